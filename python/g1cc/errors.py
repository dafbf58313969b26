"""The exceptions g1cc raises, one family per layer, all under `Error`; messages name the file
and line, or the face, vertex or option.

- `MeshError` (a `ValueError`): the mesh. `MeshReadError` (unreadable, empty or malformed
  file), `InvalidFaceError` (index out of range, degenerate face, no faces),
  `NonFiniteVertexError` (NaN/Inf), `NonManifoldError` (edge with 3+ faces, vertex where fans
  meet), `OrientationError` (inconsistent neighbours), and `BuildError`: a valid mesh the
  scheme cannot build as it is (the paper's precondition with prepare=False, a ring larger than
  the scheme supports, valence 2 under strict=True).
- `ExportError` (a `ValueError`): a file not written because of its format, an option or a
  number the format cannot hold (nothing was written); `WriteError` (also an `OSError`): the
  system refused the write.
- `UsageError` (a `ValueError`): a call the API does not accept (a wrong count of positions, an
  unknown option value, an operation the object does not support).
- `TooLargeError` (a `MemoryError`): an output refused before it was allocated.

`IgnoredTagsWarning` (a `UserWarning`) says which OpenSubdiv tags of a mesh a build does not
apply (face-varying and editing tags, holes); `FeatureApproximationWarning` which sharp features
the patches follow only approximately (counted in `Surface.preparation["features"]`).

`DegenerateNormalsWarning` (a `UserWarning`) says how many normals of a `normals` or
`tessellate` call are zero (tangents that vanish or are parallel: a degenerate patch).

`InternalError` (an `Exception`, not a `MeshError`) is a defect of g1cc itself: a Rust panic
caught at the boundary; no input should cause one, and its message asks for a report.
"""

from g1cc._core import (
    BuildError,
    DegenerateNormalsWarning,
    Error,
    ExportError,
    InternalError,
    InvalidFaceError,
    MeshError,
    MeshReadError,
    NonFiniteVertexError,
    NonManifoldError,
    OrientationError,
    TooLargeError,
    UsageError,
    WriteError,
)



class IgnoredTagsWarning(UserWarning):
    """A build did not apply some of the mesh's OpenSubdiv tags (named in the message)."""


class FeatureApproximationWarning(UserWarning):
    """The patches follow some sharp features only approximately (named and counted in the
    message): darts and lone sharp vertices smoothed, semi-sharp creases made sharp."""


class SingularCornerWarning(UserWarning):
    """Some patches have parallel tangents at a corner (a boundary corner under the edge-only
    rule), where derivatives in the surface's metric are unbounded: integrals of them converge
    slowly there. The message counts the patches and names the remedy."""


__all__ = [
    "BuildError",
    "DegenerateNormalsWarning",
    "Error",
    "ExportError",
    "FeatureApproximationWarning",
    "IgnoredTagsWarning",
    "InternalError",
    "InvalidFaceError",
    "MeshError",
    "MeshReadError",
    "NonFiniteVertexError",
    "NonManifoldError",
    "OrientationError",
    "SingularCornerWarning",
    "TooLargeError",
    "UsageError",
    "WriteError",
]
