"""Tessellated exports read back by independent readers (`trimesh`, installed for the tests
only): OBJ with normals, PLY with normals and the curvature and patch attributes, binary STL."""

import numpy as np
import pytest

import g1cc
from conftest import DATA, require_module

trimesh = require_module("trimesh")


@pytest.fixture(scope="module")
def surface():
    return g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), "g1")


def test_obj_and_ply_keep_positions_normals_and_attributes(tmp_path, surface):
    tessellation = surface.tessellate(5)
    for suffix in (".obj", ".ply"):
        path = tmp_path / f"surface{suffix}"
        surface.save(path, samples=5)
        mesh = trimesh.load(path, process=False)
        assert len(mesh.faces) == len(tessellation.triangles)
        np.testing.assert_allclose(mesh.vertices, tessellation.positions, atol=1e-12)
        np.testing.assert_allclose(mesh.vertex_normals, tessellation.normals, atol=1e-9)
    ply = trimesh.load(tmp_path / "surface.ply", process=False)
    attributes = ply.metadata["_ply_raw"]["vertex"]["data"]
    np.testing.assert_allclose(attributes["gauss"], tessellation.gauss, atol=0)
    np.testing.assert_array_equal(attributes["patch"], tessellation.patch_ids)


def test_binary_stl(tmp_path, surface):
    path = tmp_path / "surface.stl"
    surface.save(path, samples=4)
    mesh = trimesh.load(path, process=False)
    tessellation = surface.tessellate(4)
    assert len(mesh.faces) == len(tessellation.triangles)
    corners = tessellation.positions[tessellation.triangles].reshape(-1, 3)
    np.testing.assert_allclose(mesh.vertices[mesh.faces].reshape(-1, 3), corners, atol=1e-6 * np.abs(corners).max())
    # Face normals point the same way as the exact normals.
    exact = tessellation.normals[tessellation.triangles].mean(axis=1)
    assert np.all(np.sum(mesh.face_normals * exact, axis=1) > 0)


def test_meshio_reads_obj_ply_and_stl(tmp_path, surface):
    meshio = require_module("meshio")
    tessellation = surface.tessellate(3)
    for suffix in (".obj", ".ply", ".stl"):
        path = tmp_path / f"surface{suffix}"
        surface.save(path, samples=3)
        mesh = meshio.read(path)
        assert sum(len(block.data) for block in mesh.cells) == len(tessellation.triangles), suffix
        if suffix != ".stl":  # STL stores each triangle's corners on their own
            np.testing.assert_allclose(mesh.points, tessellation.positions, atol=1e-12)
