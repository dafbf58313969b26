"""Analysis layer in Python: the paper's quality measures (Section 6), read from surfaces.

- `edge_quality(surface)`: `[[n̂]]`, curvature jumps, C0 gaps, normal angles and the residual of
  eq. (2), overall, per edge and per extraordinary vertex;
- `limit_distance(surface)`: geometry and normal errors against the exact Catmull–Clark limit;
- `convergence(mesh)`: both errors under refinement, for every scheme, with fitted rates;
- `ev_convergence(valence)`: the errors next to one EV under refinement, to levels where they
  reach their asymptotic rates, and those rates predicted from `subdivision_eigenvalues`.
"""

from __future__ import annotations

import math

import numpy as np

from g1cc.errors import UsageError
from g1cc.mesh import Mesh
from g1cc.schemes import STRATEGIES
from g1cc.surface import Surface, build

# The surfaces the paper compares: ACC3 and each G1 strategy, by the names of `build`.
SCHEME_NAMES = ("acc3", *STRATEGIES)
EDGE_FIELDS = ("patch", "side", "neighbor", "neighbor_side", "c0_gap", "normal_angle_max_deg",
               "normal_jump_l2", "gauss_jump_max", "mean_jump_max", "g1_residual")


def edge_quality(surface: Surface, quadrature: int = 8) -> dict:
    """Measures across every shared patch edge, by `quadrature`-point Gauss–Legendre rules.

    Returns `normal_jump_l2` ([[n̂]] = sqrt(Σ_e ∫_e ‖n̂_L − n̂_R‖²)), `gauss_jump_max` (⟨c_G⟩),
    `mean_jump_max` (⟨c_M⟩, mean curvature (κ1 + κ2)/2), `mean_jump_max_sum` (the same with the
    mean curvature taken as κ1 + κ2, the convention of the paper's Table 1: twice it), `c0_gap_max`, `normal_angle_max_deg`, `g1_residual_max` (eq. (2)
    with the gluing data of eq. (3) on edges at an EV); `edges`: a dict of (E,) arrays keyed
    by EDGE_FIELDS plus `vertices` (E, 2) (g1_residual is NaN away from EVs); `worst_edges`:
    indices into those arrays, by normal angle, largest first (at most 10);
    `extraordinary_vertices`: a list of dicts (vertex, valence, is_boundary,
    normal_angle_max_deg, g1_residual_max), worst first.
    """
    raw = surface._core.edge_quality(quadrature)  # the edges as arrays, from the core
    raw["worst_edges"] = np.argsort(-raw["edges"]["normal_angle_max_deg"])[:10]
    raw["extraordinary_vertices"] = sorted(raw["extraordinary_vertices"], key=lambda v: -v["normal_angle_max_deg"])
    raw["creases"] = crease_quality(surface, quadrature)
    raw["mean_jump_max_sum"] = 2.0 * raw["mean_jump_max"]
    return raw


def crease_quality(surface: Surface, quadrature: int = 8) -> dict:
    """Measures across the surface's creases (the edges it is cut along, which `edge_quality`'s
    G1 measures leave out), at `quadrature` Gauss–Legendre points of each crease edge: per
    crease patch side, `patch`, `side`, `neighbor`, `neighbor_side`, `reversed` (the
    neighbour's side runs the other way), `c0_gap` (largest ‖P_L − P_R‖) and
    `normal_angle_min_deg` / `normal_angle_max_deg` (a crease should have a positive angle);
    and `c0_gap_max` over all. Empty arrays for a surface without creases."""
    patch, side, neighbor, neighbor_side, reversed_ = surface._core.crease_sides()
    nodes = (np.polynomial.legendre.leggauss(quadrature)[0] + 1) / 2
    count = patch.size
    if count == 0:
        empty = np.zeros(0)
        return {"patch": patch, "side": side, "neighbor": neighbor, "neighbor_side": neighbor_side,
                "reversed": reversed_.astype(bool), "c0_gap": empty, "normal_angle_min_deg": empty,
                "normal_angle_max_deg": empty, "c0_gap_max": 0.0}
    t = np.tile(nodes, count)
    t_other = np.where(np.repeat(reversed_, quadrature).astype(bool), 1 - t, t)

    def side_uv(sides, ts):
        sides = np.repeat(sides, quadrature)
        u = np.select([sides == 0, sides == 1, sides == 2, sides == 3], [ts, np.ones_like(ts), ts, np.zeros_like(ts)])
        v = np.select([sides == 0, sides == 1, sides == 2, sides == 3], [np.zeros_like(ts), ts, np.ones_like(ts), ts])
        return u, v

    here = surface.normals(np.repeat(patch, quadrature), *side_uv(side, t))
    there = surface.normals(np.repeat(neighbor, quadrature), *side_uv(neighbor_side, t_other))
    p_here = surface.evaluate(np.repeat(patch, quadrature), *side_uv(side, t))["P"]
    p_there = surface.evaluate(np.repeat(neighbor, quadrature), *side_uv(neighbor_side, t_other))["P"]
    gap = np.abs(p_here - p_there).max(axis=1).reshape(count, quadrature).max(axis=1)
    angle = np.degrees(np.arctan2(np.linalg.norm(np.cross(here, there), axis=1), (here * there).sum(axis=1)))
    angle = angle.reshape(count, quadrature)
    return {"patch": patch, "side": side, "neighbor": neighbor, "neighbor_side": neighbor_side,
            "reversed": reversed_.astype(bool), "c0_gap": gap, "normal_angle_min_deg": angle.min(axis=1),
            "normal_angle_max_deg": angle.max(axis=1), "c0_gap_max": float(gap.max())}


