"""Catmull–Clark through Python: the textbook cube, Euler characteristic, limit points and
normals against an independently evaluated bicubic B-spline, nesting of limits, prepare."""

import numpy as np
import pytest

import g1cc
from conftest import DATA, torus_arrays
from test_mesh import CUBE_FACES, CUBE_VERTICES


def test_cube_one_step_textbook_coordinates():
    refined = g1cc.Mesh(CUBE_VERTICES, CUBE_FACES).subdivide()
    assert (refined.vertex_count, refined.face_count) == (26, 24)
    v = refined.vertices
    np.testing.assert_allclose(np.abs(v[:8]), 5 / 9, atol=1e-15)  # vertex points
    np.testing.assert_allclose(np.sort(np.abs(v[8:20]), axis=1), [[0, 0.75, 0.75]] * 12, atol=1e-15)
    np.testing.assert_allclose(np.sort(np.abs(v[20:]), axis=1), [[0, 0, 1]] * 6, atol=1e-15)
    assert refined.faces.shape == (24, 4)


def bspline_at_knots(control: np.ndarray):
    """Uniform bicubic B-spline of a periodic (m, n, 3) control grid at every knot: positions
    and unit normals, from the tensor-product basis (1, 4, 1)/6 and derivative (-1, 0, 1)/2."""
    basis, derivative = np.array([1, 4, 1]) / 6, np.array([-1, 0, 1]) / 2

    def apply(wu, wv):
        total = np.zeros_like(control)
        for a in range(3):
            for b in range(3):
                total += wu[a] * wv[b] * np.roll(control, (1 - a, 1 - b), axis=(0, 1))
        return total

    position, du, dv = apply(basis, basis), apply(derivative, basis), apply(basis, derivative)
    normal = np.cross(du, dv)
    return position.reshape(-1, 3), (normal / np.linalg.norm(normal, axis=-1, keepdims=True)).reshape(-1, 3)


def test_limit_of_a_regular_torus_is_the_bicubic_bspline():
    m, n = 10, 7
    vertices, faces = torus_arrays(m, n, seed=1)
    mesh = g1cc.Mesh(vertices, faces)
    position, normal = bspline_at_knots(vertices.reshape(m, n, 3))
    np.testing.assert_allclose(mesh.limit_points(), position, rtol=0, atol=1e-14)
    np.testing.assert_allclose(mesh.limit_normals(), normal, rtol=0, atol=1e-14)


NESTING_MESHES = ["opensubdiv/catmark_xord_boundary.obj", "opensubdiv/catmark_xord_interior.obj",
                  "gismo/ev_valence5_carpet.obj", "gismo/bitorus.obj", "opensubdiv/catmark_car.obj"]
# Tagged meshes whose semi-sharp features resolve in a few steps (the car's take 6: it is
# nested here without its creases, and checked against OpenSubdiv with them).
CREASED_NESTING_MESHES = ["opensubdiv/catmark_tent_creases1.obj", "opensubdiv/catmark_pyramid_creases0.obj",
                          "opensubdiv/catmark_cube_creases2.obj", "opensubdiv/catmark_inf_crease0.obj"]


@pytest.mark.parametrize("name", NESTING_MESHES + CREASED_NESTING_MESHES + ["spot"])
@pytest.mark.parametrize("boundary", ["edge-only", "edge-and-corner"])
def test_limits_of_level_k_are_among_those_of_level_k_plus_1(name, boundary):
    """Limits are limits: a vertex keeps its limit through refinement. With sharp features this
    holds once no semi-sharp sharpness is left (before, the limit masks take OpenSubdiv's rule
    of the current level), so a tagged mesh is first refined that far."""
    mesh = g1cc.read_mesh(g1cc.default_mesh_path() if name == "spot" else DATA / name)
    if name in CREASED_NESTING_MESHES:
        mesh = mesh.subdivide(int(np.ceil(mesh.info()["largest_semi_sharpness"])), boundary=boundary)
        assert mesh.info()["largest_semi_sharpness"] == 0
    elif mesh.info()["largest_semi_sharpness"] > 3:
        mesh = mesh.without_features()
    scale = np.abs(mesh.vertices).max()
    coarse = mesh
    for _ in range(2):
        fine = coarse.subdivide(boundary=boundary)
        count = coarse.vertex_count
        np.testing.assert_allclose(fine.limit_points(boundary)[:count], coarse.limit_points(boundary),
                                   rtol=0, atol=1e-13 * scale)
        np.testing.assert_allclose(fine.limit_normals(boundary)[:count], coarse.limit_normals(boundary),
                                   rtol=0, atol=1e-11)
        coarse = fine


@pytest.mark.parametrize("name", NESTING_MESHES + ["spot"])
def test_euler_characteristic_preserved_and_prepare_as_predicted(name):
    mesh = g1cc.read_mesh(g1cc.default_mesh_path() if name == "spot" else DATA / name)
    info = mesh.info()
    assert mesh.subdivide(2).info()["euler_characteristic"] == info["euler_characteristic"]
    prepared, report = mesh.prepare(report=True)
    assert report["steps"] == info["prepare_steps"]
    assert len(report["reasons"]) == report["steps"]
    assert prepared.info()["precondition_ok"]


def test_spot_prepares_to_the_published_quad_mesh_counts():
    prepared, report = g1cc.read_mesh(g1cc.default_mesh_path()).prepare(report=True)
    info = prepared.info()
    assert report["steps"] == 2
    # spot_quadrangulated.obj, Keenan Crane's own two-step refinement of the same cage.
    assert (info["vertices"], info["faces"]) == (2930, 2928)
    assert info["interior_ev_by_valence"] == {"3": 56, "5": 40, "6": 4}


def test_corner_rules_differ_only_at_corners():
    mesh = g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj")
    smooth = mesh.limit_points("edge-only")
    sharp = mesh.limit_points("edge-and-corner")
    corners = [v for v in range(mesh.vertex_count) if len(mesh.one_ring(v)["faces"]) == 1]
    others = np.setdiff1d(np.arange(mesh.vertex_count), corners)
    np.testing.assert_array_equal(sharp[corners], mesh.vertices[corners])
    assert np.all(np.linalg.norm(smooth[corners] - sharp[corners], axis=1) > 1e-3)
    # A limit position depends on its vertex's own rule only (eigen-analysis of its one-ring).
    np.testing.assert_allclose(smooth[others], sharp[others], rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match="boundary must be"):
        mesh.limit_points("sharp")
