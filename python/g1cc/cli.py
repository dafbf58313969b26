"""The `g1cc` command line: mesh statistics, Catmull–Clark subdivision and preparation, demo.

Errors go to stderr as one line with a non-zero exit status (1 for bad input, 2 for bad
usage); `--json` prints machine-readable output; progress bars show on a terminal only and
`--quiet` turns them off.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

import numpy as np

from tqdm import tqdm

from g1cc import __version__
from g1cc.errors import Error, ExportError, InternalError, UsageError
from g1cc.mesh import BOUNDARY_RULES, DEFAULT_CREASE_STEPS, MAX_CREASE_STEPS, Mesh, read_mesh
from g1cc.sample_data import default_mesh_path
from g1cc.schemes import BASELINES, STRATEGIES, masks
from g1cc.surface import EXACT_FORMATS, SAVE_FORMATS, SCHEMES, build, rebuild

EXAMPLES = """\
examples:
  g1cc info spot.obj                       statistics of a mesh (Table 2 of the paper)
  g1cc info spot.obj --json                the same as JSON (keys: docs/conventions.md)
  g1cc subdivide spot.obj -n 2 -o spot2.obj  two Catmull-Clark steps
  g1cc prepare spot.obj -o ready.obj       refine until the paper's precondition holds
  g1cc build spot.obj --scheme g1 -o spot.step -o spot.glb   G1 surface (CS-S): exact STEP, glTF
  g1cc masks --valence 6 --json            the paper's masks for patch 1 around a valence-6 EV
  g1cc analyze spot.obj polycube.obj --strategy all --limit   Table 1 and 2 of the paper
  g1cc convergence polycube.obj --levels 3 --plot rates.png   Fig. 10 of the paper
  g1cc render spot.obj --mode isophotes --compare acc3,cs-s -o spot.png   Fig. 1 of the paper
  g1cc batch "models/**/*.obj" -o out --format step,glb   convert a folder on Dask (all cores)
  g1cc demo                                run the demo on the bundled Spot mesh