def limit_distance(surface: Surface, samples_per_face: int = 64) -> dict:
    """Distance to the exact Catmull–Clark limit: the limit points and normals of the surface's
    mesh refined k times (4^k ≥ samples_per_face samples per face), each projected onto the
    surface by Newton iteration from the face it descends from. Returns `geometry_max`,
    `geometry_rms` (and `_relative`, divided by the bounding-box diagonal), `normal_max`,
    `normal_rms` (‖n̂_CC − n̂(P⊥)‖), `projection_failures`, `samples`, `refinement_levels`."""
    levels = max(0, math.ceil(math.log(max(samples_per_face, 1), 4)))
    return surface._core.limit_distance(levels)


def _scheme_surface(mesh: Mesh, scheme: str) -> Surface:
    return build(mesh, "acc3") if scheme == "acc3" else build(mesh, "g1", scheme)


def convergence(mesh: Mesh, levels: int = 3, schemes=SCHEME_NAMES, samples_per_face: int = 16) -> dict:
    """Errors against the limit of `mesh` when `mesh` is refined ℓ = 0..levels times first.

    The limit is sampled identically at every level (the mesh refined to a fixed finest level),
    so the errors are comparable. A scheme builds on the refined mesh after its own preparation
    steps, so the first levels can build the same surface (Spot: G1 needs two steps, so levels
    0..2 of the cage are one surface). Returns `levels` (list), `mesh_levels[scheme]` (per
    level, how often the mesh the surface is built on was refined: ℓ + preparation steps),
    `errors[scheme]["geometry"|"normal"]` (max over the samples, per level), `rates[scheme][kind]`
    (least-squares slope of −log2(error) against the mesh level, over the distinct mesh levels
    only; NaN with fewer than two), `slopes[scheme][kind]` (the same between consecutive
    distinct mesh levels, the local rates), `coinciding[scheme]` (the levels whose surface is
    an earlier level's) and `projection_failures[scheme]` (per level)."""
    unknown = [s for s in schemes if s not in SCHEME_NAMES]
    if unknown:
        raise UsageError(f"unknown scheme {unknown[0]!r}; use {', '.join(SCHEME_NAMES)}")
    if isinstance(levels, bool) or not isinstance(levels, int) or levels < 1:
        raise UsageError(f"levels must be an integer of at least 1 (a rate needs two levels), not {levels!r}")
    finest = levels + max(0, math.ceil(math.log(max(samples_per_face, 1), 4))) + 2
    errors = {s: {"geometry": [], "normal": []} for s in schemes}
    failures = {s: [] for s in schemes}
    mesh_levels = {s: [] for s in schemes}
    current = mesh
    for level in range(levels + 1):
        for scheme in schemes:
            surface = _scheme_surface(current, scheme)
            mesh_levels[scheme].append(level + surface.preparation["steps"])
            extra = finest - level - surface.preparation["steps"]
            result = surface._core.limit_distance(max(extra, 0))
            errors[scheme]["geometry"].append(result["geometry_max"])
            errors[scheme]["normal"].append(result["normal_max"])
            failures[scheme].append(result["projection_failures"])
        if level < levels:
            current = current.subdivide()

    def distinct(scheme):
        """Indices of the first level built on each mesh level."""
        seen = {}
        for k, m in enumerate(mesh_levels[scheme]):
            seen.setdefault(m, k)
        return sorted(seen.values())

    def fitted(scheme, kind):
        keep = distinct(scheme)
        x = np.array([mesh_levels[scheme][k] for k in keep], dtype=float)
        y = -np.log2(np.maximum(np.array([errors[scheme][kind][k] for k in keep]), 1e-300))
        rate = float(np.polyfit(x, y, 1)[0]) if len(keep) > 1 else float("nan")
        return rate, [float(v) for v in np.diff(y) / np.diff(x)]

    fits = {s: {kind: fitted(s, kind) for kind in ("geometry", "normal")} for s in schemes}
    rates = {s: {kind: fit[0] for kind, fit in fits[s].items()} for s in schemes}
    slopes = {s: {kind: fit[1] for kind, fit in fits[s].items()} for s in schemes}
    coinciding = {s: sorted(set(range(levels + 1)) - set(distinct(s))) for s in schemes}
    return {"levels": list(range(levels + 1)), "mesh_levels": mesh_levels, "errors": errors, "rates": rates,
            "slopes": slopes, "coinciding": coinciding, "projection_failures": failures}


