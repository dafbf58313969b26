"""Sweep of `shared/meshes/` (skipped when absent): `info` matches the independently computed
manifest statistics, the non-manifold meshes give the expected errors, `prepare` reaches the
precondition in the predicted number of steps, and Catmull–Clark keeps the Euler characteristic."""

import numpy as np
import pytest

import g1cc
from conftest import SHARED_MESHES, edge_continuity, extraordinary_flags, shared_manifest

ENTRIES = shared_manifest()
COMPARED_KEYS = [
    "vertices", "unused_vertices", "faces", "edges", "face_sizes", "all_quads", "interior_ev_by_valence",
    "interior_evs", "boundary_ev_by_valence", "boundary_evs", "corners", "boundary", "boundary_edges",
    "boundary_loops", "ev_ev_edges", "faces_with_2plus_evs", "evs_isolated", "components",
    "euler_characteristic", "max_valence",
]
# Tags g1cc applies (they become creases, corners, holes and the boundary rule); `info()["tags"]`
# counts the others.
APPLIED_TAGS = {"crease", "corner", "hole", "interpolateboundary"}
EXPECTED_ERRORS = {
    "catmark_fan.obj": (g1cc.NonManifoldError, "non-manifold edge"),
    "catmark_gregory_test4.obj": (g1cc.NonManifoldError, "non-manifold vertex"),
    "catmark_nonman_edge100.obj": (g1cc.NonManifoldError, "non-manifold edge"),
    "catmark_nonman_edges.obj": (g1cc.InvalidFaceError, "degenerate"),
    "catmark_nonman_quadpole8.obj": (g1cc.InvalidFaceError, "degenerate"),
    "catmark_nonman_quadpole64.obj": (g1cc.InvalidFaceError, "degenerate"),
    "catmark_nonman_quadpole360.obj": (g1cc.InvalidFaceError, "degenerate"),
    "catmark_nonman_verts.obj": (g1cc.NonManifoldError, "non-manifold vertex"),
    "catmark_val2_nonman.obj": (g1cc.NonManifoldError, "non-manifold edge"),
    # OpenSubdiv's VTX_BOUNDARY_NONE (boundary faces left out of the surface) is refused.
    "catmark_edgenone.obj": (g1cc.MeshReadError, "interpolateboundary 0"),
}
# Pinch vertices (fans of faces meeting at one vertex) are split into one vertex per fan unless
# `split_pinches=False`, which gives the error above: the number of vertices split.
PINCHED = {"catmark_gregory_test4.obj": 1, "catmark_nonman_verts.obj": 4}
pytestmark = pytest.mark.skipif(not ENTRIES, reason=f"no shared meshes at {SHARED_MESHES}")


def _ids(entries):
    return [entry["file"] for entry in entries]


VALID = [e for e in ENTRIES if e["name"] not in EXPECTED_ERRORS]
INVALID = [e for e in ENTRIES if e["name"] in EXPECTED_ERRORS]


@pytest.mark.parametrize("entry", VALID, ids=_ids(VALID))
def test_info_matches_the_manifest(entry):
    info = g1cc.read_mesh(SHARED_MESHES / entry["file"]).info()
    expected = entry["stats"]
    mismatches = {key: (info[key], expected[key]) for key in COMPARED_KEYS if info[key] != expected[key]}
    assert not mismatches
    text = (SHARED_MESHES / entry["file"]).read_text(errors="replace")
    normal_method = text.count("t creasemethod 0/0/1 normal")  # the rule g1cc applies
    unapplied = {name: count - (normal_method if name == "creasemethod" else 0)
                 for name, count in expected["tags"].items() if name not in APPLIED_TAGS}
    assert info["tags"] == {name: count for name, count in unapplied.items() if count}
    # Every crease line of the corpus lists one pair, each a distinct edge, most with sharpness > 0.
    # (a pair listed twice is one edge, with its last sharpness).
    crease_lines = [line.split() for line in text.splitlines() if line.startswith("t crease ")]
    sharpness = {frozenset(words[3:5]): float(words[5]) for words in crease_lines}
    assert info["crease_edges"] == sum(s > 0 for s in sharpness.values())
    assert info["infinitely_sharp_edges"] == sum(s >= 10 for s in sharpness.values())
    assert info["holes"] == sum(len(line.split()) - 3 for line in text.splitlines() if line.startswith("t hole "))
    if not expected["boundary"] and expected["components"] == 1:
        assert info["genus"] == (2 - expected["euler_characteristic"]) // 2


@pytest.mark.parametrize("entry", INVALID, ids=_ids(INVALID))
def test_nonmanifold_meshes_give_clear_errors(entry):
    error, words = EXPECTED_ERRORS[entry["name"]]
    with pytest.raises(error) as raised:
        g1cc.read_mesh(SHARED_MESHES / entry["file"], split_pinches=entry["name"] not in PINCHED)
    message = str(raised.value)
    assert words in message and entry["name"] in message
    assert f"{entry['name']}:" in message  # names the line


