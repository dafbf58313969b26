"""The analysis layer through Python: edge measures on G1 and ACC3 surfaces, distance to the
limit, and the convergence study (levels 0..L stated in each test)."""

import numpy as np
import pytest

import g1cc
from g1cc import analysis
from conftest import DATA, fundamental_forms, side_uv
from test_mesh import CUBE_FACES, CUBE_VERTICES

G1_MESHES = ["keenan/spot_quadrangulated.obj", "keenan/blub_quadrangulated.obj", "gismo/polycube.obj",
             "gismo/bitorus.obj", "opensubdiv/catmark_xord_interior.obj", "opensubdiv/catmark_xord_boundary.obj"]
G1_MESHES += [f"gismo/ev_valence{n}_carpet.obj" for n in (3, 5, 6, 8, 10)]


@pytest.mark.parametrize("name", G1_MESHES)
def test_normal_jump_is_round_off_for_g1_and_positive_for_acc3(name):
    mesh = g1cc.read_mesh(DATA / name)
    for strategy in ("cs-s", "cs-as", "ncs-s", "ncs-as"):
        quality = analysis.edge_quality(g1cc.build(mesh, "g1", strategy))
        assert quality["normal_jump_l2"] < 1e-11, (strategy, quality["normal_jump_l2"])
        assert quality["g1_residual_max"] < 1e-11
    acc3 = analysis.edge_quality(g1cc.build(g1cc.build(mesh, "g1").mesh, "acc3"))
    assert acc3["normal_jump_l2"] > 1e-4


def test_edge_measures_equal_a_quadrature_computed_here():
    # Every per-edge measure of ACC3 on the polycube (closed: no degenerate corner), recomputed
    # from `evaluate` with numpy's Gauss–Legendre nodes on [0, 1]: [[n]] of the edge is
    # sqrt(Σ w |n_L − n_R|²), the maxima are over the nodes and both ends.
    surface = g1cc.build(g1cc.build(g1cc.read_mesh(DATA / "gismo" / "polycube.obj"), "g1").mesh, "acc3")
    quality = analysis.edge_quality(surface, quadrature=6)
    edges = quality["edges"]
    nodes, weights = np.polynomial.legendre.leggauss(6)
    nodes, weights = (nodes + 1) / 2, weights / 2
    t = np.concatenate([nodes, [0.0, 1.0]])
    reversed_ = surface.adjacency["reversed"][edges["patch"], edges["side"]]
    count = edges["patch"].size
    here_uv = side_uv(np.repeat(edges["side"], t.size), np.tile(t, count))
    there_t = np.where(np.repeat(reversed_, t.size), 1 - np.tile(t, count), np.tile(t, count))
    there_uv = side_uv(np.repeat(edges["neighbor_side"], t.size), there_t)
    here = fundamental_forms(surface, np.repeat(edges["patch"], t.size), *here_uv)
    there = fundamental_forms(surface, np.repeat(edges["neighbor"], t.size), *there_uv)
    shape = (count, t.size)
    normal_gap = np.linalg.norm(here["normal"] - there["normal"], axis=1).reshape(shape)
    jump = np.sqrt((weights * normal_gap[:, :6] ** 2).sum(axis=1))
    np.testing.assert_allclose(edges["normal_jump_l2"], jump, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(edges["normal_angle_max_deg"], np.degrees(2 * np.arcsin(normal_gap / 2)).max(axis=1),
                               rtol=1e-9, atol=1e-12)
    points = lambda forms: forms["derivatives"]["P"]  # noqa: E731
    np.testing.assert_allclose(edges["c0_gap"], np.linalg.norm(points(here) - points(there), axis=1).reshape(shape).max(axis=1),
                               atol=1e-15)
    for key in ("gauss", "mean"):
        expected = np.abs(here[key] - there[key]).reshape(shape).max(axis=1)
        np.testing.assert_allclose(edges[f"{key}_jump_max"], expected, rtol=1e-8, atol=1e-8 * np.abs(here[key]).max())
    assert quality["normal_jump_l2"] == pytest.approx(np.sqrt((jump ** 2).sum()), rel=1e-12)
    assert quality["normal_angle_max_deg"] == pytest.approx(edges["normal_angle_max_deg"].max(), rel=1e-12)
    # The paper's convention for ⟨c_M⟩ (Table 1): the mean curvature as κ1 + κ2.
    summed = np.abs((here["mean"] - there["mean"]) * 2).max()
    assert quality["mean_jump_max_sum"] == pytest.approx(summed, rel=1e-8) == 2 * quality["mean_jump_max"]
    assert quality["normal_angle_max_deg"] > 0.1
    # Per vertex: the worst edge at each extraordinary vertex.
    for entry in quality["extraordinary_vertices"]:
        at_vertex = (edges["vertices"] == entry["vertex"]).any(axis=1)
        assert entry["normal_angle_max_deg"] == pytest.approx(edges["normal_angle_max_deg"][at_vertex].max(), rel=1e-12)


def test_edge_arrays_have_one_row_per_shared_edge():
    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), "g1")
    quality = analysis.edge_quality(surface)
    info = surface.mesh.info()
    shared = info["edges"] - info["boundary_edges"]
    assert all(len(v) == shared for v in quality["edges"].values())
    at_ev = ~np.isnan(quality["edges"]["g1_residual"])
    assert at_ev.sum() == 5  # the five edges of the valence-5 EV


