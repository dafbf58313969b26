"""The documentation site (`make docs`) builds with warnings as errors: a renamed function, a
docstring that is not valid reStructuredText, or a broken link between pages fails here."""

import subprocess
import sys
from pathlib import Path

from conftest import require_module

ROOT = Path(__file__).resolve().parents[1]


def test_the_site_builds_without_warnings_and_documents_the_api(tmp_path):
    require_module("sphinx")
    require_module("myst_parser")
    run = subprocess.run([sys.executable, "-m", "sphinx", "-q", "-W", "-E", "-b", "html", str(ROOT / "docs" / "site"), str(tmp_path)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    api = (tmp_path / "api.html").read_text()
    for name in ("mesh.read_mesh", "surface.Surface.evaluate", "surface.build", "analysis.edge_quality",
                 "iga.solve_biharmonic", "iga.matrices", "batch.convert", "viewer.write_html", "errors.SingularCornerWarning"):
        assert f'id="g1cc.{name}"' in api, name
    pages = {p.name for p in tmp_path.glob("*.html")}
    assert {"index.html", "readme.html", "formats.html", "conventions.html", "iga.html", "results.html"} <= pages
