#!/usr/bin/env python3
"""The g1cc side of the Python-API rows of bench/bench_vs_opensubdiv.py: times the public calls
as a user makes them (`g1cc.read_mesh`, `g1cc.build`, then `Surface.evaluate`, `normals`,
`curvatures`, `evaluate_grid`, `tessellate`, `update`), in a process of its own so that
RAYON_NUM_THREADS (set by the caller) fixes the thread count.

    python bench/python_api_timing.py MESH.obj QUERY_DIR REPEATS [PART]

PART (default: all) is one point set, grouped, random or one, or "rest" (grids, tessellation,
update): bench_vs_opensubdiv.py times each part right before OpenSubdiv's runs on the same
points, so that both sides of a ratio meet the machine within seconds of each other.
MESH.obj meets the paper's precondition (built with prepare=False, G1 CS-S). Writes the point
sets of the three cases into QUERY_DIR (for osd_bench's `points` mode: int64 n, then n int32
faces, n float64 u, n float64 v):
- grouped: an 8x8 grid on every s-th face, patch by patch, s the smallest stride that keeps
  the set within POINT_BUDGET points (every face up to 15 625 faces);
- random: the same points in a random order;
- one: one random point on every patch, in patch order.
Prints one JSON object: {"<case> <quantity>": seconds, ...} (medians of REPEATS runs or more, see median_time), with
quantities p, d1, d2, normals, curvatures, and "grid d1" (evaluate_grid(8, derivatives=1) on the
same faces; "grid d1 out": into the arrays of the previous call), "tessellate" / "tessellate curvatures" (8x8 per patch, normals only / with Gauss
and mean curvature), "update-d1" (update(moved vertices) then evaluate the grouped points; "update-d1 out": into the
previous result's arrays, as a re-evaluation loop does).
"""

import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import g1cc

K = 8
POINT_BUDGET = 1_000_000


MIN_TIMED_SECONDS = 0.2
# Enough that the shortest calls of the harness (Spot, one point per patch, 57 us) are timed over
# MIN_TIMED_SECONDS too: at 200 runs they took 11 ms, which one slow spell of a shared machine covers.
MAX_RUNS = 5000


def median_time(repeats, call):
    """Median of at least REPEATS timed calls after one untimed call (the first scattered query
    on a surface also keeps its grids and irregular nets, as OpenSubdiv's build keeps its patch
    table; osd_bench warms up the same way), and of more, up to MAX_RUNS, until the timed calls
    add up to MIN_TIMED_SECONDS: a sub-millisecond call timed three times on a shared machine
    moves by 2x between runs. osd_bench's `median_of_enough` follows the same rule."""
    call()
    times, total = [], 0.0
    while len(times) < max(1, repeats) or (total < MIN_TIMED_SECONDS and len(times) < MAX_RUNS):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
        total += times[-1]
    return statistics.median(times)


def write_query(path, ids, u, v):
    with open(path, "wb") as f:
        f.write(np.int64(ids.size).tobytes())
        f.write(ids.astype(np.int32).tobytes())
        f.write(np.ascontiguousarray(u, dtype=np.float64).tobytes())
        f.write(np.ascontiguousarray(v, dtype=np.float64).tobytes())


def main() -> int:
    mesh_path, query_dir, repeats = sys.argv[1], Path(sys.argv[2]), int(sys.argv[3])
    part = sys.argv[4] if len(sys.argv) > 4 else "all"
    if part not in ("all", "grouped", "random", "one", "rest"):
        sys.exit(f"unknown part {part!r}: all, grouped, random, one or rest")
    mesh = g1cc.read_mesh(mesh_path)
    surface = g1cc.build(mesh, "g1", prepare=False)
    count = surface.patch_count
    faces = np.arange(0, count, -(-count * K * K // POINT_BUDGET))
    t = np.arange(K) / (K - 1)
    grouped = (np.repeat(faces, K * K), np.tile(np.repeat(t, K), faces.size), np.tile(np.tile(t, K), faces.size))
    rng = np.random.default_rng(2026)
    order = rng.permutation(grouped[0].size)
    cases = {
        "grouped": grouped,
        "random": tuple(np.ascontiguousarray(a[order]) for a in grouped),
        "one": (np.arange(count), rng.random(count), rng.random(count)),
    }
    query_dir.mkdir(parents=True, exist_ok=True)
    results = {}
    for case, (ids, u, v) in cases.items():
        write_query(query_dir / f"{case}.bin", ids, u, v)
        if part not in ("all", case):
            continue
        results[f"{case} p"] = median_time(repeats, lambda: surface.evaluate(ids, u, v, 0))
        results[f"{case} d1"] = median_time(repeats, lambda: surface.evaluate(ids, u, v, 1))
        results[f"{case} d2"] = median_time(repeats, lambda: surface.evaluate(ids, u, v, 2))
        results[f"{case} normals"] = median_time(repeats, lambda: surface.normals(ids, u, v))
        results[f"{case} curvatures"] = median_time(repeats, lambda: surface.curvatures(ids, u, v))
    results["points grouped"] = int(grouped[0].size)
    results["points one"] = int(count)
    if part not in ("all", "rest"):
        print(json.dumps(results))
        return 0
    selection = None if faces.size == count else faces
    results["grid d1"] = median_time(repeats, lambda: surface.evaluate_grid(K, selection, derivatives=1))
    reused = surface.evaluate_grid(K, selection, derivatives=1)
    results["grid d1 out"] = median_time(repeats, lambda: surface.evaluate_grid(K, selection, derivatives=1, out=reused))
    results["tessellate"] = median_time(repeats, lambda: surface.tessellate(K, curvatures=False))
    results["tessellate curvatures"] = median_time(repeats, lambda: surface.tessellate(K))
    moved = surface.mesh.vertices * np.array([1.01, 1.0, 1.0])
    ids, u, v = grouped

    def update_and_evaluate():
        surface.update(moved)
        surface.evaluate(ids, u, v, 1)

    results["update-d1"] = median_time(repeats, update_and_evaluate)
    previous = surface.evaluate(ids, u, v, 1)

    def update_and_evaluate_again():
        surface.update(moved)
        surface.evaluate(ids, u, v, 1, out=previous)

    results["update-d1 out"] = median_time(repeats, update_and_evaluate_again)
    print(json.dumps(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
