"""Isogeometric analysis on a built surface: the basis that makes the geometry, its matrices,
load vectors, boundary conditions and solvers for second- and fourth-order problems.

The basis has one function per vertex of `surface.prepared`: φ_w has the Bézier coefficients
of column w of `basis(surface)` (the smoothing matrix S), and the surface itself is
x = Σ_w x_w φ_w. On a G1 surface every φ_w is C1 on the surface, so the bilaplacian form is
conforming; on an ACC3 surface the functions are only C0 around extraordinary vertices.
The argument, the boundary treatment and measured convergence: `docs/iga.md`.

Matrices are scipy.sparse CSR arrays assembled in Rust (in parallel, the same bits for any
thread count); solvers are scipy's. Functions of the basis are given by coefficient vectors
of length `dimension(surface)`.

    surface = g1cc.build(mesh, "g1")
    u = g1cc.iga.solve_biharmonic(surface, f, g, dg_dn)     # Δ²u = f, u = g, ∂u/∂n = dg_dn
    g1cc.iga.errors(surface, u, exact, gradient, hessian)   # L2, H1, H2 errors
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import warnings

from g1cc import _core
from g1cc.errors import SingularCornerWarning, UsageError
from g1cc.surface import Surface

OPERATORS = tuple(_core.OPERATORS)  # ("mass", "stiffness", "bilaplacian")

# A basis function counts as present on the boundary where its trace (or normal derivative)
# exceeds this, relative to the largest there: the others are zero there up to round-off.
_BOUNDARY_SUPPORT = 1e-11
# Singular values of the boundary system below this, relative to the largest, count as zero:
# the functions they combine vanish on the boundary and stay free.
_RANK_TOLERANCE = 1e-9


def dimension(surface: Surface) -> int:
    """The number of basis functions: the vertices of `surface.prepared`."""
    return surface.prepared.vertex_count


def basis(surface: Surface):
    """The basis as a scipy.sparse.csr_array (control points × basis functions): column w holds
    the Bézier coefficients of φ_w on every patch, in the order of `surface.control_points()`.
    It is S with the columns of a crease vertex's copies summed (one function per vertex of
    `surface.prepared`), so `basis(surface) @ surface.prepared.vertices` is every control point."""
    from scipy.sparse import csr_array

    smoothing = surface.smoothing_matrix()
    origin = surface.vertex_origin
    merge = csr_array((np.ones(origin.size), (np.arange(origin.size), origin)), shape=(origin.size, dimension(surface)))
    return csr_array(smoothing @ merge)


def _domain(surface: Surface, domain):
    """A domain (patch ids) as the core takes it: a sorted list of distinct ids, or None."""
    if domain is None:
        return None
    ids = np.asarray(domain)
    if ids.dtype.kind not in "iu":
        raise TypeError(f"domain must be patch ids (integers), not {ids.dtype}")
    if ids.size and (ids.min() < 0 or ids.max() >= surface.patch_count):
        raise IndexError(f"domain: patch id {int(ids.min() if ids.min() < 0 else ids.max())} is out of range "
                         f"(the surface has {surface.patch_count} patches)")
    return np.unique(ids).astype(np.uint32).tolist()


@dataclass(frozen=True)
class SineSolution:
    """The manufactured solution u = sin(a x + b) cos(c y) of the planar studies (docs/iga.md),
    with everything a solver check needs, each a callable of (x, y, z) arrays: `value`,
    `gradient` (n, 3), `hessian` (n, 3, 3), `laplacian` (−(a² + c²) u), `bilaplacian`
    ((a² + c²)² u), and `normal_derivative(x, y, z, conormals)`."""

    a: float = 2.0
    b: float = 0.3
    c: float = 1.5

    def value(self, x, y, z):
        return np.sin(self.a * x + self.b) * np.cos(self.c * y)

    def gradient(self, x, y, z):
        a, b, c = self.a, self.b, self.c
        return np.stack([a * np.cos(a * x + b) * np.cos(c * y), -c * np.sin(a * x + b) * np.sin(c * y), 0 * x], axis=1)

    def hessian(self, x, y, z):
        a, b, c = self.a, self.b, self.c
        h = np.zeros((np.size(x), 3, 3))
        h[:, 0, 0], h[:, 1, 1] = -a * a * self.value(x, y, z), -c * c * self.value(x, y, z)
        h[:, 0, 1] = h[:, 1, 0] = -a * c * np.cos(a * x + b) * np.sin(c * y)
        return h

    def laplacian(self, x, y, z):
        return -(self.a**2 + self.c**2) * self.value(x, y, z)

    def bilaplacian(self, x, y, z):
        return (self.a**2 + self.c**2) ** 2 * self.value(x, y, z)

    def normal_derivative(self, x, y, z, conormals):
        return np.einsum("ij,ij->i", self.gradient(x, y, z), conormals)


def planar_ev_domain(valence: int, cells: int, ghost_rings: int = 1, *, sectors: int | None = None):
    """A planar test domain around one vertex at the origin: `sectors` (default `valence`)
    sectors of `cells`×`cells` parallelograms spanned by unit directions 2π/valence apart
    (valence 4: a regular square grid), surrounded by `ghost_rings` rings of further cells on
    their outer sides. With all `valence` sectors the vertex is an interior EV; with fewer the
    fan is open, and the vertex a boundary vertex of `sectors` + 1 edges (2 sectors: a regular
    one), whose two boundary spokes get the boundary rules.

    Returns (mesh, faces): the faces of the domain proper. Integrating over their patches only
    (`domain_of_faces`), the ghost rings give the outer boundary the interior rules, so that no
    boundary rule of Catmull–Clark restricts the space there (`docs/iga.md`)."""
    from g1cc.mesh import Mesh

    sectors = valence if sectors is None else sectors
    if not 1 <= sectors <= valence or valence < 3 or cells < 1 or ghost_rings < 0:
        raise UsageError(f"a domain needs valence ≥ 3, 1 ≤ sectors ≤ valence, cells ≥ 1 and ghost_rings ≥ 0 "
                         f"(got {valence}, {sectors}, {cells}, {ghost_rings})")
    n = cells + ghost_rings
    closed = sectors == valence
    spokes = sectors if closed else sectors + 1
    angles = 2 * np.pi * np.arange(spokes) / valence
    directions = np.stack([np.cos(angles), np.sin(angles), np.zeros(spokes)], axis=1) / cells
    # Vertex 0 the centre, then a = 1..n along each spoke, then the sectors' interiors.
    points = [np.zeros((1, 3)), (np.arange(1, n + 1)[None, :, None] * directions[:, None, :]).reshape(-1, 3)]
    a, b = np.meshgrid(np.arange(1, n + 1), np.arange(1, n + 1), indexing="ij")
    for i in range(sectors):
        points.append((a[..., None] * directions[i] + b[..., None] * directions[(i + 1) % spokes]).reshape(-1, 3))
    interior_base = 1 + spokes * n

    def vertex(i, a, b):
        if a == 0 and b == 0:
            return 0
        if b == 0:
            return 1 + i * n + a - 1
        if a == 0:
            return 1 + ((i + 1) % spokes) * n + b - 1
        return interior_base + i * n * n + (a - 1) * n + (b - 1)

    faces, inside = [], []
    for i in range(sectors):
        for a in range(n):
            for b in range(n):
                inside.append(a < cells and b < cells)
                faces.append([vertex(i, a, b), vertex(i, a + 1, b), vertex(i, a + 1, b + 1), vertex(i, a, b + 1)])
    return Mesh(np.vstack(points), faces), np.flatnonzero(inside)


def domain_of_faces(surface: Surface, faces, levels: int = 0) -> np.ndarray:
    """The patches on the given faces of a quad mesh whose `levels`-fold subdivision is
    `surface.cage` (the children of face f are faces 4f … 4f + 3), as a domain for the
    functions here: integrate over part of a mesh, the rest acting as the outer rings that
    give the domain's boundary the interior rules (`docs/iga.md`)."""
    steps = levels + surface.preparation["steps"]
    ancestor = surface.face_of_patch // 4**steps
    return np.flatnonzero(np.isin(ancestor, np.asarray(faces)))


