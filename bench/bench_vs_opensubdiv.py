#!/usr/bin/env python3
"""g1cc against OpenSubdiv on the same meshes, in one run on the same machine (issue:
performance). OpenSubdiv (Debian's libosd-dev, double precision, Gregory end caps, EDGE_ONLY)
is driven by bench/opensubdiv/osd_bench.cpp, compiled here; g1cc by the bench_surface example.
Single thread for both. Steps: build (mesh in memory -> evaluable surface; OpenSubdiv at
isolation 0 and 2), evaluation of P, Pu, Pv on a 16x16 grid per face, re-evaluation after the
vertices move. Prints medians and the ratio OpenSubdiv / g1cc (above 1: g1cc is faster). Peak
memory is not compared yet: the g1cc example also tessellates in the same process.

    python bench/bench_vs_opensubdiv.py [--quick]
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
OUT = ROOT / "bench" / "out"
EXAMPLES = ROOT / "target" / "release" / "examples"


def run_json(command):
    return json.loads(subprocess.run(command, capture_output=True, text=True, check=True).stdout)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="10k and 100k faces, one repetition (well under a minute)")
    args = parser.parse_args()
    if not Path("/usr/include/opensubdiv/far/patchTable.h").exists() or shutil.which("g++") is None:
        print("OpenSubdiv (libosd-dev) and g++ are needed", file=sys.stderr)
        return 1
    OUT.mkdir(parents=True, exist_ok=True)
    osd = OUT / "osd_bench"
    subprocess.run(["g++", "-O2", "-std=c++17", "-o", str(osd), str(ROOT / "bench" / "opensubdiv" / "osd_bench.cpp"),
                    "-losdCPU"], check=True)
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "g1cc", "--example", "bench_mesh",
                    "--example", "bench_surface"], cwd=ROOT, check=True)
    repeats = 1 if args.quick else 3
    meshes = [("torus-evs", n) for n in ((50, 158) if args.quick else (50, 158, 500))]
    meshes += [] if args.quick else [("dense", 63)]
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} cores; single thread")
    print(f"{'mesh':<22}{'step':<24}{'g1cc':>10}{'OpenSubdiv':>12}{'OSD/g1cc':>10}")
    for kind, n in meshes:
        path = OUT / f"{kind}_{n}.obj"
        if not path.exists():
            subprocess.run([str(EXAMPLES / "bench_mesh"), "generate-evs" if kind == "torus-evs" else "generate-dense",
                            str(n), str(path)], check=True)
        ours = run_json([str(EXAMPLES / "bench_surface"), "0", "1", str(repeats), str(path)])
        osd0 = run_json([str(osd), str(path), "0", "16", str(repeats)])
        osd2 = run_json([str(osd), str(path), "2", "16", str(repeats)])
        name = f"{kind} {ours['faces']}"
        points = ours["faces"] * 256
        rows = [
            ("build ACC3 vs iso 0", ours["build_s"], osd0["build_s"]),
            ("build G1 vs iso 0", ours["g1_build_s"], osd0["build_s"]),
            ("build G1 vs iso 2", ours["g1_build_s"], osd2["build_s"]),
            ("eval 16x16 (ns/point)", 1e9 / ours["evaluation_points_per_s"], 1e9 * osd0["evaluation_s"] / points),
            ("move + eval (s)", ours["update_s"] + points / ours["evaluation_points_per_s"], osd0["reevaluation_s"]),
        ]
        for step, g1cc_value, osd_value in rows:
            print(f"{name:<22}{step:<24}{g1cc_value:>10.4g}{osd_value:>12.4g}{osd_value / g1cc_value:>10.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
