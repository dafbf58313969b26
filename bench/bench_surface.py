#!/usr/bin/env python3
"""Benchmark of the ACC3 surface (issue: ACC3 and patches), run on demand.

On generated tori of 10k, 100k and 1M quads with 96 EVs (32 collapsed quads, refined once so
that the EVs are isolated), and on a torus where about a third of the vertices are EVs of
valence 3 to 8 (prepared by one more step), single thread and all cores: ACC3 and G1 (CS-S)
builds, `update` (S applied to moved vertices), evaluation of P+Pu+Pv on a 16x16 grid per patch,
tessellation (8x8 per patch, normals and curvatures), one copy of the control points (the
memory-bandwidth floor the build and update are compared with), and the cold-cache computation
of the G1 masks for every valence 3..64. Each run is its own process, so the peak memory is its
own.

    python bench/bench_surface.py [--sizes 10000 100000 1000000] [--repeats 3]
"""

import argparse
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BINARY = ROOT / "target" / "release" / "examples" / "bench_surface"
MASKS = ROOT / "target" / "release" / "examples" / "bench_masks"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    parser.add_argument("--dense-sizes", type=int, nargs="*", default=[100_000, 400_000])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "g1cc", "--example", "bench_surface",
                    "--example", "bench_masks"], cwd=ROOT, check=True)
    cores = os.cpu_count() or 1
    print(f"machine: {platform.node()} {platform.machine()}, {cores} cores")
    header = (f"{'mesh':>6} {'faces':>8} {'thr':>3} {'acc3 s':>8} {'g1 s':>8} {'g1/acc3':>7} {'update s':>9} "
              f"{'copy s':>7} {'acc3/copy':>9} {'update/copy':>11} {'eval Mpt/s':>10} {'tess Mpt/s':>10} {'peak MiB':>9}")
    print(header)
    runs = [(faces, "") for faces in args.sizes] + [(faces, "dense") for faces in args.dense_sizes]
    for faces, kind in runs:
        for threads in sorted({1, cores}):
            command = [str(BINARY), str(faces), str(threads), str(args.repeats)] + ([kind] if kind else [])
            r = json.loads(subprocess.run(command, capture_output=True, text=True, check=True).stdout)
            print(f"{kind or 'torus':>6} {r['faces']:>8} {threads:>3} {r['build_s']:>8.4f} {r['g1_build_s']:>8.4f} "
                  f"{r['g1_build_s'] / r['build_s']:>7.2f} {r['update_s']:>9.4f} {r['copy_s']:>7.4f} "
                  f"{r['build_s'] / r['copy_s']:>9.2f} {r['update_s'] / r['copy_s']:>11.2f} "
                  f"{r['evaluation_points_per_s'] / 1e6:>10.1f} {r['tessellation_points_per_s'] / 1e6:>10.1f} "
                  f"{r['peak_bytes'] / 2**20:>9.1f}")
    masks = json.loads(subprocess.run([str(MASKS)], capture_output=True, text=True, check=True).stdout)
    print(f"G1 masks for valences 3..64, cold cache: CS-S {masks['cs_s_seconds'] * 1e3:.2f} ms, "
          f"NCS-S {masks['ncs_s_seconds'] * 1e3:.2f} ms (aim: below 10 ms)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