def singular_corners(surface: Surface, domain=None) -> np.ndarray:
    """The patches (of `domain`, default all) with parallel or vanishing tangents at a corner:
    ‖Pu × Pv‖ ≤ 1e-10 ‖Pu‖ ‖Pv‖ there (under the edge-only rule, the one-face corners of a
    mesh's boundary)."""
    singular = np.unique(surface.degenerate_corners()["patch"])
    return singular if domain is None else singular[np.isin(singular, _domain(surface, domain))]


def matrices(surface: Surface, operators=OPERATORS, *, quadrature: int | None = None, domain=None) -> dict:
    """{name: csr_array} for the named operators of `OPERATORS`, assembled in one pass:
    "mass" ∫ φ_i φ_j, "stiffness" ∫ ∇φ_i · ∇φ_j (Laplace–Beltrami), "bilaplacian"
    ∫ Δφ_i Δφ_j, over the surface, with derivatives along it. quadrature: Gauss points per
    direction on every patch (default: the patch degree + 2); domain: the patch ids to
    integrate over (default: all). Functions that vanish on the domain have empty rows.
    Warns (SingularCornerWarning) where derivatives are integrated over singular corners."""
    return _assembled(surface, [operators] if isinstance(operators, str) else list(operators), quadrature, domain)


def _assembled(surface: Surface, names: list, quadrature, domain) -> dict:
    """`matrices`, called from a public function (the warning points at that one's caller)."""
    from scipy.sparse import csr_array

    if set(names) & {"stiffness", "bilaplacian"}:
        singular = singular_corners(surface, domain)
        if singular.size:
            warnings.warn(f"{singular.size} patches have parallel tangents at a corner (e.g. patch {singular[0]}), where "
                          "the integrands of derivatives are unbounded and the Gauss rule converges slowly; build with "
                          "boundary='edge-and-corner', or integrate over a domain without those patches",
                          SingularCornerWarning, stacklevel=3)
    indptr, indices, values, shape = _core.iga_assemble(surface._core, names, quadrature, _domain(surface, domain))
    return {name: csr_array((data, indices, indptr), shape=shape) for name, data in zip(names, values)}


