"""Mesh layer through Python: construction, arrays, statistics, errors, one-rings, stencils."""

import numpy as np
import pytest

import g1cc
from conftest import DATA, torus_arrays

CUBE_VERTICES = np.array([[x, y, z] for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)], dtype=float)
CUBE_FACES = np.array([[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]])


def test_mesh_from_arrays_and_lists_agree():
    from_array = g1cc.Mesh(CUBE_VERTICES, CUBE_FACES)
    from_lists = g1cc.Mesh(CUBE_VERTICES.tolist(), CUBE_FACES.tolist())
    np.testing.assert_array_equal(from_array.faces, from_lists.faces)
    np.testing.assert_array_equal(from_array.vertices, CUBE_VERTICES)
    assert from_array.faces.shape == (6, 4)
    info = from_array.info()
    assert (info["vertices"], info["edges"], info["faces"], info["genus"]) == (8, 12, 6, 0)
    assert info["interior_ev_by_valence"] == {"3": 8}


def test_mixed_face_sizes_come_back_as_lists():
    mesh = g1cc.Mesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0.5, 0]], [[0, 1, 2, 3], [1, 4, 2]])
    faces = mesh.faces
    assert [f.tolist() for f in faces] == [[0, 1, 2, 3], [1, 4, 2]]
    assert mesh.face_offsets.tolist() == [0, 4, 7]


@pytest.mark.parametrize(
    "vertices, faces, error, words",
    [
        (CUBE_VERTICES, [[0, 1, 9]], g1cc.InvalidFaceError, "out of range"),
        (CUBE_VERTICES, [[0, 1, 1]], g1cc.InvalidFaceError, "degenerate"),
        (CUBE_VERTICES, [[0, 1, -1]], g1cc.InvalidFaceError, "negative"),
        (CUBE_VERTICES, [[0, 1.5, 2]], g1cc.InvalidFaceError, "integer"),
        (np.where(np.arange(24).reshape(8, 3) == 5, np.nan, CUBE_VERTICES), CUBE_FACES, g1cc.NonFiniteVertexError, "vertex 1"),
        (CUBE_VERTICES, [[0, 1, 2], [1, 0, 3], [0, 1, 4]], g1cc.NonManifoldError, "non-manifold edge (0, 1)"),
        (CUBE_VERTICES, [[0, 1, 2], [0, 3, 4]], g1cc.NonManifoldError, "non-manifold vertex 0"),
        (CUBE_VERTICES, [[0, 1, 2], [0, 1, 3]], g1cc.OrientationError, "reorient"),
        (CUBE_VERTICES[:, :2], CUBE_FACES, g1cc.MeshError, "shape"),
    ],
)
def test_bad_meshes_raise_clear_errors(vertices, faces, error, words):
    # (The pinch vertex is an error only when asked: by default it is split, one vertex per fan.)
    with pytest.raises(error, match=None) as raised:
        g1cc.Mesh(vertices, faces, split_pinches=False)
    assert words in str(raised.value)
    assert isinstance(raised.value, ValueError)


def test_reorient_fixes_a_flipped_face():
    faces = CUBE_FACES.copy()
    faces[2] = faces[2][::-1]
    with pytest.raises(g1cc.OrientationError):
        g1cc.Mesh(CUBE_VERTICES, faces)
    mesh = g1cc.Mesh(CUBE_VERTICES, faces, reorient=True)
    assert mesh.info()["euler_characteristic"] == 2
    # Every interior edge is now used once in each direction.
    directed = {(a, b) for f in mesh.faces.tolist() for a, b in zip(f, f[1:] + f[:1])}
    assert all((b, a) in directed for a, b in directed)


def test_one_ring_is_ordered_counter_clockwise():
    m, n = 6, 5
    vertices, faces = torus_arrays(m, n)
    mesh = g1cc.Mesh(vertices, faces)
    ring = mesh.one_ring(2 * n + 3)
    edges = ring["edge_neighbors"].tolist()
    expected = [3 * n + 3, 2 * n + 4, 1 * n + 3, 2 * n + 2]
    start = edges.index(expected[0])
    assert edges[start:] + edges[:start] == expected
    assert not ring["is_boundary"]


def test_boundary_fan_lists_both_boundary_neighbours():
    mesh = g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj")
    info = mesh.info()
    corner = next(v for v in range(mesh.vertex_count) if mesh.one_ring(v)["is_boundary"] and len(mesh.one_ring(v)["faces"]) == 1)
    ring = mesh.one_ring(corner)
    assert len(ring["edge_neighbors"]) == 2 and len(ring["faces"]) == 1
    assert info["corners"] == 5


def test_ev_patch_stencil_has_2n_plus_8_vertices():
    mesh = g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj")
    ev = next(v for v in range(mesh.vertex_count)
              if not mesh.one_ring(v)["is_boundary"] and len(mesh.one_ring(v)["faces"]) == 5)
    ring = mesh.one_ring(ev)
    face = int(ring["faces"][0])
    corner = mesh.faces[face].tolist().index(ev)
    stencil = mesh.ev_patch_stencil(face, corner)
    assert len(stencil) == 2 * 5 + 8
    assert len(set(stencil.tolist())) == 18
    assert stencil[0] == ev
    with pytest.raises(IndexError):
        mesh.ev_patch_stencil(face, 4)


