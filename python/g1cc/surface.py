"""Surfaces of Bézier patches built on a mesh: `build`, `Surface`, `Tessellation`.

Patch k lies on face k of `Surface.mesh` (the mesh after preparation); its net `b_ij` (i along
u) has `b_00` at the face's first vertex with u running towards its second vertex. Conventions:
`docs/conventions.md`.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from g1cc import _core
from g1cc.errors import ExportError, FeatureApproximationWarning, IgnoredTagsWarning, UsageError
from g1cc.mesh import DEFAULT_CREASE_STEPS, MAX_CREASE_STEPS, Mesh, crease_step_count, real_positions

SCHEMES = tuple(_core.SCHEMES)  # ("acc3", "g1"), from the core
DERIVATIVE_KEYS = ("P", "Pu", "Pv", "Puu", "Puv", "Pvv")
TESSELLATION_FORMATS = (".obj", ".ply", ".stl", ".glb")
EXACT_FORMATS = (".step", ".stp", ".igs", ".iges", ".xml", ".bv", ".3dm", ".vtu")
SAVE_FORMATS = EXACT_FORMATS + TESSELLATION_FORMATS


@dataclass(frozen=True)
class Tessellation:
    """A k×k grid of samples per patch, vertices repeated along patch edges.

    positions, normals: (n, 3) float64 (exact unit normals from the derivatives);
    gauss, mean: (n,) curvatures; patch_ids: (n,) int64; uv: (n, 2) local parameters;
    triangles: (t, 3) int64 vertex indices, counter-clockwise like the patches.
    Vertex `p k² + a k + b` is sample (u, v) = (a, b)/(k − 1) of patch p.
    """

    positions: np.ndarray
    normals: np.ndarray
    gauss: np.ndarray
    mean: np.ndarray
    patch_ids: np.ndarray
    uv: np.ndarray
    triangles: np.ndarray

    def __repr__(self) -> str:
        # The arrays' sizes, not their contents (the dataclass default prints them whole).
        patches = int(self.patch_ids.max()) + 1 if self.patch_ids.size else 0
        return (f"Tessellation(samples={self.positions.shape[0]}, triangles={self.triangles.shape[0]}, "
                f"patches={patches}, dtype={self.positions.dtype})")


CURVATURE_KEYS = ("gauss", "mean", "k1", "k2", "direction1", "direction2")


def _integer(value, what: str) -> int:
    """`value` as a Python int if it is an integer (bool excluded), else a TypeError."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{what} must be an integer, not {value!r}")
    return int(value)


def _patch_index(patch) -> int:
    return _integer(patch, "patch")


def _derivative_order(derivatives) -> int:
    if type(derivatives) is int and 0 <= derivatives <= 2:
        return derivatives
    order = _integer(derivatives, "derivatives")
    if order not in (0, 1, 2):
        raise UsageError(f"derivatives must be 0, 1 or 2, not {order}")
    return order


def _sample_count(samples, least: int) -> int:
    count = _integer(samples, "samples")
    if count < least:
        raise UsageError(f"samples must be at least {least}, not {count}")
    return count


def _patch_selection(patches):
    if patches is None:
        return None
    ids = np.asarray(patches)
    if ids.dtype.kind not in "iu":
        raise TypeError(f"patches must be integers, not {ids.dtype}")
    return np.ascontiguousarray(ids.ravel(), dtype=np.int64)


def _out_arrays(out, order: int):
    """The arrays of an `out=` dict as (n, 3) views, in key order, or None."""
    if out is None:
        return None
    keys = DERIVATIVE_KEYS[:[1, 3, 6][order]]
    if not isinstance(out, Mapping):
        raise UsageError(f"out must be a dict of arrays keyed {', '.join(keys)} (as evaluate returns), "
                         f"not {type(out).__name__}")
    missing = [key for key in keys if key not in out]
    if missing:
        raise UsageError(f"out needs the arrays {', '.join(keys)} for derivatives={order}; missing {', '.join(missing)}")
    views = []
    for key in keys:
        array = out[key]
        if not isinstance(array, np.ndarray) or array.dtype != np.float64 or not array.flags.c_contiguous \
                or not array.flags.writeable or array.shape[-1:] != (3,):
            raise UsageError(f"out[{key!r}] must be a writeable C-contiguous float64 array of 3-vectors")
        views.append(array.reshape(-1, 3))
    return views


