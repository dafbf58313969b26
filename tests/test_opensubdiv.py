"""Independent check of g1cc's Catmull–Clark refinement and limit against OpenSubdiv
(Far::PrimvarRefiner in double precision, the file's boundary rule, EDGE_ONLY when it says none;
uniform creasing), where the machine has libosd-dev (CI installs it; without it the module skips, or fails under CI).

Both refine each mesh once; OpenSubdiv's limit of its refined vertices (matched to ours by their
refined positions, which agree to round-off) must equal ours: positions to 1e-12 (relative to
the mesh size) and unit normals to 1e-12, or to 64 ulps of the coordinates relative to the
shorter limit tangent where that is larger (small faces), divided by the sine of the angle between
the two tangents (a normal from nearly parallel tangents carries their round-off magnified). Two things
are left out, on purpose and documented in docs/conventions.md: meshes with interior vertices of
valence 2 (OpenSubdiv gives those vertices its corner mask, the vertex itself, and treats their
neighbourhoods specially; g1cc uses eq. (1), whose value is the same at every refinement level),
the normals at boundary EVs with 3+ faces (OpenSubdiv uses Biermann et al.'s mask, which is
not a limit tangent of the standard rules; g1cc uses the exact eigenvector), and darts (a vertex
with one sharp edge: OpenSubdiv gives it the smooth masks, which ignore the sharp edge; g1cc the
eigenvectors of the dart's own subdivision matrix). The test checks that these differences are
real, so that it would notice if either side changed.

Both sides read the same tags (`crease`, `corner`, `hole`, `interpolateboundary`; the helper's
reader in `opensubdiv/read_obj.h` reads them as OpenSubdiv's own regression reader does), so
the creased refinement and limit are compared too.
"""

import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

import g1cc
from conftest import DATA, SHARED_MESHES, require, require_programs, shared_manifest

HEADER = Path("/usr/include/opensubdiv/far/primvarRefiner.h")
SOURCE = Path(__file__).parent / "opensubdiv" / "osd_limit.cpp"
require(HEADER.exists(), "OpenSubdiv (Debian's libosd-dev) is not installed; scripts/install-system-packages.sh installs it")
require_programs("g++")


@pytest.fixture(scope="module")
def osd_limit(tmp_path_factory):
    binary = tmp_path_factory.mktemp("osd") / "osd_limit"
    subprocess.run(["g++", "-O2", "-std=c++14", "-o", str(binary), str(SOURCE), "-losdCPU"], check=True)
    return binary


def compare(binary, path, levels=1):
    """(position error, normal error, valence-2 position differences, boundary-EV normal differences)
    after `levels` steps, both sides applying the file's crease, corner, hole and boundary tags.
    Normals are compared where the limit has one normal: not at crease or corner vertices inside
    the surface, whose normal depends on which of their sectors is meant (each side takes the
    first sector from its own first edge)."""
    run = subprocess.run([str(binary), str(path), str(levels)], capture_output=True, text=True, check=True)
    osd = np.loadtxt(run.stdout.splitlines()).reshape(-1, 9)
    mesh = g1cc.read_mesh(path).subdivide(levels)
    classes = mesh.vertex_classes()
    used = classes["used"]
    gap, match = cKDTree(osd[:, :3]).query(mesh.vertices[used])
    scale = max(1.0, np.abs(mesh.vertices).max())
    assert gap.max() <= 1e-12 * scale, "refined vertices differ"
    position = np.linalg.norm(mesh.limit_points()[used] - osd[match, 3:6], axis=1)
    normal = np.linalg.norm(mesh.limit_normals()[used] - osd[match, 6:9], axis=1)
    faces, boundary = classes["faces"][used], classes["boundary"][used]
    rules = mesh.vertex_rules()[used]
    # Left out of the position comparison, each a documented difference: OpenSubdiv gives both
    # the smooth masks, g1cc the limit of the rules (see the module docstring).
    valence_two = (~boundary & (faces == 2)) | (rules == "dart")
    sectors = (np.isin(rules, ["crease", "corner"]) & ~boundary) | ((rules == "corner") & boundary & (faces > 1))
    boundary_ev = (boundary & (faces >= 3)) | sectors
    tangent_u, tangent_v = (t[used] for t in mesh.limit_tangents())
    sine = np.linalg.norm(np.cross(tangent_u, tangent_v), axis=1) / (
        np.linalg.norm(tangent_u, axis=1) * np.linalg.norm(tangent_v, axis=1))
    ordinary = ~valence_two & ~boundary_ev
    shortest = np.minimum(np.linalg.norm(tangent_u, axis=1), np.linalg.norm(tangent_v, axis=1))[ordinary]
    round_off = 64 * np.finfo(float).eps * scale / np.maximum(shortest, 1e-300)
    tolerance = np.maximum(1e-12, round_off) / np.maximum(sine[ordinary], 1e-6)
    return (position[~valence_two].max(initial=0) / scale,
            (normal[ordinary] / tolerance).max(initial=0),
            position[valence_two], normal[boundary_ev])