def closest_points(surface, targets, candidates=3, iterations=30):
    """Distance from each target to the surface, the unit normal there and whether that point is
    on a patch side (where an ACC3 surface has two normals), found here: the
    nearest samples of a 33×33 grid per patch give starting points on `candidates` patches,
    each refined by Gauss–Newton on |S(u, v) − x|² within [0, 1]², the closest kept."""
    from scipy.spatial import cKDTree

    grid = surface.tessellate(33, curvatures=False)
    _, nearest = cKDTree(grid.positions).query(targets, k=8 * candidates)
    best = np.full(len(targets), np.inf)
    normal = np.zeros((len(targets), 3))
    on_side = np.zeros(len(targets), dtype=bool)
    for rank in range(candidates):
        # the rank-th distinct patch among each target's nearest samples
        pick = []
        for row in nearest:
            patches = list(dict.fromkeys(grid.patch_ids[row]))
            pick.append(row[list(grid.patch_ids[row]).index(patches[min(rank, len(patches) - 1)])])
        pick = np.array(pick)
        patch, (u, v) = grid.patch_ids[pick], grid.uv[pick].T.copy()
        for _ in range(iterations):
            d = surface.evaluate(patch, u, v, derivatives=1)
            r = d["P"] - targets
            jacobian = np.stack([d["Pu"], d["Pv"]], axis=-1)
            step = np.linalg.solve(np.einsum("nki,nkj->nij", jacobian, jacobian), -np.einsum("nki,nk->ni", jacobian, r)[..., None])[..., 0]
            u, v = np.clip(u + step[:, 0], 0, 1), np.clip(v + step[:, 1], 0, 1)
        distance = np.linalg.norm(surface.evaluate(patch, u, v)["P"] - targets, axis=1)
        closer = distance < best
        best[closer] = distance[closer]
        normal[closer] = surface.normals(patch[closer], u[closer], v[closer])
        on_side[closer] = (np.minimum(np.minimum(u, 1 - u), np.minimum(v, 1 - v)) < 1e-9)[closer]
    return best, normal, on_side


@pytest.mark.parametrize("scheme", ["acc3", "cs-s"])
def test_limit_distance_equals_a_projection_computed_here(scheme):
    # The limit points and normals of the mesh refined twice (OpenSubdiv's, see
    # test_opensubdiv.py), projected onto the surface by the search above.
    mesh = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "polycube.obj"), "g1").mesh
    surface = g1cc.build(mesh, "acc3") if scheme == "acc3" else g1cc.build(mesh, "g1", scheme)
    distance = analysis.limit_distance(surface, samples_per_face=16)
    refined = mesh.subdivide(2)
    targets = refined.limit_points()
    assert distance["projection_failures"] == 0 and distance["refinement_levels"] == 2
    assert distance["samples"] == refined.vertex_count == 1154
    found, normals, on_side = closest_points(surface, targets)
    diagonal = np.linalg.norm(np.ptp(surface.mesh.vertices, axis=0))
    assert distance["geometry_max"] == pytest.approx(found.max(), rel=1e-6)
    assert distance["geometry_rms"] == pytest.approx(np.sqrt(np.mean(found ** 2)), rel=1e-6)
    assert distance["geometry_max_relative"] == pytest.approx(found.max() / diagonal, rel=1e-6)
    # Polynomial patches do not reproduce the limit near the cube's valence-3 EVs: 1e-3 of the size.
    assert 1e-4 < distance["geometry_max_relative"] < 1e-2
    error = np.linalg.norm(refined.limit_normals() - normals, axis=1)
    if scheme == "acc3":  # two normals on the patch sides at an EV: compare inside the patches
        assert error[~on_side].max() <= distance["normal_max"] * (1 + 1e-9) and on_side.sum() < 1154 / 2
    else:
        assert distance["normal_max"] == pytest.approx(error.max(), rel=1e-5)
        assert distance["normal_rms"] == pytest.approx(np.sqrt(np.mean(error ** 2)), rel=1e-5)