def _grid_shape(array, samples: int):
    return array.reshape(-1, samples, samples, *array.shape[1:])


def _real_parameters(values, name: str) -> np.ndarray:
    array = np.asarray(values)
    if array.dtype.kind not in "fiu":
        raise TypeError(f"{name} must be real numbers, not {array.dtype}")
    return np.ascontiguousarray(array.ravel(), dtype=np.float64)


def _ready(array, dtype) -> bool:
    """Whether `array` is already a contiguous 1-D numpy array of `dtype` (then it is passed on
    as it is: the checks below cost microseconds, more than evaluating a few points)."""
    return type(array) is np.ndarray and array.dtype == dtype and array.ndim == 1 and array.flags.c_contiguous


def _points(patch_ids, u, v):
    """The (patch, u, v) arrays of a query as contiguous int64 / float64 (no copy when they are
    already); patch ids must be integers (a float id is refused, never truncated)."""
    if _ready(patch_ids, np.int64) and _ready(u, np.float64) and _ready(v, np.float64) and patch_ids.size == u.size:
        return patch_ids, u, v
    ids = np.asarray(patch_ids)
    if ids.dtype.kind not in "iu":
        raise TypeError(f"patch_ids must be integers, not {ids.dtype}")
    if ids.dtype == np.uint64 and ids.size and ids.max() > np.iinfo(np.int64).max:
        raise IndexError(f"patch id {ids.max()} is out of range")
    patch_ids = np.ascontiguousarray(ids.ravel(), dtype=np.int64)
    u, v = _real_parameters(u, "u"), _real_parameters(v, "v")
    if patch_ids.size == 1 and u.size > 1:
        patch_ids = np.full(u.size, patch_ids[0], dtype=np.int64)
    return patch_ids, u, v