"""


def _histogram(counts: dict) -> str:
    return ", ".join(f"{key}:{value}" for key, value in counts.items()) or "-"


def describe(info: dict) -> str:
    """Human-readable form of `Mesh.info()`."""
    genus = info["genus"] if info["genus"] is not None else (
        ", ".join(map(str, info["genus_of_closed_components"])) or "-")
    lines = [
        ("vertices", f"{info['vertices']}" + (f" ({info['unused_vertices']} unused)" if info["unused_vertices"] else "")),
        ("faces", f"{info['faces']} (sizes {_histogram(info['face_sizes'])})"),
        ("edges", f"{info['edges']}"),
        ("interior EVs", f"{info['interior_evs']} (valence:count {_histogram(info['interior_ev_by_valence'])})"),
        ("boundary EVs", f"{info['boundary_evs']} (valence:count {_histogram(info['boundary_ev_by_valence'])})"),
        ("boundary", f"{info['boundary_loops']} loops, {info['boundary_edges']} edges, {info['corners']} corners"),
        ("components", f"{info['components']}, Euler characteristic {info['euler_characteristic']}, genus {genus}"),
        ("EVs isolated", "yes" if info["evs_isolated"] else
         f"no ({info['ev_ev_edges']} EV-EV edges, {info['faces_with_2plus_evs']} faces with 2+ EVs)"),
        ("precondition", ("holds" + (f"; prepare takes {info['prepare_steps']} Catmull-Clark step(s) for the semi-sharp "
                                     "creases" if info["prepare_steps"] else "")) if info["precondition_ok"] else
         f"fails; prepare takes {info['prepare_steps']} Catmull-Clark step(s)"),
    ]
    if info["crease_edges"] or info["sharp_vertices"] or info["holes"]:
        semi = f", semi-sharp up to {info['largest_semi_sharpness']:g}" if info["largest_semi_sharpness"] else ""
        lines.append(("creases", f"{info['crease_edges']} edges ({info['infinitely_sharp_edges']} infinitely sharp{semi}), "
                                 f"{info['sharp_vertices']} sharp vertices, {info['holes']} holes"))
    if info["interpolate_boundary"]:
        lines.append(("boundary rule", info["interpolate_boundary"]))
    if info["pinch_vertices_split"]:
        lines.append(("pinches", f"{info['pinch_vertices_split']} vertices where fans of faces meet, split into "
                                 f"{info['pinch_vertices_split'] + info['pinch_copies']} (one per fan)"))
    if info["valence_two_vertices"]:
        lines.append(("valence 2", f"{info['valence_two_vertices']} interior vertices (G1 gives them ACC3 patches, C0)"))
    if info["tags"]:
        lines.append(("tags", _histogram(info["tags"]) + " (not applied)"))
    return "\n".join(f"{name:<14}{value}" for name, value in lines)


def _show_progress(args) -> bool:
    return not args.quiet and sys.stderr.isatty()


def _read(args) -> Mesh:
    mesh = read_mesh(args.mesh, reorient=args.reorient, split_pinches=not args.keep_pinches)
    return mesh.without_features() if args.ignore_creases else mesh


def command_info(args) -> None:
    info = _read(args).info()
    if args.json:
        print(as_json(info, indent=1))
    else:
        print(f"{args.mesh}")
        print(describe(info))


def command_subdivide(args) -> None:
    mesh = _read(args)
    if args.levels < 0:
        raise UsageError(f"-n must be >= 0, not {args.levels}")
    with tqdm(total=args.levels, desc="Catmull-Clark", unit="level", disable=not _show_progress(args),
              file=sys.stderr) as bar:
        for _ in range(args.levels):
            mesh = mesh.subdivide(1, boundary=args.boundary)
            bar.update()
    mesh.write(args.output)
    summary = {"output": str(args.output), "levels": args.levels,
               "vertices": mesh.vertex_count, "faces": mesh.face_count}
    print(as_json(summary) if args.json else
          f"wrote {args.output}: {mesh.vertex_count} vertices, {mesh.face_count} faces ({args.levels} levels)")


def command_prepare(args) -> None:
    mesh, report = _read(args).prepare(boundary=args.boundary, report=True, crease_steps=args.crease_steps)
    mesh.write(args.output)
    summary = {"output": str(args.output), "steps": report["steps"], "reasons": report["reasons"],
               "vertices": mesh.vertex_count, "faces": mesh.face_count}
    if args.json:
        print(as_json(summary))
        return
    print(f"wrote {args.output}: {mesh.vertex_count} vertices, {mesh.face_count} faces "
          f"after {report['steps']} Catmull-Clark step(s)")
    for step, reasons in enumerate(report["reasons"], start=1):
        for reason in reasons:
            print(f"  step {step}: {reason}")


def command_build(args) -> None:
    mesh = _read(args)
    surface = build(mesh, args.scheme, args.strategy, args.theta, prepare=not args.no_prepare,
                    boundary=args.boundary, uniform_quintic=args.uniform_quintic, strict=args.strict,
                    crease_steps=args.crease_steps)
    for output in args.output:
        if output.suffix.lower() not in SAVE_FORMATS:
            raise ExportError(f"{output}: unknown output format; use one of {', '.join(SAVE_FORMATS)}")
    with tqdm(total=len(args.output), desc="writing", unit="file", disable=not _show_progress(args),
              file=sys.stderr) as bar:
        for output in args.output:
            surface.save(output, samples=args.samples, schema=args.step_schema, unit=args.unit,
                         smoothing_matrix=args.smoothing_matrix, tessellated=args.tessellated)
            bar.update()
    summary = {"outputs": [str(o) for o in args.output], "scheme": surface.scheme,
               "strategy": args.strategy if surface.scheme == "g1" else None,
               "patches": surface.patch_count, "preparation_steps": surface.preparation["steps"],
               "features": surface.preparation["features"],
               "valence_two_fallback": surface.valence_two_fallback["vertices"].tolist(),
               "samples": args.samples}
    if args.json:
        print(as_json(summary))
        return
    for output in args.output:
        exact = output.suffix.lower() in EXACT_FORMATS and not (output.suffix.lower() == ".vtu" and args.tessellated)
        detail = "exact patches" if exact else f"{args.samples}x{args.samples} samples each"
        print(f"wrote {output}: {surface.scheme} surface, {surface.patch_count} patches, {detail}")


def command_masks(args) -> None:
    result = masks(args.valence, args.strategy, args.theta)
    labels = result.pop("labels")
    if args.json:
        print(as_json({"valence": args.valence, "strategy": args.strategy, "theta": args.theta,
                          "labels": labels, "masks": {k: v.tolist() for k, v in result.items()}}))
        return
    print(f"masks of patch 1 around a vertex of valence {args.valence}, strategy {args.strategy}"
          f"{'' if args.theta is None else f', theta {args.theta}'}; stencil:")
    print("  " + " ".join(f"{label:>9}" for label in labels))
    for key, weights in result.items():
        print(f"{key} " + " ".join(f"{w:>9.5f}" for w in weights))


def _surfaces_to_analyze(args):
    """(row name, scheme, strategy) for the schemes and strategies asked for."""
    if args.scheme == "acc3":
        return [("acc3", "acc3", None)]
    strategies = STRATEGIES if args.strategy == "all" else (args.strategy,)
    rows = [(s, "g1", s) for s in strategies]
    return ([("acc3", "acc3", None)] if args.strategy == "all" else []) + rows


def command_analyze(args) -> None:
    from g1cc import analysis

    rows = _surfaces_to_analyze(args)
    results = {}
    work = [(path, row) for path in args.mesh for row in rows]
    with tqdm(total=len(work), desc="analyzing", unit="surface", disable=not _show_progress(args),
              file=sys.stderr) as bar:
        meshes = {path: read_mesh(path, reorient=args.reorient) for path in args.mesh}
        for path, (name, scheme, strategy) in work:
            mesh = meshes[path]
            surface = build(mesh, "g1", strategy) if scheme == "g1" else rebuild(build(mesh, "g1"), "acc3")
            quality = analysis.edge_quality(surface)
            entry = {key: quality[key] for key in ("normal_jump_l2", "gauss_jump_max", "mean_jump_max",
                                                   "c0_gap_max", "normal_angle_max_deg", "g1_residual_max")}
            entry["worst_evs"] = quality["extraordinary_vertices"][:3]
            if args.limit:
                entry["limit"] = analysis.limit_distance(surface, samples_per_face=args.samples)
            info = surface.mesh.info()
            results.setdefault(str(path), {"info": {k: info[k] for k in ("vertices", "faces", "interior_ev_by_valence",
                                                                          "boundary_ev_by_valence")},
                                           "preparation_steps": surface.preparation["steps"], "schemes": {}})
            results[str(path)]["schemes"][name] = entry
            bar.update()
    if args.json:
        print(as_json(results))
        return
    names = [Path(p).stem for p in results]
    print("Table 1: rows strategies, columns meshes ([[n]], <c_G>, <c_M>)")
    print(f"{'':<10}{'':<8}" + "".join(f"{n[:14]:>15}" for n in names))
    for name, _, _ in rows:
        for key, label in (("normal_jump_l2", "[[n]]"), ("gauss_jump_max", "<c_G>"), ("mean_jump_max", "<c_M>")):
            print(f"{name:<10}{label:<8}" + "".join(f"{results[p]['schemes'][name][key]:>15.2e}" for p in results))
        if args.limit:
            for key, label in (("geometry_max", "limit d"), ("normal_max", "limit n")):
                print(f"{name:<10}{label:<8}" + "".join(f"{results[p]['schemes'][name]['limit'][key]:>15.2e}" for p in results))
    print("\nTable 2: meshes after preparation")
    print(f"{'mesh':<24}{'vertices':>10}{'faces':>10}  {'EVs by valence (interior; boundary)':<40}" +
          "".join(f"{'[[n]] ' + n:>16}" for n, _, _ in rows))
    for path, name in zip(results, names):
        info = results[path]["info"]
        evs = ", ".join(f"{k}:{v}" for k, v in info["interior_ev_by_valence"].items()) or "-"
        bevs = ", ".join(f"{k}:{v}" for k, v in info["boundary_ev_by_valence"].items()) or "-"
        print(f"{name[:23]:<24}{info['vertices']:>10}{info['faces']:>10}  {evs + '; ' + bevs:<40}" +
              "".join(f"{results[path]['schemes'][n]['normal_jump_l2']:>16.2e}" for n, _, _ in rows))


def command_convergence(args) -> None:
    from g1cc import analysis

    mesh = _read(args)
    schemes = tuple(args.schemes.split(","))
    study = analysis.convergence(mesh, levels=args.levels, schemes=schemes, samples_per_face=args.samples)
    if args.plot:
        from g1cc.plots import plot_convergence

        plot_convergence(study, args.plot, Path(args.mesh).stem)
    if args.json:
        print(as_json(study))
        return
    print(f"{'scheme':<8}{'kind':<10}" + "".join(f"{'level ' + str(l):>12}" for l in study["levels"]) + f"{'rate':>8}")
    for scheme in schemes:
        for kind in ("geometry", "normal"):
            values = study["errors"][scheme][kind]
            print(f"{scheme:<8}{kind:<10}" + "".join(f"{v:>12.3e}" for v in values) + f"{study['rates'][scheme][kind]:>8.2f}")
    for scheme in schemes:
        note = analysis.coinciding_note(study, scheme)
        if note:
            print(f"note: {note}")
    if args.plot:
        print(f"wrote {args.plot}")


def as_json(value, indent=None) -> str:
    """`--json` output: standard JSON, a NaN (a rate that cannot be fitted) written as null."""
    return json.dumps(_without_nan(value), indent=indent, allow_nan=False)


def _without_nan(value):
    """`value` with every NaN float replaced by None (JSON has no NaN; a rate that cannot be
    fitted is NaN)."""
    if isinstance(value, float) and value != value:
        return None
    if isinstance(value, dict):
        return {key: _without_nan(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_without_nan(item) for item in value]
    return value


def _parse_size(text: str) -> tuple[int, int]:
    try:
        width, height = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"--size must look like 800x600, not {text!r}") from None
    if not (16 <= width <= 8192 and 16 <= height <= 8192):
        raise UsageError(f"--size {text}: each side must be between 16 and 8192 pixels")
    return width, height


def _scheme_surfaces(mesh, names):
    """Surfaces for scheme names ('acc3', or a G1 strategy), all on the mesh G1 prepares."""
    prepared = build(mesh, "g1")
    surfaces = []
    for name in names:
        if name == "acc3":
            surfaces.append(rebuild(prepared, "acc3"))
        elif name in STRATEGIES:
            surfaces.append(rebuild(prepared, "g1", name))
        else:
            raise UsageError(f"unknown scheme {name!r}; use acc3 or one of {', '.join(STRATEGIES)}")
    return surfaces


def command_render(args) -> None:
    from g1cc.render import render, worst_ev

    mesh = _read(args)
    names = args.compare.split(",") if args.compare else [args.scheme if args.scheme == "acc3" else args.strategy]
    size = _parse_size(args.size)
    with tqdm(total=2, desc="rendering", unit="step", disable=not _show_progress(args), file=sys.stderr) as bar:
        surfaces = _scheme_surfaces(mesh, names)
        bar.update()
        ev = args.ev
        if ev == -1:
            ev = worst_ev(surfaces[0])
        render(surfaces, args.output, mode=args.mode, size=size, ev=ev, samples=args.samples, stripes=args.stripes,
               titles=[n.upper() for n in names] if len(names) > 1 else None, creases=args.creases)
        bar.update()
    summary = {"output": str(args.output), "mode": args.mode, "schemes": names, "ev": ev,
               "size": [size[0] * len(names), size[1]]}
    print(as_json(summary) if args.json else f"wrote {args.output}: {args.mode}, {', '.join(names)}"
          + (f", zoom on vertex {ev}" if ev is not None else ""))


def command_report(args) -> None:
    from g1cc.report import write_report

    mesh = _read(args)
    with tqdm(total=4, desc="report", unit="step", disable=not _show_progress(args), file=sys.stderr) as bar:
        numbers = write_report(mesh, args.output, levels=args.levels, name=Path(args.mesh).stem, progress=bar.update)
    if args.json:
        print(as_json({"output": str(args.output), **numbers}))
    else:
        print(f"wrote {args.output}")


def command_view(args) -> None:
    from g1cc import viewer

    mesh = _read(args)
    surface = build(mesh, "g1", args.strategy) if args.scheme == "g1" else build(mesh, "acc3")
    if args.html:
        viewer.write_html(surface, args.html, samples=args.samples)
        print(as_json({"output": str(args.html)}) if args.json else f"wrote {args.html}")
        return
    viewer.serve(surface, samples=args.samples, open_browser=not args.no_browser,
                 announce=lambda message: print(message, flush=True))


def command_batch(args) -> int:
    from g1cc import batch

    rows = batch.convert(args.patterns, args.output, formats=args.format, scheme=args.scheme, strategy=args.strategy,
                         scheduler=args.scheduler, workers=args.workers, force=args.force,
                         progress=_show_progress(args), boundary=args.boundary, samples=args.samples,
                         reorient=args.reorient)
    counts = {status: sum(row["status"] == status for row in rows) for status in batch.STATUSES}
    summary = {"meshes": len(rows), **counts, "summary": str(args.output / "summary.parquet"),
               "failed_inputs": [{"input": row["input"], "error": row["error"]} for row in rows if row["status"] == "failed"]}
    if args.json:
        print(as_json(summary))
    else:
        print(f"{len(rows)} meshes: {counts['converted']} converted, {counts['up to date']} up to date, "
              f"{counts['failed']} failed; summary in {args.output / 'summary.parquet'} and .csv")
        for failure in summary["failed_inputs"]:
            print(f"  failed: {failure['input']}: {failure['error']}")
    if counts["failed"]:
        print(f"g1cc: error: {counts['failed']} of {len(rows)} meshes failed (their rows in the summary say why)",
              file=sys.stderr)
        return 1
    return 0


def command_demo(args) -> None:
    from g1cc.report import write_report

    path = default_mesh_path()
    mesh = read_mesh(path)
    info = mesh.info()
    args.output_dir.mkdir(parents=True, exist_ok=True)
    written = [args.output_dir / name for name in ("spot_g1.step", "spot_g1.glb", "spot_report.html")]
    with tqdm(total=7, desc="demo", unit="step", disable=not _show_progress(args), file=sys.stderr) as bar:
        g1 = build(mesh, "g1", "cs-s")
        bar.update()
        g1.save(written[0])
        g1.save(written[1], samples=8)
        bar.update()
        numbers = write_report(mesh, written[2], levels=2, name="Spot", progress=bar.update)
        bar.update()
    headline = {name: numbers["quality"][name] for name in ("acc3", "cs-s")}
    if args.json:
        print(as_json({"mesh": str(path), "info": info, "preparation_steps": numbers["preparation_steps"],
                          "patches": g1.patch_count, "measures": headline, "rates": numbers["rates"],
                          "written": [str(w) for w in written]}))
        return
    print(f"g1cc demo: Keenan Crane's Spot control mesh ({path.name}, public domain)\n")
    print(describe(info))
    degrees = np.bincount(g1.degrees, minlength=6)
    print(f"\nprepared by {numbers['preparation_steps']} Catmull-Clark steps; G1 surface (CS-S): "
          f"{g1.patch_count} patches, {degrees[3]} bicubic and {degrees[5]} biquintic")
    print(f"{'':<9}{'[[n]]':>10}{'max normal angle':>18}{'distance to CC limit':>22}{'normal error':>14}")
    for name, h in headline.items():
        print(f"{name:<9}{h['normal_jump_l2']:>10.2e}{h['normal_angle_max_deg']:>16.2e} deg"
              f"{h['limit_geometry_max_relative']:>17.2e} diag{h['limit_normal_max']:>14.2e}")
    print("\nwrote " + ", ".join(str(w) for w in written))


def add_crease_steps(sub) -> None:
    sub.add_argument("--crease-steps", type=int, choices=range(MAX_CREASE_STEPS + 1), default=DEFAULT_CREASE_STEPS,
                     metavar="N", help=f"most refinement steps for semi-sharp creases, 0..{MAX_CREASE_STEPS}, each "
                     f"quadrupling the faces; still semi-sharp after them: made infinitely sharp (default "
                     f"{DEFAULT_CREASE_STEPS})")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="g1cc", description="Catmull-Clark meshes to G1 polynomial Bezier surfaces.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"g1cc {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def add(name: str, function, help_text: str, example: str, needs_mesh: bool = True):
        sub = commands.add_parser(name, help=help_text, description=help_text, epilog=f"example:\n  {example}",
                                  formatter_class=argparse.RawDescriptionHelpFormatter)
        if needs_mesh:
            sub.add_argument("mesh", type=Path, help="input mesh (.obj, .off, .ply)")
            sub.add_argument("--reorient", action="store_true",
                             help="flip inconsistently oriented faces instead of failing")
            sub.add_argument("--ignore-creases", action="store_true",
                             help="drop the mesh's creases, corners and holes (smooth everywhere, on purpose)")
            sub.add_argument("--keep-pinches", action="store_true",
                             help="refuse a vertex where separate fans of faces meet, instead of splitting it "
                                  "into one vertex per fan")
        sub.add_argument("--json", action="store_true", help="machine-readable output")
        sub.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
        sub.set_defaults(function=function)
        return sub

    add("info", command_info, "print the statistics of a mesh (Table 2 of the paper)", "g1cc info spot.obj --json")
    sub = add("subdivide", command_subdivide, "apply Catmull-Clark refinement", "g1cc subdivide cage.obj -n 3 -o fine.ply")
    sub.add_argument("-n", "--levels", type=at_least(0), default=1, help="number of refinement steps (default 1)")
    sub.add_argument("-o", "--output", type=Path, required=True, help="output mesh (.obj, .off, .ply)")
    sub.add_argument("--boundary", choices=BOUNDARY_RULES, default=None,
                     help="corner rule (default: the mesh's interpolateboundary tag, else edge-only)")
    sub = add("prepare", command_prepare, "refine until the paper's precondition holds", "g1cc prepare cage.obj -o ready.obj")
    sub.add_argument("-o", "--output", type=Path, required=True, help="output mesh (.obj, .off, .ply)")
    sub.add_argument("--boundary", choices=BOUNDARY_RULES, default=None,
                     help="corner rule (default: the mesh's interpolateboundary tag, else edge-only)")
    add_crease_steps(sub)
    sub = add("build", command_build, "build a Bezier surface and write it (tessellated)",
              "g1cc build cage.obj -o surface.step -o surface.ply --samples 12")
    sub.add_argument("--scheme", choices=SCHEMES, default="g1", help="approximation scheme (default g1)")
    sub.add_argument("--strategy", choices=STRATEGIES, default="cs-s", help="G1 strategy (default cs-s)")
    sub.add_argument("--theta", type=float, help="override the strategy's split parameter theta of eq. (31)")
    sub.add_argument("--uniform-quintic", action="store_true", help="G1: elevate every patch to degree 5")
    sub.add_argument("--strict", action="store_true",
                     help="G1: refuse interior vertices of valence 2 instead of giving them ACC3 patches (C0)")
    sub.add_argument("-o", "--output", type=Path, action="append", required=True,
                     help="output file (.step/.stp exact, .obj or .ply tessellated); repeat for several")
    sub.add_argument("--samples", type=at_least(2), default=8, help="samples per patch side (default 8)")
    sub.add_argument("--no-prepare", action="store_true", help="fail instead of refining a non-quad mesh")
    sub.add_argument("--step-schema", choices=("ap214", "ap242"), default="ap214", help="STEP schema (default ap214)")
    sub.add_argument("--unit", choices=("mm", "cm", "m", "in"), default="mm", help="STEP length unit (default mm)")
    sub.add_argument("--smoothing-matrix", action="store_true", help="G+Smo .xml: include the smoothing matrix S")
    sub.add_argument("--tessellated", action="store_true", help=".vtu: triangles with point data, not Bezier cells")
    sub.add_argument("--boundary", choices=BOUNDARY_RULES, default=None,
                     help="corner rule (default: the mesh's interpolateboundary tag, else edge-only)")
    add_crease_steps(sub)
    sub = add("render", command_render, "draw a surface to a PNG (isophotes, zebra, curvature, patches)",
              "g1cc render spot.obj --mode isophotes --compare acc3,cs-s --ev -1 -o spot.png")
    from g1cc.render import MODES
    sub.add_argument("--mode", choices=MODES, default="shaded", help="what to show (default shaded)")
    sub.add_argument("-o", "--output", type=Path, required=True, help="output PNG")
    sub.add_argument("--scheme", choices=SCHEMES, default="g1", help="default g1")
    sub.add_argument("--strategy", choices=STRATEGIES, default="cs-s", help="G1 strategy (default cs-s)")
    sub.add_argument("--compare", help="comma-separated schemes side by side, e.g. acc3,cs-s,ncs-s")
    sub.add_argument("--ev", type=int, help="zoom on this vertex of the prepared mesh (-1: the highest-valence EV)")
    sub.add_argument("--size", default="800x600", help="size of each view, WxH (default 800x600)")
    sub.add_argument("--samples", type=at_least(2), default=12, help="samples per patch side (default 12)")
    sub.add_argument("--stripes", type=at_least(1), default=12, help="stripes for isophotes and zebra (default 12)")
    sub.add_argument("--creases", action="store_true", help="draw the infinitely sharp creases as orange lines")
    sub = add("view", command_view, "interactive viewer in the browser (or one self-contained HTML file)",
              "g1cc view spot.obj --scheme g1 --html spot.html")
    sub.add_argument("--scheme", choices=SCHEMES, default="g1", help="default g1")
    sub.add_argument("--strategy", choices=STRATEGIES, default="cs-s", help="G1 strategy (default cs-s)")
    sub.add_argument("--html", type=Path, help="write one self-contained page instead of serving")
    sub.add_argument("--samples", type=at_least(2), default=8, help="samples per patch side the GPU starts at, 2..64 (a slider in the page; default 8)")
    sub.add_argument("--no-browser", action="store_true", help="serve without opening a browser")
    sub = add("report", command_report, "write a self-contained HTML report (tables, convergence, renders)",
              "g1cc report spot.obj -o report.html")
    sub.add_argument("-o", "--output", type=Path, required=True, help="output HTML")
    sub.add_argument("--levels", type=at_least(1), default=2, help="convergence levels 0..L (default 2)")
    sub = add("masks", command_masks, "print the masks of patch 1 around a vertex of valence N",
              "g1cc masks --valence 6 --strategy cs-s --json", needs_mesh=False)
    sub.add_argument("--valence", type=at_least(3), required=True, help="valence N >= 3 (4 gives the regular masks)")
    sub.add_argument("--strategy", choices=STRATEGIES + BASELINES, default="cs-s", help="default cs-s")
    sub.add_argument("--theta", type=float, help="override the strategy's split parameter theta of eq. (31)")
    sub = commands.add_parser("analyze", help="the paper's quality measures (Tables 1 and 2)",
                              description="the paper's quality measures (Tables 1 and 2) of one or more meshes",
                              epilog="example:\n  g1cc analyze spot.obj polycube.obj --strategy all --limit --json",
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    sub.add_argument("mesh", type=Path, nargs="+", help="input meshes (.obj, .off, .ply)")
    sub.add_argument("--reorient", action="store_true", help="flip inconsistently oriented faces instead of failing")
    sub.add_argument("--scheme", choices=SCHEMES, default="g1", help="default g1")
    sub.add_argument("--strategy", choices=STRATEGIES + ("all",), default="all",
                     help="G1 strategy, or all (with ACC3 for comparison; default)")
    sub.add_argument("--limit", action="store_true", help="also the distance to the Catmull-Clark limit")
    sub.add_argument("--samples", type=at_least(1), default=16, help="limit samples per face (default 16)")
    sub.add_argument("--json", action="store_true", help="machine-readable output")
    sub.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
    sub.set_defaults(function=command_analyze)
    sub = add("convergence", command_convergence, "errors against the Catmull-Clark limit under refinement (Fig. 10)",
              "g1cc convergence polycube.obj --levels 3 --plot rates.png")
    sub.add_argument("--levels", type=at_least(1), default=3, help="levels 0..L (default 3)")
    sub.add_argument("--schemes", default="acc3,cs-s,cs-as,ncs-s,ncs-as", help="comma-separated (default all five)")
    sub.add_argument("--samples", type=at_least(1), default=16, help="limit samples per face of the finest level (default 16)")
    sub.add_argument("--plot", type=Path, help="write the log-log plot (PNG) here")
    sub = add("batch", command_batch, "convert many meshes on Dask, with a summary table (Parquet and CSV)",
              'g1cc batch "models/**/*.obj" -o out --format step,glb --scheduler tcp://10.0.0.5:8786', needs_mesh=False)
    sub.add_argument("patterns", nargs="+", help="mesh files or glob patterns (quote them; ** recurses)")
    sub.add_argument("-o", "--output", type=Path, required=True, help="output folder (inputs' folders mirrored below it)")
    sub.add_argument("--format", default="step", help="comma-separated output formats, e.g. step,glb,3dm (default step)")
    sub.add_argument("--scheme", choices=SCHEMES, default="g1", help="default g1")
    sub.add_argument("--strategy", choices=STRATEGIES, default="cs-s", help="G1 strategy (default cs-s)")
    sub.add_argument("--scheduler", help="address of a dask.distributed scheduler (default: a local cluster), "
                                         "or 'synchronous' (one at a time, in this process)")
    sub.add_argument("--workers", type=at_least(1), help="local cluster: worker processes (default: one per core)")
    sub.add_argument("--force", action="store_true", help="convert meshes whose outputs are up to date too")
    sub.add_argument("--samples", type=at_least(2), default=8, help="samples per patch side of tessellations (default 8)")
    sub.add_argument("--reorient", action="store_true", help="flip inconsistently oriented faces instead of failing")
    sub.add_argument("--boundary", choices=BOUNDARY_RULES, default=None,
                     help="corner rule (default: each mesh's interpolateboundary tag, else edge-only)")
    sub = add("demo", command_demo, "run the demo on the bundled Spot control mesh", "g1cc demo", needs_mesh=False)
    sub.add_argument("--output-dir", type=Path, default=Path("demo-output"), help="where to write (default demo-output)")
    return parser


def at_least(least: int):
    """An argparse type: an integer of at least `least`, else a one-line usage error."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < least:
            raise argparse.ArgumentTypeError(f"must be at least {least}, not {value}")
        return value
    parse.__name__ = f"integer >= {least}"
    return parse


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"g1cc: warning: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    warnings.showwarning = _one_line_warning
    try:
        status = args.function(args)
    except (Error, OSError, ValueError, MemoryError, ImportError) as error:
        print(f"g1cc: error: {error or type(error).__name__}", file=sys.stderr)
        return 1
    except InternalError as error:
        print(f"g1cc: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("g1cc: interrupted", file=sys.stderr)
        return 130
    return status or 0


if __name__ == "__main__":
    sys.exit(main())
