"""Renders (PyVista/VTK offscreen through Mesa's EGL; skipped where pyvista is missing): each
mode gives an image of the requested size whose pixels show what the mode means."""

import numpy as np
import pytest

import g1cc
from conftest import DATA, require_module

require_module("pyvista")
from g1cc.render import MODES, render, worst_ev  # noqa: E402

plt = require_module("matplotlib.pyplot")


@pytest.fixture(scope="module")
def surfaces():
    mesh = g1cc.read_mesh(DATA / "gismo" / "polycube.obj")
    g1 = g1cc.build(mesh, "g1")
    return g1cc.build(g1.mesh, "acc3"), g1


def picture(path):
    image = plt.imread(path)[..., :3]
    foreground = np.any(image < 0.97, axis=-1)
    return image, foreground


@pytest.mark.parametrize("mode", MODES)
def test_every_mode_draws_something_of_the_requested_size(tmp_path, surfaces, mode):
    path = tmp_path / f"{mode}.png"
    render(surfaces[1], path, mode=mode, size=(320, 240))
    image, foreground = picture(path)
    assert image.shape[:2] == (240, 320)
    assert 0.05 < foreground.mean() < 0.95
    pixels = image[foreground]
    if mode in ("isophotes", "zebra"):
        dark = (pixels.mean(axis=1) < 0.3).mean()
        assert 0.1 < dark < 0.9  # both bands present
        rows = image.mean(axis=-1) < 0.5
        transitions = np.abs(np.diff(rows.astype(int), axis=1)).sum()
        assert transitions > 200  # many stripe edges
    if mode in ("gauss", "mean"):
        warm = ((pixels[:, 0] - pixels[:, 2]) > 0.15).mean()
        cool = ((pixels[:, 2] - pixels[:, 0]) > 0.15).mean()
        assert warm > 0.01 and cool > 0.01  # a signed colour map uses both ends
    if mode == "patches":
        assert len(np.unique((pixels * 16).astype(int), axis=0)) > 30  # many patch colours


def test_compare_and_ev_zoom(tmp_path, surfaces):
    path = tmp_path / "compare.png"
    render(list(surfaces), path, mode="zebra", size=(300, 200), ev=worst_ev(surfaces[1]), titles=["ACC3", "CS-S"])
    image, foreground = picture(path)
    assert image.shape[:2] == (200, 600) and foreground.mean() > 0.5  # zoomed in: the surface fills the view
    with pytest.raises(ValueError, match="unknown render mode"):
        render(surfaces[1], tmp_path / "x.png", mode="wireframe")


def test_golden_image_of_a_small_mesh(tmp_path):
    # tests/data/golden/carpet3_isophotes.png was rendered by this code on this machine kind
    # (Mesa llvmpipe through EGL); small differences in rasterisation are tolerated.
    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence3_carpet.obj"), "g1")
    path = tmp_path / "carpet3.png"
    render(surface, path, mode="isophotes", size=(240, 180))
    ours, golden = plt.imread(path)[..., :3], plt.imread(DATA / "golden" / "carpet3_isophotes.png")[..., :3]
    assert ours.shape == golden.shape
    assert np.abs(ours - golden).mean() < 0.01