class Surface:
    """Bézier patches approximating the Catmull–Clark limit of a mesh; made by `build`."""

    __slots__ = ("_core", "_mesh")

    def __init__(self, core: _core.Surface):
        self._core = core
        self._mesh = None

    @property
    def mesh(self) -> Mesh:
        """The mesh the patches are built on: the input after the preparation steps (`prepared`),
        cut along its infinitely sharp creases."""
        if self._mesh is None:
            self._mesh = Mesh._wrap(self._core.mesh)
        return self._mesh

    @property
    def valence_two_fallback(self) -> dict:
        """Where a G1 surface is only C0: the interior vertices of valence 2 of `mesh`, whose
        faces have ACC3 patches (the paper's masks need valence 3 or more). Returns
        `vertices` (int64), `patches` (the faces around them) and `normal_angle_max_deg`, the
        largest normal jump across the patch edges at those vertices (0 when there are none)."""
        vertices = self._core.valence_two_fallback
        if vertices.size == 0:
            return {"vertices": vertices, "patches": np.zeros(0, np.int64), "normal_angle_max_deg": 0.0}
        from g1cc.analysis import edge_quality

        edges = edge_quality(self)["edges"]
        touching = np.isin(edges["vertices"], vertices).any(axis=1)
        faces = self.mesh.faces
        patches = [f for f in range(self.patch_count) if np.isin(faces[f], vertices).any()]
        return {"vertices": vertices, "patches": np.array(patches, dtype=np.int64),
                "normal_angle_max_deg": float(edges["normal_angle_max_deg"][touching].max(initial=0.0))}

    @property
    def prepared(self) -> Mesh:
        """The input after the preparation steps, with its creases: `mesh` is this mesh cut
        along its infinitely sharp creases (the same faces; a crease vertex has one copy per
        side)."""
        return Mesh._wrap(self._core.prepared)

    @property
    def vertex_origin(self) -> np.ndarray:
        """(V,) int64: for each vertex of `mesh`, the vertex of `prepared` it copies (so
        `S[:, w]` belongs to `prepared` vertex `vertex_origin[w]`); the identity when nothing
        was cut."""
        return self._core.vertex_origin

    @property
    def cage(self) -> Mesh:
        """The mesh as given to `build`."""
        return Mesh._wrap(self._core.cage)

    @property
    def scheme(self) -> str:
        return self._core.scheme

    @property
    def boundary(self) -> str:
        """The corner rule of the preparation steps and the patches ("edge-only" or
        "edge-and-corner")."""
        return self._core.boundary

    @property
    def preparation(self) -> dict:
        """{"steps": Catmull-Clark steps taken before building, "reasons": [[str]]}."""
        return self._core.preparation

    @property
    def patch_count(self) -> int:
        return self._core.patch_count

    @property
    def degrees(self) -> np.ndarray:
        """(P,) int64 degree of each patch (3 for bicubic, 5 for biquintic)."""
        return self._core.degrees

    def degenerate_corners(self) -> dict:
        """The patch corners without a normal: parallel or vanishing tangents there,
        ‖Pu × Pv‖ ≤ 1e-10 ‖Pu‖ ‖Pv‖ (under the edge-only rule, the one-face corners of a mesh's
        boundary, where the smooth boundary curve runs through both sides). `patch` and
        `corner` (0: (0, 0), 1: (1, 0), 2: (1, 1), 3: (0, 1)) arrays, one entry a corner; the
        normals there are taken just inside the patch (and the calls that return them warn)."""
        ids = np.repeat(np.arange(self.patch_count), 4)
        corner = np.tile(np.arange(4), self.patch_count)
        d = self.evaluate(ids, np.array([0.0, 1.0, 1.0, 0.0])[corner], np.array([0.0, 0.0, 1.0, 1.0])[corner], derivatives=1)
        area = np.linalg.norm(np.cross(d["Pu"], d["Pv"]), axis=1)
        singular = area <= 1e-10 * np.linalg.norm(d["Pu"], axis=1) * np.linalg.norm(d["Pv"], axis=1)
        return {"patch": ids[singular], "corner": corner[singular]}

    @property
    def face_of_patch(self) -> np.ndarray:
        """(P,) int64: the face of `prepared` each patch lies on. Patch k is face k of `mesh`, and
        of `prepared` too unless it has holes (hole faces make no patches)."""
        return self._core.face_of_patch

    @property
    def adjacency(self) -> dict:
        """Per patch side s (0: v=0, 1: u=1, 2: v=1, 3: u=0): `neighbor` (P, 4) patch across it
        (-1 on the boundary), `neighbor_side` (P, 4), `reversed` (P, 4) whether the neighbour's
        side parameter runs against ours (see `docs/conventions.md`)."""
        neighbor, side, reversed_ = self._core.adjacency()
        return {"neighbor": neighbor, "neighbor_side": side, "reversed": reversed_}

    def control_net(self, patch: int) -> np.ndarray:
        """(d+1, d+1, 3) control points `b[i][j]` of one patch, i along u: that patch's net alone,
        computed on each call (`control_points()` gives every net at once)."""
        net = self._core.control_net(_patch_index(patch))
        d = int(round(np.sqrt(net.shape[0]))) - 1
        return net.reshape(d + 1, d + 1, 3)

    def control_points(self) -> tuple[np.ndarray, np.ndarray]:
        """All control points (N, 3), nets one after the other, and the (P+1,) offsets: the rows
        of `smoothing_matrix() @ mesh.vertices`."""
        return self._core.control_points()

    def evaluate(self, patch_ids, u, v, derivatives: int = 0, *, out=None) -> dict:
        """Positions and derivatives at (patch, u, v) points: dict of (n, 3) arrays keyed
        "P" (derivatives=0), plus "Pu", "Pv" (1), plus "Puu", "Puv", "Pvv" (2).
        patch_ids: int array (or one id for all points); u, v: float arrays in [0, 1].
        Points may come in any order (each patch's net is computed about once per call); the
        GIL is released while they are evaluated, and the values are the same bits for any
        order and thread count. Fresh arrays are cut from one allocation per call, which
        lives while any of them does; once all are freed, an allocation of 32 to 256 MiB is
        kept for the next call of its size (at most two are kept). out: a dict like the
        result (C-contiguous float64 arrays of the same shapes) to write into instead of fresh
        arrays, e.g. the previous result when re-evaluating after `update`."""
        order = _derivative_order(derivatives)
        arrays = self._core.evaluate(*_points(patch_ids, u, v), order, _out_arrays(out, order))
        if out is not None:
            return {key: out[key] for key in DERIVATIVE_KEYS[:len(arrays)]}
        return dict(zip(DERIVATIVE_KEYS, arrays))

    def evaluate_grid(self, samples: int, patches=None, derivatives: int = 0, *, out=None) -> dict:
        """A `samples`×`samples` grid on each patch, u = a/(samples−1), v = b/(samples−1)
        (samples = 1: the patch centre): dict of (P, samples, samples, 3) arrays keyed as
        `evaluate`, entry [s, a, b] on the s-th patch of `patches` (every patch when None).
        out: as in `evaluate`, arrays of shape (P, samples, samples, 3)."""
        selection = _patch_selection(patches)
        order = _derivative_order(derivatives)
        arrays = self._core.evaluate_grid(_sample_count(samples, 1), selection, "derivatives", order,
                                          _out_arrays(out, order))
        if out is not None:
            return {key: out[key] for key in DERIVATIVE_KEYS[:len(arrays)]}
        return {key: _grid_shape(array, samples) for key, array in zip(DERIVATIVE_KEYS, arrays)}

    def normals_grid(self, samples: int, patches=None) -> np.ndarray:
        """(P, samples, samples, 3) unit normals on the grid of `evaluate_grid`."""
        array = self._core.evaluate_grid(_sample_count(samples, 1), _patch_selection(patches), "normals", 1)
        return _grid_shape(array, samples)

    def curvatures_grid(self, samples: int, patches=None) -> dict:
        """`curvatures` on the grid of `evaluate_grid`: (P, samples, samples) scalars and
        (P, samples, samples, 3) directions."""
        arrays = self._core.evaluate_grid(_sample_count(samples, 1), _patch_selection(patches), "curvatures", 2)
        return {key: _grid_shape(array, samples) for key, array in zip(CURVATURE_KEYS, arrays)}

    def normals(self, patch_ids, u, v) -> np.ndarray:
        """(n, 3) unit normals Pu × Pv / ‖Pu × Pv‖."""
        return self._core.normals(*_points(patch_ids, u, v))

    def curvatures(self, patch_ids, u, v) -> dict:
        """Curvatures at (patch, u, v): "gauss", "mean", "k1" ≥ "k2" (n,), and unit principal
        directions "direction1", "direction2" (n, 3), cut from one allocation (it lives while
        any of them does). Sign: with normal Pu × Pv, a sphere with outward normals has mean
        curvature −1/r."""
        return dict(zip(CURVATURE_KEYS, self._core.curvatures(*_points(patch_ids, u, v))))

    def smoothing_matrix(self):
        """The smoothing operator S as a scipy.sparse.csr_matrix of shape (control points,
        vertices of `mesh`): `S @ mesh.vertices` gives every control point, in the order of
        `control_points()`. Every row sums to 1."""
        from scipy.sparse import csr_matrix

        indptr, indices, data, shape = self._core.smoothing_matrix_csr()
        return csr_matrix((data, indices, indptr), shape=shape)

    def update(self, vertices) -> None:
        """New control points for moved vertices, topology untouched: `vertices` (V, 3) are the
        cage's (refined again through the preparation steps) or those of `mesh`."""
        self._core.update(np.ascontiguousarray(real_positions(vertices)))
        self._mesh = None

    def tessellate(self, samples: int = 8, *, curvatures: bool = True, dtype=np.float64) -> Tessellation:
        """A `samples`×`samples` grid per patch with exact normals, and Gauss and mean curvature
        unless `curvatures=False` (then `gauss` and `mean` are None, and the second derivatives
        are never computed). dtype: np.float64 or np.float32 for the float arrays (what
        renderers and glTF use); ids and triangles stay int64."""
        single = np.dtype(dtype) == np.float32
        if not single and np.dtype(dtype) != np.float64:
            raise UsageError(f"dtype must be float64 or float32, not {np.dtype(dtype)}")
        return Tessellation(*self._core.tessellate(_sample_count(samples, 2), bool(curvatures), single))

    def save(self, path: str | os.PathLike, samples: int = 8, *, schema: str = "ap214", unit: str = "mm",
             smoothing_matrix: bool = False, tessellated: bool = False) -> None:
        """Writes the surface, atomically; the format comes from the extension:
        .step/.stp (exact B-spline patches sewn into one shell; `schema` "ap214" or "ap242",
        `unit` "mm", "cm", "m" or "in"), .igs/.iges (IGES 5.3, entity 128 per patch), .xml (G+Smo
        multipatch with interfaces and boundary; `smoothing_matrix=True` adds S), .bv (BezierView),
        .3dm (Rhino, one NURBS surface per patch; needs the rhino3dm package), .vtu (exact
        VTK_BEZIER_QUADRILATERAL cells; `tessellated=True`: triangles with normals, curvatures,
        patch id and (u, v) as point data),
        .obj (tessellation with normals), .ply (tessellation with normals, gauss, mean, patch, u,
        v), .stl (binary) or .glb (glTF 2.0 with normals and _GAUSS, _MEAN, _PATCH attributes);
        `samples` per patch side for the tessellations. See docs/formats.md."""
        suffix = Path(path).suffix.lower()
        samples = _sample_count(samples, 2)
        if suffix == ".3dm":
            from g1cc.rhino import write_3dm

            write_3dm(self, path)
        elif suffix in SAVE_FORMATS:
            self._core.save(os.fspath(path), samples, schema, unit, smoothing_matrix, tessellated)
        else:
            raise ExportError(f"{path}: cannot save a surface as {suffix or 'a file without extension'}; "
                            f"use one of {', '.join(SAVE_FORMATS)}")

    def _repr_html_(self) -> str:
        """Jupyter: the interactive viewer inline, and the surface's numbers (g1cc.notebook)."""
        from g1cc.notebook import surface_html

        return surface_html(self)

    def _repr_png_(self) -> bytes | None:
        """Jupyter where no JavaScript runs: an isophote render (needs pyvista, else None)."""
        from g1cc.notebook import surface_png

        return surface_png(self)

    def __repr__(self) -> str:
        return f"Surface(scheme={self.scheme!r}, patches={self.patch_count})"