def test_convergence_on_valence_3_is_quadratic():
    # The cube: all 8 EVs of valence 3. Levels 0..3, limit sampled at 16 per face of the finest
    # mesh level used; errors are the max over the samples.
    cube = g1cc.Mesh(CUBE_VERTICES, CUBE_FACES)
    study = analysis.convergence(cube, levels=3, schemes=("acc3", "cs-s"))
    assert study["levels"] == [0, 1, 2, 3]
    assert study["rates"]["cs-s"]["geometry"] >= 1.8, study["rates"]
    assert all(f == 0 for f in study["projection_failures"]["cs-s"])


@pytest.mark.parametrize("name", ["gismo/polycube.obj", "gismo/ev_valence5_carpet.obj"])
def test_g1_is_never_worse_than_acc3_and_its_normal_error_decreases(name):
    # Levels 0..2; the geometry error of G1 CS-S may exceed ACC3's by round-off only.
    study = analysis.convergence(g1cc.read_mesh(DATA / name), levels=2, schemes=("acc3", "cs-s"))
    g1, acc3 = study["errors"]["cs-s"], study["errors"]["acc3"]
    assert all(a <= b * (1 + 1e-9) for a, b in zip(g1["geometry"], acc3["geometry"])), study["errors"]
    assert all(later < earlier for earlier, later in zip(g1["normal"], g1["normal"][1:])), g1["normal"]


def test_unknown_scheme_is_refused():
    with pytest.raises(ValueError, match="unknown scheme"):
        analysis.convergence(g1cc.Mesh(CUBE_VERTICES, CUBE_FACES), levels=1, schemes=("loop",))


def test_levels_that_build_the_same_surface_are_named_and_left_out_of_the_rates(tmp_path):
    # Spot needs one step for ACC3 (triangles) and two for G1 (the precondition): levels 0..2
    # of the cage build ACC3 on mesh levels 1, 1, 2 and G1 on 2, 2, 2 (one surface).
    spot = g1cc.read_mesh(g1cc.default_mesh_path())
    study = analysis.convergence(spot, levels=2, schemes=("acc3", "cs-s"), samples_per_face=4)
    assert study["mesh_levels"] == {"acc3": [1, 1, 2], "cs-s": [2, 2, 2]}
    assert study["coinciding"] == {"acc3": [1], "cs-s": [1, 2]}
    assert study["errors"]["cs-s"]["geometry"][0] == study["errors"]["cs-s"]["geometry"][2]  # the same surface
    # ACC3's rate is the one slope between its two distinct mesh levels; G1 has none.
    errors = study["errors"]["acc3"]["geometry"]
    assert study["rates"]["acc3"]["geometry"] == pytest.approx(np.log2(errors[0] / errors[2]), rel=1e-12)
    assert study["slopes"]["acc3"]["geometry"] == [pytest.approx(study["rates"]["acc3"]["geometry"], rel=1e-12)]
    assert np.isnan(study["rates"]["cs-s"]["geometry"]) and study["slopes"]["cs-s"]["geometry"] == []
    assert analysis.coinciding_note(study, "cs-s").startswith("cs-s: levels 0-2 build the same surface (preparation "
                                                               "refines to mesh level 2)")
    assert analysis.coinciding_note(study, "cs-s").endswith("ask for more levels")
    # The plot draws one point per distinct mesh level and says there is no rate.
    from g1cc.plots import plot_convergence

    plot_convergence(study, tmp_path / "spot.png", "spot")
    assert (tmp_path / "spot.png").stat().st_size > 0
    # A mesh its schemes build on directly: every level distinct, rates over all of them.
    carpet = analysis.convergence(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), levels=2,
                                  schemes=("acc3",), samples_per_face=4)
    assert carpet["mesh_levels"] == {"acc3": [0, 1, 2]} and carpet["coinciding"] == {"acc3": []}
    assert analysis.coinciding_note(carpet, "acc3") is None and len(carpet["slopes"]["acc3"]["normal"]) == 2


