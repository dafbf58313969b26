"""The viewer and the report in a real browser: Debian's chromium (/usr/bin/chromium, never a
downloaded one) driven by playwright-core from npm (installed into the virtual environment's
folder on first use). Skipped without chromium, node or npm; failed for want of them under CI."""

import http.server
import json
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import g1cc
from conftest import DATA, require, require_module, require_programs

CHROMIUM = Path("/usr/bin/chromium")
DRIVER = Path(__file__).parent / "browser" / "drive.js"


@pytest.fixture(scope="module")
def node_modules():
    require(CHROMIUM.exists(), f"{CHROMIUM} (Debian's chromium) is not installed; scripts/install-system-packages.sh installs it")
    require_programs("node", "npm")
    prefix = Path(sys.prefix) / "node"
    if not (prefix / "node_modules" / "playwright-core").exists():
        prefix.mkdir(parents=True, exist_ok=True)
        install = subprocess.run(["npm", "install", "--prefix", str(prefix), "--no-audit", "--no-fund", "--silent",
                                  "playwright-core@1"], capture_output=True, text=True, timeout=300)
        if install.returncode != 0:
            require(False, f"could not install playwright-core: {install.stderr[-300:]}")
    return prefix / "node_modules"


def drive(node_modules, kind, url, folder, **args):
    run = subprocess.run(["node", str(DRIVER), kind, url, str(folder), json.dumps(args)], capture_output=True, text=True,
                         timeout=300, env={"NODE_PATH": str(node_modules), "PATH": "/usr/bin:/bin:/usr/local/bin", "HOME": str(folder)})
    assert run.returncode == 0, run.stderr[-2000:]
    return json.loads((Path(folder) / "summary.json").read_text())


def assert_loaded(result):
    """The page loaded without a console error, a failed request or an error of its own."""
    assert result["errors"] == [] and result["failed"] == [] and not result["status"].startswith("error"), result


def grid_points(surface, k):
    """Patch ids and (u, v) of the k×k grid per patch the page's `positions(k)` evaluates."""
    a, b = np.meshgrid(np.arange(k), np.arange(k), indexing="ij")
    u, v = (np.tile(x.ravel() / (k - 1), surface.patch_count) for x in (a, b))
    return np.repeat(np.arange(surface.patch_count), k * k), u, v


def assert_gpu_matches(surface, positions, k):
    # The GPU's positions equal Surface.evaluate at the same points to 1e-5 of the bounding box
    # (single precision data and arithmetic on the GPU).
    expected = surface.evaluate(*grid_points(surface, k))["P"]
    gpu = np.array(positions).reshape(-1, 3)
    diagonal = np.linalg.norm(np.ptp(expected, axis=0))
    assert gpu.shape == expected.shape
    assert np.abs(gpu - expected).max() <= 1e-5 * diagonal, np.abs(gpu - expected).max() / diagonal


def test_viewer_draws_every_mode_picks_and_resamples(tmp_path, node_modules):
    import matplotlib.pyplot as plt

    # The valence-5 carpet under G1: B-spline patches and biquintic ones at the EV. (Software GL
    # evaluates every vertex on the CPU: a small surface keeps the many redraws quick.)
    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), "g1")
    page = tmp_path / "viewer.html"
    g1cc.viewer.write_html(surface, page, samples=6)
    result = drive(node_modules, "viewer", page.as_uri(), tmp_path, k=3)
    assert_loaded(result)
    images = {mode: plt.imread(tmp_path / f"{mode}.png")[..., :3] for mode in ("shaded", "isophotes", "zebra", "gauss", "mean", "patches")}
    for mode, image in images.items():
        assert image.std() > 0.05, f"{mode} is blank"
    names = list(images)
    for i, first in enumerate(names):
        for second in names[i + 1:]:
            assert np.abs(images[first] - images[second]).mean() > 0.004, f"{first} and {second} look the same"
    for mode in ("gauss", "mean"):  # both signs of curvature show: warm and cold pixels
        red, blue = images[mode][..., 0], images[mode][..., 2]
        assert ((red - blue) > 0.2).mean() > 0.002 and ((blue - red) > 0.2).mean() > 0.002, mode
    picked = result["picked"]
    assert result["pick"] == (f"patch {picked['patch']}  (u, v) = ({picked['u']:.3f}, {picked['v']:.3f})  " + result["pick"].split("  ", 2)[2])
    assert 0 <= picked["patch"] < surface.patch_count and 0 <= picked["u"] <= 1 and 0 <= picked["v"] <= 1
    # The picked K and H are the surface's at the picked (u, v), to single precision.
    expected = surface.curvatures([picked["patch"]], [picked["u"]], [picked["v"]])
    shown = dict(part.split(" = ") for part in result["pick"].split("  ")[2:])
    assert float(shown["K"]) == pytest.approx(expected["gauss"][0], rel=1e-3, abs=1e-6)
    assert float(shown["H"]) == pytest.approx(expected["mean"][0], rel=1e-3, abs=1e-6)
    assert result["samples"] == [6, 3, 24]
    coarse, fine = (plt.imread(tmp_path / f"samples{k}.png")[..., :3] for k in (3, 24))
    assert np.abs(coarse - fine).mean() > 0.002  # the slider changed what is drawn
    assert_gpu_matches(surface, result["positions"], 3)


