"""g1cc: Catmull–Clark control meshes to CAD-ready polynomial Bézier surfaces.

Bicubic patches on regular faces and exactly G1 biquintic patches around extraordinary
vertices, after Marsala, Mantzaflaris & Mourrain, "G1-smooth Biquintic Approximation of
Catmull-Clark Subdivision Surfaces" (CAGD 99, 2022). Arrays in, arrays out: positions are
(V, 3) float64 numpy arrays, faces (F, k) integer arrays or lists of index lists.
"""

from g1cc import analysis, errors, viewer
from g1cc.errors import *  # noqa: F403 (the exception classes, listed in errors.__all__)
from g1cc.mesh import Mesh, read_mesh
from g1cc.sample_data import default_mesh_path
from g1cc.schemes import masks
from g1cc.surface import Surface, Tessellation, build

__all__ = [*errors.__all__, "Mesh", "Surface", "Tessellation", "build", "default_mesh_path", "masks", "read_mesh"]
__version__ = "0.1.0"