def _warn_of_ignored_tags(mesh: Mesh) -> None:
    """One `IgnoredTagsWarning` naming the tags a build does not apply (creases, corners, holes
    and the boundary rule are applied): ignored input must never look like applied input."""
    counts: dict[str, int] = {}
    for tag in mesh.tags:
        counts[tag["name"]] = counts.get(tag["name"], 0) + 1
    if counts:
        listed = ", ".join(f"{name} ×{count}" for name, count in sorted(counts.items()))
        warnings.warn(IgnoredTagsWarning(
            f"some of the mesh's OpenSubdiv tags are not applied ({listed}): "
            "creases, corners, holes and the boundary rule are"), stacklevel=3)


def _warn_of_approximated_features(surface: "Surface") -> None:
    """One `FeatureApproximationWarning` when the patches could not follow every sharp feature
    exactly (each case is counted in `surface.preparation["features"]`)."""
    features = surface.preparation["features"]
    parts = []
    if features["semi_sharp_made_sharp"]:
        parts.append(f"{features['semi_sharp_made_sharp']} semi-sharp crease edges still sharp after "
                     f"{surface.preparation['steps']} steps were made infinitely sharp (crease_steps, up to "
                     f"{MAX_CREASE_STEPS}, refines further)")
    if features["smoothed_dart_edges"]:
        parts.append(f"{features['smoothed_dart_edges']} crease edges of chains ending inside the surface (darts) "
                     "are smooth in the patches")
    if features["smoothed_corners"]:
        parts.append(f"{features['smoothed_corners']} sharp vertices on no crease are smooth in the patches")
    if features.get("c0_corner_fans"):
        parts.append(f"{features['c0_corner_fans']} corners of two faces sharing a face with another fan keep ACC3 "
                     "patches (C0 across their inner edge)")
    if parts:
        warnings.warn(FeatureApproximationWarning("; ".join(parts) + " (docs/conventions.md, \"Creases, corners and "
                                                  "holes\")"), stacklevel=3)


