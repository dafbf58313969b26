#!/usr/bin/env python3
"""The table of docs/results.md, "Creased meshes" (docs/make_results.py writes it there; this
script prints it alone): every tagged OpenSubdiv mesh of the repo (and of
`shared/meshes/opensubdiv/` when present, up to 2000 cage faces), built with both schemes: what
preparation did with the features, the measures across creases and smooth edges, and the
distance to the creased Catmull–Clark limit; two untagged meshes for comparison.

    .venv/bin/python docs/make_crease_results.py
"""

import platform
import warnings
from datetime import date
from pathlib import Path

import numpy as np

import g1cc
from g1cc import analysis

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = [ROOT / "tests" / "data" / "opensubdiv", ROOT.parent / "shared" / "meshes" / "opensubdiv"]
UNTAGGED = ["catmark_xord_interior.obj", "catmark_xord_boundary.obj"]


def paths():
    seen = {}
    for folder in FOLDERS:
        for path in sorted(folder.glob("*.obj")) if folder.exists() else []:
            seen.setdefault(path.name, path)
    return [seen[name] for name in sorted(seen)]


def row(path):
    try:
        mesh = g1cc.read_mesh(path)
    except g1cc.MeshError as error:  # non-manifold, or interpolateboundary 0 (refused)
        return f"<!-- {path.name}: {type(error).__name__} -->"
    info = mesh.info()
    tagged = info["crease_edges"] or info["sharp_vertices"]
    if (not tagged and path.name not in UNTAGGED) or info["faces"] > 2000:
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        g1, acc3 = g1cc.build(mesh, "g1"), g1cc.build(mesh, "acc3")
    quality = analysis.edge_quality(g1, quadrature=4)
    creases, edges = quality["creases"], quality["edges"]
    size = np.linalg.norm(np.ptp(mesh.vertices, axis=0))
    samples = 16 if g1.patch_count < 20000 else 4
    distance_g1 = analysis.limit_distance(g1, samples)
    distance_acc3 = analysis.limit_distance(acc3, samples)
    features = g1.preparation["features"]
    angle_min = f"{creases['normal_angle_min_deg'].min():.1f}" if len(creases["patch"]) else "-"
    smooth = edges["normal_angle_max_deg"].max(initial=0) * np.pi / 180
    return (f"| {path.stem.removeprefix('catmark_')} | {info['faces']} | {info['crease_edges']} "
            f"({info['infinitely_sharp_edges']} inf) | {g1.preparation['steps']} | {g1.patch_count} | {features['cut_edges']} | "
            f"{features['semi_sharp_made_sharp']} | {features['smoothed_dart_edges']} | {features['corners']} | "
            f"{features['smoothed_corners']} | "
            f"{creases['c0_gap_max'] / size:.0e} | {angle_min} | {smooth:.0e} | "
            f"{distance_acc3['geometry_max_relative']:.1e} | {distance_g1['geometry_max_relative']:.1e} | "
            f"{distance_g1['geometry_rms_relative']:.1e} | {distance_g1['projection_failures']} |")


def table() -> list[str]:
    """The table's lines, one row per mesh (or a comment naming why a mesh is left out)."""
    lines = [f"<!-- {date.today()}, {platform.machine()}, g1cc docs/make_crease_results.py -->",
             "| mesh | faces | creases | steps | patches | cut | made sharp | dart edges smoothed | corners | "
             "corners smoothed | crease C0 gap / diag | crease angle min (°) | smooth-edge angle max (rad) | "
             "limit dist. ACC3 | limit dist. G1 | G1 rms | G1 projections not converged |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    return lines + [line for line in map(row, paths()) if line]


def main():
    print("\n".join(table()))


if __name__ == "__main__":
    main()