REPO_MESHES = ["gismo/polycube.obj", "gismo/bitorus.obj", "gismo/ev_valence5_carpet.obj",
               "opensubdiv/catmark_xord_interior.obj", "opensubdiv/catmark_xord_boundary.obj",
               "opensubdiv/catmark_car.obj", "keenan/spot_quadrangulated.obj"]


@pytest.mark.parametrize("name", REPO_MESHES + ["spot cage"])
def test_limit_agrees_with_opensubdiv(osd_limit, name):
    path = g1cc.default_mesh_path() if name == "spot cage" else DATA / name
    position, normal_ratio, _, boundary_ev_normals = compare(osd_limit, path)
    assert position <= 1e-12 and normal_ratio <= 1.0
    if name == "opensubdiv/catmark_xord_boundary.obj":
        assert boundary_ev_normals.max() > 1e-3  # Biermann's mask vs the exact eigenvector


SHARED = [e for e in shared_manifest() if "nonmanifold" not in e["folder"] and e["name"] != "catmark_edgenone.obj"]
TAGGED = ["opensubdiv/catmark_car.obj", "opensubdiv/catmark_cube_creases1.obj", "opensubdiv/catmark_cube_creases2.obj",
          "opensubdiv/catmark_tent_creases0.obj", "opensubdiv/catmark_tent_creases1.obj",
          "opensubdiv/catmark_pyramid_creases0.obj", "opensubdiv/catmark_inf_crease0.obj",
          "opensubdiv/catmark_hole_test2.obj", "opensubdiv/catmark_dart_edgeonly.obj"]


@pytest.mark.parametrize("levels", [1, 2, 3])
@pytest.mark.parametrize("name", TAGGED)
def test_creased_refinement_and_limit_agree_with_opensubdiv(osd_limit, name, levels):
    """OpenSubdiv's crease, corner, dart and semi-sharp rules (uniform creasing, fractional
    sharpness), level after level: the refined vertices and their limit positions agree to 1e-12."""
    mesh = g1cc.read_mesh(DATA / name)
    assert len(mesh.creases[1]) + len(mesh.corners[1]) > 0  # the tags are applied, on both sides
    position, normal_ratio, _, _ = compare(osd_limit, DATA / name, levels)
    assert position <= 1e-12 and normal_ratio <= 1.0


def test_darts_differ_from_opensubdiv_as_documented(osd_limit):
    """At a dart g1cc's limit is the eigenvector of the dart's subdivision matrix (it nests:
    test_subdivision), OpenSubdiv's the smooth mask; they differ by about 1 % of the mesh."""
    _, _, left_out, _ = compare(osd_limit, DATA / "opensubdiv/catmark_inf_crease0.obj", 1)
    assert left_out.max() > 1e-3


def test_ignoring_the_tags_is_noticed(osd_limit):
    """The comparison would fail if g1cc dropped the tags OpenSubdiv applies."""
    path = DATA / "opensubdiv/catmark_tent_creases0.obj"
    run = subprocess.run([str(osd_limit), str(path), "2"], capture_output=True, text=True, check=True)
    osd = np.loadtxt(run.stdout.splitlines()).reshape(-1, 9)
    smooth = g1cc.read_mesh(path).without_features().subdivide(2)
    gap, _ = cKDTree(osd[:, :3]).query(smooth.vertices)
    assert gap.max() > 1e-3


@pytest.mark.skipif(not SHARED, reason=f"no shared meshes at {SHARED_MESHES}")
def test_limit_agrees_with_opensubdiv_on_every_shared_mesh(osd_limit):
    failures, valence_two_differences, compared = [], 0, 0
    for entry in SHARED:
        levels = 2 if "t crease" in (SHARED_MESHES / entry["file"]).read_text(errors="replace") else 1
        position, normal_ratio, valence_two, _ = compare(osd_limit, SHARED_MESHES / entry["file"], levels)
        if valence_two.size:
            valence_two_differences += int((valence_two > 1e-6).sum())
            continue
        compared += 1
        if position > 1e-12 or normal_ratio > 1.0:
            failures.append((entry["file"], position, normal_ratio))
    assert not failures
    assert compared > 120
    assert valence_two_differences > 0  # the val2 meshes: corner mask vs eq. (1)
