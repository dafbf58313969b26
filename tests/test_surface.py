"""The ACC3 surface through Python: B-spline reproduction, patch/face correspondence, the
smoothing matrix, update, affine invariance, continuity, evaluation, tessellation, saving."""

import numpy as np
import pytest

import g1cc
from conftest import DATA, edge_continuity, extraordinary_flags, fundamental_forms, torus_arrays

RNG = np.random.default_rng(7)


def bspline_basis(t):
    t = np.asarray(t)
    s = 1 - t
    return np.stack([s**3, 3 * t**3 - 6 * t**2 + 4, -3 * t**3 + 3 * t**2 + 3 * t + 1, t**3], axis=-1) / 6


def test_regular_torus_is_the_uniform_bicubic_bspline():
    m, n = 8, 6
    vertices, faces = torus_arrays(m, n, seed=2)
    surface = g1cc.build(g1cc.Mesh(vertices, faces), "acc3")
    grid = vertices.reshape(m, n, 3)
    patches = np.repeat(np.arange(m * n), 10)
    u, v = RNG.random(patches.size), RNG.random(patches.size)
    i, j = patches // n, patches % n
    rows = (i[:, None] + np.arange(-1, 3)[None, :]) % m
    cols = (j[:, None] + np.arange(-1, 3)[None, :]) % n
    control = grid[rows[:, :, None], cols[:, None, :]]  # (points, 4, 4, 3)
    expected = np.einsum("pa,pb,pabc->pc", bspline_basis(u), bspline_basis(v), control)
    got = surface.evaluate(patches, u, v)["P"]
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-13 * np.abs(vertices).max())


def test_patch_k_is_face_k_starting_at_its_first_vertex():
    mesh = g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj")
    surface = g1cc.build(mesh, "acc3")
    assert surface.preparation["steps"] == 0
    np.testing.assert_array_equal(surface.face_of_patch, np.arange(mesh.face_count))
    limit = mesh.limit_points()
    for patch in range(surface.patch_count):
        net = surface.control_net(patch)
        face = mesh.faces[patch]
        np.testing.assert_allclose(net[0, 0], limit[face[0]], atol=1e-14)
        np.testing.assert_allclose(net[3, 0], limit[face[1]], atol=1e-14)  # u runs to face[1]
        np.testing.assert_allclose(net[3, 3], limit[face[2]], atol=1e-14)
        np.testing.assert_allclose(net[0, 3], limit[face[3]], atol=1e-14)


def test_smoothing_matrix_reproduces_the_control_points_and_rows_sum_to_one():
    surface = g1cc.build(g1cc.read_mesh(g1cc.default_mesh_path()), "acc3")
    S = surface.smoothing_matrix()
    points, offsets = surface.control_points()
    assert S.shape == (16 * surface.patch_count, surface.mesh.vertex_count)
    np.testing.assert_allclose(np.asarray(S.sum(axis=1)).ravel(), 1.0, atol=1e-14)
    np.testing.assert_allclose(S @ surface.mesh.vertices, points, atol=1e-14)
    assert offsets[-1] == points.shape[0]


def test_update_equals_a_fresh_build_for_cage_and_prepared_positions():
    cage = g1cc.read_mesh(g1cc.default_mesh_path())  # needs one step to be all quads
    surface = g1cc.build(cage, "acc3")
    assert surface.preparation["steps"] == 1
    moved = cage.vertices + 0.05 * RNG.normal(size=cage.vertices.shape)
    surface.update(moved)
    fresh = g1cc.build(g1cc.Mesh(moved, cage.faces), "acc3")
    np.testing.assert_array_equal(surface.control_points()[0], fresh.control_points()[0])
    prepared_moved = fresh.mesh.vertices * 1.5
    surface.update(prepared_moved)
    np.testing.assert_allclose(surface.control_points()[0], 1.5 * fresh.control_points()[0], atol=1e-13)
    with pytest.raises(g1cc.UsageError, match="expected 188 cage positions"):
        surface.update(moved[:10])


def test_affine_maps_commute_with_building():
    mesh = g1cc.read_mesh(DATA / "gismo" / "bitorus.obj")
    rotation, _ = np.linalg.qr(RNG.normal(size=(3, 3)))
    affine = lambda x: 1.7 * x @ rotation.T + np.array([1.0, -2.0, 0.5])  # noqa: E731
    a = g1cc.build(mesh, "acc3").control_points()[0]
    b = g1cc.build(g1cc.Mesh(affine(mesh.vertices), mesh.faces), "acc3").control_points()[0]
    np.testing.assert_allclose(affine(a), b, atol=1e-12 * np.abs(b).max())


def test_c1_on_regular_edges_and_a_normal_jump_at_evs():
    mesh = g1cc.read_mesh(g1cc.default_mesh_path()).prepare()
    surface = g1cc.build(mesh, "acc3")
    ev, faces = extraordinary_flags(mesh), mesh.faces

    def touches_ev(p, s):
        return ev[faces[p][s]] or ev[faces[p][(s + 1) % 4]]

    scale = np.ptp(mesh.vertices, axis=0).max()
    regular = edge_continuity(surface, lambda p, s: not touches_ev(p, s))
    assert regular["gap"] < 1e-13 * scale and regular["c1"] < 1e-12 * scale
    at_evs = edge_continuity(surface, touches_ev)
    assert at_evs["gap"] < 1e-13 * scale
    assert at_evs["angle"] > 1e-3  # ACC3 is only C0 there: the defect the G1 scheme removes


