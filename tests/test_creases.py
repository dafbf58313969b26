"""Creased surfaces, as users build them from tagged OBJ files: one shared curve along every
crease (C0 gap at round-off), a real angle across it, G1 across every other edge, corners
interpolated, and a distance to the creased Catmull–Clark limit of the same order as on
untagged meshes. The rules themselves are checked against OpenSubdiv in test_opensubdiv.py."""

import warnings

import numpy as np
import pytest

import g1cc
from conftest import DATA, SHARED_MESHES

TAGGED = ["catmark_cube_creases2.obj", "catmark_tent_creases0.obj", "catmark_tent_creases1.obj",
          "catmark_pyramid_creases0.obj", "catmark_inf_crease0.obj", "catmark_cube_creases1.obj"]


def build(name, scheme="g1"):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", g1cc.FeatureApproximationWarning)
        return g1cc.build(g1cc.read_mesh(DATA / "opensubdiv" / name), scheme)


@pytest.mark.parametrize("name", TAGGED)
def test_creases_are_one_shared_curve_with_an_angle_and_g1_elsewhere(name):
    surface = build(name)
    size = np.ptp(surface.cage.vertices, axis=0).max()
    quality = g1cc.analysis.edge_quality(surface)
    creases = quality["creases"]
    assert len(creases["patch"]) == 2 * surface.preparation["features"]["cut_edges"]
    assert creases["c0_gap_max"] <= 1e-14 * size
    if len(creases["patch"]):
        assert creases["normal_angle_max_deg"].min() > 1.0  # each crease edge really is one
    # G1 across every smooth edge, the inner edges of corner fans (a quarter turn) included.
    edges = quality["edges"]
    assert np.radians(edges["normal_angle_max_deg"].max()) <= 1e-10
    assert quality["c0_gap_max"] <= 1e-14 * size


@pytest.mark.parametrize("name, fan, before", [("catmark_inf_crease0.obj", 2, 6.12), ("catmark_cubes_infsharp.obj", 3, 8.15)])
def test_corner_fans_are_g1_across_their_inner_edges(name, fan, before):
    # A corner of two faces (no EV: one inner edge) or of three (an EV): the fan spans a quarter
    # turn, and gets the boundary construction over it (`before`: the largest normal jump in
    # degrees when these fans kept ACC3 patches).
    surface = build(name)
    mesh = surface.mesh
    corners = mesh.corners[0]
    fan_sizes = np.bincount(mesh.faces.ravel(), minlength=mesh.vertex_count)[corners]
    assert (fan_sizes == fan).any(), fan_sizes
    edges = g1cc.analysis.edge_quality(surface)["edges"]
    inner = np.isin(edges["vertices"], corners[fan_sizes == fan]).any(axis=1)
    assert inner.sum() >= fan - 1
    assert np.radians(edges["normal_angle_max_deg"][inner].max()) <= 1e-10


SHARED_TAGGED = sorted((SHARED_MESHES / "opensubdiv").glob("catmark_*.obj")) if SHARED_MESHES.is_dir() else []
SHARED_CREASED = [path for path in SHARED_TAGGED if "\nt corner" in path.read_text(errors="replace")
                  or "\nt crease" in path.read_text(errors="replace")]


@pytest.mark.skipif(not SHARED_CREASED, reason="no shared meshes")
@pytest.mark.parametrize("path", SHARED_CREASED, ids=[p.name for p in SHARED_CREASED])
def test_every_creased_mesh_of_the_shared_corpus_is_g1_across_its_smooth_edges(path):
    # Measured worst: 1.9e-10 rad on catmark_rook (a corner fan; 180 degrees, flipped normals,
    # before corner fans got the construction), 7e-11 on catmark_bishop, below 4e-13 elsewhere.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            surface = g1cc.build(g1cc.read_mesh(path), "g1")
        except g1cc.MeshError:
            pytest.skip("refused with a clear error (test_shared_meshes covers which)")
    quality = g1cc.analysis.edge_quality(surface)
    assert np.radians(quality["edges"]["normal_angle_max_deg"].max(initial=0.0)) <= 5e-10


