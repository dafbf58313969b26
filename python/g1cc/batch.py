"""Batch conversion of many meshes on Dask: `convert(paths, out_dir, formats=...)` and
`g1cc batch`. Each mesh is one task (read, build, write every format, measure); a failing
mesh becomes a row with its error and never stops the batch. The summary table, one row a
mesh, is written as Parquet and CSV beside the outputs. Reruns skip meshes whose outputs are
all newer than their input. How to point it at a cluster, and what one conversion costs:
`docs/batch.md`.

Runs on a `dask.distributed` cluster: a `LocalCluster` of one single-threaded worker process
per core by default, or an existing scheduler by address (`scheduler="tcp://host:8786"`);
`scheduler="synchronous"` runs the same tasks in this process, one after the other (Dask's
synchronous scheduler, for debugging and as the serial reference).
"""

from __future__ import annotations

import glob
import os
import time
import warnings
from pathlib import Path

from g1cc.errors import UsageError

# The summary's columns, in order (also the schema of an empty table).
COLUMNS = {
    "input": str, "status": str, "error": str,
    "vertices": int, "faces": int, "interior_evs": int, "boundary_evs": int, "components": int,
    "crease_edges": int, "valence_two_vertices": int,
    "scheme": str, "strategy": str, "preparation_steps": int,
    "patches": int, "bicubic_patches": int, "biquintic_patches": int,
    "normal_jump_l2": float, "normal_angle_max_deg": float,
    "outputs": str, "warnings": str, "seconds": float,
}
STATUSES = ("converted", "up to date", "failed")

__all__ = ["COLUMNS", "STATUSES", "convert"]


def _expand(patterns) -> list[Path]:
    """Input paths from paths and glob patterns (`**` recurses), sorted, each once. A pattern
    that matches nothing is an error naming it (a typo should not be an empty batch)."""
    found = []
    for pattern in [patterns] if isinstance(patterns, (str, os.PathLike)) else patterns:
        text = os.fspath(pattern)
        matches = sorted(glob.glob(text, recursive=True)) if glob.has_magic(text) else [text]
        matches = [m for m in matches if Path(m).is_file()]
        if not matches:
            raise FileNotFoundError(f"{text}: no mesh file matches")
        found += matches
    return sorted({Path(p).resolve() for p in found})


def _output_paths(inputs: list[Path], out_dir: Path, formats: list[str]) -> dict[Path, list[Path]]:
    """Where each input's outputs go: its path relative to the inputs' common folder, under
    `out_dir`, with each format's suffix (so inputs of the same name in different folders do not
    collide)."""
    root = Path(os.path.commonpath([p.parent for p in inputs])) if inputs else Path()
    return {p: [out_dir / p.parent.relative_to(root) / f"{p.stem}.{f}" for f in formats] for p in inputs}


def _formats(formats) -> list[str]:
    from g1cc.surface import SAVE_FORMATS

    names = [f.strip().lower().lstrip(".") for f in (formats.split(",") if isinstance(formats, str) else formats)]
    unknown = [f for f in names if "." + f not in SAVE_FORMATS]
    if unknown or not names:
        raise UsageError(f"unknown output format {', '.join(unknown) or '(none)'}; use some of "
                         f"{', '.join(s.lstrip('.') for s in SAVE_FORMATS)}")
    return names


def _convert_one(path: str, outputs: list[str], scheme: str, strategy: str, options: dict) -> dict:
    """Converts one mesh: the summary row. Never raises for a bad mesh or a failed write: the
    error is the row's `error` (one line), and the warnings of the build its `warnings`."""
    started = time.perf_counter()
    row = dict.fromkeys(COLUMNS)
    row.update(input=str(path), scheme=scheme, strategy=strategy if scheme == "g1" else "", outputs="")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        _convert_into(row, path, outputs, scheme, strategy, options)
    row["warnings"] = "; ".join(dict.fromkeys(f"{w.category.__name__}: {w.message}" for w in caught))
    row["seconds"] = time.perf_counter() - started
    return row


def _convert_into(row: dict, path: str, outputs: list[str], scheme: str, strategy: str, options: dict) -> None:
    import numpy as np

    import g1cc
    from g1cc.analysis import edge_quality

    try:
        mesh = g1cc.read_mesh(path, reorient=options.get("reorient", False))
        info = mesh.info()
        row.update({key: info[key] for key in ("vertices", "faces", "interior_evs", "boundary_evs", "components",
                                                "crease_edges", "valence_two_vertices")})
        surface = g1cc.build(mesh, scheme, strategy, boundary=options.get("boundary"))
        degrees = surface.degrees
        row.update(preparation_steps=surface.preparation["steps"], patches=surface.patch_count,
                   bicubic_patches=int(np.count_nonzero(degrees == 3)), biquintic_patches=int(np.count_nonzero(degrees == 5)))
        quality = edge_quality(surface)
        row.update(normal_jump_l2=float(quality["normal_jump_l2"]), normal_angle_max_deg=float(quality["normal_angle_max_deg"]))
        written = []
        for output in outputs:
            Path(output).parent.mkdir(parents=True, exist_ok=True)
            surface.save(output, samples=options.get("samples", 8))
            written.append(output)
        row.update(status="converted", error="", outputs=";".join(written))
    except Exception as error:  # noqa: BLE001 (every failure becomes the mesh's row, by design)
        row.update(status="failed", error=f"{type(error).__name__}: {' '.join(str(error).split())}")


def _up_to_date(path: Path, outputs: list[Path]) -> bool:
    source = path.stat().st_mtime
    return all(o.exists() and o.stat().st_mtime > source for o in outputs)