def test_the_remark_tangent_planes_nearly_coincide_and_coincide_at_valence_4():
    # Section 6.3's Remark: two small trailing singular values of [T_u, T_v, ∂_u, ∂_v]. Measured
    # (docs/results_tables.md): unit-column σ3 0.019–0.071, principal angles 1.5–5.2°; zero at N = 4,
    # where the patch is the B-spline's and its tangents the limit's.
    regular = analysis.tangent_planes_at_ev(4)
    assert np.all(regular["singular_values"][2:] <= 1e-15 * regular["singular_values"][0])
    assert np.all(regular["angles_deg"] <= 1e-12)
    for n in (3, 5, 6, 8, 16):
        remark = analysis.tangent_planes_at_ev(n)
        unit = remark["singular_values_normalized"]
        assert 1e-3 < unit[3] <= unit[2] < 0.08, (n, unit)
        assert 1.0 < unit[1] <= unit[0] < 1.8
        assert 1.0 < remark["angles_deg"][0] < 5.5, (n, remark["angles_deg"])


def test_subdivision_eigenvalues_are_the_closed_form_inside_and_defective_at_a_boundary_ev_of_four_faces():
    # Interior: λ_k = (5 + cos(2πk/N) + cos(πk/N)·√(18 + 2cos(2πk/N)))/16 for k = 1, 2 (to 1e-12).
    for n in range(3, 11):
        values = analysis.subdivision_eigenvalues(n)
        lam = [(5 + np.cos(2 * np.pi * k / n) + np.cos(np.pi * k / n) * np.sqrt(18 + 2 * np.cos(2 * np.pi * k / n))) / 16
               for k in (1, 2)]
        assert values[0] == pytest.approx(1, abs=1e-12)
        assert values[1] == pytest.approx(lam[0], abs=1e-12) and values[2] == pytest.approx(lam[0], abs=1e-12)
        assert np.min(np.abs(values - lam[1])) < 1e-12
    rates = analysis.predicted_rates(5)
    assert rates["geometry"] == pytest.approx(-np.log2(0.3401), abs=1e-3)
    assert rates["normal"] == pytest.approx(np.log2(0.5500 / 0.3401), abs=1e-3)
    assert rates["non_normalised_normal"] == pytest.approx(-2 * np.log2(0.5500), abs=1e-3)
    # A regular boundary vertex: the cubic B-spline's 1, 1/2, 1/2, 1/4.
    assert analysis.subdivision_eigenvalues(3, boundary=True)[:4] == pytest.approx([1, 0.5, 0.5, 0.25], abs=1e-12)
    # Four faces (valence 5): 1/2 twice, with one eigenvector only.
    matrix = analysis.subdivision_matrix(5, boundary=True)
    assert np.sum(np.abs(analysis.subdivision_eigenvalues(5, boundary=True) - 0.5) < 1e-9) == 2
    assert np.linalg.matrix_rank(matrix - 0.5 * np.eye(len(matrix)), tol=1e-9) == len(matrix) - 1


def test_the_cropped_ev_neighbourhood_builds_the_patches_of_the_whole_refined_cage():
    # The study refines only the EV's rings: at level 2 the patches at the EV must be those of the
    # whole cage refined twice (to 1e-13 of the cage's size), for ACC3 and G1.
    cage = analysis.single_ev_cage(5)
    whole = cage.subdivide(2)
    part, ev = analysis.ev_rings(cage, 0, 4)
    for _ in range(2):
        part, ev = analysis.ev_rings(part.subdivide(), ev, 4)
    assert np.allclose(part.vertices[ev], whole.vertices[0], atol=1e-15)
    for scheme in ("acc3", "cs-s"):
        full, cropped = (analysis._scheme_surface(m, scheme) for m in (whole, part))
        faces_full = np.flatnonzero((whole.faces == 0).any(axis=1))
        faces_part = np.flatnonzero((part.faces == ev).any(axis=1))
        nets_full = sorted(full.control_net(int(f)).round(12).tobytes() for f in faces_full)
        nets_part = sorted(cropped.control_net(int(f)).round(12).tobytes() for f in faces_part)
        assert len(faces_part) == 5 and nets_full == nets_part