def test_crease_tags_become_features():
    path = DATA / "opensubdiv" / "catmark_cube_creases1.obj"
    mesh = g1cc.read_mesh(path)
    # Read independently from the text: `t crease 2/1/0 a b s` (0-based ids).
    lines = [line.split() for line in path.read_text().splitlines() if line.startswith("t crease")]
    expected = {(int(w[3]), int(w[4])): float(w[5]) for w in lines}
    pairs, sharpness = mesh.creases
    assert {(int(a), int(b)): s for (a, b), s in zip(pairs, sharpness)} == pytest.approx(expected)
    assert mesh.interpolate_boundary == "edge-only"  # `t interpolateboundary 1/0/0 2`
    assert mesh.tags == []  # everything in this file is applied
    assert mesh.info()["crease_edges"] == 12 and "creases=12" in repr(mesh)


def test_features_from_python_and_back_through_files(tmp_path):
    vertices, faces = torus_arrays(6, 5, seed=2)
    mesh = g1cc.Mesh(vertices, faces, creases={(0, 1): 2.5, (1, 2): float("inf")}, corners={7: 10},
                     holes=[3], boundary="edge-and-corner")
    pairs, sharpness = mesh.creases
    assert pairs.tolist() == [[0, 1], [1, 2]] and sharpness.tolist() == [2.5, 10.0]  # inf is stored as 10
    assert mesh.corners[0].tolist() == [7] and mesh.holes.tolist() == [3]
    assert mesh.interpolate_boundary == "edge-and-corner"
    mesh.write(tmp_path / "t.obj")
    back = g1cc.read_mesh(tmp_path / "t.obj")
    assert back.creases[0].tolist() == pairs.tolist() and back.creases[1].tolist() == sharpness.tolist()
    assert back.corners[1].tolist() == [10.0] and back.holes.tolist() == [3]
    assert back.interpolate_boundary == "edge-and-corner"
    # One step: each crease splits in two with sharpness less 1; the corner keeps its id.
    fine = mesh.subdivide(1)
    assert sorted(fine.creases[1].tolist()) == [1.5, 1.5, 10.0, 10.0]
    assert fine.corners[0].tolist() == [7] and len(fine.holes) == 4
    # OFF keeps the infinitely sharp ones, as `v1 v2` records after the faces.
    mesh.write(tmp_path / "t.off")
    off = g1cc.read_mesh(tmp_path / "t.off")
    assert off.creases[0].tolist() == [[1, 2]] and off.creases[1].tolist() == [10.0]
    assert len(mesh.without_features().creases[1]) == 0


@pytest.mark.parametrize("text, words", [
    ("t crease 2/1/0 0 2 1.0\n", "crease 0: vertices 0 and 2 are not the ends of an edge"),
    ("t crease 2/1/0 0 1 -1\n", "sharpness -1 is negative"),
    ("t crease 2/1/0 0 1 nan\n", "sharpness is NaN"),
    ("t crease 3/1/0 0 1 2 1.0\n", "needs vertex pairs"),
    ("t hole 1/0/0 9\n", "hole 0: face 9 is out of range"),
    ("t corner 1/1/0 99 1.0\n", "corner 0: vertex 99 is out of range"),
    ("t interpolateboundary 1/0/0 0\n", "interpolateboundary 0"),
])
def test_bad_tags_name_the_line(tmp_path, text, words):
    path = tmp_path / "bad.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n" + text)
    with pytest.raises(g1cc.MeshError) as raised:
        g1cc.read_mesh(path)
    assert words in str(raised.value) and f"{path}:6:" in str(raised.value)


def test_bad_features_from_python_are_clear():
    vertices, faces = torus_arrays(4, 4, seed=1)
    with pytest.raises(g1cc.MeshError, match="crease 0: vertices 0 and 5 are not the ends of an edge"):
        g1cc.Mesh(vertices, faces, creases=[[0, 5]])
    with pytest.raises(ValueError, match="2 creases but 1 sharpness values"):
        g1cc.Mesh(vertices, faces, creases=[[0, 1], [1, 2]], crease_sharpness=[1.0])
    with pytest.raises(ValueError, match="creases must have shape"):
        g1cc.Mesh(vertices, faces, creases=[0, 1, 2])


@pytest.mark.parametrize("suffix", [".obj", ".off", ".ply"])
def test_write_and_read_back(tmp_path, suffix):
    vertices, faces = torus_arrays(5, 4, seed=3)
    mesh = g1cc.Mesh(vertices, faces)
    path = tmp_path / f"torus{suffix}"
    mesh.write(path)
    back = g1cc.read_mesh(path)
    np.testing.assert_array_equal(back.vertices, vertices)
    np.testing.assert_array_equal(back.faces, faces)


def test_read_errors_name_file_and_line(tmp_path):
    path = tmp_path / "bad.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
    with pytest.raises(g1cc.MeshReadError, match=r"bad\.obj:4: face index 4 is out of range"):
        g1cc.read_mesh(path)
    with pytest.raises(g1cc.MeshReadError, match="cannot read"):
        g1cc.read_mesh(tmp_path / "missing.obj")
    (tmp_path / "empty.ply").write_bytes(b"")
    with pytest.raises(g1cc.MeshReadError, match="empty.ply"):
        g1cc.read_mesh(tmp_path / "empty.ply")
    with pytest.raises(g1cc.MeshReadError, match="unknown mesh format"):
        g1cc.read_mesh(tmp_path / "mesh.stl")


def test_repo_meshes_match_independent_statistics(expected_stats):
    for name, entry in expected_stats.items():
        path = DATA / name if (DATA / name).exists() else g1cc.default_mesh_path()
        info = g1cc.read_mesh(path).info()
        for key, value in entry["stats"].items():
            if key == "tags":  # the applied ones become features
                value = {tag: n for tag, n in value.items() if tag not in ("crease", "corner", "hole", "interpolateboundary")}
            assert info[key] == value, f"{name}: {key}"
