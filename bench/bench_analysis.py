#!/usr/bin/env python3
"""Benchmark of the analysis layer (issue: quality analysis), run on demand: [[n̂]] (edge
quality) and the distance to the Catmull-Clark limit on Blub refined twice (113 664 faces),
for ACC3 and G1 CS-S; time and samples per second, all cores.

    python bench/bench_analysis.py
"""

import os
import platform
import sys
import time
from pathlib import Path

import g1cc
from g1cc import analysis

ROOT = Path(__file__).resolve().parents[1]


def timed(function):
    start = time.perf_counter()
    result = function()
    return time.perf_counter() - start, result


def main() -> int:
    mesh = g1cc.read_mesh(ROOT / "tests" / "data" / "keenan" / "blub_quadrangulated.obj").subdivide(2)
    print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} cores; mesh: {mesh.face_count} faces")
    print(f"{'scheme':<7} {'edges':>8} {'[[n]] s':>8} {'edge samples/s':>15} {'limit samples':>14} {'limit s':>8} "
          f"{'samples/s':>10} {'failures':>9}")
    for scheme, strategy in (("acc3", None), ("g1", "cs-s")):
        surface = g1cc.build(mesh, scheme, strategy or "cs-s")
        seconds, quality = timed(lambda: analysis.edge_quality(surface))
        edges = len(quality["edges"]["patch"])
        limit_seconds, distance = timed(lambda: analysis.limit_distance(surface, samples_per_face=4))
        print(f"{scheme:<7} {edges:>8} {seconds:>8.3f} {edges * 10 * 2 / seconds:>15.0f} {distance['samples']:>14} "
              f"{limit_seconds:>8.3f} {distance['samples'] / limit_seconds:>10.0f} {distance['projection_failures']:>9}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
