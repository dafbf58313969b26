"""Batch conversion on Dask (`g1cc.batch`, `g1cc batch`): the same rows from a LocalCluster of
two workers, an existing scheduler reached by address, and Dask's synchronous scheduler; bad
meshes become rows with errors; reruns skip what is up to date; the Parquet and CSV summaries
hold the same table."""

import csv
import json
import os
import subprocess
import sys
import time

import pytest

from conftest import DATA, SHARED_MESHES, require_module

dask = require_module("dask")
distributed = require_module("distributed")
pq = require_module("pyarrow.parquet")

from g1cc import batch  # noqa: E402

# Where each test mesh goes among the inputs: one name in two folders, and a broken file.
LAYOUT = {"b/ev_valence5_carpet.obj": "gismo/ev_valence5_carpet.obj", "a/polycube.obj": "gismo/bitorus.obj",
          "b/polycube.obj": "gismo/polycube.obj", "a/catmark_tent_creases0.obj": "opensubdiv/catmark_tent_creases0.obj",
          "a/catmark_fan.obj": "opensubdiv/catmark_fan.obj", "b/spot_quadrangulated.obj": "keenan/spot_quadrangulated.obj"}


def comparable(rows):
    """The rows without what differs between runs (time; the output folder)."""
    return [{k: v for k, v in row.items() if k not in ("seconds", "outputs")} for row in rows]


@pytest.fixture
def inputs(tmp_path):
    """Copies of some test meshes (LAYOUT) and b/broken.obj, whose face names vertex 7 of 3."""
    folder = tmp_path / "in"
    for target, name in LAYOUT.items():
        (folder / target).parent.mkdir(parents=True, exist_ok=True)
        (folder / target).write_bytes((DATA / name).read_bytes())
    (folder / "b" / "broken.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 7\n")
    return folder


def test_cluster_and_synchronous_runs_give_the_same_summary(inputs, tmp_path):
    serial = batch.convert(str(inputs / "**" / "*.obj"), tmp_path / "serial", formats="step,glb",
                           scheduler="synchronous", progress=False)
    parallel = batch.convert(str(inputs / "**" / "*.obj"), tmp_path / "parallel", formats="step,glb", workers=2,
                             progress=False)
    assert comparable(serial) == comparable(parallel)
    assert [row["input"] for row in serial] == sorted(row["input"] for row in serial)
    by_name = {os.path.relpath(row["input"], inputs): row for row in serial}
    assert set(by_name) == set(LAYOUT) | {"b/broken.obj"}
    broken = by_name["b/broken.obj"]
    assert broken["status"] == "failed" and broken["error"].startswith("MeshReadError: ")
    assert "broken.obj:4: face index 7 is out of range" in broken["error"] and broken["outputs"] == ""
    assert by_name["a/catmark_fan.obj"]["error"].startswith("NonManifoldError: ")
    spot = by_name["b/spot_quadrangulated.obj"]
    assert spot["status"] == "converted" and spot["patches"] == 2928 and spot["biquintic_patches"] > 0
    assert spot["bicubic_patches"] + spot["biquintic_patches"] == spot["patches"]
    assert spot["normal_angle_max_deg"] < 1e-8 and spot["normal_jump_l2"] < 1e-9
    # Inputs of one name in two folders keep their folders below the output folder.
    for row in parallel:
        for output in filter(None, row["outputs"].split(";")):
            assert os.path.getsize(output) > 0
    assert (tmp_path / "parallel" / "a" / "polycube.step").exists() and (tmp_path / "parallel" / "b" / "polycube.step").exists()
    tent = by_name["a/catmark_tent_creases0.obj"]
    assert tent["crease_edges"] > 0 and tent["warnings"] == ""


def test_a_running_scheduler_is_reached_by_address(inputs, tmp_path):
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster:
        rows = batch.convert([inputs / "b" / "ev_valence5_carpet.obj", inputs / "a" / "polycube.obj"], tmp_path / "out",
                             scheduler=cluster.scheduler_address, progress=False)
    assert [row["status"] for row in rows] == ["converted", "converted"]


def test_reruns_skip_up_to_date_meshes_and_redo_changed_and_failed_ones(inputs, tmp_path):
    out = tmp_path / "out"
    first = batch.convert(str(inputs / "**" / "*.obj"), out, scheduler="synchronous", progress=False)
    again = batch.convert(str(inputs / "**" / "*.obj"), out, scheduler="synchronous", progress=False)
    status = {os.path.basename(r["input"]) + r["input"][-20:]: r["status"] for r in again}
    assert sorted(set(status.values())) == ["failed", "up to date"]
    assert comparable([r for r in again if r["status"] != "failed"]) == \
        [{**r, "status": "up to date"} for r in comparable([r for r in first if r["status"] != "failed"])]
    carpet = inputs / "b" / "ev_valence5_carpet.obj"
    later = time.time() + 5
    os.utime(carpet, (later, later))
    third = batch.convert(str(inputs / "**" / "*.obj"), out, scheduler="synchronous", progress=False)
    assert {r["input"]: r["status"] for r in third}[str(carpet)] == "converted"
    forced = batch.convert(str(inputs / "**" / "*.obj"), out, scheduler="synchronous", progress=False, force=True)
    assert {r["status"] for r in forced} == {"converted", "failed"}


