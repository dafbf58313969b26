#!/usr/bin/env python3
"""Benchmark of the isogeometric-analysis layer, run on demand: on Blub refined twice (113 664
patches, G1 CS-S), the mass, stiffness and bilaplacian matrices together, the Gauss rule and a
load vector, each in a fresh process with one thread and with all cores (RAYON_NUM_THREADS),
and a digest of the matrices' values, which must be the same for both.

    python bench/bench_iga.py
"""

import os
import platform
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# Run in a fresh process per thread count: rayon's pool is sized once per process.
WORKER = f"""
import hashlib, time, g1cc
from g1cc import iga
surface = g1cc.build(g1cc.read_mesh({str(ROOT / "tests/data/keenan/blub_quadrangulated.obj")!r}).subdivide(2), "g1")
iga.mass_matrix(surface)  # the B-spline grids are found once per surface
def timed(function):
    start = time.perf_counter(); result = function(); return time.perf_counter() - start, result
assembly, forms = timed(lambda: iga.matrices(surface))
rule_seconds, rule = timed(lambda: iga.gauss_rule(surface))
load_seconds, _ = timed(lambda: iga.load_vector(surface, lambda x, y, z: x * y))
digest = hashlib.sha256(b"".join(forms[k].data.tobytes() for k in forms)).hexdigest()[:16]
print(surface.patch_count, forms["mass"].shape[0], forms["mass"].nnz, len(rule), assembly, rule_seconds, load_seconds, digest)
"""


def main() -> int:
    print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} cores")
    print(f"{'threads':>7} {'patches':>8} {'functions':>9} {'nonzeros':>9} {'points':>8} {'3 matrices s':>12} "
          f"{'rule s':>7} {'load s':>7}  digest")
    digests = set()
    for threads in sorted({1, os.cpu_count()}):
        run = subprocess.run([sys.executable, "-c", WORKER], capture_output=True, text=True, check=True,
                             env={**os.environ, "RAYON_NUM_THREADS": str(threads)})
        patches, functions, nonzeros, points, assembly, rule, load, digest = run.stdout.split()
        digests.add(digest)
        print(f"{threads:>7} {patches:>8} {functions:>9} {nonzeros:>9} {points:>8} {float(assembly):>12.2f} "
              f"{float(rule):>7.2f} {float(load):>7.2f}  {digest}")
    if len(digests) != 1:
        print("the matrices differ between thread counts", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