def mass_matrix(surface: Surface, *, quadrature: int | None = None, domain=None):
    """∫ φ_i φ_j over the surface (csr_array); its entries sum to the area."""
    return _assembled(surface, ["mass"], quadrature, domain)["mass"]


def stiffness_matrix(surface: Surface, *, quadrature: int | None = None, domain=None):
    """∫ ∇φ_i · ∇φ_j with the surface gradient (csr_array); constants are its null space."""
    return _assembled(surface, ["stiffness"], quadrature, domain)["stiffness"]


def bilaplacian_matrix(surface: Surface, *, quadrature: int | None = None, domain=None):
    """∫ Δφ_i Δφ_j with the Laplace–Beltrami operator (csr_array)."""
    return _assembled(surface, ["bilaplacian"], quadrature, domain)["bilaplacian"]


@dataclass(frozen=True)
class Quadrature:
    """Points of a rule on the surface: `Σ weights · f(points)` approximates ∫ f.
    patch_ids (n,) int64, u, v (n,), weights (n,) (Gauss weight × area element, or × arc length
    on the boundary), points (n, 3); on the boundary also `conormals` (n, 3): unit, tangent to
    the surface, normal to the boundary, pointing out."""

    patch_ids: np.ndarray
    u: np.ndarray
    v: np.ndarray
    weights: np.ndarray
    points: np.ndarray
    conormals: np.ndarray | None = None

    def __len__(self) -> int:
        return self.weights.size


def gauss_rule(surface: Surface, points: int | None = None, *, domain=None) -> Quadrature:
    """The tensor Gauss rule on every patch of `domain` (default all; `points` per
    direction, default degree + 2)."""
    return Quadrature(*_core.iga_quadrature(surface._core, points, _domain(surface, domain)))