def orange(image):
    """Pixels of the viewer's crease colour (1, 0.45, 0)."""
    return (image[..., 0] > 0.85) & (np.abs(image[..., 1] - 0.45) < 0.15) & (image[..., 2] < 0.2)


def test_creases_are_drawn_where_the_surface_is_cut_and_nowhere_else(tmp_path, node_modules):
    import matplotlib.pyplot as plt

    cube = g1cc.build(g1cc.read_mesh(DATA / "opensubdiv" / "catmark_cube_creases2.obj"), "g1")
    assert len(cube._core.crease_sides()[0]) > 0
    g1cc.viewer.write_html(cube, tmp_path / "cube.html", samples=6)
    assert_loaded(drive(node_modules, "screens", (tmp_path / "cube.html").as_uri(), tmp_path, modes=["shaded"]))
    assert orange(plt.imread(tmp_path / "shaded.png")[..., :3]).mean() > 5e-4  # one-pixel lines on the 11 sharp edges
    carpet = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), "g1")
    g1cc.viewer.write_html(carpet, tmp_path / "carpet.html", samples=6)
    assert_loaded(drive(node_modules, "screens", (tmp_path / "carpet.html").as_uri(), tmp_path, modes=["shaded"]))
    assert orange(plt.imread(tmp_path / "shaded.png")[..., :3]).mean() == 0


def test_gpu_positions_equal_surface_evaluate_on_spot(tmp_path, node_modules):
    # Spot: 2928 patches, B-spline and biquintic, read back from the vertex shader's evaluation
    # by transform feedback at a 3×3 grid per patch.
    surface = g1cc.build(g1cc.read_mesh(DATA / "keenan" / "spot_quadrangulated.obj"), "g1")
    page = tmp_path / "spot.html"
    g1cc.viewer.write_html(surface, page, samples=2)
    result = drive(node_modules, "positions", page.as_uri(), tmp_path, k=3)
    assert_loaded(result)
    print(f"Spot, load to first frame at 2×2 samples: {result['firstFrameMs']:.0f} ms (software GL)")
    assert_gpu_matches(surface, result["positions"], 3)


def test_served_viewer_follows_cage_edits_and_python_updates_with_new_nets_only(tmp_path, node_modules):
    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), "g1")
    g1cc.viewer.prepare_site(surface, tmp_path, samples=4, editable=True)
    editor = g1cc.viewer.CageEditor(surface)
    vertex, dragged = 0, 7
    position = (surface.cage.vertices[vertex] + [0.1, -0.2, 0.3]).tolist()
    lifted = []

    class Handler(g1cc.viewer._handler(tmp_path, editor)):
        def do_POST(self):  # /python-move: what a script does while the surface is served
            if self.path != "/python-move":
                return super().do_POST()
            vertices = editor.cage.copy()
            vertices[:, 2] += 0.25
            editor.surface.update(vertices)
            lifted.append(vertices)
            self._send(200, b"moved", "text/plain")

    with http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler) as server:
        threading.Thread(target=server.serve_forever, daemon=True).start()
        result = drive(node_modules, "edit", f"http://127.0.0.1:{server.server_address[1]}/index.html", tmp_path,
                       k=4, vertex=vertex, position=position, dragged=dragged, pythonMove="python-move")
        server.shutdown()
    assert_loaded(result)
    expected = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), "g1")
    assert_gpu_matches(expected, result["before"], 4)
    moved = expected.cage.vertices.copy()
    moved[vertex] = position
    expected.update(moved)
    assert_gpu_matches(expected, result["after"], 4)
    assert not np.allclose(result["before"], result["after"])
    # The mouse drag moved the other vertex (visibly), and the surface followed it.
    start, end = (np.array(result["dragged"][k]) for k in ("from", "to"))
    assert np.allclose(start, expected.cage.vertices[dragged], atol=1e-6) and np.linalg.norm(end - start) > 1e-3
    moved[dragged] = end
    expected.update(moved)
    assert_gpu_matches(expected, result["afterDrag"], 4)
    # Surface.update from Python, then the page's reload: the nets follow.
    assert np.allclose(lifted[0][:, :2], moved[:, :2], atol=1e-6)
    expected.update(lifted[0])
    assert_gpu_matches(expected, result["afterReload"], 4)


