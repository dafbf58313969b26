"""Mesh layer in Python: `Mesh` and `read_mesh`, thin numpy wrappers over the Rust core.

Conventions (ring labels, vertex order after refinement, boundary rules) are in
`docs/conventions.md`.
"""

from __future__ import annotations

import os
from typing import Sequence

import numpy as np

from g1cc import _core
from g1cc.errors import InvalidFaceError, MeshError, UsageError

# Preparation steps spent on semi-sharp creases by default, and the most that ever help (no
# crease is semi-sharp after 10): from the core.
DEFAULT_CREASE_STEPS = _core.DEFAULT_CREASE_STEPS
MAX_CREASE_STEPS = _core.MAX_CREASE_STEPS


def crease_step_count(crease_steps) -> int:
    """`crease_steps` checked: an int from 0 to MAX_CREASE_STEPS."""
    if isinstance(crease_steps, bool) or not isinstance(crease_steps, (int, np.integer)) \
            or not 0 <= crease_steps <= MAX_CREASE_STEPS:
        raise UsageError(f"crease_steps must be an integer from 0 to {MAX_CREASE_STEPS}, not {crease_steps!r}")
    return int(crease_steps)

BOUNDARY_RULES = tuple(_core.BOUNDARY_RULES)  # ("edge-only", "edge-and-corner"), from the core
VERTEX_RULES = ("smooth", "dart", "crease", "corner")


def _faces_to_arrays(faces) -> tuple[np.ndarray, np.ndarray]:
    """(F, k) integer array or sequence of index sequences -> (offsets (F+1,), indices)."""
    if isinstance(faces, np.ndarray) and faces.ndim == 2:
        array = faces
        if not np.issubdtype(array.dtype, np.integer):
            if not np.all(np.isfinite(array)) or not np.all(array == np.round(array)):
                raise InvalidFaceError("face indices must be integers")
            array = array.astype(np.int64)
        count, size = array.shape
        return np.arange(count + 1, dtype=np.int64) * size, np.ascontiguousarray(array, dtype=np.int64).ravel()
    try:
        lists = [np.asarray(face) for face in faces]
    except TypeError as error:
        raise InvalidFaceError(f"faces must be an (F, k) array or a list of index lists: {error}") from None
    for number, face in enumerate(lists):
        if face.ndim != 1 or (face.size and not np.issubdtype(face.dtype, np.integer)):
            raise InvalidFaceError(f"face {number} is not a list of integer vertex indices: {face.tolist()!r}")
    sizes = np.fromiter((face.size for face in lists), dtype=np.int64, count=len(lists))
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    indices = np.concatenate(lists).astype(np.int64) if lists else np.zeros(0, dtype=np.int64)
    return offsets, indices


def real_positions(vertices) -> np.ndarray:
    """`vertices` as float64, refusing what would be converted with a loss (complex numbers
    lose their imaginary part, strings and objects are not coordinates)."""
    array = np.asarray(vertices)
    if array.dtype.kind not in "fiub":
        raise MeshError(f"vertices must be real numbers, not {array.dtype}")
    return array.astype(np.float64, copy=False)