@pytest.mark.parametrize("name", sorted(PINCHED))
def test_pinch_vertices_are_split_into_one_vertex_per_fan_and_each_sheet_is_g1(name):
    entry = next(e for e in ENTRIES if e["name"] == name)
    mesh = g1cc.read_mesh(SHARED_MESHES / entry["file"])
    info = mesh.info()
    copies = mesh.pinch_copies
    assert info["pinch_vertices_split"] == PINCHED[name] == len(set(copies.tolist()))
    assert mesh.vertex_count == entry["stats"]["vertices"] + copies.size == info["vertices"]
    np.testing.assert_array_equal(mesh.vertices[entry["stats"]["vertices"]:], mesh.vertices[copies])
    # Nothing else moves: mapped back through the copies, the faces are the file's.
    original = np.concatenate([np.arange(entry["stats"]["vertices"]), copies])
    text = (SHARED_MESHES / entry["file"]).read_text()
    file_faces = [[int(token.split("/")[0]) - 1 for token in line.split()[1:]] for line in text.splitlines()
                  if line.startswith("f ")]
    assert [original[face].tolist() for face in mesh.faces] == file_faces
    assert info["edges"] == entry["stats"]["edges"] and info["faces"] == entry["stats"]["faces"]
    assert info["nonmanifold_vertices"] == 0
    for scheme, bound in (("acc3", None), ("g1", 1e-10)):
        surface = g1cc.build(mesh, scheme)
        quality = edge_continuity(surface, samples=7)
        assert quality["gap"] < 1e-12 * np.ptp(mesh.vertices, axis=0).max()
        if bound is not None:
            assert quality["angle"] < bound, (scheme, quality)


def test_every_nonmanifold_mesh_is_covered():
    names = {e["name"] for e in ENTRIES if e["folder"].endswith("nonmanifold")}
    assert names - set(EXPECTED_ERRORS) == {"catmark_nonman_bareverts.obj"}


SMALL = [e for e in VALID if e["stats"]["faces"] <= 4000]


@pytest.mark.parametrize("entry", SMALL, ids=_ids(SMALL))
def test_prepare_reaches_the_precondition_as_predicted(entry):
    mesh = g1cc.read_mesh(SHARED_MESHES / entry["file"])
    info = mesh.info()
    prepared, report = mesh.prepare(report=True)
    # 2 for the precondition, 3 for semi-sharp creases. The prediction does not cut the mesh
    # along its infinitely sharp creases, which can put a boundary next to an extraordinary
    # vertex and so take one step more.
    # Nor does it leave out hole faces, which can take away the faces that needed the steps.
    extra = 1 if info["infinitely_sharp_edges"] else 0
    fewer = info["prepare_steps"] if info["holes"] else 0
    assert info["prepare_steps"] - fewer <= report["steps"] <= info["prepare_steps"] + extra
    prepared_info = prepared.info()
    # With holes, the precondition holds where the patches are: on the mesh without them.
    patch_mesh = g1cc.build(mesh, "g1").mesh if info["holes"] else prepared
    patch_info = patch_mesh.info() if info["holes"] else prepared_info
    assert patch_info["precondition_ok"] and patch_info["evs_isolated"]
    # The precondition counted here from the faces (not by the library's check): all quads,
    # and no face with two extraordinary vertices.
    faces = patch_mesh.faces
    assert isinstance(faces, np.ndarray) and faces.shape[1] == 4
    assert extraordinary_flags(patch_mesh)[faces].sum(axis=1).max(initial=0) <= 1
    assert prepared_info["euler_characteristic"] == info["euler_characteristic"]
    if not info["holes"]:  # V − E + F is kept by refinement, counted here
        edges = {tuple(sorted(e)) for f in faces for e in zip(f, np.roll(f, -1))}
        assert prepared.vertex_count - len(edges) + len(faces) == info["euler_characteristic"] + info["unused_vertices"]


@pytest.mark.parametrize("entry", VALID + INVALID, ids=_ids(VALID + INVALID))
def test_every_mesh_builds_with_both_schemes_or_gives_a_clear_error(entry):
    """Surface or `MeshError`, never a panic (an `InternalError`) or anything else; a G1 surface
    is G1 across every edge not at a valence-2 fallback or a corner of a crease (tolerance
    1e-8 rad: the residual of the paper's construction is round-off, ~1e-12)."""
    import warnings

    try:
        mesh = g1cc.read_mesh(SHARED_MESHES / entry["file"])
    except g1cc.MeshError:
        assert entry["name"] in EXPECTED_ERRORS
        return
    for scheme in ("acc3", "g1"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", (g1cc.IgnoredTagsWarning, g1cc.FeatureApproximationWarning))
            surface = g1cc.build(mesh, scheme)
        assert surface.patch_count == surface.mesh.face_count
        corners = surface.control_points()[0]
        assert np.isfinite(corners).all()
    if entry["name"] == "catmark_val2_back2back.obj":
        return  # two sheets folded onto each other: the normals of the coincident sheets flip
    quality = g1cc.analysis.edge_quality(surface, quadrature=4)
    edges = quality["edges"]
    fallback = surface.valence_two_fallback["patches"]
    excused = np.isin(edges["patch"], fallback) | np.isin(edges["neighbor"], fallback)
    excused |= np.isin(edges["vertices"], surface.mesh.corners[0]).any(axis=1)
    assert edges["normal_angle_max_deg"][~excused].max(initial=0) * np.pi / 180 <= 1e-8