@pytest.mark.parametrize("valence", [3, 5, 6])
def test_ev_convergence_reaches_the_rates_the_eigenvalues_predict(valence):
    # Next to one EV, levels 0..7: the last local slope of CS-S and ACC3 is within ±0.15 of
    # geometry −log2 μ, unit normal log2(λ/μ) and non-normalised normal −2·log2 λ.
    study = analysis.ev_convergence(valence, levels=7, schemes=("acc3", "cs-s"))
    predicted = study["predicted"]
    assert predicted["tangential"][0] == pytest.approx(predicted["tangential"][1], abs=1e-12)
    for scheme in ("acc3", "cs-s"):
        assert max(study["projection_failures"][scheme]) == 0
        for kind in ("geometry", "normal", "non_normalised_normal"):
            assert study["slopes"][scheme][kind][-1] == pytest.approx(predicted[kind], abs=0.15), (scheme, kind)
    # The hypothesis min(2, −log2 μ) is refuted at valence 3: μ_3 = 1/6, rate 2.58.
    if valence == 3:
        assert predicted["mu"] == pytest.approx(1 / 6, abs=1e-12) and predicted["geometry"] > 2.5


def test_ev_convergence_refuses_what_it_cannot_study():
    with pytest.raises(ValueError, match="valence"):
        analysis.ev_convergence(2)
    with pytest.raises(ValueError, match="scheme"):
        analysis.ev_convergence(5, schemes=("acc5",))
    with pytest.raises(ValueError, match="quad mesh"):
        analysis.ev_rings(g1cc.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], [[0, 1, 2], [1, 3, 2]]), 0, 2)


@pytest.mark.parametrize("scheme", ["acc3", "cs-s", "ncs-as"])
def test_every_patch_corner_is_the_limit_point_of_its_vertex(scheme):
    # The paper: the G1 surface interpolates the Catmull–Clark limit at the EVs (and ACC3 at every
    # vertex). Every patch corner equals its vertex's exact limit point, to 1e-12 of the mesh size.
    surface = analysis._scheme_surface(g1cc.read_mesh(DATA / "gismo" / "polycube.obj"), scheme)
    faces = surface.mesh.faces
    assert surface.patch_count == len(faces)
    corners = np.array([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)])
    patches = np.repeat(np.arange(len(faces)), 4)
    at = surface.evaluate(patches, np.tile(corners[:, 0], len(faces)), np.tile(corners[:, 1], len(faces)))
    limit = surface.mesh.limit_points()[faces.ravel()]
    scale = np.abs(surface.mesh.vertices).max()
    assert np.abs(at["P"] - limit).max() <= 1e-12 * scale
    ev = surface.mesh.info()["interior_ev_by_valence"]
    assert ev  # EVs of valence 3, 5 and 6 are among the corners checked


def test_edge_quality_gives_every_edge_field_as_one_array():
    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), "g1")
    quality = analysis.edge_quality(surface, quadrature=4)
    edges = quality["edges"]
    assert set(edges) == {*analysis.EDGE_FIELDS, "vertices"}
    count = len(edges["patch"])
    assert count > 0 and edges["vertices"].shape == (count, 2) and edges["vertices"].dtype == np.int64
    assert all(edges[key].shape == (count,) for key in analysis.EDGE_FIELDS)
    assert edges["patch"].dtype == np.int64 and edges["c0_gap"].dtype == np.float64
    # Away from EVs the residual of eq. (2) is not defined: NaN, and the maximum ignores it.
    assert np.isnan(edges["g1_residual"]).any() and quality["g1_residual_max"] == np.nanmax(edges["g1_residual"])
    assert quality["normal_angle_max_deg"] == edges["normal_angle_max_deg"].max()