class Mesh:
    """A validated manifold polygon mesh with its half-edge topology.

    Parameters
    ----------
    vertices : (V, 3) float array of positions.
    faces : (F, k) integer array, or a list of F index lists of any sizes (0-based).
    reorient : flip faces of orientable components into agreement instead of raising
        `OrientationError`.

    Raises a subclass of `MeshError` for out-of-range or degenerate faces, NaN/Inf
    coordinates, non-manifold edges or vertices and inconsistent orientation.
    Vertices no face uses are kept (indices match the input) and reported by `info()`.
    """

    __slots__ = ("_core",)

    def __init__(self, vertices, faces, *, reorient: bool = False, creases=None, crease_sharpness=None,
                 corners=None, corner_sharpness=None, holes=None, boundary: str | None = None,
                 split_pinches: bool = True):
        positions = real_positions(vertices)
        if positions.ndim != 2 or positions.shape[1] != 3:
            raise MeshError(f"vertices must have shape (V, 3), not {positions.shape}")
        offsets, indices = _faces_to_arrays(faces)
        if isinstance(creases, dict):
            if crease_sharpness is not None:
                raise UsageError("creases given as a dict carry their sharpness: leave crease_sharpness out")
            crease_sharpness = list(creases.values())
            creases = list(creases.keys())
        if isinstance(corners, dict):
            if corner_sharpness is not None:
                raise UsageError("corners given as a dict carry their sharpness: leave corner_sharpness out")
            corner_sharpness = list(corners.values())
            corners = list(corners.keys())
        self._core = _core.Mesh(np.ascontiguousarray(positions), offsets, indices, reorient,
                                _ids(creases, "creases", (-1, 2)), _sharpness(crease_sharpness, "crease_sharpness"),
                                _ids(corners, "corners", (-1,)), _sharpness(corner_sharpness, "corner_sharpness"),
                                _ids(holes, "holes", (-1,)), boundary, bool(split_pinches))

    @classmethod
    def _wrap(cls, core: _core.Mesh) -> "Mesh":
        mesh = cls.__new__(cls)
        mesh._core = core
        return mesh

    @property
    def vertices(self) -> np.ndarray:
        """(V, 3) float64 positions (a copy)."""
        return self._core.vertices

    @property
    def pinch_copies(self) -> np.ndarray:
        """(K,) int64: the vertex each vertex after the input's copies, where pinch vertices were
        split when the mesh was made (vertex V_input + k copies `pinch_copies[k]`); empty when
        none was."""
        return self._core.pinch_copies

    @property
    def face_offsets(self) -> np.ndarray:
        """(F+1,) int64: face f is ``face_indices[face_offsets[f]:face_offsets[f+1]]``."""
        return self._core.face_offsets

    @property
    def face_indices(self) -> np.ndarray:
        """(sum of face sizes,) int64 vertex indices of all faces, face after face."""
        return self._core.face_indices

    @property
    def faces(self) -> np.ndarray | list[np.ndarray]:
        """(F, k) int64 array when every face has k vertices, else a list of F index arrays."""
        offsets, indices = self.face_offsets, self.face_indices
        sizes = np.diff(offsets)
        if sizes.size and np.all(sizes == sizes[0]):
            return indices.reshape(-1, int(sizes[0]))
        return np.split(indices, offsets[1:-1])

    @property
    def vertex_count(self) -> int:
        return self._core.vertex_count

    @property
    def face_count(self) -> int:
        return self._core.face_count

    @property
    def creases(self) -> tuple[np.ndarray, np.ndarray]:
        """The creased edges: ((E, 2) int64 vertex pairs, (E,) float64 sharpness). Sharpness is
        OpenSubdiv's: 0 smooth, 10 (or more, stored as 10) infinitely sharp, fractional
        values allowed; each Catmull–Clark step takes 1 off."""
        return self._core.creases

    @property
    def corners(self) -> tuple[np.ndarray, np.ndarray]:
        """The sharp vertices: ((C,) int64 vertices, (C,) float64 sharpness)."""
        return self._core.corners

    @property
    def holes(self) -> np.ndarray:
        """(H,) int64 faces that are holes: they make no patches, but their vertices still act
        on the faces around them."""
        return self._core.holes

    @property
    def interpolate_boundary(self) -> str | None:
        """The boundary rule the mesh asks for ('edge-only' or 'edge-and-corner', from an OBJ
        `t interpolateboundary` tag or `Mesh(boundary=...)`), or None. Subdivision, limits and
        builds use it when not given a `boundary` of their own."""
        return self._core.interpolate_boundary

    def without_features(self) -> "Mesh":
        """The same mesh with no creases, corners or holes (`ignore_creases=True` builds on it)."""
        return Mesh._wrap(self._core.without_features())

    @property
    def tags(self) -> list[dict]:
        """The OpenSubdiv `t` tags read with the mesh that g1cc does not apply (creases,
        corners, holes and the boundary rule are applied, and are not listed here): dicts with
        name, ints, floats, strings."""
        return self._core.tags

    def info(self) -> dict:
        """Table 2 statistics (keys defined in `docs/conventions.md`, "Statistics": vertices,
        faces, edges, face_sizes, interior_ev_by_valence, boundary_ev_by_valence, boundary_loops,
        components, euler_characteristic, evs_isolated, …), plus genus, precondition_ok,
        precondition (offending faces and vertices) and prepare_steps. Histogram keys are str."""
        return self._core.info()

    def precondition(self) -> dict:
        """The paper's precondition: lists `non_quad_faces`, `faces_with_several_evs`,
        `evs_with_irregular_ring`; all empty when it holds."""
        return self._core.precondition()

    def subdivide(self, levels: int = 1, boundary: str | None = None) -> "Mesh":
        """Catmull–Clark refinement, `levels` times, with OpenSubdiv's crease rules. Vertex v
        stays vertex v; then edge points, then face points. Creases, corners and holes are kept
        (sharpness less 1 per step). boundary: 'edge-only' (smooth corners) or
        'edge-and-corner'; None takes the mesh's own (`interpolate_boundary`), else edge-only."""
        if levels < 0:
            raise UsageError(f"levels must be >= 0, not {levels}")
        return Mesh._wrap(self._core.subdivide(levels, boundary))

    def prepare(self, boundary: str | None = None, *, report: bool = False, crease_steps: int = DEFAULT_CREASE_STEPS):
        """Catmull–Clark steps until the paper's precondition holds (0, 1 or 2 steps), after
        those that make semi-sharp creases smooth or infinitely sharp (at most `crease_steps`,
        0..10; creases still semi-sharp then are made infinitely sharp, and counted). The
        precondition is checked on the mesh the patches see: cut along the creases, without the
        hole faces. Returns the prepared mesh, or (mesh, {"steps": int, "reasons": [[str]],
        "features": {...}}) with report=True."""
        core, steps = self._core.prepare(boundary, crease_step_count(crease_steps))
        prepared = Mesh._wrap(core)
        return (prepared, steps) if report else prepared

    def limit_points(self, boundary: str | None = None) -> np.ndarray:
        """(V, 3) exact Catmull–Clark limit positions of the vertices. A crease or corner vertex
        takes OpenSubdiv's limit rule for its sharpness at this level (as
        `Far::PrimvarRefiner::Limit`): exact once semi-sharp features have been refined away."""
        return self._core.limit_frames(boundary)[0]

    def limit_normals(self, boundary: str | None = None) -> np.ndarray:
        """(V, 3) exact unit limit normals (zero for unused vertices)."""
        return self._core.limit_frames(boundary)[3]

    def limit_tangents(self, boundary: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Two (V, 3) limit tangent arrays, scaled like OpenSubdiv's limit tangent masks."""
        frames = self._core.limit_frames(boundary)
        return frames[1], frames[2]

    def vertex_classes(self) -> dict:
        """Per vertex, (V,) arrays: "used" (by a face), "boundary", "faces" (number of faces
        around it), "valence" (edges: faces, plus one on the boundary) and "extraordinary"
        (interior with valence != 4, or boundary with 3+ faces)."""
        used, boundary, faces, extraordinary = self._core.vertex_classes()
        return {"used": used, "boundary": boundary, "faces": faces,
                "valence": faces + (boundary & used), "extraordinary": extraordinary}

    def vertex_rules(self, boundary: str | None = None) -> np.ndarray:
        """(V,) str: each vertex's OpenSubdiv rule at this level: "smooth" (no sharp edge;
        also unused vertices), "dart" (one sharp edge: smooth too), "crease" (two: the cubic
        B-spline rule along them) or "corner" (a sharp vertex, or three or more sharp edges).
        Boundary edges are sharp; under 'edge-and-corner' a boundary vertex with one face is a
        corner."""
        return np.array(VERTEX_RULES)[self._core.vertex_rules(boundary)]

    def one_ring(self, vertex: int) -> dict:
        """Counter-clockwise one-ring: center, edge_neighbors (e_1..e_N, or e_0..e_k on the
        boundary), face_neighbors (f_i of face (v, e_i, f_i, e_i+1)), faces, is_boundary."""
        return self._core.one_ring(vertex)

    def ev_patch_stencil(self, face: int, corner: int) -> np.ndarray:
        """The 2N+8 vertex stencil of quad `face` whose extraordinary vertex is its `corner`-th
        vertex: [v, e_1..e_N, f_1..f_N] then the 7 outer vertices (docs/conventions.md)."""
        return self._core.ev_patch_stencil(face, corner)

    def write(self, path: str | os.PathLike) -> None:
        """Writes .obj, .off or .ply (by extension), atomically."""
        self._core.write(os.fspath(path))

    def _repr_html_(self) -> str:
        """Jupyter: the mesh's (ACC3) surface in the interactive viewer, and its statistics."""
        from g1cc.notebook import mesh_html

        return mesh_html(self)

    def _repr_png_(self) -> bytes | None:
        """Jupyter where no JavaScript runs: an isophote render of the ACC3 surface (pyvista)."""
        from g1cc.notebook import mesh_png

        return mesh_png(self)

    def __repr__(self) -> str:
        creases, holes = len(self.creases[1]), len(self.holes)
        features = (f", creases={creases}" if creases else "") + (f", holes={holes}" if holes else "")
        return f"Mesh(vertices={self.vertex_count}, faces={self.face_count}{features})"


def _ids(values, name: str, shape: tuple[int, ...]) -> np.ndarray | None:
    """`values` as an int64 array of `shape` (None stays None); ids must be whole numbers."""
    if values is None:
        return None
    array = np.asarray(values)
    if array.size == 0:
        array = array.reshape(0, *shape[1:])
    if not (np.issubdtype(array.dtype, np.integer) or array.size == 0):
        raise UsageError(f"{name} must hold integer ids, not {array.dtype}")
    try:
        return np.ascontiguousarray(array.astype(np.int64).reshape(shape))
    except ValueError:
        raise UsageError(f"{name} must have shape {tuple('N' if d == -1 else d for d in shape)}, not {array.shape}") from None


def _sharpness(values, name: str) -> np.ndarray | None:
    if values is None:
        return None
    array = np.asarray(values, dtype=np.float64).reshape(-1)
    return np.ascontiguousarray(array)


def read_mesh(path: str | os.PathLike, *, reorient: bool = False, split_pinches: bool = True) -> Mesh:
    """Reads an .obj, .off or .ply mesh (ASCII or binary PLY) and validates it.

    Raises a `MeshError` subclass naming the file and line for unreadable or malformed input.
    With reorient=True, faces of orientable components are flipped into agreement. A pinch
    vertex (two or more fans of faces meeting at one vertex) gets one copy per fan, appended
    after the file's vertices (`Mesh.pinch_copies`; `info()["pinch_vertices_split"]`);
    split_pinches=False makes it a `NonManifoldError` instead.
    """
    core, _flipped = _core.read_mesh_file(os.fspath(path), reorient, bool(split_pinches))
    return Mesh._wrap(core)


__all__: Sequence[str] = ["Mesh", "read_mesh", "BOUNDARY_RULES"]
