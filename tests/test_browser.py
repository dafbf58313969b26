"""The viewer and the report in a real browser: Debian's chromium (/usr/bin/chromium, never a
downloaded one) driven by playwright-core from npm (installed into the virtual environment's
folder on first use). Skipped without chromium, node or npm; failed for want of them under CI."""

import json
import subprocess
import sys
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


def drive(node_modules, kind, url, folder):
    run = subprocess.run(["node", str(DRIVER), kind, url, str(folder)], capture_output=True, text=True, timeout=180,
                         env={"NODE_PATH": str(node_modules), "PATH": "/usr/bin:/bin:/usr/local/bin", "HOME": str(folder)})
    assert run.returncode == 0, run.stderr[-2000:]
    return json.loads(run.stdout)


def test_viewer_page_draws_switches_modes_and_picks(tmp_path, node_modules):
    import matplotlib.pyplot as plt

    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), "g1")
    page = tmp_path / "viewer.html"
    g1cc.viewer.write_html(surface, page, samples=6)
    result = drive(node_modules, "viewer", page.as_uri(), tmp_path)
    assert result["errors"] == [] and result["failed"] == []
    isophotes = plt.imread(tmp_path / "isophotes.png")[..., :3]
    patches = plt.imread(tmp_path / "patches.png")[..., :3]
    assert isophotes.std() > 0.1  # not blank
    assert np.abs(isophotes - patches).mean() > 0.02  # switching the mode changed the pixels
    assert result["pick"].startswith("patch ") and "K = " in result["pick"] and "H = " in result["pick"]


def test_served_viewer_loads_its_files(tmp_path, node_modules):
    import functools
    import http.server
    import threading

    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence3_carpet.obj"), "acc3")
    g1cc.viewer.prepare_site(surface, tmp_path, samples=4)
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(tmp_path))
    handler.log_message = lambda *args: None
    with http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler) as server:
        threading.Thread(target=server.serve_forever, daemon=True).start()
        result = drive(node_modules, "viewer", f"http://127.0.0.1:{server.server_address[1]}/index.html", tmp_path)
        server.shutdown()
    assert result["errors"] == [] and result["failed"] == []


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
