"""Meshes shipped inside the package: Keenan Crane's Spot control mesh (public domain, see
`data/README_spot.txt` and `data/CC0-1.0.txt`), the default mesh of the demo."""

from importlib import resources
from pathlib import Path


def default_mesh_path() -> Path:
    """Path of the bundled Spot control mesh (188 vertices, 180 faces: triangles, quads, pentagons)."""
    return Path(str(resources.files("g1cc") / "data" / "spot_control_mesh.obj"))
