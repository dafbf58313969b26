"""VTK export read back by VTK itself (the `vtk` package, installed for the tests only): exact
Bézier quadrilateral cells evaluate to our patches, and the tessellated variant carries its
point data, which `meshio` reads too (it has no Bézier cell type)."""

import numpy as np
import pytest

import g1cc
from conftest import DATA, require_module

vtk = require_module("vtk")


def read(path):
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


@pytest.fixture(scope="module")
def surface():
    mesh = g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj")
    return g1cc.build(g1cc.Mesh(mesh.vertices * np.array([1.0, 2.2, 0.5]), mesh.faces), "g1")


def test_bezier_cells_evaluate_to_our_patches(tmp_path, surface):
    path = tmp_path / "surface.vtu"
    surface.save(path)
    grid = read(path)
    assert grid.GetNumberOfCells() == surface.patch_count
    rng = np.random.default_rng(2)
    for k in range(surface.patch_count):
        cell = grid.GetCell(k)
        assert cell.GetCellType() == vtk.VTK_BEZIER_QUADRILATERAL
        for u, v in rng.random((3, 2)):
            x, weights = [0.0, 0.0, 0.0], [0.0] * cell.GetNumberOfPoints()
            cell.EvaluateLocation(vtk.reference(0), [u, v, 0.0], x, weights)
            ours = surface.evaluate([k], [u], [v])["P"][0]
            np.testing.assert_allclose(x, ours, atol=1e-12 * max(1, np.abs(ours).max()))


def test_tessellated_vtu_carries_point_data(tmp_path, surface):
    path = tmp_path / "tessellated.vtu"
    surface.save(path, samples=4, tessellated=True)
    grid = read(path)
    t = surface.tessellate(4)
    assert grid.GetNumberOfCells() == len(t.triangles)
    data = grid.GetPointData()
    normals = np.array([data.GetArray("Normals").GetTuple3(k) for k in range(grid.GetNumberOfPoints())])
    np.testing.assert_allclose(normals, t.normals, atol=1e-15)
    gauss = np.array([data.GetArray("gauss").GetValue(k) for k in range(grid.GetNumberOfPoints())])
    np.testing.assert_allclose(gauss, t.gauss, rtol=1e-15)
    meshio = require_module("meshio")
    mesh = meshio.read(path)
    assert sum(len(block.data) for block in mesh.cells) == len(t.triangles)
    np.testing.assert_allclose(np.ravel(mesh.point_data["mean"]), t.mean, rtol=1e-15)
