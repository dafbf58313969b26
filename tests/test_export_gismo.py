"""G+Smo XML export read back by G+Smo itself (`pygismo`, installed for the tests only): the
patches evaluate to ours, the interfaces in the file are the ones G+Smo finds by matching the
patches' geometry, the boundary sides are the mesh's boundary, and the smoothing matrix maps the
mesh vertices to the control points in G+Smo's coefficient order."""

import numpy as np
import pytest

import g1cc
from conftest import DATA, require_module

gs = require_module("pygismo")
GISMO_SIDE = {0: 3, 1: 2, 2: 4, 3: 1}  # ours (v=0, u=1, v=1, u=0) -> G+Smo (south, east, north, west)


def read_multipatch(path, multipatch_id):
    data = gs.io.gsFileData(str(path))
    multipatch = gs.core.gsMultiPatch()
    data.getId(multipatch_id, multipatch)
    return data, multipatch


def side_pairs(interfaces):
    return {frozenset([(i.first().patchIndex(), i.first().index()), (i.second().patchIndex(), i.second().index())])
            for i in interfaces}


@pytest.mark.parametrize("name", ["gismo/ev_valence5_carpet.obj", "gismo/polycube.obj"])
def test_gismo_reads_our_multipatch(tmp_path, name):
    mesh = g1cc.read_mesh(DATA / name)
    mesh = g1cc.Mesh(mesh.vertices * np.array([1.0, 2.3, 0.6]), mesh.faces)
    surface = g1cc.build(mesh, "g1")
    path = tmp_path / "surface.xml"
    surface.save(path, smoothing_matrix=True)
    _, multipatch = read_multipatch(path, surface.patch_count)
    assert multipatch.nPatches() == surface.patch_count
    rng = np.random.default_rng(3)
    for k in range(surface.patch_count):
        uv = rng.random((2, 4))
        theirs = multipatch.patch(k).eval(uv)  # (3, n)
        ours = surface.evaluate(np.full(4, k), uv[0], uv[1])["P"]
        np.testing.assert_allclose(theirs.T, ours, atol=1e-12 * max(1, np.abs(ours).max()))
    adjacency = surface.adjacency
    ours = {frozenset([(p, GISMO_SIDE[s]), (int(adjacency["neighbor"][p, s]), GISMO_SIDE[int(adjacency["neighbor_side"][p, s])])])
            for p, s in zip(*np.nonzero(adjacency["neighbor"] >= 0))}
    assert side_pairs(multipatch.interfaces()) == ours
    assert len(multipatch.boundaries()) == surface.mesh.info()["boundary_edges"]
    multipatch.computeTopology(1e-9, False, False)
    assert side_pairs(multipatch.interfaces()) == ours  # G+Smo finds the same interfaces
    # The SparseMatrix triplets (row, column, value), rows in G+Smo's coefficient order.
    text = path.read_text()
    triplets = np.array([line.split() for line in text[text.index("<SparseMatrix"):].splitlines()[1:-2]], dtype=float)
    S = np.zeros((int(triplets[:, 0].max()) + 1, surface.mesh.vertex_count))
    np.add.at(S, (triplets[:, 0].astype(int), triplets[:, 1].astype(int)), triplets[:, 2])
    coefs = np.vstack([multipatch.patch(k).coefs() for k in range(surface.patch_count)])
    np.testing.assert_allclose(S @ surface.mesh.vertices, coefs, atol=1e-12 * np.abs(coefs).max())
