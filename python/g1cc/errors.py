"""The exceptions g1cc raises for bad meshes; all derive from `MeshError`, a `ValueError`.

`MeshReadError` (unreadable, empty or malformed file), `InvalidFaceError` (index out of range,
degenerate face, no faces), `NonFiniteVertexError` (NaN/Inf), `NonManifoldError` (edge with 3+
faces, vertex where fans meet), `OrientationError` (inconsistent neighbours). Messages name the
file and line, or the face and vertex ids.

`IgnoredTagsWarning` (a `UserWarning`) says which OpenSubdiv tags of a mesh a build does not
apply (creases, corners, holes are not supported yet): the surface is smooth across them.

`DegenerateNormalsWarning` (a `UserWarning`) says how many normals of a `normals` or
`tessellate` call are zero (tangents that vanish or are parallel: a degenerate patch).

`InternalError` (an `Exception`, not a `MeshError`) is a defect of g1cc itself: a Rust panic
caught at the boundary; no input should cause one, and its message asks for a report.
"""

from g1cc._core import (
    DegenerateNormalsWarning,
    InternalError,
    InvalidFaceError,
    MeshError,
    MeshReadError,
    NonFiniteVertexError,
    NonManifoldError,
    OrientationError,
)



class IgnoredTagsWarning(UserWarning):
    """A build did not apply some of the mesh's OpenSubdiv tags (named in the message)."""


__all__ = [
    "DegenerateNormalsWarning",
    "IgnoredTagsWarning",
    "InternalError",
    "InvalidFaceError",
    "MeshError",
    "MeshReadError",
    "NonFiniteVertexError",
    "NonManifoldError",
    "OrientationError",
]