def boundary_quadrature(surface: Surface, points: int = 6, *, domain=None) -> Quadrature:
    """A Gauss rule of `points` points on each boundary side of the patches of `domain`
    (default all): sides with no neighbour in the domain, crease sides excepted; with outward
    conormals. Empty on a closed surface."""
    neighbor = surface.adjacency["neighbor"]
    inside = np.ones(surface.patch_count, dtype=bool)
    if domain is not None:
        inside[:] = False
        inside[_domain(surface, domain)] = True
    across = np.where(neighbor < 0, False, inside[np.maximum(neighbor, 0)])
    patch, side = np.nonzero(inside[:, None] & ~across)
    crease_patch, crease_side = surface._core.crease_sides()[:2]
    creased = set(zip(crease_patch.tolist(), crease_side.tolist()))
    keep = np.array([(p, s) not in creased for p, s in zip(patch.tolist(), side.tolist())], dtype=bool)
    patch, side = patch[keep], side[keep]
    nodes, weights = np.polynomial.legendre.leggauss(points)
    t, w = (nodes + 1) / 2, weights / 2
    patch_ids = np.repeat(patch, points).astype(np.int64)
    sides = np.repeat(side, points)
    tt = np.tile(t, patch.size)
    # Side s of a patch (0: v = 0, 1: u = 1, 2: v = 1, 3: u = 0) as (u, v)(t).
    u = np.select([sides == 0, sides == 1, sides == 2], [tt, np.ones_like(tt), tt], np.zeros_like(tt))
    v = np.select([sides == 0, sides == 1, sides == 2], [np.zeros_like(tt), tt, np.ones_like(tt)], tt)
    d = surface.evaluate(patch_ids, u, v, derivatives=1)
    along_u = (sides == 0) | (sides == 2)
    tangent = np.where(along_u[:, None], d["Pu"], d["Pv"])
    # Into the patch: +Pv across side 0, −Pu across 1, −Pv across 2, +Pu across 3.
    inward = np.select([sides[:, None] == 0, sides[:, None] == 1, sides[:, None] == 2], [d["Pv"], -d["Pu"], -d["Pv"]], d["Pu"])
    length = np.linalg.norm(tangent, axis=1)
    normal = np.cross(d["Pu"], d["Pv"])
    conormal = np.cross(tangent, normal)
    conormal /= np.linalg.norm(conormal, axis=1)[:, None]
    conormal *= np.where(np.einsum("ij,ij->i", conormal, inward) > 0, -1.0, 1.0)[:, None]
    return Quadrature(patch_ids, u, v, np.tile(w, patch.size) * length, d["P"], conormal)


def _finite(values: np.ndarray, what: str) -> np.ndarray:
    if not np.all(np.isfinite(values)):
        raise UsageError(f"{what} is not finite at {int(np.count_nonzero(~np.isfinite(values)))} quadrature points")
    return values


def _values_at(f, points: np.ndarray, what: str) -> np.ndarray:
    """f(x, y, z) at each point as a float array of the points' count (a scalar broadcasts)."""
    return _finite(np.broadcast_to(np.asarray(f(*points.T), dtype=np.float64), points.shape[:1]), what)


def load_vector(surface: Surface, f, *, quadrature: int | None = None, domain=None) -> np.ndarray:
    """∫ f φ_i for every basis function (over `domain`, default all patches); f(x, y, z)
    takes and returns numpy arrays."""
    rule = gauss_rule(surface, quadrature, domain=domain)
    weights = rule.weights * _values_at(f, rule.points, "f")
    return _core.iga_integrate(surface._core, rule.patch_ids, rule.u, rule.v, np.ascontiguousarray(weights))


def _query(patch_ids, u, v):
    ids = np.ascontiguousarray(np.asarray(patch_ids).ravel(), dtype=np.int64)
    u = np.ascontiguousarray(np.asarray(u, dtype=np.float64).ravel())
    v = np.ascontiguousarray(np.asarray(v, dtype=np.float64).ravel())
    if ids.size == 1 and u.size > 1:
        ids = np.full(u.size, ids[0], dtype=np.int64)
    return ids, u, v


