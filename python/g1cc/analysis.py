"""Analysis layer in Python: the paper's quality measures (Section 6), read from surfaces.

- `edge_quality(surface)`: `[[n̂]]`, curvature jumps, C0 gaps, normal angles and the residual of
  eq. (2), overall, per edge and per extraordinary vertex;
- `limit_distance(surface)`: geometry and normal errors against the exact Catmull–Clark limit;
- `convergence(mesh)`: both errors under refinement, for every scheme, with fitted rates.
"""

from __future__ import annotations

import math

import numpy as np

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
    raw = surface._core.edge_quality(quadrature)
    edges = raw.pop("edges")
    arrays = {key: np.array([e[key] for e in edges], dtype=float if key not in ("patch", "side", "neighbor", "neighbor_side") else np.int64)
              for key in EDGE_FIELDS}
    for key in ("g1_residual",):
        arrays[key] = np.array([np.nan if e[key] is None else e[key] for e in edges], dtype=float)
    arrays["vertices"] = np.array([e["vertices"] for e in edges], dtype=np.int64).reshape(-1, 2)
    raw["edges"] = arrays
    raw["worst_edges"] = np.argsort(-arrays["normal_angle_max_deg"])[:10]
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
        raise ValueError(f"unknown scheme {unknown[0]!r}; use {', '.join(SCHEME_NAMES)}")
    if isinstance(levels, bool) or not isinstance(levels, int) or levels < 1:
        raise ValueError(f"levels must be an integer of at least 1 (a rate needs two levels), not {levels!r}")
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