def test_base85_round_trips_and_needs_no_escaping_in_html_or_javascript():
    from conftest import base85_decode

    rng = np.random.default_rng(3)
    for length in (0, 1, 4, 7, 1001):
        data = rng.integers(0, 256, length, dtype=np.uint8).tobytes()
        text = g1cc.viewer.base85(data)
        assert len(text) == 5 * -(-length // 4) and base85_decode(text, length) == data
        assert not set(text) & set("\"'\\<>&`")


def nets_float32_bytes(surface):
    return 12 * int(((surface.degrees + 1) ** 2).sum())


@pytest.mark.parametrize("name", ["spot", "blub"])
def test_the_page_carries_the_nets_in_at_most_their_float32_size(name, tmp_path):
    # The page's data is at most 1.3× the float32 size of its nets (B-spline patches are 64 bytes
    # of indices into shared vertices, the rest deflated, in base 85); with the fixed script
    # (three.js and the viewer, inlined) the page stays near 2 MB.
    surface = g1cc.build(g1cc.read_mesh(DATA / "keenan" / f"{name}_quadrangulated.obj"), "g1")
    page = tmp_path / "page.html"
    g1cc.viewer.write_html(surface, page)
    text = page.read_text()
    data = re.search(r'window.G1CC_DATA = "([^"]*)"', text).group(1)
    print(f"{name}: page {len(text) / 1e6:.2f} MB, data {len(data) / 1e6:.2f} MB, nets {nets_float32_bytes(surface) / 1e6:.2f} MB")
    assert len(data) <= 1.3 * nets_float32_bytes(surface)
    assert len(text) - len(data) < 1.2e6 and len(text) < 2.5e6


def test_a_million_quad_page_is_written_in_two_seconds_and_under_100_mb(tmp_path):
    from conftest import torus_arrays

    surface = g1cc.build(g1cc.Mesh(*torus_arrays(1000, 1000)), "g1")
    page = tmp_path / "torus.html"
    times = []
    for _ in range(2):  # the best of two: the machine's noise is not the page's
        started = time.perf_counter()
        g1cc.viewer.write_html(surface, page)
        times.append(time.perf_counter() - started)
    size = page.stat().st_size
    print(f"1M-quad torus: page {size / 1e6:.1f} MB written in {min(times):.2f} s")
    assert size < 100e6 and min(times) < 2.0


def test_report_opens_with_no_missing_resources(tmp_path, node_modules):
    require_module("pyvista")
    from g1cc.report import write_report

    report = tmp_path / "report.html"
    write_report(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), report, levels=1, name="carpet5")
    result = drive(node_modules, "report", report.as_uri(), tmp_path)
    assert result["errors"] == [] and result["failed"] == []
    assert len(result["images"]) == 4 and all(complete and width > 0 for complete, width in result["images"])


def test_notebook_display_draws_the_viewer_inside_its_cell(tmp_path, node_modules):
    import matplotlib.pyplot as plt

    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), "g1")
    page = tmp_path / "notebook.html"
    # What Jupyter does with _repr_html_: the HTML inside the output cell of a bigger page.
    page.write_text(f"<!doctype html><html><body><div class='output'>{surface._repr_html_()}</div></body></html>")
    result = drive(node_modules, "notebook", page.as_uri(), tmp_path)
    assert result["errors"] == [] and result["failed"] == []
    shaded = plt.imread(tmp_path / "notebook.png")[..., :3]
    patches = plt.imread(tmp_path / "notebook_patches.png")[..., :3]
    assert shaded.std() > 0.1 and np.abs(shaded - patches).mean() > 0.02
