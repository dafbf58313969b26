"""The paper's G1 surface through Python: golden masks, and on real meshes (Spot, Blub,
polycube, bitorus, the one-EV carpets, OpenSubdiv's xord meshes, and perturbed copies), for all
four strategies: C0 to round-off, eq. (2) with the gluing data of eq. (3) along every EV edge,
unit normals equal across every edge, C1 across regular edges; the EV corner on the limit
surface; ACC3 away from EV faces; update and affine invariance."""

import numpy as np
import pytest

import g1cc
from conftest import DATA, edge_continuity, extraordinary_flags

STRATEGIES = ["cs-s", "cs-as", "ncs-s", "ncs-as"]
MESHES = ["keenan/spot_quadrangulated.obj", "keenan/blub_quadrangulated.obj", "gismo/polycube.obj",
          "gismo/bitorus.obj", "gismo/ev_valence3_carpet.obj", "gismo/ev_valence5_carpet.obj",
          "gismo/ev_valence6_carpet.obj", "gismo/ev_valence8_carpet.obj", "gismo/ev_valence10_carpet.obj",
          "opensubdiv/catmark_xord_interior.obj", "opensubdiv/catmark_xord_boundary.obj"]
RNG = np.random.default_rng(11)


def golden(denominator, numerators):
    return np.array(numerators, dtype=float) / denominator


def regular_quintic_masks(labels):
    """(36, 16) masks b_ij (i outer) of a regular face's patch over the stencil `labels`, built
    here from the textbook: B-spline to Bézier per direction (b0 = (d0 + 4d1 + d2)/6, b1 =
    (2d1 + d2)/3, b2 = (d1 + 2d2)/3, b3 = (d1 + 4d2 + d3)/6), then two degree elevations
    (b'_k = k/(n+1) b_(k−1) + (1 − k/(n+1)) b_k). The stencil: v at grid (1, 1), e1 along u, e2
    along v, e3, e4 opposite, f_i between e_i and e_(i+1); label (i, j) is grid (i, j)."""
    to_bezier = np.array([[1, 4, 1, 0], [0, 4, 2, 0], [0, 2, 4, 0], [0, 1, 4, 1]]) / 6.0
    operator = to_bezier
    for n in (3, 4):
        elevate = np.zeros((n + 2, n + 1))
        for k in range(n + 2):
            if k > 0:
                elevate[k, k - 1] = k / (n + 1)
            if k <= n:
                elevate[k, k] = 1 - k / (n + 1)
        operator = elevate @ operator
    grid = {"v": (1, 1), "e1": (2, 1), "e2": (1, 2), "e3": (0, 1), "e4": (1, 0),
            "f1": (2, 2), "f2": (0, 2), "f3": (0, 0), "f4": (2, 0)}
    cells = [grid[label] if label in grid else tuple(int(c) for c in label.strip("()").split(",")) for label in labels]
    assert sorted(cells) == [(a, b) for a in range(4) for b in range(4)]
    return np.array([[operator[i, a] * operator[j, b] for a, b in cells] for i in range(6) for j in range(6)])


