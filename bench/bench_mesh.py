#!/usr/bin/env python3
"""Benchmark of the mesh and subdivision layers (issue: foundation), run on demand.

Steps: read + topology of a 1M-quad OBJ, one Catmull-Clark step of a 1M-face mesh, `prepare` of
Spot. Each step runs in its own process (pinned to one core) so that its peak resident memory is
its own; figures are medians of several runs. Prints a table and the ratios to the aims (under
one second, peak memory within 3x the step's output arrays).

    python bench/bench_mesh.py [--quads 1000000] [--repeats 3]
"""

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BINARY = ROOT / "target" / "release" / "examples" / "bench_mesh"
SPOT = ROOT / "python" / "g1cc" / "data" / "spot_control_mesh.obj"


def run_step(*args) -> dict | None:
    pin = ["taskset", "-c", "0"] if shutil.which("taskset") else []
    result = subprocess.run([*pin, str(BINARY), *map(str, args)], capture_output=True, text=True, check=True)
    return json.loads(result.stdout) if result.stdout.strip() else None


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quads", type=int, default=1_000_000, help="faces of the generated torus")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "g1cc", "--example", "bench_mesh"],
                   cwd=ROOT, check=True)
    side = int(round(args.quads ** 0.5))
    out = ROOT / "bench" / "out"
    out.mkdir(parents=True, exist_ok=True)
    torus_file = out / f"torus_{side}x{side}.obj"
    if not torus_file.exists():
        run_step("generate", side, torus_file)

    rows = [
        (f"read + topology, {side * side} quads (OBJ {torus_file.stat().st_size / 2**20:.0f} MiB)",
         run_step("read", torus_file, args.repeats)),
        (f"one Catmull-Clark step, {side * side} quads", run_step("refine", side, args.repeats)),
        ("prepare Spot (2 steps)", run_step("prepare", SPOT, max(args.repeats, 5))),
    ]
    print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} cores; one core used")
    print(f"{'step':<52} {'seconds':>8} {'peak MiB':>9} {'arrays MiB':>11} {'peak/arrays':>12} {'time/aim':>9}")
    for name, row in rows:
        peak, arrays = row["peak_bytes"] / 2**20, row["output_array_bytes"] / 2**20
        print(f"{name:<52} {row['seconds']:>8.3f} {peak:>9.1f} {arrays:>11.1f} {peak / arrays:>12.2f} "
              f"{row['seconds'] / 1.0:>9.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
