#!/usr/bin/env python3
"""Draws docs/images/viewer_spot.png for the README: Spot's G1 surface in the GPU viewer
(`g1cc view`), isophotes and mean curvature with patch boundaries, as headless chromium
(software GL) draws the page. Needs Debian's chromium and the playwright-core the browser
tests install into the virtual environment (run `make test` once first).

    .venv/bin/python docs/make_viewer_figure.py
"""

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import g1cc  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
NODE_MODULES = Path(sys.prefix) / "node" / "node_modules"


def main():
    surface = g1cc.build(g1cc.read_mesh(ROOT / "tests" / "data" / "keenan" / "spot_quadrangulated.obj"), "g1")
    with tempfile.TemporaryDirectory() as folder:
        page = Path(folder) / "spot.html"
        g1cc.viewer.write_html(surface, page, samples=8)
        subprocess.run(["node", str(ROOT / "tests" / "browser" / "drive.js"), "screens", page.as_uri(), folder,
                        json.dumps({"modes": ["isophotes", "mean"]})],
                       check=True, capture_output=True, timeout=600,
                       env={"NODE_PATH": str(NODE_MODULES), "PATH": "/usr/bin:/bin", "HOME": folder})
        figure, axes = plt.subplots(1, 2, figsize=(10, 4.2))
        for axis, mode in zip(axes, ("isophotes", "mean")):
            axis.imshow(plt.imread(Path(folder) / f"{mode}.png")[90:560, 170:730])
            axis.set_title(f"g1cc view: {mode}", fontsize=11)
            axis.axis("off")
        figure.tight_layout()
        figure.savefig(ROOT / "docs" / "images" / "viewer_spot.png", dpi=90)
    print("wrote docs/images/viewer_spot.png")


if __name__ == "__main__":
    main()