def evaluate(surface: Surface, coefficients, patch_ids, u, v) -> dict:
    """The function Σ coefficients[i] φ_i at (patch, u, v) points: "value" (n,), "gradient"
    (n, 3) along the surface, "hessian" (n, 3, 3) tangential, "laplacian" (n,) Laplace–Beltrami
    (derivatives NaN where the patch's tangents are parallel)."""
    c = np.ascontiguousarray(np.asarray(coefficients, dtype=np.float64).ravel())
    value, gradient, hessian, laplacian = _core.iga_evaluate(surface._core, c, *_query(patch_ids, u, v))
    return {"value": value, "gradient": gradient, "hessian": hessian, "laplacian": laplacian}


def basis_at(surface: Surface, patch_ids, u, v, *, gradients: bool = False):
    """The basis at points as csr_array rows (points × basis functions): the values, or with
    `gradients` a dict of "value", "dx", "dy", "dz" (the surface gradient's components)."""
    from scipy.sparse import csr_array

    indptr, indices, values, shape = _core.iga_basis_at(surface._core, *_query(patch_ids, u, v), gradients)
    arrays = [csr_array((data, indices, indptr), shape=shape) for data in values]
    return dict(zip(("value", "dx", "dy", "dz"), arrays)) if gradients else arrays[0]


def errors(surface: Surface, coefficients, exact, gradient=None, hessian=None, *, quadrature: int | None = None,
           domain=None) -> dict:
    """Errors of the function with `coefficients` against exact solution callables of (x, y, z):
    "L2" ‖u − u_h‖, "H1" ‖∇(u − u_h)‖ (surface gradient), "H2" ‖∇²(u − u_h)‖ (tangential Hessian,
    Frobenius), each given only with its callable (`gradient` returns (n, 3), `hessian`
    (n, 3, 3)), and the same norms of the exact solution ("L2_exact", ...) for relative errors;
    over `domain` (default all patches)."""
    rule = gauss_rule(surface, quadrature, domain=domain)
    x, y, z = rule.points.T
    h = evaluate(surface, coefficients, rule.patch_ids, rule.u, rule.v)
    result = {}
    pairs = [("L2", exact, "value", ()), ("H1", gradient, "gradient", (3,)), ("H2", hessian, "hessian", (3, 3))]
    for name, function, key, shape in pairs:
        if function is None:
            continue
        truth = np.broadcast_to(np.asarray(function(x, y, z), dtype=np.float64), (len(rule), *shape))
        difference = (truth - h[key]).reshape(len(rule), -1)
        result[name] = float(np.sqrt(np.sum(rule.weights * np.sum(difference**2, axis=1))))
        result[f"{name}_exact"] = float(np.sqrt(np.sum(rule.weights * np.sum(truth.reshape(len(rule), -1) ** 2, axis=1))))
    return result


def _boundary_rows(surface: Surface, rule: Quadrature, normal_derivatives: bool):
    """The least-squares rows of the boundary data: √w φ_j(q) (and √w ∂φ_j/∂n(q))."""
    from scipy.sparse import diags_array

    rows = basis_at(surface, rule.patch_ids, rule.u, rule.v, gradients=normal_derivatives)
    root = diags_array(np.sqrt(rule.weights))
    if not normal_derivatives:
        return [root @ rows]
    n = rule.conormals
    normal = diags_array(n[:, 0]) @ rows["dx"] + diags_array(n[:, 1]) @ rows["dy"] + diags_array(n[:, 2]) @ rows["dz"]
    return [root @ rows["value"], root @ normal]


@dataclass(frozen=True)
class BoundaryConstraint:
    """The functions satisfying boundary data in the least-squares sense, as an affine space:
    coefficients `c = particular + columns @ y` on the functions `indices` (those present on
    the boundary), any y; every other function is free. `columns` (len(indices), k) is an
    orthonormal basis of the boundary functions that vanish on the boundary in the measure
    used (value and, for fourth order, normal derivative)."""

    indices: np.ndarray
    particular: np.ndarray
    columns: np.ndarray