def test_parquet_and_csv_summaries_hold_the_same_table(inputs, tmp_path):
    rows = batch.convert(str(inputs / "b" / "*.obj"), tmp_path / "out", scheduler="synchronous", progress=False)
    table = pq.read_table(tmp_path / "out" / "summary.parquet")
    assert table.column_names == list(batch.COLUMNS)
    assert table.to_pylist() == rows
    with open(tmp_path / "out" / "summary.csv", newline="") as file:
        records = list(csv.DictReader(file))
    assert [r["input"] for r in records] == [r["input"] for r in rows]
    assert [r["status"] for r in records] == [r["status"] for r in rows]
    assert [float(r["seconds"]) for r in records] == pytest.approx([r["seconds"] for r in rows])


def test_bad_arguments_are_clear_errors(inputs, tmp_path):
    with pytest.raises(FileNotFoundError, match="nonesuch/\\*.obj: no mesh file matches"):
        batch.convert(str(inputs / "nonesuch" / "*.obj"), tmp_path)
    with pytest.raises(ValueError, match="unknown output format dwg"):
        batch.convert(str(inputs / "b" / "*.obj"), tmp_path, formats="step,dwg")
    with pytest.raises(ValueError, match="unknown scheme"):
        batch.convert(str(inputs / "b" / "*.obj"), tmp_path, scheme="loop")


def test_cli_batch_prints_a_summary_and_exits_1_when_a_mesh_failed(inputs, tmp_path):
    run = subprocess.run([sys.executable, "-m", "g1cc.cli", "batch", str(inputs / "b" / "*.obj"), "-o", str(tmp_path / "out"),
                          "--format", "glb", "--scheduler", "synchronous", "--json"], capture_output=True, text=True)
    assert run.returncode == 1
    summary = json.loads(run.stdout)
    assert summary["meshes"] == 4 and summary["failed"] == 1 and summary["converted"] == 3
    assert summary["failed_inputs"][0]["input"].endswith("broken.obj")
    assert run.stderr.strip() == "g1cc: error: 1 of 4 meshes failed (their rows in the summary say why)"
    ok = subprocess.run([sys.executable, "-m", "g1cc.cli", "batch", str(inputs / "b" / "polycube.obj"), "-o", str(tmp_path / "ok"),
                         "--scheduler", "synchronous"], capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    assert ok.stdout.startswith("1 meshes: 1 converted, 0 up to date, 0 failed")


def test_without_dask_the_message_names_the_extra(inputs, tmp_path):
    code = ("import sys; sys.modules['dask'] = None; from g1cc.cli import main; "
            f"sys.exit(main(['batch', {str(inputs / 'b' / 'polycube.obj')!r}, '-o', {str(tmp_path)!r}]))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 1
    assert run.stderr.strip() == ("g1cc: error: batch conversion needs the dask package: pip install 'g1cc[batch]' "
                                  "(or pip install 'dask[distributed]' pyarrow)")


@pytest.mark.skipif(not SHARED_MESHES.exists(), reason="shared meshes not present")
def test_the_shared_corpus_on_two_workers_matches_a_serial_run(tmp_path):
    # glb at 2×2 samples a patch: the corpus's STEP files would take 1.3 GB of disk.
    rows = batch.convert(str(SHARED_MESHES / "**" / "*.obj"), tmp_path / "cluster", formats="glb", samples=2, workers=2,
                         progress=False)
    assert len(rows) == 149
    failed = {os.path.relpath(r["input"], SHARED_MESHES): r["error"] for r in rows if r["status"] == "failed"}
    # Every non-manifold mesh is a row with its error; so is the one boundary rule we refuse.
    nonmanifold = {os.path.relpath(p, SHARED_MESHES) for p in map(str, (SHARED_MESHES / "opensubdiv" / "nonmanifold").glob("*.obj"))}
    built = {os.path.relpath(r["input"], SHARED_MESHES) for r in rows if r["status"] == "converted"}
    assert set(failed) <= nonmanifold | {"opensubdiv/catmark_edgenone.obj"}
    assert all(error.split(":")[0] in ("NonManifoldError", "InvalidFaceError", "MeshReadError") for error in failed.values())
    assert len(failed) >= 8 and built | set(failed) == {os.path.relpath(r["input"], SHARED_MESHES) for r in rows}
    # A serial run of every third mesh gives the same rows.
    some = [r["input"] for r in rows][::3]
    serial = batch.convert(some, tmp_path / "serial", formats="glb", samples=2, scheduler="synchronous", progress=False)
    assert comparable(serial) == comparable([r for r in rows if r["input"] in set(some)])
