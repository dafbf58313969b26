"""Evaluation through the public Python API: any point order gives the same bits, grids equal
their points, outputs are fresh arrays of the documented shapes, the GIL is released while the
points are evaluated, and bad queries are refused before anything is computed."""

import threading
from pathlib import Path

import numpy as np
import pytest

import g1cc
from conftest import DATA

RNG = np.random.default_rng(16)


@pytest.fixture(scope="module")
def spot():
    return g1cc.build(g1cc.read_mesh(g1cc.default_mesh_path()), "g1")


def grid_points(patch_count, k):
    t = np.arange(k) / (k - 1)
    return (np.repeat(np.arange(patch_count), k * k), np.tile(np.repeat(t, k), patch_count),
            np.tile(np.tile(t, k), patch_count))


@pytest.mark.parametrize("derivatives", [0, 1, 2])
def test_shuffled_points_give_the_bits_of_grouped_points(spot, derivatives):
    ids, u, v = grid_points(spot.patch_count, 4)
    order = RNG.permutation(ids.size)
    grouped = spot.evaluate(ids, u, v, derivatives)
    shuffled = spot.evaluate(ids[order], u[order], v[order], derivatives)
    assert list(grouped) == ["P", "Pu", "Pv", "Puu", "Puv", "Pvv"][:[1, 3, 6][derivatives]]
    for key in grouped:
        assert grouped[key].shape == (ids.size, 3) and grouped[key].dtype == np.float64
        np.testing.assert_array_equal(shuffled[key], grouped[key][order])


def test_one_point_per_patch_and_normals_and_curvatures_in_any_order(spot):
    ids = np.arange(spot.patch_count)
    u, v = RNG.random(ids.size), RNG.random(ids.size)
    order = RNG.permutation(ids.size)
    np.testing.assert_array_equal(spot.normals(ids[order], u[order], v[order]), spot.normals(ids, u, v)[order])
    a, b = spot.curvatures(ids, u, v), spot.curvatures(ids[order], u[order], v[order])
    for key in ("gauss", "mean", "k1", "k2", "direction1", "direction2"):
        np.testing.assert_array_equal(b[key], a[key][order])
    # Normals are unit and perpendicular to both tangents (an independent property).
    d = spot.evaluate(ids, u, v, 1)
    n = spot.normals(ids, u, v)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-14)
    scale = np.linalg.norm(d["Pu"], axis=1) * np.linalg.norm(d["Pv"], axis=1)
    assert np.abs(np.einsum("ij,ij->i", n, d["Pu"])).max() <= 1e-13 * scale.max()


def test_evaluate_grid_equals_evaluate_at_its_points(spot):
    k = 5
    ids, u, v = grid_points(spot.patch_count, k)
    grid = spot.evaluate_grid(k, derivatives=2)
    points = spot.evaluate(ids, u, v, 2)
    for key in points:
        assert grid[key].shape == (spot.patch_count, k, k, 3)
        np.testing.assert_array_equal(grid[key].reshape(-1, 3), points[key])
    chosen = np.array([7, 3, 3, spot.patch_count - 1])
    some = spot.evaluate_grid(k, chosen, derivatives=1)
    np.testing.assert_array_equal(some["Pv"], grid["Pv"][chosen])
    np.testing.assert_array_equal(spot.normals_grid(k, chosen).reshape(-1, 3),
                                  spot.normals(np.repeat(chosen, k * k), u[:k * k * 4], v[:k * k * 4]))
    curvatures = spot.curvatures_grid(k)
    np.testing.assert_array_equal(curvatures["gauss"].reshape(-1), spot.curvatures(ids, u, v)["gauss"])
    centre = spot.evaluate_grid(1, [0])["P"]
    np.testing.assert_array_equal(centre[0, 0, 0], spot.evaluate([0], [0.5], [0.5])["P"][0])


def test_control_net_is_one_patch_of_control_points(spot):
    points, offsets = spot.control_points()
    for patch in (0, 1, int(np.argmax(spot.degrees)), spot.patch_count - 1):
        d = int(spot.degrees[patch])
        net = spot.control_net(patch)
        assert net.shape == (d + 1, d + 1, 3)
        np.testing.assert_array_equal(net.reshape(-1, 3), points[offsets[patch]:offsets[patch + 1]])
    with pytest.raises(IndexError, match="out of range"):
        spot.control_net(spot.patch_count)
    with pytest.raises(TypeError, match="integer"):
        spot.control_net(0.7)


