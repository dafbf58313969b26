#!/usr/bin/env python3
"""g1cc against OpenSubdiv on the same meshes, in one run on the same machine (issue:
performance). OpenSubdiv 3.5 (Debian's libosd-dev, double precision, Gregory end caps,
EDGE_ONLY) runs through bench/opensubdiv/osd_bench.cpp, compiled here; g1cc through its twin,
the bench_vs_opensubdiv example. Both read the same OBJ, which meets the paper's precondition,
and the two programs take turns (ROUNDS alternations, each the median of REPEATS runs; the
evaluations, tessellations and point queries of either side run more often, up to 5000 times,
until their timed runs add up to 0.2 s, so that sub-millisecond calls get a median that holds).

Steps: (1) build from the arrays in memory: g1cc topology + surface (ACC3 and G1 CS-S) against
TopologyRefiner + PatchTable + PatchMap + local points at isolation 0 (one patch per face, like
ours) and at OpenSubdiv's default isolation 10; also g1cc's surface from a mesh that has its
topology (what `g1cc.build(mesh)` does); (2) evaluation of P, Pu, Pv on a KxK grid per face,
K = 8 and 16; (3) re-evaluation after the vertices move (K = 16); (4) tessellation, 8x8 samples
per face with exact normals; peak resident memory of a process that reads the mesh and builds;
(5) the public Python API as users call it (bench/python_api_timing.py: `Surface.evaluate` with
derivatives 0, 1, 2, `normals` and `curvatures` on points grouped by patch, the same points in
random order, and one point per patch; `evaluate_grid`; `tessellate`; `update` + `evaluate`)
against OpenSubdiv evaluating the same points into fresh arrays (PatchMap lookup +
EvaluateBasis + the weighted sum, osd_bench's `points` mode).
Threads: 1 and 2 (rayon for g1cc; OpenMP over faces for OpenSubdiv's evaluation, whose table
construction is single-threaded). Prints one line per measurement with the ratio
OpenSubdiv / g1cc (above 1: g1cc is faster) and writes the table as Markdown to
bench/out/vs_opensubdiv.md.

    python bench/bench_vs_opensubdiv.py            # every mesh (about 20 minutes)
    python bench/bench_vs_opensubdiv.py --quick    # 10k and 100k tori and Spot, under a minute
"""

import argparse
import datetime
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "bench" / "out"
EXAMPLES = ROOT / "target" / "release" / "examples"
OSD = OUT / "osd_bench"
DEFAULT_ISOLATION = 10  # Far::PatchTableFactory::Options() and its adaptive refinement

# name, how to make it (bench_mesh subcommand and argument), faces after preparation
MESHES = {
    "torus 10k": ("generate-evs", "50"),
    "torus 100k": ("generate-evs", "158"),
    "torus 1M": ("generate-evs", "500"),
    "dense 100k": ("generate-dense", "69"),
    "dense 400k": ("generate-dense", "139"),
    "Spot": ("write-prepared", str(ROOT / "tests/data/keenan/spot_quadrangulated.obj")),
    "Blub": ("write-prepared", str(ROOT / "tests/data/keenan/blub_quadrangulated.obj")),
    "car": ("write-prepared", str(ROOT / "tests/data/opensubdiv/catmark_car.obj")),
}
QUICK = ["torus 10k", "torus 100k", "Spot"]
# The Python-API rows: point sets (python_api_timing.py) and quantities (osd_bench `points`).
PYTHON_CASES = ("grouped", "random", "one")
PYTHON_CASE_NAMES = {"grouped": "8x8 per patch, grouped", "random": "the same points in random order",
                     "one": "one point per patch"}
PYTHON_QUANTITIES = ("p", "d1", "d2", "normals", "curvatures")
PYTHON_CALLS = {"p": "evaluate P", "d1": "evaluate P, Pu, Pv", "d2": "evaluate to 2nd derivatives",
                "normals": "normals", "curvatures": "curvatures"}