def test_semi_sharp_creases_are_refined_away_and_counted():
    # Sharpness 2 (tent): two steps, after which nothing is sharp; the surface is smooth and
    # differs from the untagged one (the crease shaped the refined control points).
    surface = build("catmark_tent_creases0.obj")
    assert surface.preparation["steps"] >= 2 and surface.preparation["features"]["cut_edges"] == 0
    smooth = g1cc.build(g1cc.read_mesh(DATA / "opensubdiv" / "catmark_tent_creases0.obj"), "g1", ignore_creases=True)
    ids = np.arange(smooth.patch_count)
    half = np.full(ids.size, 0.5)
    assert np.abs(surface.evaluate(ids, half, half)["P"] - smooth.evaluate(ids, half, half)["P"]).max() > 1e-3
    # Sharpness 5 (cube_creases1): still 2 after the 3 crease steps, so made infinitely sharp, loudly.
    with pytest.warns(g1cc.FeatureApproximationWarning, match="semi-sharp crease edges still sharp after 3 steps"):
        g1cc.build(g1cc.read_mesh(DATA / "opensubdiv" / "catmark_cube_creases1.obj"), "g1")


def test_crease_steps_refine_semi_sharp_creases_away_up_to_the_asked_number():
    # Sharpness 5 (cube_creases1): 5 crease steps leave nothing semi-sharp, so nothing is made
    # sharp, no warning, and the surface is closer to the creased limit than with 3 steps,
    # whose crease (still of sharpness 2) was made infinitely sharp. 0 steps: all made sharp.
    mesh = g1cc.read_mesh(DATA / "opensubdiv" / "catmark_cube_creases1.obj")
    with warnings.catch_warnings():
        warnings.simplefilter("error", g1cc.FeatureApproximationWarning)
        exact = g1cc.build(mesh, "g1", crease_steps=5)
    assert exact.preparation["steps"] == 5 and exact.patch_count == 6 * 4 ** 5
    assert exact.preparation["features"]["semi_sharp_made_sharp"] == 0
    assert exact.preparation["features"]["cut_edges"] == 0  # sharpness 5 has fallen to 0: smooth
    default, none = build("catmark_cube_creases1.obj"), None
    with pytest.warns(g1cc.FeatureApproximationWarning, match="after 0 steps"):
        none = g1cc.build(mesh, "g1", crease_steps=0)
    assert none.preparation["steps"] == 0 and none.preparation["features"]["semi_sharp_made_sharp"] == 12
    # Against the cage's true creased limit: refined 5 times nothing is semi-sharp, so its limit
    # points are exact, and vertex points keep their index, so vertex w of a mesh prepared in
    # k <= 5 steps has its exact limit at vertex w of the 5-times refined cage. Each patch's
    # corner (0, 0) is the limit point of its face's first vertex as the patches see it.
    truth = mesh.subdivide(5).limit_points()
    error = {}
    for name, surface in (("exact", exact), ("default", default), ("none", none)):
        ids = np.arange(surface.patch_count)
        corners = surface.evaluate(ids, np.zeros(ids.size), np.zeros(ids.size))["P"]
        first = surface.vertex_origin[surface.mesh.face_indices[surface.mesh.face_offsets[:-1]]]
        error[name] = np.sqrt((np.linalg.norm(corners - truth[first], axis=1) ** 2).mean())
    # rms: the exact limit (the cube's size is 2); made sharp after 3 steps, 0.011; after 0, 0.027
    # (the largest error, 0.027, stays at the cube's corners, interpolated once made sharp).
    assert error["exact"] <= 1e-13
    assert 1e-3 < error["default"] < 0.5 * error["none"]
    assert mesh.prepare(crease_steps=5).face_count == 6 * 4 ** 5
    for bad in (-1, 11, 2.5, True):
        with pytest.raises(ValueError, match="crease_steps must be an integer from 0 to 10"):
            g1cc.build(mesh, "g1", crease_steps=bad)


@pytest.mark.parametrize("scheme", ["acc3", "g1"])
def test_distance_to_the_creased_limit_is_of_the_order_of_untagged_meshes(scheme):
    creased = g1cc.analysis.limit_distance(build("catmark_cube_creases2.obj", scheme), 16)
    untagged = g1cc.analysis.limit_distance(build("catmark_xord_interior.obj", scheme), 16)
    assert creased["projection_failures"] == 0
    assert creased["geometry_max_relative"] <= max(10 * untagged["geometry_max_relative"], 1e-12)