def test_tessellation_without_curvature_and_in_float32(spot):
    full = spot.tessellate(4)
    plain = spot.tessellate(4, curvatures=False)
    single = spot.tessellate(4, curvatures=False, dtype=np.float32)
    assert plain.gauss is None and plain.mean is None
    np.testing.assert_array_equal(plain.positions, full.positions)
    np.testing.assert_array_equal(plain.normals, full.normals)
    np.testing.assert_array_equal(plain.triangles, full.triangles)
    assert single.positions.dtype == np.float32 and single.uv.dtype == np.float32
    np.testing.assert_array_equal(single.positions, full.positions.astype(np.float32))
    np.testing.assert_array_equal(single.normals, full.normals.astype(np.float32))
    ids, u, v = grid_points(spot.patch_count, 4)
    np.testing.assert_array_equal(full.positions, spot.evaluate(ids, u, v)["P"])
    with pytest.raises(ValueError, match="dtype"):
        spot.tessellate(4, dtype=np.int32)


def test_evaluation_releases_the_gil(spot):
    # A Python thread counting while one call evaluates a million points: with the GIL held for
    # the whole call it could not count at all during it.
    ids = RNG.integers(0, spot.patch_count, 1_000_000)
    u, v = RNG.random(ids.size), RNG.random(ids.size)
    counted, stop = [0], threading.Event()

    def count():
        while not stop.is_set():
            counted[0] += 1

    worker = threading.Thread(target=count)
    worker.start()
    try:
        for _ in range(3):
            before = counted[0]
            spot.evaluate(ids, u, v, 2)
            during = counted[0] - before
            if during > 0:
                break
    finally:
        stop.set()
        worker.join()
    assert during > 0


@pytest.mark.parametrize("ids, u, error, match", [
    ([0, 10**9], [0.5, 0.5], IndexError, "point 1: patch id 1000000000 is out of range"),
    ([0, -3], [0.5, 0.5], IndexError, "point 1: patch id -3 is out of range"),
    ([0, 1], [0.5, np.nan], ValueError, r"point 1: parameters must lie in \[0, 1\], found NaN"),
    ([0.0, 0.7], [0.5, 0.5], TypeError, "patch_ids must be integers"),
    ([0, 1], [0.5 + 0j, 0.5], TypeError, "u must be real numbers"),
    (np.array([0, 2**63], dtype=np.uint64), [0.5, 0.5], IndexError, "out of range"),
])
def test_bad_queries_name_the_point(spot, ids, u, error, match):
    with pytest.raises(error, match=match):
        spot.evaluate(ids, u, [0.5, 0.5])


def test_bad_grid_and_derivative_arguments(spot):
    with pytest.raises(ValueError, match="derivatives must be 0, 1 or 2"):
        spot.evaluate([0], [0.5], [0.5], 3)
    with pytest.raises(ValueError, match="samples must be at least 1"):
        spot.evaluate_grid(0)
    with pytest.raises(ValueError, match="at most"):
        spot.evaluate_grid(2**20)
    with pytest.raises(IndexError, match="out of range"):
        spot.evaluate_grid(2, [spot.patch_count])
    with pytest.raises(ValueError, match="samples must be at least 2"):
        spot.tessellate(1)


def test_out_arrays_are_written_and_returned(spot):
    ids, u, v = grid_points(spot.patch_count, 3)
    fresh = spot.evaluate(ids, u, v, 1)
    out = {key: np.full_like(array, np.nan) for key, array in fresh.items()}
    written = spot.evaluate(ids, u, v, 1, out=out)
    for key in fresh:
        assert written[key] is out[key]
        np.testing.assert_array_equal(out[key], fresh[key])
    grid = spot.evaluate_grid(3, derivatives=2)
    grid_out = {key: np.zeros_like(array) for key, array in grid.items()}
    assert spot.evaluate_grid(3, derivatives=2, out=grid_out)["Pvv"] is grid_out["Pvv"]
    for key in grid:
        np.testing.assert_array_equal(grid_out[key], grid[key])