def test_derivatives_match_finite_differences():
    surface = g1cc.build(g1cc.read_mesh(g1cc.default_mesh_path()).prepare(), "acc3")
    p = RNG.integers(0, surface.patch_count, 50)
    u, v, h = 0.1 + 0.8 * RNG.random(50), 0.1 + 0.8 * RNG.random(50), 1e-6
    d = surface.evaluate(p, u, v, derivatives=2)
    at = lambda uu, vv: surface.evaluate(p, uu, vv, derivatives=1)  # noqa: E731
    scale = np.abs(d["P"]).max()
    np.testing.assert_allclose(d["Pu"], (at(u + h, v)["P"] - at(u - h, v)["P"]) / (2 * h), atol=1e-7 * scale)
    np.testing.assert_allclose(d["Pv"], (at(u, v + h)["P"] - at(u, v - h)["P"]) / (2 * h), atol=1e-7 * scale)
    np.testing.assert_allclose(d["Puv"], (at(u, v + h)["Pu"] - at(u, v - h)["Pu"]) / (2 * h), atol=1e-5 * scale)
    n = surface.normals(p, u, v)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1, atol=1e-14)
    np.testing.assert_allclose(np.sum(n * d["Pu"], axis=1), 0, atol=1e-12 * scale)


def test_tessellation_and_saving(tmp_path):
    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), "acc3")
    t = surface.tessellate(5)
    assert t.positions.shape == (25 * surface.patch_count, 3)
    assert t.triangles.shape == (2 * 16 * surface.patch_count, 3)
    np.testing.assert_array_equal(t.patch_ids[:25], 0)
    # The tessellation's curvatures against the fundamental forms of the derivatives, at every sample.
    # Five samples are left out: the carpet's five corners (one face each), where the edge-only
    # rule makes the two boundary tangents opposite (Pu ∥ Pv, no tangent plane).
    forms = fundamental_forms(surface, t.patch_ids, t.uv[:, 0], t.uv[:, 1])
    regular = np.isfinite(forms["gauss"])
    assert (~regular).sum() == 5 and np.all(t.uv[~regular] == 1)
    size = np.abs(forms["mean"][regular]).max()
    np.testing.assert_allclose(t.gauss[regular], forms["gauss"][regular], atol=1e-10 * size ** 2)
    np.testing.assert_allclose(t.mean[regular], forms["mean"][regular], atol=1e-10 * size)
    np.testing.assert_allclose(t.normals[regular], forms["normal"][regular], atol=1e-12)
    np.testing.assert_allclose(t.positions[24], surface.control_net(0)[3, 3], atol=1e-14)
    for name in ("surface.obj", "surface.ply"):
        surface.save(tmp_path / name, samples=4)
        back = g1cc.read_mesh(tmp_path / name)  # vertices repeated along patch edges: unused none
        assert back.face_count == 2 * 9 * surface.patch_count
    with pytest.raises(g1cc.ExportError, match="cannot save a surface as .dwg"):
        surface.save(tmp_path / "surface.dwg")


def test_bad_calls_raise_clear_errors():
    cage = g1cc.read_mesh(g1cc.default_mesh_path())
    with pytest.raises(g1cc.MeshError, match="20 faces are not quads: 36, 57"):
        g1cc.build(cage, "acc3", prepare=False)
    with pytest.raises(ValueError, match="unknown scheme"):
        g1cc.build(cage, scheme="loop")
    surface = g1cc.build(cage, "acc3")
    with pytest.raises(IndexError, match="patch id 9999 is out of range"):
        surface.evaluate([9999], [0.5], [0.5])
    with pytest.raises(ValueError, match=r"parameters must lie in \[0, 1\]"):
        surface.evaluate([0], [1.5], [0.5])
    with pytest.raises(ValueError, match="same length"):
        surface.evaluate([0, 1], [0.5], [0.5])


def test_degenerate_corners_are_the_one_face_corners_of_the_boundary_under_the_edge_only_rule():
    # Edge-only: the smooth boundary curve runs through both sides of a one-face corner, so
    # Pu ∥ Pv there; those corners, and no others, are reported. Interpolated corners and a
    # closed mesh have none.
    mesh = g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj")
    for scheme in ("acc3", "g1"):
        surface = g1cc.build(mesh, scheme)
        found = surface.degenerate_corners()
        faces_at = np.bincount(surface.mesh.faces.ravel(), minlength=surface.mesh.vertex_count)
        vertices = surface.mesh.faces[found["patch"], found["corner"]]
        expected = np.flatnonzero(faces_at == 1)
        assert len(expected) > 0 and sorted(vertices.tolist()) == sorted(expected.tolist())
        assert surface.degenerate_corners()["patch"].size == len(expected)
        assert g1cc.build(mesh, scheme, boundary="edge-and-corner").degenerate_corners()["patch"].size == 0
    assert g1cc.build(g1cc.read_mesh(DATA / "gismo" / "polycube.obj"), "g1").degenerate_corners()["patch"].size == 0