def test_golden_masks():
    np.testing.assert_allclose(g1cc.masks(6)["b10"][:13], golden(660, [360, 76, 58, 22, 4, 22, 58, 19, 10, 1, 1, 10, 19]), atol=1e-14)
    cs = g1cc.masks(6, "cs-s")
    np.testing.assert_allclose(cs["b20"][:13], golden(1320, [592, 294, 130, -8, 18, -8, 130, 79, 8, -1, -1, 8, 79]), atol=1e-14)
    np.testing.assert_allclose(cs["b11"][:13], golden(9900, [5016, 1512, 1512, 258, 144, 144, 258, 604, 185, 43, -4, 43, 185]), atol=1e-14)
    np.testing.assert_allclose(g1cc.masks(3)["b10"][:7], golden(240, [90, 52, 34, 34, 13, 4, 13]), atol=1e-15)
    acc3 = g1cc.masks(6, "acc3")
    assert set(acc3) == {f"b{i}{j}" for i in range(4) for j in range(4)} | {"labels"}
    np.testing.assert_allclose(acc3["b10"][:13], golden(22, [12, 4, 2, 0, 0, 0, 2, 1, 0, 0, 0, 0, 1]), atol=1e-15)
    np.testing.assert_allclose(g1cc.masks(6, "acc5")["b10"][:13], golden(660, [360, 88, 52, 16, 16, 16, 52, 22, 4, 4, 4, 4, 22]), atol=1e-15)
    labels = cs["labels"]
    assert labels[:3] == ["v", "e1", "e2"] and labels[13:] == ["(3,0)", "(3,1)", "(3,2)", "(3,3)", "(2,3)", "(1,3)", "(0,3)"]
    # Valence 4: the regular masks are the bicubic B-spline patch, degree-elevated (below).
    np.testing.assert_allclose(np.stack([g1cc.masks(4)[f"b{i}{j}"] for i in range(6) for j in range(6)]),
                               regular_quintic_masks(g1cc.masks(4)["labels"]), atol=1e-15)
    for key in (k for k in cs if k != "labels"):
        assert abs(cs[key].sum() - 1) < 1e-13
    with pytest.raises(ValueError, match="no solution"):
        g1cc.masks(5, "cs-s", theta=-1.0)
    with pytest.raises(ValueError, match="unknown strategy"):
        g1cc.masks(5, "loop")


def corner_to_patch(corner, a, b, d):
    return [(a, b), (d - b, a), (d - a, d - b), (b, d - a)][corner]


def ev_frame_net(surface, face, corner):
    """The biquintic net of `face` re-indexed so that b00 is its `corner` (the EV), i towards
    the face's next vertex: the frame of the paper's eq. (2)."""
    net = surface.control_net(face)
    return np.array([[net[corner_to_patch(corner, a, b, 5)] for b in range(6)] for a in range(6)])


def bernstein(d, t):
    from math import comb
    return np.array([comb(d, i) * t**i * (1 - t) ** (d - i) for i in range(d + 1)])


def gluing_residual(surface, mesh):
    """Largest residual of eq. (2) with a(u) = a0 (1-u)^2, b = -1 along every edge at an EV:
    a0 = 2 cos(2 pi/N) around an interior EV, 2 cos(pi/kappa) across the inner edges of a
    boundary EV with kappa faces (docs/scheme.md)."""
    worst = 0.0
    ev = extraordinary_flags(mesh)
    faces = mesh.faces
    t = np.linspace(0, 1, 11)
    B5, dB5 = np.array([bernstein(5, x) for x in t]), np.array([5 * (np.r_[0, bernstein(4, x)] - np.r_[bernstein(4, x), 0]) for x in t])
    for v in np.nonzero(ev)[0]:
        ring = mesh.one_ring(v)
        ring_faces = ring["faces"]
        n = len(ring_faces)
        a0 = 2 * np.cos(np.pi / n) if ring["is_boundary"] else 2 * np.cos(2 * np.pi / n)
        for k in range(1, n) if ring["is_boundary"] else range(n):
            f1, f0 = ring_faces[k], ring_faces[k - 1]
            n1 = ev_frame_net(surface, f1, list(faces[f1]).index(v))
            n0 = ev_frame_net(surface, f0, list(faces[f0]).index(v))
            f1_edge = np.einsum("ti,ic->tc", B5, n1[:, 0])
            f0_edge = np.einsum("ti,ic->tc", B5, n0[0, :])
            dv_f1 = np.einsum("ti,ic->tc", B5, 5 * (n1[:, 1] - n1[:, 0]))
            du_f0 = np.einsum("ti,ic->tc", B5, 5 * (n0[1, :] - n0[0, :]))
            dv_f0 = np.einsum("ti,ic->tc", dB5, n0[0, :])
            a = a0 * (1 - t) ** 2
            residual = dv_f1 - (-du_f0 + a[:, None] * dv_f0)
            worst = max(worst, np.abs(f1_edge - f0_edge).max(), np.abs(residual).max())
    return worst