def coinciding_note(study: dict, scheme: str) -> str | None:
    """One sentence saying which levels of `scheme` built an earlier level's surface, or None."""
    same = study["coinciding"][scheme]
    if not same:
        return None
    first = study["mesh_levels"][scheme][0]
    shared = [k for k, m in enumerate(study["mesh_levels"][scheme]) if m == first]
    return (f"{scheme}: levels {shared[0]}-{shared[-1]} build the same surface (preparation refines to mesh level {first}); "
            f"its rate uses the distinct mesh levels only" + ("" if len(same) < len(study["levels"]) - 1 else
                                                              ", and there are fewer than two: ask for more levels"))


def tangent_planes_at_ev(valence: int, strategy: str = "cs-s") -> dict:
    """The paper's Remark (Section 6.3) at an interior EV of `valence`: D has as columns the
    masks of the Catmull–Clark limit tangents T_u, T_v (over the 2N+8 stencil, OpenSubdiv's
    scaling) and of the G1 patch's derivative directions ∂_u = M10 − M00, ∂_v = M01 − M00.
    Two small trailing singular values mean the two tangent planes nearly coincide for any
    cage. Returns `singular_values` (4,), `singular_values_normalized` (of D with unit
    columns) and `angles_deg`, the principal angles between span{T_u, T_v} and span{∂_u, ∂_v}.

    The limit tangent masks are read off g1cc's own limit frames (each stencil vertex's weight:
    the tangent when only that vertex has x = 1), on the valence-N domain of
    `iga.planar_ev_domain`, whose EV is vertex 0 and corner 0 of face 0."""
    from scipy.linalg import subspace_angles

    from g1cc.iga import planar_ev_domain
    from g1cc.schemes import masks

    domain, _ = planar_ev_domain(valence, 3, ghost_rings=0)
    stencil = domain.ev_patch_stencil(0, 0)
    limit = np.zeros((len(stencil), 2))
    for slot, vertex in enumerate(stencil):
        positions = domain.vertices.copy()
        positions[:, 0] = 0.0
        positions[vertex, 0] = 1.0
        first, second = Mesh(positions, domain.faces).limit_tangents()
        limit[slot] = first[0, 0], second[0, 0]
    patch = masks(valence, strategy)
    d = np.column_stack([limit, patch["b10"] - patch["b00"], patch["b01"] - patch["b00"]])
    return {"singular_values": np.linalg.svd(d, compute_uv=False),
            "singular_values_normalized": np.linalg.svd(d / np.linalg.norm(d, axis=0), compute_uv=False),
            "angles_deg": np.degrees(subspace_angles(d[:, :2], d[:, 2:]))}


def _ev_domain(valence: int, boundary: bool, rings: int):
    """The planar fan of `iga.planar_ev_domain` around vertex 0: `valence` sectors of
    rings×rings cells (interior), or valence − 1 sectors of 180°/(valence − 1) (boundary)."""
    from g1cc.iga import planar_ev_domain

    if isinstance(valence, bool) or not isinstance(valence, int) or valence < (2 if boundary else 3):
        raise UsageError(f"an {'boundary' if boundary else 'interior'} EV needs an integer valence of at least "
                         f"{2 if boundary else 3}, not {valence!r}")
    sectors = valence - 1 if boundary else valence
    domain, _ = planar_ev_domain(2 * sectors if boundary else valence, rings, ghost_rings=0, sectors=sectors)
    return domain