def boundary_constraint(surface: Surface, value, normal_derivative=None, *, points: int = 6, domain=None) -> BoundaryConstraint:
    """Dirichlet data (and, for fourth-order problems, the normal derivative ∂u/∂n) imposed by
    L2 projection onto the trace of the basis, on the boundary of `domain` (default all
    patches): the functions with a nonzero value (or normal derivative) there are constrained
    to minimise ∫_∂Γ (u_h − value)² + ℓ² (∂u_h/∂n − normal_derivative)² (ℓ: the boundary's
    length / its number of patch sides, so both terms scale alike). Where fewer conditions
    than such functions act (a boundary inside a larger mesh, whose rows on both sides are
    present on it), the rest stay free: the minimisers form an affine space, which the
    solvers search with the interior functions. value(x, y, z) and
    normal_derivative(x, y, z, conormals) are callables (conormals (n, 3): unit, outward).

    The constrained block is factored densely (an SVD): fine for boundaries of a few thousand
    functions, the sizes of the studies in `docs/iga.md`."""
    from scipy.sparse import vstack

    rule = boundary_quadrature(surface, points, domain=domain)
    if len(rule) == 0:
        raise UsageError("the surface has no boundary to impose values on")
    blocks = _boundary_rows(surface, rule, normal_derivative is not None)
    targets = [np.sqrt(rule.weights) * _values_at(value, rule.points, "the boundary value")]
    if normal_derivative is not None:
        scale = rule.weights.sum() / (len(rule) / points)
        blocks[1] = blocks[1] * scale
        normal = np.asarray(normal_derivative(*rule.points.T, rule.conormals), dtype=np.float64)
        targets.append(scale * np.sqrt(rule.weights) * _finite(np.broadcast_to(normal, (len(rule),)), "the normal derivative"))
    system = vstack(blocks).tocsc()
    column_size = np.sqrt(np.asarray(system.multiply(system).sum(axis=0)).ravel())
    present = np.flatnonzero(column_size > _BOUNDARY_SUPPORT * column_size.max())
    dense = system[:, present].toarray()
    left, singular, right = np.linalg.svd(dense, full_matrices=dense.shape[0] < dense.shape[1])
    rank = int(np.count_nonzero(singular > _RANK_TOLERANCE * singular[0]))
    particular = right[:rank].T @ ((left[:, :rank].T @ np.concatenate(targets)) / singular[:rank])
    return BoundaryConstraint(present, particular, right[rank:].T)


def _solve_constrained(operator, load, constraint: BoundaryConstraint) -> np.ndarray:
    """Solves operator · c = load over the coefficients the constraint allows (Galerkin on its
    affine space); functions with an empty row (no patch of the domain uses them) stay 0."""
    from scipy.sparse import csr_array
    from scipy.sparse.linalg import spsolve

    size = operator.shape[0]
    used = np.diff(operator.indptr) > 0
    free = np.setdiff1d(np.flatnonzero(used), constraint.indices)
    columns = constraint.columns
    # c = offset + T y: T the identity on the free functions, `columns` on the constrained.
    offset = np.zeros(size)
    offset[constraint.indices] = constraint.particular
    rows = np.concatenate([free, np.repeat(constraint.indices, columns.shape[1])])
    cols = np.concatenate([np.arange(free.size), free.size + np.tile(np.arange(columns.shape[1]), constraint.indices.size)])
    transform = csr_array((np.concatenate([np.ones(free.size), columns.ravel()]), (rows, cols)),
                          shape=(size, free.size + columns.shape[1]))
    reduced = (transform.T @ operator @ transform).tocsc()
    y = spsolve(reduced, transform.T @ (load - operator @ offset))
    return offset + transform @ y


def solve_poisson(surface: Surface, f, g, *, quadrature: int | None = None, domain=None) -> np.ndarray:
    """Coefficients of u with −Δu = f on the surface (or on `domain`) and u = g on its boundary
    (g by L2 projection, `boundary_constraint`); f, g callables of (x, y, z)."""
    constraint = boundary_constraint(surface, g, domain=domain)
    return _solve_constrained(stiffness_matrix(surface, quadrature=quadrature, domain=domain),
                              load_vector(surface, f, quadrature=quadrature, domain=domain), constraint)