def run_json(command, threads):
    # numpy's OpenBLAS threads spin while idle: one thread, or they take a core from the run.
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads), OMP_NUM_THREADS=str(threads), OPENBLAS_NUM_THREADS="1")
    result = subprocess.run([str(c) for c in command], capture_output=True, text=True, env=env)
    if result.returncode != 0:
        sys.exit(f"{command[0]} failed: {result.stderr.strip()}")
    return json.loads(result.stdout)


def mesh_file(name):
    kind, argument = MESHES[name]
    path = OUT / (name.replace(" ", "_") + ".obj")
    if not path.exists():
        command = [EXAMPLES / "bench_mesh", kind, argument, path]
        subprocess.run([str(c) for c in command], check=True)
    return path


class Alternation:
    """Runs each registered command once per round, in turn (in reverse order every other
    round, so that neither program always meets the machine cold), and keeps the median per
    key."""

    def __init__(self, rounds, threads):
        self.rounds, self.threads, self.commands = rounds, threads, {}

    def add(self, key, command):
        self.commands[key] = command

    def run(self):
        results = {key: [] for key in self.commands}
        for round_ in range(self.rounds):
            keys = list(self.commands)
            for key in keys if round_ % 2 == 0 else reversed(keys):
                results[key].append(run_json(self.commands[key], self.threads))
        return {key: {field: statistics.median(r[field] for r in runs) for field in runs[0]}
                for key, runs in results.items()}