def test_update_follows_a_moving_creased_cage():
    mesh = g1cc.read_mesh(DATA / "opensubdiv" / "catmark_cube_creases2.obj")
    surface = g1cc.build(mesh, "g1")
    moved = mesh.vertices * 2.0
    surface.update(moved)
    rebuilt = g1cc.build(g1cc.Mesh(moved, mesh.faces, creases=dict(zip(map(tuple, mesh.creases[0]), mesh.creases[1])),
                                   boundary=mesh.interpolate_boundary), "g1")
    np.testing.assert_allclose(surface.control_points()[0], rebuilt.control_points()[0], rtol=0, atol=1e-13)
    # S belongs to the cut mesh: its columns are copies of the prepared vertices.
    origin = surface.vertex_origin
    assert origin.size == surface.mesh.vertex_count > surface.prepared.vertex_count
    np.testing.assert_array_equal(surface.mesh.vertices, surface.prepared.vertices[origin])


def test_holes_make_no_patches_and_leave_a_boundary():
    mesh = g1cc.read_mesh(DATA / "opensubdiv" / "catmark_hole_test2.obj")
    assert mesh.holes.tolist() == [5, 6, 9, 10]
    for scheme in ("acc3", "g1"):
        surface = build("catmark_hole_test2.obj", scheme)
        prepared = surface.prepared
        holes = set(prepared.holes.tolist())
        assert len(holes) == 4 * 4 ** surface.preparation["steps"] == surface.preparation["features"]["hole_faces"]
        assert surface.patch_count == prepared.face_count - len(holes)
        assert not holes & set(surface.face_of_patch.tolist())
        # The patches around the hole have a boundary there: one hole of 2 × 2 faces, its rim
        # 8 cage edges long, each split 2^steps times.
        rim = 8 * 2 ** surface.preparation["steps"]
        open_sides = (surface.adjacency["neighbor"] == -1).sum()
        assert open_sides == prepared.info()["boundary_edges"] + rim
        assert surface.mesh.info()["boundary_loops"] == prepared.info()["boundary_loops"] + 1
        quality = g1cc.analysis.edge_quality(surface)
        assert quality["c0_gap_max"] <= 1e-14
        if scheme == "g1":
            assert quality["normal_angle_max_deg"] <= 1e-9


def test_preparing_again_changes_nothing():
    """Once the crease steps are spent, what is still semi-sharp is made infinitely sharp in
    the prepared mesh too, so building on a surface's mesh (as the CLI's comparisons do) takes
    no further step and gives the same patches."""
    mesh = g1cc.read_mesh(DATA / "opensubdiv" / "catmark_cube_creases1.obj")  # sharpness 5
    prepared, report = mesh.prepare(report=True)
    assert report["steps"] == 3 and prepared.info()["largest_semi_sharpness"] == 0
    assert prepared.prepare(report=True)[1]["steps"] == 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", g1cc.FeatureApproximationWarning)
        first = g1cc.build(mesh, "g1")
        again = g1cc.build(first.mesh, "g1")
    assert first.preparation["features"]["semi_sharp_made_sharp"] == 11 * 2 ** 3
    assert again.preparation["steps"] == 0 and again.patch_count == first.patch_count
    np.testing.assert_allclose(again.control_points()[0], first.control_points()[0], rtol=0, atol=1e-14)


def test_rebuild_compares_schemes_on_one_mesh_warning_once():
    with pytest.warns(g1cc.FeatureApproximationWarning, match="darts"):
        g1 = g1cc.build(g1cc.read_mesh(DATA / "opensubdiv" / "catmark_inf_crease0.obj"), "g1")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        acc3 = g1cc.surface.rebuild(g1, "acc3")
    assert acc3.patch_count == g1.patch_count and acc3.preparation["steps"] == 0
    np.testing.assert_array_equal(acc3.mesh.vertices, g1.mesh.vertices)


def test_a_two_face_corner_whose_fan_is_taken_keeps_acc3_patches_counted_and_warned():
    # Two faces side by side, their two shared boundary vertices made corners: both fans are the
    # same two faces, so the first corner gets the construction and the second is counted.
    vertices = [[0, 0, 0], [1, 0, 0.2], [2, 0, 0], [0, 1, 0], [1, 1, 0.3], [2, 1, 0]]
    mesh = g1cc.Mesh(vertices, [[0, 1, 4, 3], [1, 2, 5, 4]], corners={1: 10.0, 4: 10.0})
    with pytest.warns(g1cc.FeatureApproximationWarning, match="1 corners of two faces sharing a face with another fan"):
        surface = g1cc.build(mesh, "g1")
    assert surface.preparation["steps"] == 0 and surface.preparation["features"]["c0_corner_fans"] == 1
    assert g1cc.build(mesh, "acc3").preparation["features"]["c0_corner_fans"] == 0
