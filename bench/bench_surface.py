#!/usr/bin/env python3
"""Benchmark of the ACC3 surface (issue: ACC3 and patches), run on demand.

On generated tori of 10k, 100k and 1M quads with 32 collapsed quads (96 EVs), single thread
and all cores: ACC3 build, `update` (S applied to moved vertices), evaluation of P+Pu+Pv on a
16x16 grid per patch, tessellation (8x8 per patch, normals and curvatures), and one copy of the
control points (the memory-bandwidth floor the build and update are compared with). Each run
is its own process, so the peak memory is its own.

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


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "g1cc", "--example", "bench_surface"],
                   cwd=ROOT, check=True)
    cores = os.cpu_count() or 1
    print(f"machine: {platform.node()} {platform.machine()}, {cores} cores")
    header = (f"{'faces':>8} {'thr':>3} {'build s':>8} {'update s':>9} {'copy s':>7} {'build/copy':>10} "
              f"{'update/copy':>11} {'eval Mpt/s':>10} {'tess Mpt/s':>10} {'peak MiB':>9}")
    print(header)
    for faces in args.sizes:
        for threads in sorted({1, cores}):
            out = subprocess.run([str(BINARY), str(faces), str(threads), str(args.repeats)],
                                 capture_output=True, text=True, check=True).stdout
            r = json.loads(out)
            print(f"{r['faces']:>8} {threads:>3} {r['build_s']:>8.4f} {r['update_s']:>9.4f} {r['copy_s']:>7.4f} "
                  f"{r['build_s'] / r['copy_s']:>10.2f} {r['update_s'] / r['copy_s']:>11.2f} "
                  f"{r['evaluation_points_per_s'] / 1e6:>10.1f} {r['tessellation_points_per_s'] / 1e6:>10.1f} "
                  f"{r['peak_bytes'] / 2**20:>9.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
