#!/usr/bin/env python3
"""Peak memory of read + build + save, per format (issue: reliability): a torus of M×M quads
written as OBJ, then, in a fresh process per format, `read_mesh` + `build(mesh, "g1")` +
`save`. Prints the process's peak resident memory, the memory of the output's own arrays (the
control points of the exact formats, 24 bytes a point; the tessellation's samples of the
tessellated ones: positions and normals, and the curvatures and ids of the formats that store
them), and their ratio; the target is at most 3. Also the peak of read + build alone.

    python bench/bench_memory.py [--faces-per-side 1000] [--samples 4]
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

CHILD = r"""
import json, resource, sys, time
import g1cc
obj, target, samples = sys.argv[1], sys.argv[2], int(sys.argv[3])
start = time.perf_counter()
mesh = g1cc.read_mesh(obj)
surface = g1cc.build(mesh, "g1")
built = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
if target != "-":
    surface.save(target, samples=samples)
print(json.dumps({"peak_kib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, "built_kib": built,
                  "seconds": time.perf_counter() - start, "patches": surface.patch_count,
                  "control_points": int(((surface.degrees + 1) ** 2).sum())}))
"""

# Bytes a tessellation sample of each format holds in its arrays: positions and normals (48),
# plus Gauss and mean curvature, patch id and (u, v) where the format stores them.
SAMPLE_BYTES = {".obj": 48, ".stl": 48, ".ply": 48 + 16 + 4 + 16, ".glb": 48 + 16 + 4}
FORMATS = (".step", ".igs", ".xml", ".bv", ".vtu", ".obj", ".ply", ".stl", ".glb")


def write_torus_obj(path: Path, m: int) -> None:
    i, j = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
    phi, theta = 2 * np.pi * i / m, 2 * np.pi * j / m
    rho = 3 + np.cos(theta)
    vertices = np.stack([rho * np.cos(phi), rho * np.sin(phi), np.sin(theta)], -1).reshape(-1, 3)
    index = lambda a, b: (a % m) * m + (b % m) + 1  # noqa: E731
    faces = np.stack([index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)], -1).reshape(-1, 4)
    with open(path, "w") as out:
        np.savetxt(out, vertices, fmt="v %.17g %.17g %.17g")
        np.savetxt(out, faces, fmt="f %d %d %d %d")


def run(obj: Path, target: str, samples: int) -> dict:
    environment = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    result = subprocess.run([sys.executable, "-c", CHILD, str(obj), target, str(samples)], capture_output=True,
                            text=True, env=environment, check=True)
    return json.loads(result.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--faces-per-side", type=int, default=1000)
    parser.add_argument("--samples", type=int, default=4)
    args = parser.parse_args()
    m = args.faces_per_side
    with tempfile.TemporaryDirectory() as folder:
        obj = Path(folder) / "torus.obj"
        write_torus_obj(obj, m)
        print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} cores; torus {m}x{m} "
              f"({m * m} quads, OBJ {obj.stat().st_size / 2**20:.0f} MiB), samples {args.samples}")
        base = run(obj, "-", args.samples)
        print(f"read + build: peak {base['built_kib'] / 2**10:.0f} MiB, {base['seconds']:.1f} s")
        print(f"| format | peak, MiB | output arrays, MiB | peak / arrays | file, MiB | s |")
        print("|---|---:|---:|---:|---:|---:|")
        for suffix in FORMATS:
            target = Path(folder) / f"surface{suffix}"
            row = run(obj, str(target), args.samples)
            if suffix in SAMPLE_BYTES:
                arrays = row["patches"] * args.samples**2 * SAMPLE_BYTES[suffix]
            else:
                arrays = 24 * row["control_points"]
            peak = row["peak_kib"] * 1024
            print(f"| {suffix} | {peak / 2**20:.0f} | {arrays / 2**20:.0f} | {peak / arrays:.2f} | "
                  f"{target.stat().st_size / 2**20:.0f} | {row['seconds']:.1f} |", flush=True)
            target.unlink()
    return 0


if __name__ == "__main__":
    sys.exit(main())