def test_fresh_outputs_are_separate_full_arrays(spot):
    # One call's outputs are cut from one allocation: each must be its own C-contiguous,
    # writeable array, overlapping no other, and hold its own quantity in full.
    ids, u, v = grid_points(spot.patch_count, 3)
    results = [spot.evaluate(ids, u, v, 2), spot.curvatures(ids, u, v), spot.evaluate_grid(3, derivatives=2),
               spot.curvatures_grid(3)]
    for result in results:
        arrays = list(result.values())
        for i, array in enumerate(arrays):
            assert array.flags.c_contiguous and array.flags.writeable and array.dtype == np.float64
            assert all(not np.shares_memory(array, other) for other in arrays[i + 1:])
    second = spot.evaluate(ids, u, v, 2)
    for order in (0, 1):
        for key, array in spot.evaluate(ids, u, v, order).items():
            np.testing.assert_array_equal(array, second[key])
    curvatures = results[1]
    np.testing.assert_array_equal(curvatures["direction2"], spot.curvatures(ids, u, v)["direction2"])
    np.testing.assert_allclose(curvatures["gauss"], curvatures["k1"] * curvatures["k2"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(curvatures["mean"], (curvatures["k1"] + curvatures["k2"]) / 2, rtol=1e-9, atol=1e-12)
    # A fresh result can be written into again (its arrays share a base, not memory), and
    # writing into one of its arrays changes no other.
    again = spot.evaluate(ids, u, v, 2, out=second)
    assert again["Pvv"] is second["Pvv"]
    second["P"][:] = np.nan
    assert np.isfinite(second["Pu"]).all() and np.isfinite(second["Pvv"]).all()
    for dtype in (np.float64, np.float32):
        mesh = spot.tessellate(3, dtype=dtype)
        arrays = [mesh.positions, mesh.normals, mesh.gauss, mesh.mean, mesh.patch_ids, mesh.uv, mesh.triangles]
        for i, array in enumerate(arrays):
            assert array.flags.c_contiguous and array.flags.writeable
            assert all(not np.shares_memory(array, other) for other in arrays[i + 1:])
    # No points: empty arrays of the documented shapes, which can be written into again.
    none = np.array([], dtype=np.int64), np.array([]), np.array([])
    for order in (0, 1, 2):
        empty = spot.evaluate(*none, order)
        assert [array.shape for array in empty.values()] == [(0, 3)] * [1, 3, 6][order]
        assert spot.evaluate(*none, order, out=empty)["P"] is empty["P"]
    assert [array.shape for array in spot.curvatures(*none).values()] == [(0,)] * 4 + [(0, 3)] * 2


def test_large_outputs_are_recycled_only_once_no_array_holds_them(spot):
    # Outputs of 32 MiB to 256 MiB (here 600 000 points of curvatures, 80 bytes a point: 48 MB)
    # go to a pool of the two blocks freed last when their last array is freed, for a later
    # call of that size or a quarter less. A block must never be handed out again while a view
    # of it lives, and a reused block must hold exactly what a fresh one would.
    recycled = g1cc._core._recycled_output_blocks
    n = 600_000
    queries = [(RNG.integers(0, spot.patch_count, n), RNG.random(n), RNG.random(n)) for _ in range(3)]
    first = spot.curvatures(*queries[0])
    expected = {key: array.copy() for key, array in first.items()}
    kept = first["direction1"][1000:1010]
    del first
    results = [spot.curvatures(*query) for query in queries[1:]]
    del results
    # The view still holds the first block, unchanged by the calls after it.
    np.testing.assert_array_equal(kept, expected["direction1"][1000:1010])
    pool = recycled()
    assert len(pool) == 2 and all(80 * n <= size <= 100 * n for size in pool)
    again = spot.curvatures(*queries[0])
    assert len(recycled()) == 1  # one block taken
    del kept  # frees the first block into the pool
    assert len(recycled()) == 2
    for key in expected:
        np.testing.assert_array_equal(again[key], expected[key])
    del again
    # Larger than the pool keeps (345 MB), smaller than 32 MiB (31.7 MB), or more than a
    # quarter smaller than what the pool holds (34 MB): none takes a block, and the blocks of
    # the first two are freed as any array is.
    pool = recycled()
    reference = spot.evaluate(*[q[:1000] for q in queries[0]], 2)["Pvv"]
    for points in (4 * n, 220_000, 236_000):
        result = spot.evaluate(*[np.resize(q, points) for q in queries[0]], 2)
        assert recycled() == pool
        np.testing.assert_array_equal(result["Pvv"][:1000], reference)
        del result
    assert recycled()[-1] == 144 * 236_000
    # Arrays of other element types cut from a recycled block: float32 positions, normals and
    # uv (2 928 patches × 20² samples, 37 MB) and int64 patch ids and triangles (60 MB).
    positions = spot.tessellate(20, curvatures=False, dtype=np.float32).positions.copy()
    pool = recycled()
    reused = spot.tessellate(20, curvatures=False, dtype=np.float32)
    assert len(recycled()) == 0 and 32 * 1_171_200 in pool
    np.testing.assert_array_equal(reused.positions, positions)
    assert reused.triangles.max() == reused.positions.shape[0] - 1


def test_out_arrays_that_alias_or_do_not_fit_are_refused(spot):
    ids = np.arange(4)
    u = np.full(4, 0.5)
    out = spot.evaluate(ids, u, u, 1)
    with pytest.raises(ValueError, match="already borrowed"):
        spot.evaluate(ids, u, u, 1, out={"P": out["P"], "Pu": out["P"], "Pv": out["Pv"]})
    with pytest.raises(ValueError, match="missing Pv"):
        spot.evaluate(ids, u, u, 1, out={"P": out["P"], "Pu": out["Pu"]})
    with pytest.raises(ValueError, match="out must be a dict of arrays keyed P, Pu, Pv .* not list"):
        spot.evaluate(ids, u, u, 1, out=list(out.values()))
    with pytest.raises(ValueError, match="out must be a dict .* not ndarray"):
        spot.evaluate_grid(2, derivatives=0, out=np.zeros((spot.patch_count, 2, 2, 3)))
    with pytest.raises(ValueError, match="shape"):
        spot.evaluate(ids[:2], u[:2], u[:2], 1, out=out)
    with pytest.raises(ValueError, match="C-contiguous float64"):
        spot.evaluate(ids, u, u, 0, out={"P": np.zeros((3, 4))[:, :3]})
    # An output that is also an input (u lives inside P's memory) is refused, not raced.
    buffer = np.zeros((4, 3))
    with pytest.raises(ValueError, match="borrowed"):
        spot.evaluate(ids, buffer.reshape(-1)[:4], u, 0, out={"P": buffer})


PORTABLE_SCRIPT = r'''
import sys
import numpy as np
import g1cc
mesh = g1cc.read_mesh(sys.argv[1])
surface = g1cc.build(mesh, "g1")
rng = np.random.default_rng(11)
count = surface.patch_count
scattered = rng.integers(0, count, 5000)
grouped = np.repeat(np.arange(count), 7)
lone = np.arange(count)
results = {"points": surface.control_points()[0]}
for name, ids in (("scattered", scattered), ("grouped", grouped), ("lone", lone)):
    u, v = rng.uniform(0, 1, (2, ids.size))
    for key, value in surface.evaluate(ids, u, v, derivatives=2).items():
        results[f"{name}_{key}"] = value
    results[f"{name}_normals"] = surface.normals(ids, u, v)
    for key, value in surface.curvatures(ids, u, v).items():
        results[f"{name}_{key}"] = value
for key, value in surface.evaluate_grid(5, derivatives=2).items():
    results[f"grid_{key}"] = value
for key, value in surface.curvatures_grid(5).items():
    results[f"grid_curvature_{key}"] = value
for curvatures in (True, False):
    tessellation = surface.tessellate(4, curvatures=curvatures)
    results[f"tessellation_{curvatures}_positions"], results[f"tessellation_{curvatures}_normals"] = tessellation.positions, tessellation.normals
    if curvatures:
        results["tessellation_gauss"], results["tessellation_mean"] = tessellation.gauss, tessellation.mean
np.savez(sys.argv[2], **results)
'''


def test_portable_kernels_give_the_bits_of_the_avx2_kernels(tmp_path):
    # The AVX2 kernels (the smoothing operator, grids, scattered and lone points) run wherever
    # the CPU has AVX2; the portable ones only where it has not. G1CC_PORTABLE_KERNELS picks
    # the portable ones: both must give the same bits on every path.
    import os
    import subprocess
    import sys

    if "avx2" not in Path("/proc/cpuinfo").read_text():
        pytest.skip("this CPU has no AVX2: the portable kernels are the only ones it runs")
    script = tmp_path / "kernels.py"
    script.write_text(PORTABLE_SCRIPT)
    mesh = DATA / "keenan" / "spot_quadrangulated.obj"
    outputs = {}
    for name, portable in (("avx2", "0"), ("portable", "1")):
        environment = {**os.environ, "G1CC_PORTABLE_KERNELS": portable}
        subprocess.run([sys.executable, str(script), str(mesh), str(tmp_path / f"{name}.npz")], env=environment,
                       check=True, timeout=300)
        outputs[name] = np.load(tmp_path / f"{name}.npz")
    # points; per case 6 derivatives, normals, 6 curvature arrays; the grid's 6 and 6; two
    # tessellations' positions and normals, and the Gauss and mean curvature of one.
    assert len(outputs["avx2"].files) == 1 + 3 * (6 + 1 + 6) + 6 + 6 + 2 * 2 + 2
    for key in outputs["avx2"].files:
        np.testing.assert_array_equal(outputs["avx2"][key], outputs["portable"][key], err_msg=key)