def subdivision_matrix(valence: int, boundary: bool = False) -> np.ndarray:
    """The Catmull–Clark subdivision matrix of an EV's one-ring: the EV, its edge neighbours
    and its face neighbours (2N + 1 vertices inside, 2N on the boundary, N the valence), in
    that order, each counter-clockwise from the first spoke; row i gives the refined ring's
    vertex i from the ring before. Read off g1cc's own refinement, one column per ring vertex,
    so the rules are those g1cc applies (the ring's own refinement depends on nothing else)."""
    domain = _ev_domain(valence, boundary, 2)

    def ring(mesh: Mesh) -> list[int]:
        # Ordered by kind, then by angle: the refined ring lies on the same spokes and bisectors
        # (the fan is symmetric), so the orders match from level to level.
        r = mesh.one_ring(0)
        def by_angle(ids):
            ids = np.asarray(ids)
            xy = mesh.vertices[ids, :2]
            angle = np.round(np.arctan2(xy[:, 1], xy[:, 0]) % (2 * np.pi), 9) % round(2 * np.pi, 9)
            return list(ids[np.argsort(angle)])
        return [0, *by_angle(r["edge_neighbors"]), *by_angle(r["face_neighbors"])]

    before, after = ring(domain), ring(domain.subdivide())
    matrix = np.zeros((len(after), len(before)))
    for column, vertex in enumerate(before):
        unit = np.zeros_like(domain.vertices)
        unit[vertex, 0] = 1.0
        matrix[:, column] = Mesh(unit, domain.faces).subdivide().vertices[after, 0]
    return matrix


def subdivision_eigenvalues(valence: int, boundary: bool = False) -> np.ndarray:
    """Eigenvalues of `subdivision_matrix`, by decreasing magnitude (real parts: the spectrum is
    real). Interior: 1, then λ_k = (5 + cos(2πk/N) + cos(πk/N)·√(18 + 2cos(2πk/N)))/16 for
    k = 1, 2, …, and the k = 0 block's."""
    values = np.linalg.eigvals(subdivision_matrix(valence, boundary))
    return np.real(values[np.argsort(-np.abs(values), kind="stable")])


def predicted_rates(valence: int, boundary: bool = False) -> dict:
    """Asymptotic convergence rates next to an EV, from the eigen-expansion of the refined
    neighbourhood: after the eigenvalue 1 (the limit point), the two leading eigenvalues
    λ1 ≥ λ2 span the tangent plane (the characteristic map), which a distance measured by
    projection does not see, and the next one, μ, leads what the patches do not reproduce.
    Geometry: −log2 μ; unit normal (the height over the tangential scale): log2(λ2/μ); the
    non-normalised normal ∂u × ∂v in a patch's own parameter, whose size is λ1^ℓ·λ2^ℓ and whose
    tangential part no polynomial patch reproduces: −log2(λ1·λ2)."""
    values = subdivision_eigenvalues(valence, boundary)
    first, second, mu = values[1], values[2], values[3]
    return {"eigenvalues": values, "tangential": (float(first), float(second)), "mu": float(mu),
            "geometry": float(-np.log2(mu)), "normal": float(np.log2(second / mu)),
            "non_normalised_normal": float(-np.log2(first * second))}


def _ev_height(points: np.ndarray) -> np.ndarray:
    """The heights of the study's cages over their planar fans: a generic cubic with a tilt,
    so that every eigen-component of the refined neighbourhood is present."""
    x, y = points[:, 0], points[:, 1]
    return 0.2 * x + 0.5 * x**2 - 0.3 * x * y + 0.35 * y**2 + 0.25 * x**3 - 0.15 * x * y * y + 0.1 * y**3


def single_ev_cage(valence: int, boundary: bool = False, rings: int = 4) -> Mesh:
    """A cage with one EV, vertex 0: the planar fan of `rings` rings (`_ev_domain`) lifted by
    `_ev_height`. Interior EVs of valence N have N sectors; boundary ones valence − 1."""
    domain = _ev_domain(valence, boundary, rings)
    points = domain.vertices.copy()
    points[:, 2] = _ev_height(points)
    return Mesh(points, domain.faces)


