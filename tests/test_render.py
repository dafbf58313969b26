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


def test_crease_lines_follow_the_creases_and_are_drawn_when_asked(tmp_path):
    from g1cc.render import CREASE_COLOUR, _crease_lines

    surface = g1cc.build(g1cc.read_mesh(DATA / "opensubdiv" / "catmark_cube_creases2.obj"), "g1")
    samples = 6
    tessellation = surface.tessellate(samples, curvatures=False)
    lines = _crease_lines(surface, tessellation, samples)
    patch, side = surface._core.crease_sides()[:2]
    assert len(lines) == len(patch) * (samples - 1) > 0
    # Each segment is on a crease side, both sides' lines are one curve (C0 across a crease, to
    # the order of a sum: 1e-12 of the cube's size), and no segment lies on a smooth edge.
    ends = lines.reshape(-1, 3)
    nearest = np.linalg.norm(ends[:, None, :] - ends[None, :, :], axis=-1)
    np.fill_diagonal(nearest, np.inf)
    segment_of = np.arange(len(ends)) // 2 // (samples - 1)
    other_side = segment_of[None, :] != segment_of[:, None]
    assert np.where(other_side, nearest, np.inf).min(axis=1).max() < 1e-12
    evaluated = surface.evaluate(patch.repeat(samples), *_side_parameters(side, samples))["P"]
    assert np.abs(evaluated.reshape(len(patch), samples, 3)[:, :-1] - lines[:, 0].reshape(len(patch), samples - 1, 3)).max() < 1e-12

    plain, drawn = tmp_path / "plain.png", tmp_path / "creases.png"
    render(surface, plain, mode="shaded", size=(240, 180), markers=False)
    render(surface, drawn, mode="shaded", size=(240, 180), markers=False, creases=True)
    orange = lambda image: (np.abs(image - np.array(CREASE_COLOUR)).max(axis=-1) < 0.15).mean()  # noqa: E731
    assert orange(picture(plain)[0]) == 0 and orange(picture(drawn)[0]) > 0.002


def _side_parameters(side, samples):
    """(u, v) of `samples` points along each side, in the order the tessellation lists them."""
    t = np.linspace(0.0, 1.0, samples)
    u = np.where(side[:, None] == 1, 1.0, np.where(side[:, None] == 3, 0.0, t[None, :]))
    v = np.where(side[:, None] == 0, 0.0, np.where(side[:, None] == 2, 1.0, t[None, :]))
    return u.ravel(), v.ravel()