@pytest.mark.parametrize("name", MESHES)
@pytest.mark.parametrize("perturbed", [False, True], ids=["original", "perturbed"])
def test_g1_on_real_meshes_for_every_strategy(name, perturbed):
    mesh = g1cc.read_mesh(DATA / name)
    if perturbed:
        scale = np.ptp(mesh.vertices, axis=0).max()
        mesh = g1cc.Mesh(mesh.vertices + 0.01 * scale * RNG.normal(size=mesh.vertices.shape), mesh.faces)
    diagonal = np.linalg.norm(np.ptp(mesh.vertices, axis=0))
    for strategy in STRATEGIES:
        surface = g1cc.build(mesh, "g1", strategy)
        prepared = surface.mesh
        quality = edge_continuity(surface, samples=13)
        assert quality["gap"] <= 1e-13 * diagonal, (strategy, quality)
        assert quality["angle"] <= 1e-10, (strategy, quality)
        assert gluing_residual(surface, prepared) <= 1e-12 * max(diagonal, 1.0), strategy
        ev, faces = extraordinary_flags(prepared), prepared.faces
        regular = edge_continuity(surface, lambda p, s: not (ev[faces[p][s]] or ev[faces[p][(s + 1) % 4]]))
        assert regular["c1"] <= 1e-12 * diagonal, (strategy, regular)


def test_ev_corner_is_the_limit_point_and_regular_faces_are_acc3():
    mesh = g1cc.read_mesh(DATA / "gismo" / "polycube.obj")
    surface = g1cc.build(mesh, "g1")
    acc3 = g1cc.build(surface.mesh, "acc3")
    limit = surface.mesh.limit_points()
    ev, faces = extraordinary_flags(surface.mesh), surface.mesh.faces
    degrees = surface.degrees
    for face in range(surface.patch_count):
        corners = [c for c in range(4) if ev[faces[face][c]]]
        if corners:
            assert degrees[face] == 5
            np.testing.assert_allclose(ev_frame_net(surface, face, corners[0])[0, 0], limit[faces[face][corners[0]]], atol=1e-14)
        else:
            assert degrees[face] == 3
            np.testing.assert_array_equal(surface.control_net(face), acc3.control_net(face))


def test_update_affine_invariance_and_smoothing_matrix():
    mesh = g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj")
    surface = g1cc.build(mesh, "g1", "ncs-s")
    rotation, _ = np.linalg.qr(RNG.normal(size=(3, 3)))
    moved = 0.7 * mesh.vertices @ rotation.T + 2.0
    surface.update(moved)
    fresh = g1cc.build(g1cc.Mesh(moved, mesh.faces), "g1", "ncs-s")
    np.testing.assert_array_equal(surface.control_points()[0], fresh.control_points()[0])
    original = g1cc.build(mesh, "g1", "ncs-s").control_points()[0]
    np.testing.assert_allclose(0.7 * original @ rotation.T + 2.0, fresh.control_points()[0], atol=1e-12)
    S = fresh.smoothing_matrix()
    np.testing.assert_allclose(np.asarray(S.sum(axis=1)).ravel(), 1, atol=1e-13)
    np.testing.assert_allclose(S @ fresh.mesh.vertices, fresh.control_points()[0], atol=1e-13)


def test_preparation_and_errors():
    cage = g1cc.read_mesh(g1cc.default_mesh_path())
    surface = g1cc.build(cage, "g1")
    assert surface.preparation["steps"] == 2 and surface.patch_count == 2928
    with pytest.raises(g1cc.MeshError, match="precondition"):
        g1cc.build(cage, "g1", prepare=False)
    with pytest.raises(ValueError, match="unknown G1 strategy"):
        g1cc.build(cage, "g1", "cs")
    uniform = g1cc.build(cage, "g1", uniform_quintic=True)
    assert set(uniform.degrees.tolist()) == {5}
