"""g1cc: Catmull–Clark control meshes to CAD-ready polynomial Bézier surfaces.

Bicubic patches on regular faces and exactly G1 biquintic patches around extraordinary
vertices, after Marsala, Mantzaflaris & Mourrain, "G1-smooth Biquintic Approximation of
Catmull-Clark Subdivision Surfaces" (CAGD 99, 2022). Arrays in, arrays out: positions are
(V, 3) float64 numpy arrays, faces (F, k) integer arrays or lists of index lists.
"""

from g1cc import analysis, errors, iga, viewer
from g1cc.errors import *  # noqa: F403 (the exception classes, listed in errors.__all__)
from g1cc.mesh import Mesh, read_mesh
from g1cc.sample_data import default_mesh_path
from g1cc.schemes import masks
from g1cc.surface import Surface, Tessellation, build

__all__ = [*errors.__all__, "Mesh", "Surface", "Tessellation", "build", "default_mesh_path", "masks", "read_mesh"]
__version__ = "0.1.0"

# Subpackages whose imports are heavy (pyvista, matplotlib, rhino3dm) or only for the command
# line load on first use, as numpy's and scipy's do: `import g1cc; g1cc.render.render(...)`.
_LAZY_SUBMODULES = ("batch", "cli", "plots", "render", "report", "rhino")


def __getattr__(name: str):
    if name in _LAZY_SUBMODULES:
        import importlib

        return importlib.import_module(f"g1cc.{name}")
    raise AttributeError(f"module 'g1cc' has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_LAZY_SUBMODULES])
