"""The analysis layer through Python: edge measures on G1 and ACC3 surfaces, distance to the
limit, and the convergence study (levels 0..L stated in each test)."""

import numpy as np
import pytest

import g1cc
from g1cc import analysis
from conftest import DATA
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
    worst = acc3["edges"]["normal_angle_max_deg"][acc3["worst_edges"][0]]
    assert worst == pytest.approx(acc3["normal_angle_max_deg"])
    assert acc3["extraordinary_vertices"][0]["normal_angle_max_deg"] == pytest.approx(worst)


def test_edge_arrays_have_one_row_per_shared_edge():
    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), "g1")
    quality = analysis.edge_quality(surface)
    info = surface.mesh.info()
    shared = info["edges"] - info["boundary_edges"]
    assert all(len(v) == shared for v in quality["edges"].values())
    at_ev = ~np.isnan(quality["edges"]["g1_residual"])
    assert at_ev.sum() == 5  # the five edges of the valence-5 EV


def test_limit_distance_on_g1_surfaces():
    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "polycube.obj"), "g1")
    distance = analysis.limit_distance(surface, samples_per_face=16)
    assert distance["projection_failures"] == 0 and distance["refinement_levels"] == 2
    assert distance["samples"] >= 16 * surface.patch_count * 0.9
    assert 0 < distance["geometry_rms"] <= distance["geometry_max"] < 1e-2 * np.ptp(surface.mesh.vertices)
    assert distance["normal_max"] < 0.1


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
