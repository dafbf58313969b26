"""Independent check of g1cc's Catmull–Clark limit against OpenSubdiv (Far::PrimvarRefiner in
double precision, boundary rule EDGE_ONLY), where the machine has libosd-dev (CI installs it).

Both refine each mesh once; OpenSubdiv's limit of its refined vertices (matched to ours by their
refined positions, which agree to round-off) must equal ours: positions to 1e-12 (relative to
the mesh size) and unit normals to 1e-12, or to 64 ulps of the coordinates relative to the
shorter limit tangent where that is larger (small faces), divided by the sine of the angle between
the two tangents (a normal from nearly parallel tangents carries their round-off magnified). Two things
are left out, on purpose and documented in docs/conventions.md: meshes with interior vertices of
valence 2 (OpenSubdiv gives those vertices its corner mask, the vertex itself, and treats their
neighbourhoods specially; g1cc uses eq. (1), whose value is the same at every refinement level),
and the normals at boundary EVs with 3+ faces (OpenSubdiv uses Biermann et al.'s mask, which is
not a limit tangent of the standard rules; g1cc uses the exact eigenvector). The test checks
that both differences are real, so that it would notice if either side changed.
"""

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

import g1cc
from conftest import DATA, SHARED_MESHES, shared_manifest

HEADER = Path("/usr/include/opensubdiv/far/primvarRefiner.h")
SOURCE = Path(__file__).parent / "opensubdiv" / "osd_limit.cpp"
pytestmark = pytest.mark.skipif(not HEADER.exists() or shutil.which("g++") is None,
                                reason="OpenSubdiv (libosd-dev) or g++ not installed")


@pytest.fixture(scope="module")
def osd_limit(tmp_path_factory):
    binary = tmp_path_factory.mktemp("osd") / "osd_limit"
    subprocess.run(["g++", "-O2", "-std=c++14", "-o", str(binary), str(SOURCE), "-losdCPU"], check=True)
    return binary


def compare(binary, path):
    """(position error, normal error, valence-2 position differences, boundary-EV normal differences)."""
    run = subprocess.run([str(binary), str(path), "1"], capture_output=True, text=True, check=True)
    osd = np.loadtxt(run.stdout.splitlines()).reshape(-1, 9)
    mesh = g1cc.read_mesh(path).subdivide(1)
    classes = mesh.vertex_classes()
    used = classes["used"]
    gap, match = cKDTree(osd[:, :3]).query(mesh.vertices[used])
    scale = max(1.0, np.abs(mesh.vertices).max())
    assert gap.max() <= 1e-12 * scale, "refined vertices differ"
    position = np.linalg.norm(mesh.limit_points()[used] - osd[match, 3:6], axis=1)
    normal = np.linalg.norm(mesh.limit_normals()[used] - osd[match, 6:9], axis=1)
    faces, boundary = classes["faces"][used], classes["boundary"][used]
    valence_two = ~boundary & (faces == 2)
    boundary_ev = boundary & (faces >= 3)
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


SHARED = [e for e in shared_manifest() if "nonmanifold" not in e["folder"]]


@pytest.mark.skipif(not SHARED, reason=f"no shared meshes at {SHARED_MESHES}")
def test_limit_agrees_with_opensubdiv_on_every_shared_mesh(osd_limit):
    failures, valence_two_differences, compared = [], 0, 0
    for entry in SHARED:
        position, normal_ratio, valence_two, _ = compare(osd_limit, SHARED_MESHES / entry["file"])
        if valence_two.size:
            valence_two_differences += int((valence_two > 1e-6).sum())
            continue
        compared += 1
        if position > 1e-12 or normal_ratio > 1.0:
            failures.append((entry["file"], position, normal_ratio))
    assert not failures
    assert compared > 120
    assert valence_two_differences > 0  # the val2 meshes: corner mask vs eq. (1)
