#!/usr/bin/env python3
"""Benchmark of the writers (issue: export), run on demand: the G1 surface of Blub refined twice
(113 664 patches) written in every format; seconds and file size.

    python bench/bench_export.py
"""

import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import g1cc

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    mesh = g1cc.read_mesh(ROOT / "tests" / "data" / "keenan" / "blub_quadrangulated.obj").subdivide(2)
    surface = g1cc.build(mesh, "g1")
    print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} cores; {surface.patch_count} patches")
    print(f"{'file':<22}{'seconds':>9}{'MiB':>9}")
    with tempfile.TemporaryDirectory() as folder:
        for name, options in (("surface.step", {}), ("surface.igs", {}), ("surface.xml", {"smoothing_matrix": True}),
                              ("surface.vtu", {}), ("surface.bv", {}), ("surface.glb", {"samples": 8}),
                              ("surface.ply", {"samples": 8}), ("surface.stl", {"samples": 8})):
            path = Path(folder) / name
            start = time.perf_counter()
            surface.save(path, **options)
            print(f"{name:<22}{time.perf_counter() - start:>9.2f}{path.stat().st_size / 2**20:>9.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