def solve_biharmonic(surface: Surface, f, g, dg_dn, *, quadrature: int | None = None, domain=None) -> np.ndarray:
    """Coefficients of u with Δ²u = f on the surface (or on `domain`), clamped: u = g and
    ∂u/∂n = dg_dn on the boundary, by L2 projection (`boundary_constraint`); f, g callables
    of (x, y, z), dg_dn of (x, y, z, conormals) with the outward unit conormals (n, 3). Needs
    the C1 basis of a G1 surface to converge (ACC3's is not conforming: `docs/iga.md`)."""
    constraint = boundary_constraint(surface, g, dg_dn, domain=domain)
    return _solve_constrained(bilaplacian_matrix(surface, quadrature=quadrature, domain=domain),
                              load_vector(surface, f, quadrature=quadrature, domain=domain), constraint)


def gismo_matrices(surface: Surface, *, extra_points: int = 1) -> dict:
    """The mass and bilaplacian matrices as G+Smo assembles them (needs pygismo): over the
    multipatch and S of `surface.save(".xml", smoothing_matrix=True)`, read back by G+Smo,
    with its mapped basis (`gsMappedBasis`) as the basis. G+Smo's Gauss rule has degree +
    `extra_points` points per direction (its default is 1; compare with `matrices(surface,
    quadrature=...)` of as many). For cross-checking our assembly; on a surface without
    creases (G+Smo's basis is over `surface.mesh`, ours over `surface.prepared`)."""
    import tempfile
    from pathlib import Path

    import pygismo as gs
    from scipy.sparse import csc_matrix, csr_array

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "surface.xml"
        surface.save(path, smoothing_matrix=True)
        data = gs.io.gsFileData(str(path))
        multipatch = gs.core.gsMultiPatch()
        data.getId(surface.patch_count, multipatch)
        text = path.read_text()
    # S in G+Smo's order of coefficients: the file's (row, column, value) triplets.
    triplets = np.array([line.split() for line in text[text.index("<SparseMatrix"):].splitlines()[1:-2]], dtype=float)
    smoothing = csc_matrix((triplets[:, 2], (triplets[:, 0].astype(int), triplets[:, 1].astype(int))),
                           shape=(int(triplets[:, 0].max()) + 1, surface.mesh.vertex_count))
    # pygismo keeps references to its arguments, not copies: every one must outlive its use.
    bases = gs.core.gsMultiBasis(multipatch)
    mapped = gs.msplines.gsMappedBasis2(bases, smoothing)
    options = gs.io.gsOptionList()
    options.addInt("quB", "", extra_points)
    options.addReal("quA", "", 1.0)
    no_conditions = gs.pde.gsBoundaryConditions()
    mass = gs.utils.gsL2Projection.matrix(mapped, bases, multipatch, 1, no_conditions, options)
    load = gs.core.gsFunctionExpr("1", 3)
    assembler = gs.assembler.gsBiharmonicExprAssembler(multipatch, bases, load, no_conditions)
    settings = assembler.options()
    settings.setInt("ExprAssembler.quB", extra_points)
    assembler.setOptions(settings)
    assembler.setSpaceBasis(mapped)
    assembler.assemble()
    return {"mass": csr_array(mass), "bilaplacian": csr_array(assembler.matrix())}


def laplace_beltrami_eigenpairs(surface: Surface, count: int = 10, *, quadrature: int | None = None):
    """The `count` smallest eigenvalues of −Δ on a closed surface (K x = λ M x, scipy's eigsh
    in shift-invert mode about a shift below 0) and their coefficient vectors (columns),
    normalised in the mass matrix's inner product. 0 is an eigenvalue once per connected
    component."""
    from scipy.sparse.linalg import eigsh

    forms = _assembled(surface, ["mass", "stiffness"], quadrature, None)
    mass, stiffness = forms["mass"], forms["stiffness"]
    used = np.flatnonzero(np.diff(mass.indptr) > 0)
    mass, stiffness = mass[used][:, used].tocsc(), stiffness[used][:, used].tocsc()
    # The shift sits below the spectrum, scaled to the problem: K − σM is then positive
    # definite and the factorisation never meets the null space.
    shift = -1e-3 * abs(stiffness.diagonal()).max() / abs(mass.diagonal()).max()
    values, vectors = eigsh(stiffness, k=count, M=mass, sigma=shift, which="LM")
    order = np.argsort(values)
    full = np.zeros((dimension(surface), count))
    full[used] = vectors[:, order]
    return values[order], full