def _previous_rows(summary: Path) -> dict[str, dict]:
    """The rows of an earlier run's summary (Parquet) by input, or {} without one."""
    if not summary.exists():
        return {}
    pq = _parquet()

    return {row["input"]: row for row in pq.read_table(summary).to_pylist()}


def convert(paths, out_dir, *, formats=("step",), scheme: str = "g1", strategy: str = "cs-s", scheduler=None,
            workers: int | None = None, force: bool = False, progress: bool = True, boundary: str | None = None,
            samples: int = 8, reorient: bool = False) -> list[dict]:
    """Converts every mesh of `paths` (paths or glob patterns) into `out_dir`, one file per
    format ("step", "glb", "igs", "3dm", "ply", ...), and writes `out_dir/summary.parquet` and
    `summary.csv`: one row per mesh with its statistics, preparation steps, patch counts, the
    G1 residual ([[n̂]] and the largest normal angle across patch edges), output files, time,
    and `status` ("converted", "up to date" or "failed" with `error`). Returns the rows, in
    input order.

    scheduler: None (a LocalCluster of `workers` processes, default one per core), the address
    of a running dask.distributed scheduler, or "synchronous" (in this process, in order).
    force: convert meshes whose outputs are already newer than their input too."""
    from g1cc.mesh import BOUNDARY_RULES
    from g1cc.surface import SCHEMES

    if scheme not in SCHEMES:
        raise UsageError(f"unknown scheme {scheme!r}; use one of {', '.join(SCHEMES)}")
    if boundary is not None and boundary not in BOUNDARY_RULES:
        raise UsageError(f"unknown boundary rule {boundary!r}; use one of {', '.join(BOUNDARY_RULES)}")
    names = _formats(formats)
    out_dir = Path(out_dir)
    inputs = _expand(paths)
    targets = _output_paths(inputs, out_dir, names)
    summary = out_dir / "summary.parquet"
    previous = {} if force else _previous_rows(summary)
    options = {"boundary": boundary, "samples": samples, "reorient": reorient}
    rows: dict[Path, dict] = {}
    to_run = []
    for path in inputs:
        earlier = previous.get(str(path))
        if not force and earlier is not None and earlier["status"] != "failed" and _up_to_date(path, targets[path]) \
                and earlier["scheme"] == scheme and earlier["outputs"] == ";".join(map(str, targets[path])):
            rows[path] = {**earlier, "status": "up to date"}
        else:
            to_run.append(path)
    for path, row in zip(to_run, _run(to_run, targets, scheme, strategy, options, scheduler, workers, progress)):
        rows[path] = row
    ordered = [rows[p] for p in inputs]
    out_dir.mkdir(parents=True, exist_ok=True)
    _write_summary(ordered, summary)
    return ordered


def _run(paths, targets, scheme, strategy, options, scheduler, workers, progress) -> list[dict]:
    """The rows of `paths`, converted on Dask, in the order of `paths`."""
    if not paths:
        return []
    try:
        import dask
    except ImportError:
        raise ImportError("batch conversion needs the dask package: pip install 'g1cc[batch]' "
                          "(or pip install 'dask[distributed]' pyarrow)") from None
    from tqdm import tqdm

    tasks = [dask.delayed(_convert_one, pure=False)(str(p), [str(o) for o in targets[p]], scheme, strategy, options)
             for p in paths]
    if scheduler == "synchronous":
        with tqdm(total=len(tasks), desc="meshes", unit="mesh", disable=not progress) as bar:
            rows = []
            for task in tasks:
                rows.append(dask.compute(task, scheduler="synchronous")[0])
                bar.update()
            return rows
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        # One single-threaded worker process a core: a build uses its core fully, and a crash
        # (an out-of-memory abort) takes down one worker, not the batch.
        cluster = LocalCluster(n_workers=workers or os.cpu_count(), threads_per_worker=1, processes=True,
                               dashboard_address=None)
    try:
        with Client(cluster if cluster is not None else scheduler) as client:
            futures = client.compute(tasks)
            index = {future.key: k for k, future in enumerate(futures)}
            rows: list[dict | None] = [None] * len(futures)
            with tqdm(total=len(futures), desc="meshes", unit="mesh", disable=not progress) as bar:
                for future in as_completed(futures):
                    k = index[future.key]
                    try:
                        rows[k] = future.result()
                    except Exception as error:  # noqa: BLE001 (a worker that died on this mesh)
                        rows[k] = {**dict.fromkeys(COLUMNS), "input": str(paths[k]), "status": "failed",
                                   "scheme": scheme, "outputs": "",
                                   "error": f"{type(error).__name__}: {' '.join(str(error).split())}"}
                    bar.update()
            return rows
    finally:
        if cluster is not None:
            cluster.close()


def _write_summary(rows: list[dict], parquet: Path) -> None:
    """The rows as Parquet at `parquet` and as CSV beside it (same name, .csv)."""
    pq = _parquet()
    import pyarrow as pa
    import pyarrow.csv as pcsv

    types = {str: pa.string(), int: pa.int64(), float: pa.float64()}
    schema = pa.schema([(name, types[kind]) for name, kind in COLUMNS.items()])
    table = pa.Table.from_pylist([{name: row.get(name) for name in COLUMNS} for row in rows], schema=schema)
    pq.write_table(table, parquet)
    pcsv.write_csv(table, parquet.with_suffix(".csv"))


def _parquet():
    try:
        import pyarrow.parquet as pq
    except ImportError:
        raise ImportError("the batch summary needs the pyarrow package: pip install 'g1cc[batch]' "
                          "(or pip install pyarrow)") from None
    return pq
