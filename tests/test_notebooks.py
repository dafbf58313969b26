"""The example notebooks (`examples/`) run from top to bottom in a fresh kernel (nbclient), so
they cannot rot; their displays of meshes and surfaces are the inline viewer (and, with
pyvista, the PNG fallback)."""

from pathlib import Path

import pytest

from conftest import require_module

nbclient = require_module("nbclient")
nbformat = require_module("nbformat")
require_module("ipykernel")

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize("name", ["quick_start.ipynb", "g1_vs_acc3.ipynb"])
def test_example_notebook_runs_and_shows_the_viewer(name, tmp_path):
    notebook = nbformat.read(EXAMPLES / name, as_version=4)
    assert all(not cell.get("outputs") for cell in notebook.cells if cell.cell_type == "code"), "committed without outputs"
    nbclient.NotebookClient(notebook, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [output for cell in notebook.cells if cell.cell_type == "code" for output in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    displays = [o["data"] for o in outputs if o.output_type == "execute_result" and "text/html" in o.get("data", {})]
    assert displays and all("<iframe srcdoc=" in d["text/html"] and "G1CC_DATA" in d["text/html"] for d in displays)
    # The static fallback beside each view: an isophote render (the render extra, pyvista).
    require_module("pyvista")
    assert all(d.get("image/png", "").startswith("iVBORw0KGgo") for d in displays)  # base64 of a PNG header


def test_reprs_show_the_viewer_and_the_numbers_and_fall_back_to_a_table_when_large(monkeypatch, tmp_path):
    import g1cc
    from conftest import DATA
    from g1cc import notebook

    mesh = g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj")
    page = mesh._repr_html_()
    assert page.startswith("<iframe srcdoc=") and "sandbox=\"allow-scripts\"" in page
    assert "<th style='text-align:left;padding-right:1em'>vertices</th><td style='text-align:left'>31</td>" in page
    surface = g1cc.build(mesh, "g1")
    # The cell's page is the one `g1cc view --html` writes (at the notebook's sample count).
    g1cc.viewer.write_html(surface, tmp_path / "view.html", samples=4)
    assert (tmp_path / "view.html").read_text() == g1cc.viewer.page_html(surface, samples=4)
    page = surface._repr_html_()
    assert "20 (15 bicubic, 5 biquintic)" in page and "G1CC_DATA" in page
    # The view is the embeddable page at the largest sampling the notebook allows (8 for 20 patches).
    assert page.startswith(g1cc.viewer.iframe_html(surface, samples=8, height=notebook.VIEW_HEIGHT))
    monkeypatch.setattr(notebook, "INLINE_PATCH_LIMIT", 10)
    small = surface._repr_html_()
    assert "<iframe" not in small and "no inline view above 10 patches" in small
    assert surface._repr_png_() is None and "<iframe" not in mesh._repr_html_()
    monkeypatch.undo()
    require_module("pyvista")
    assert surface._repr_png_().startswith(b"\x89PNG") and mesh._repr_png_().startswith(b"\x89PNG")