def measure(path, threads, quick):
    faces = sum(1 for line in open(path) if line.startswith("f "))
    large = faces > 200_000
    rounds, repeats = (1, 1) if quick else (2, 1) if large else (2, 3)
    ours, osd = EXAMPLES / "bench_vs_opensubdiv", OSD
    runs = Alternation(rounds, threads)
    for k in (8, 16):
        for scheme in ("acc3", "g1"):
            runs.add(f"{scheme} {k}", [ours, path, scheme, k, repeats, "time"])
        runs.add(f"osd0 {k}", [osd, path, 0, k, repeats, "time"])
    if not quick:
        runs.add("osd default 8", [osd, path, DEFAULT_ISOLATION, 8, repeats, "time"])
    runs.add("g1 tess", [ours, path, "g1", 8, repeats, "tessellate"])
    runs.add("osd0 tess", [osd, path, 0, 8, repeats, "tessellate"])
    runs.add("g1 memory", [ours, path, "g1", 8, 1, "memory"])
    runs.add("acc3 memory", [ours, path, "acc3", 8, 1, "memory"])
    runs.add("osd0 memory", [osd, path, 0, 8, 1, "memory"])
    queries = OUT / "queries" / path.stem
    point_repeats = 1 if large else 3  # each after one untimed call, on both sides
    # Each point set's Python run beside OpenSubdiv's runs on it, so that both sides of a ratio
    # meet the machine within seconds of each other (its slow spells last minutes). Every
    # Python run writes the point sets the OpenSubdiv runs read; the first is registered first.
    python = [sys.executable, ROOT / "bench" / "python_api_timing.py", path, queries, point_repeats]
    for case in PYTHON_CASES:
        runs.add(f"python {case}", python + [case])
        for quantity in PYTHON_QUANTITIES:
            runs.add(f"osd {case} {quantity}", [osd, path, 0, 8, point_repeats, "points", queries / f"{case}.bin", quantity])
    runs.add("python rest", python + ["rest"])
    runs.add("osd update-d1", [osd, path, 0, 8, point_repeats, "points", queries / "grouped.bin", "update-d1"])
    r = runs.run()
    ns = lambda result, k: 1e9 * result["evaluation_s"] / (faces * k * k)
    rows = [
        ("build ACC3 (topology + surface) vs isolation 0, s", r["acc3 8"]["build_s"], r["osd0 8"]["build_s"]),
        ("build G1 (topology + surface) vs isolation 0, s", r["g1 8"]["build_s"], r["osd0 8"]["build_s"]),
        ("build ACC3 (surface of a mesh) vs isolation 0, s", r["acc3 8"]["surface_s"], r["osd0 8"]["build_s"]),
        ("build G1 (surface of a mesh) vs isolation 0, s", r["g1 8"]["surface_s"], r["osd0 8"]["build_s"]),
    ]
    if not quick:
        rows.append((f"build G1 (topology + surface) vs default (isolation {DEFAULT_ISOLATION}), s",
                     r["g1 8"]["build_s"], r["osd default 8"]["build_s"]))
    rows += [
        ("evaluation P, Pu, Pv, 8x8, ns per point", ns(r["g1 8"], 8), ns(r["osd0 8"], 8)),
        ("evaluation P, Pu, Pv, 16x16, ns per point", ns(r["g1 16"], 16), ns(r["osd0 16"], 16)),
    ]
    if not quick:
        rows.append((f"evaluation 8x8 vs default (isolation {DEFAULT_ISOLATION}), ns per point",
                     ns(r["g1 8"], 8), ns(r["osd default 8"], 8)))
    rows += [
        ("move + evaluation 16x16, s", r["g1 16"]["reevaluation_s"], r["osd0 16"]["reevaluation_s"]),
        ("tessellation 8x8 with normals, s", r["g1 tess"]["tessellation_s"], r["osd0 tess"]["tessellation_s"]),
        ("peak memory, read + build G1 vs isolation 0, MiB", r["g1 memory"]["peak_bytes"] / 2**20,
         r["osd0 memory"]["peak_bytes"] / 2**20),
        ("peak memory, read + build ACC3 vs isolation 0, MiB", r["acc3 memory"]["peak_bytes"] / 2**20,
         r["osd0 memory"]["peak_bytes"] / 2**20),
    ]
    py = {key: value for part in (*PYTHON_CASES, "rest") for key, value in r[f"python {part}"].items()}
    for case in PYTHON_CASES:
        points = py["points one"] if case == "one" else py["points grouped"]
        for quantity in PYTHON_QUANTITIES:
            rows.append((f"Python {PYTHON_CALLS[quantity]}, {PYTHON_CASE_NAMES[case]}, ns per point",
                         1e9 * py[f"{case} {quantity}"] / points, 1e9 * r[f"osd {case} {quantity}"]["seconds"] / points))
    grouped = py["points grouped"]
    kernel = ns(r["g1 8"], 8)
    # The kernel row above sums the grid of every patch, in order, in a buffer that stays in
    # cache; grid_selection_s sums those of the patches Python evaluates (every s-th, to keep
    # its arrays within a million points; on a large mesh they meet vertices that no patch
    # before them brought near the core), grid_arrays_s evaluates them into arrays as the
    # bindings do.
    assert r["g1 8"]["grid_arrays_points"] == grouped, "the Rust and Python grids select the same patches"
    arrays = 1e9 * r["g1 8"]["grid_arrays_s"] / grouped
    rows += [
        ("Python evaluate_grid(8, derivatives=1) vs OpenSubdiv grouped, ns per point", 1e9 * py["grid d1"] / grouped,
         1e9 * r["osd grouped d1"]["seconds"] / grouped),
        ("Python evaluate_grid(8, derivatives=1) vs the Rust grid kernel (ratio >= 0.67 is within 1.5x), ns per point",
         1e9 * py["grid d1"] / grouped, kernel),
        ("Python evaluate_grid(8, derivatives=1, out=previous) vs the Rust grid kernel, ns per point",
         1e9 * py["grid d1 out"] / grouped, kernel),
        ("Python evaluate_grid(8, derivatives=1) vs the Rust grid kernel on the same patches, ns per point",
         1e9 * py["grid d1"] / grouped, 1e9 * r["g1 8"]["grid_selection_s"] / grouped),
        ("Python evaluate_grid(8, derivatives=1) vs the Rust evaluate_grids into arrays, ns per point",
         1e9 * py["grid d1"] / grouped, arrays),
        ("Python evaluate_grid(8, derivatives=1, out=previous) vs the Rust evaluate_grids into arrays, ns per point",
         1e9 * py["grid d1 out"] / grouped, arrays),
        ("Python tessellate(8, curvatures=False) vs tessellation 8x8 with normals, s", py["tessellate"],
         r["osd0 tess"]["tessellation_s"]),
        ("Python tessellate(8) with Gauss and mean curvature vs tessellation with normals, s",
         py["tessellate curvatures"], r["osd0 tess"]["tessellation_s"]),
        ("Python update + evaluate(P, Pu, Pv), grouped points, s", py["update-d1"], r["osd update-d1"]["seconds"]),
        ("Python update + evaluate(P, Pu, Pv, out=previous), grouped points, s", py["update-d1 out"],
         r["osd update-d1"]["seconds"]),
    ]
    return faces, rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="10k and 100k tori and Spot, one repetition")
    parser.add_argument("--meshes", help="comma-separated subset of: " + ", ".join(MESHES))
    parser.add_argument("--threads", default="1,2", help="thread counts to run (default 1,2)")
    args = parser.parse_args()
    if not Path("/usr/include/opensubdiv/far/patchTable.h").exists() or shutil.which("g++") is None:
        print("OpenSubdiv (libosd-dev) and g++ are needed (scripts/install-system-packages.sh installs them)",
              file=sys.stderr)
        return 1
    OUT.mkdir(parents=True, exist_ok=True)
    subprocess.run(["g++", "-O2", "-std=c++17", "-fopenmp", "-o", str(OSD),
                    str(ROOT / "bench" / "opensubdiv" / "osd_bench.cpp"), "-losdCPU"], check=True)
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "g1cc", "--example", "bench_mesh",
                    "--example", "bench_vs_opensubdiv"], cwd=ROOT, check=True)
    names = args.meshes.split(",") if args.meshes else (QUICK if args.quick else list(MESHES))
    unknown = [n for n in names if n not in MESHES]
    if unknown:
        parser.error(f"unknown meshes {unknown}; known: {', '.join(MESHES)}")
    thread_counts = [int(t) for t in args.threads.split(",")]
    header = f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} cores, {datetime.date.today()}"
    print(header)
    print(f"{'mesh':<22}{'threads':>8}  {'step':<62}{'g1cc':>10}{'OpenSubdiv':>12}{'OSD/g1cc':>10}")
    results = {}  # (mesh, faces, step) -> {threads: (g1cc, OpenSubdiv)}
    for name in names:
        path = mesh_file(name)
        for threads in thread_counts:
            faces, rows = measure(path, threads, args.quick)
            for step, ours, theirs in rows:
                print(f"{name:<22}{threads:>8}  {step:<62}{ours:>10.4g}{theirs:>12.4g}{theirs / ours:>10.2f}", flush=True)
                results.setdefault((name, faces, step), {})[threads] = (ours, theirs)
    columns = "".join(f" g1cc, {t} thread{'s' if t > 1 else ''} | OpenSubdiv | ratio |" for t in thread_counts)
    table = [header, "", f"| mesh | step |{columns}", "|---|---|" + "---:|---:|---:|" * len(thread_counts)]
    for (name, faces, step), by_threads in results.items():
        cells = "".join(f" {ours:.4g} | {theirs:.4g} | {theirs / ours:.2f} |" for ours, theirs in by_threads.values())
        face_count = f"{faces:,}".replace(",", " ")
        table.append(f"| {name} ({face_count} faces) | {step} |{cells}")
    (OUT / ("vs_opensubdiv_quick.md" if args.quick else "vs_opensubdiv.md")).write_text("\n".join(table) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
