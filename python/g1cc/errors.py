"""The exceptions g1cc raises for bad meshes; all derive from `MeshError`, a `ValueError`.

`MeshReadError` (unreadable, empty or malformed file), `InvalidFaceError` (index out of range,
degenerate face, no faces), `NonFiniteVertexError` (NaN/Inf), `NonManifoldError` (edge with 3+
faces, vertex where fans meet), `OrientationError` (inconsistent neighbours). Messages name the
file and line, or the face and vertex ids.
"""

from g1cc._core import (
    InvalidFaceError,
    MeshError,
    MeshReadError,
    NonFiniteVertexError,
    NonManifoldError,
    OrientationError,
)

__all__ = [
    "InvalidFaceError",
    "MeshError",
    "MeshReadError",
    "NonFiniteVertexError",
    "NonManifoldError",
    "OrientationError",
]
