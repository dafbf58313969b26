"""Rhino export read back by `rhino3dm` (openNURBS): one NURBS surface per patch, evaluating
to ours (on a lopsided surface, so a u/v swap would show)."""

import numpy as np
import pytest

import g1cc
from conftest import DATA, require_module

rhino3dm = require_module("rhino3dm")


def test_3dm_surfaces_evaluate_to_our_patches(tmp_path):
    mesh = g1cc.read_mesh(DATA / "gismo" / "ev_valence6_carpet.obj")
    surface = g1cc.build(g1cc.Mesh(mesh.vertices * np.array([1.0, 3.1, 0.4]), mesh.faces), "g1")
    path = tmp_path / "surface.3dm"
    surface.save(path)
    model = rhino3dm.File3dm.Read(str(path))
    assert len(model.Objects) == surface.patch_count
    rng = np.random.default_rng(9)
    for k, item in enumerate(model.Objects):
        geometry = item.Geometry
        assert geometry.OrderU == geometry.OrderV == surface.degrees[k] + 1
        for u, v in rng.random((3, 2)):
            p = geometry.PointAt(u, v)
            ours = surface.evaluate([k], [u], [v])["P"][0]
            np.testing.assert_allclose([p.X, p.Y, p.Z], ours, atol=1e-12 * max(1, np.abs(ours).max()))
    assert not list(tmp_path.glob("*.3dm.tmp*")) and len(list(tmp_path.iterdir())) == 1