def ev_rings(mesh: Mesh, vertex: int, rings: int) -> tuple[Mesh, int]:
    """The faces of `mesh` within `rings` rings of `vertex` (ring 1: the faces at the vertex;
    ring k + 1: those sharing a vertex with rings ≤ k) as a mesh of their own, and the
    vertex's index there. The Catmull–Clark refinement of that mesh equals the refinement of
    `mesh` on rings ≤ 2·rings − 1 of the vertex (only points on its own boundary differ), so
    cropping after each step follows the neighbourhood at constant cost."""
    faces = mesh.faces
    if isinstance(faces, list) or faces.shape[1] != 4:
        raise UsageError("ev_rings needs a quad mesh: subdivide a polygon mesh once first")
    near = np.zeros(mesh.vertex_count, dtype=bool)
    near[vertex] = True
    keep = np.zeros(len(faces), dtype=bool)
    for _ in range(rings):
        keep |= near[faces].any(axis=1)
        near[faces[keep].ravel()] = True
    used = np.flatnonzero(near)
    index = np.full(mesh.vertex_count, -1, dtype=np.int64)
    index[used] = np.arange(len(used))
    return Mesh(mesh.vertices[used], index[faces[keep]]), int(index[vertex])


def ev_convergence(valence: int, boundary: bool = False, *, levels: int = 7, schemes=SCHEME_NAMES,
                   samples_level: int = 4, rings: int = 4) -> dict:
    """Errors next to one EV of the cage `single_ev_cage(valence, boundary)` when it is refined
    ℓ = 0..levels times, for each scheme, against the exact Catmull–Clark limit.

    At each level only the EV's neighbourhood is kept (`ev_rings`, `rings` rings), so every
    level costs the same; the surface is built on it (no preparation: a single-EV fan needs
    none) and compared with the limit on the faces at the EV only, sampled at the limit points
    of those faces refined `samples_level` more times ((2^samples_level + 1)² a face, dense
    where the errors lead). Errors per sample as in `limit_distance`: `geometry` (distance to
    the closest point), `normal` (‖n̂_CC − n̂(P⊥)‖) and `non_normalised_normal`
    (‖N − N_CC‖ with N = ∂u × ∂v in the patch's parameter at the sample's natural parameter).

    Returns `levels`, `errors[scheme][kind]` (max per level), `slopes[scheme][kind]` (local
    rates −log2(e_{ℓ+1}/e_ℓ)), `predicted` (`predicted_rates`), `samples` (per level) and
    `projection_failures[scheme]` (per level)."""
    unknown = [s for s in schemes if s not in SCHEME_NAMES]
    if unknown:
        raise UsageError(f"unknown scheme {unknown[0]!r}; use {', '.join(SCHEME_NAMES)}")
    if isinstance(levels, bool) or not isinstance(levels, int) or levels < 1:
        raise UsageError(f"levels must be an integer of at least 1 (a slope needs two levels), not {levels!r}")
    if not 1 <= samples_level <= 6 or not 3 <= rings <= 8:
        raise UsageError(f"samples_level must be 1..6 and rings 3..8, not {samples_level!r} and {rings!r}")
    kinds = ("geometry", "normal", "non_normalised_normal")
    errors = {s: {k: [] for k in kinds} for s in schemes}
    failures = {s: [] for s in schemes}
    samples = []
    neighbourhood, ev = ev_rings(single_ev_cage(valence, boundary, rings), 0, rings)
    for level in range(levels + 1):
        at_ev = np.flatnonzero((neighbourhood.faces == ev).any(axis=1))
        for scheme in schemes:
            surface = _scheme_surface(neighbourhood, scheme)
            if surface.preparation["steps"]:
                raise RuntimeError(f"{scheme} refined the EV neighbourhood before building: the study assumes it does not")
            result = surface._core.limit_errors(samples_level, at_ev, True)
            for kind in kinds:
                errors[scheme][kind].append(float(np.nanmax(result[kind])))
            failures[scheme].append(int((~result["converged"]).sum()))
        samples.append(len(result["geometry"]))
        if level < levels:
            neighbourhood, ev = ev_rings(neighbourhood.subdivide(), ev, rings)
    slopes = {s: {k: [float(v) for v in -np.diff(np.log2(np.maximum(errors[s][k], 1e-300)))] for k in kinds}
              for s in schemes}
    return {"levels": list(range(levels + 1)), "errors": errors, "slopes": slopes,
            "predicted": predicted_rates(valence, boundary), "samples": samples, "projection_failures": failures}