def build(mesh: Mesh, scheme: str = "g1", strategy: str = "cs-s", theta: float | None = None, *,
          prepare: bool = True, boundary: str | None = None, uniform_quintic: bool = False,
          ignore_creases: bool = False, strict: bool = False, crease_steps: int = DEFAULT_CREASE_STEPS) -> Surface:
    """Builds the Bézier surface of `mesh`.

    scheme: "g1" (the default, the paper: G1 biquintic patches on faces with an EV, ACC3 bicubic
    elsewhere) or "acc3" (Loop & Schaefer's bicubic patches, C0 at extraordinary vertices).
    strategy (g1): "cs-s" (default), "cs-as", "ncs-s", "ncs-as"; theta overrides its split
    parameter θ of eq. (31) (any value but -1, or float("inf")).
    prepare: refine the mesh first when the scheme needs it (ACC3: one Catmull–Clark step makes
    a polygon mesh all quads; G1: steps until the paper's precondition holds); with
    prepare=False such a mesh raises `BuildError` (a `MeshError`) naming the offending faces.
    boundary: corner rule of those steps and of the patches ("edge-only" or "edge-and-corner");
    None takes the mesh's own (`Mesh.interpolate_boundary`), else edge-only.
    Creases and corners (`Mesh.creases`, `Mesh.corners`) are part of the surface: preparation
    also refines until semi-sharp creases are smooth or infinitely sharp (at most `crease_steps`
    steps, 0..10, each quadrupling the faces; what is still semi-sharp then is made infinitely
    sharp and counted), and the patches are cut along infinitely sharp creases (C0 there, G1
    elsewhere; see `preparation["features"]`). ignore_creases=True builds the smooth surface
    instead, on purpose.
    uniform_quintic (g1): elevate the ACC3 patches so that every patch has degree 5.
    An interior vertex of valence 2 (Blender's Suzanne has some) has no G1 construction: its
    faces get ACC3 patches, C0 there (`Surface.valence_two_fallback` says where, and how large
    the normal jump is); strict=True (g1) refuses such a mesh instead, with a `BuildError` naming
    the vertex.
    """
    if scheme not in SCHEMES:
        raise UsageError(f"unknown scheme {scheme!r}; available: {', '.join(SCHEMES)}")
    if ignore_creases:
        mesh = mesh.without_features()
    _warn_of_ignored_tags(mesh)
    surface = Surface(_core.build_surface(mesh._core, scheme, strategy, theta, prepare, boundary, uniform_quintic,
                                          strict, crease_step_count(crease_steps)))
    _warn_of_approximated_features(surface)
    return surface


def rebuild(surface: Surface, scheme: str, strategy: str = "cs-s") -> Surface:
    """`scheme` built on `surface.prepared` with its corner rule (already prepared, so no
    further step; its creases cut the same way), to compare schemes on one mesh; the warnings
    `build` gave for `surface` are not given again."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", (FeatureApproximationWarning, IgnoredTagsWarning))
        return build(surface.prepared, scheme, strategy, boundary=surface.boundary)
