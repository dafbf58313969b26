#!/usr/bin/env python3
"""The GPU viewer's page: size against the float32 nets it carries, time to write it, and, where
Debian's chromium and the browser tests' playwright-core are installed, the time from load to
the first frame and per frame at a few sample densities (on whatever GL the browser has: a
software rasteriser without a GPU, which says nothing of a GPU's frame rate).

    .venv/bin/python bench/bench_viewer.py [--quick]
"""

import argparse
import json
import platform
import re
import subprocess
import sys
import tempfile
import time
from datetime import date
from pathlib import Path

import numpy as np

import g1cc

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
DRIVER = ROOT / "tests" / "browser" / "drive.js"
NODE_MODULES = Path(sys.prefix) / "node" / "node_modules"


def torus(m):
    i, j = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
    phi, theta = 2 * np.pi * i / m, 2 * np.pi * j / m
    rho = 3 + np.cos(theta)
    vertices = np.stack([rho * np.cos(phi), rho * np.sin(phi), np.sin(theta)], axis=-1).reshape(-1, 3)
    index = lambda a, b: (a % m) * m + (b % m)  # noqa: E731
    return g1cc.Mesh(vertices, np.stack([index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)], -1).reshape(-1, 4))


def frames(page: Path, folder: Path) -> dict | None:
    if not (Path("/usr/bin/chromium").exists() and (NODE_MODULES / "playwright-core").exists()):
        return None
    run = subprocess.run(["node", str(DRIVER), "frames", page.as_uri(), str(folder), json.dumps({"samples": [4, 8, 16], "frames": 5})],
                         capture_output=True, text=True, timeout=600, env={"NODE_PATH": str(NODE_MODULES), "PATH": "/usr/bin:/bin",
                                                                            "HOME": str(folder)})
    return json.loads((folder / "summary.json").read_text()) if run.returncode == 0 else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="Spot and Blub only")
    args = parser.parse_args()
    meshes = [("Spot", g1cc.read_mesh(DATA / "keenan" / "spot_quadrangulated.obj")),
              ("Blub", g1cc.read_mesh(DATA / "keenan" / "blub_quadrangulated.obj"))]
    if not args.quick:
        meshes.append(("torus 1M", torus(1000)))
    print(f"machine: {platform.machine()}, {date.today()}")
    print("| mesh | patches | nets float32, MB | page, MB | its data, MB | data / nets | write, s | load to first frame, ms | "
          "ms a frame at 4, 8, 16 samples | renderer |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---|---|")
    for name, mesh in meshes:
        surface = g1cc.build(mesh, "g1")
        nets = 12 * int(((surface.degrees + 1) ** 2).sum())
        with tempfile.TemporaryDirectory() as folder:
            page = Path(folder) / "page.html"
            times = []
            for _ in range(3):
                started = time.perf_counter()
                g1cc.viewer.write_html(surface, page)
                times.append(time.perf_counter() - started)
            size = page.stat().st_size
            data = len(re.search(r'window.G1CC_DATA = "([^"]*)"', page.read_text()).group(1))
            seen = frames(page, Path(folder)) if surface.patch_count < 200000 else None
        first = f"{seen['firstFrameMs']:.0f}" if seen else "-"
        per_frame = ", ".join(f"{seen['frameMs'][k]:.0f}" for k in ("4", "8", "16")) if seen else "-"
        print(f"| {name} | {surface.patch_count} | {nets / 1e6:.2f} | {size / 1e6:.2f} | {data / 1e6:.2f} | {data / nets:.2f} | {min(times):.2f} | "
              f"{first} | {per_frame} | {seen['renderer'] if seen else '-'} |")


if __name__ == "__main__":
    main()
