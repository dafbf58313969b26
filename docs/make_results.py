#!/usr/bin/env python3
"""Regenerates docs/results.md and docs/images/convergence_*.png: our versions of Table 1,
Table 2 and Fig. 10 of the paper, from the repo's test meshes and `shared/meshes/` when present.

    .venv/bin/python docs/make_results.py
"""

import math
import platform
import sys
import time
from datetime import date
from pathlib import Path

import g1cc
from g1cc import analysis
from g1cc.plots import plot_convergence

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
SHARED = ROOT.parent / "shared" / "meshes"
IMAGES = ROOT / "docs" / "images"
ROWS = [("acc3", None), ("cs-s", "cs-s"), ("cs-as", "cs-as"), ("ncs-s", "ncs-s"), ("ncs-as", "ncs-as")]


def surface_for(mesh, row):
    name, strategy = row
    g1 = g1cc.build(mesh, "g1", strategy or "cs-s")
    return g1cc.build(g1.mesh, "acc3") if strategy is None else g1


def subdominant_eigenvalue(n):
    """λ_N of Catmull–Clark at an interior vertex of valence N."""
    c, h = math.cos(2 * math.pi / n), math.cos(math.pi / n)
    return (5 + c + h * math.sqrt(2 * (9 + c))) / 16


def table(meshes, title):
    lines = [f"### {title}", "", "| strategy | measure | " + " | ".join(name for name, _ in meshes) + " |",
             "|---|---|" + "---:|" * len(meshes)]
    for row in ROWS:
        qualities = [analysis.edge_quality(surface_for(mesh, row)) for _, mesh in meshes]
        for key, label in (("normal_jump_l2", "[[n̂]]"), ("gauss_jump_max", "⟨c_G⟩"), ("mean_jump_max", "⟨c_M⟩")):
            lines.append(f"| {row[0]} | {label} | " + " | ".join(f"{q[key]:.1e}" for q in qualities) + " |")
    return lines


def paper_figures():
    """The paper's Fig. 1 (isophotes, ACC3 against G1, at a valence-6 EV) and Figs. 7–8
    (isophotes, Gauss and mean curvature of the four strategies at a valence-5 and a valence-8
    EV) as we render them (`g1cc.render`, zoomed on the EV), into docs/images/."""
    from g1cc.render import render, worst_ev

    carpet = lambda n: g1cc.read_mesh(DATA / "gismo" / f"ev_valence{n}_carpet.obj")  # noqa: E731
    lines = ["## Figs. 1, 7 and 8: isophotes and curvature at the EV", "",
             "Rendered by `g1cc.render` from the exact derivatives (no triangle normals), zoomed on the EV of the "
             "G+Smo carpets; Gauss and mean curvature maps share a symmetric colour range within each figure.", ""]
    six = surface_for(carpet(6), ("cs-s", "cs-s"))
    pair = [surface_for(carpet(6), ("acc3", None)), six]
    render(pair, IMAGES / "fig1_carpet6_isophotes.png", mode="isophotes", size=(420, 340), ev=worst_ev(six),
           titles=["ACC3", "G1 CS-S"], samples=24, stripes=16)
    lines += ["Fig. 1, valence 6: ACC3 (left) bends its isophotes at the patch edges around the EV; G1 CS-S "
              "(right) keeps them continuous.", "", "![fig1](images/fig1_carpet6_isophotes.png)", ""]
    strategies = [row for row in ROWS if row[1] is not None]
    for figure, valence in ((7, 5), (8, 8)):
        surfaces = [surface_for(carpet(valence), row) for row in strategies]
        ev = worst_ev(surfaces[0])
        lines.append(f"Fig. {figure}, valence {valence}, left to right " + ", ".join(name.upper() for name, _ in strategies) + ":")
        lines.append("")
        for mode in ("isophotes", "gauss", "mean"):
            name = f"fig{figure}_carpet{valence}_{mode}.png"
            render(surfaces, IMAGES / name, mode=mode, size=(320, 280), ev=ev, titles=[n.upper() for n, _ in strategies],
                   samples=24, stripes=40)
            lines += [f"![fig{figure} {mode}](images/{name})", ""]
    return lines


def remark_table():
    """The paper's Remark (Section 6.3): the singular values of D = [T_u, T_v, ∂_u, ∂_v] for
    N = 3..16, the principal angle between the two mask planes, and, on a cage with random
    heights around the EV, the angle between the G1 patch's normal at the EV and the exact
    limit normal; with the plot of the trailing singular values."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from g1cc.iga import planar_ev_domain

    lines = ["## The Remark (Section 6.3): the patch's tangent plane at an EV against the limit's", "",
             "D has columns T_u, T_v (the limit tangent masks, OpenSubdiv's scaling) and ∂_u = M10 − M00, "
             "∂_v = M01 − M00 (CS-S), over the 2N+8 stencil (`analysis.tangent_planes_at_ev`). The normal "
             "angle is measured on the valence-N domain of `iga.planar_ev_domain` (3 rings of cells) with "
             "heights drawn from N(0, 0.2²) (seed 1), edge-and-corner boundary.", "",
             "| N | σ1 | σ2 | σ3 | σ4 | σ3, σ4 with unit columns | angle between the mask planes (deg) | normal angle at the EV on a random cage (deg) |",
             "|---:|---:|---:|---:|---:|---|---:|---:|"]
    valences, trailing = list(range(3, 17)), []
    rng = np.random.default_rng(1)
    for n in valences:
        remark = analysis.tangent_planes_at_ev(n)
        domain, _ = planar_ev_domain(n, 3, ghost_rings=0)
        heights = domain.vertices.copy()
        heights[:, 2] = rng.normal(scale=0.2, size=len(heights))
        cage = g1cc.Mesh(heights, domain.faces)
        surface = g1cc.build(cage, "g1", boundary="edge-and-corner")
        limit = cage.limit_normals(boundary="edge-and-corner")[0]
        normal = surface.normals([0], [0.0], [0.0])[0]
        angle = np.degrees(2 * np.arcsin(min(1.0, np.linalg.norm(normal - limit) / 2)))
        s, unit = remark["singular_values"], remark["singular_values_normalized"]
        trailing.append(unit[2:])
        lines.append(f"| {n} | {s[0]:.3f} | {s[1]:.3f} | {s[2]:.1e} | {s[3]:.1e} | {unit[2]:.3f}, {unit[3]:.3f} | "
                     f"{remark['angles_deg'][0]:.2f} | {angle:.2f} |")
    figure, axis = plt.subplots(figsize=(6, 3.6))
    trailing = np.array(trailing)
    axis.semilogy(valences, np.maximum(trailing[:, 0], 1e-17), "o-", label="σ3 (unit columns)")
    axis.semilogy(valences, np.maximum(trailing[:, 1], 1e-17), "s-", label="σ4 (unit columns)")
    axis.set_xlabel("valence N")
    axis.set_title("Remark: trailing singular values of [T_u, T_v, ∂_u, ∂_v]")
    axis.legend()
    axis.grid(True, which="both", alpha=0.3)
    figure.tight_layout()
    figure.savefig(IMAGES / "remark_tangent_planes.png", dpi=110)
    plt.close(figure)
    return lines + ["", "![remark](images/remark_tangent_planes.png)", ""]


def main():
    started = time.time()
    single = [(f"carpet{n}", g1cc.read_mesh(DATA / "gismo" / f"ev_valence{n}_carpet.obj")) for n in (3, 5, 6, 8, 10)]
    single += [(name, g1cc.read_mesh(DATA / "opensubdiv" / f"catmark_{name}.obj")) for name in ("xord_interior", "xord_boundary")]
    surflab = sorted(SHARED.glob("surflab_pns/eop*sct.obj")) if SHARED.exists() else []
    single += [(p.stem, g1cc.read_mesh(p)) for p in surflab]
    complex_meshes = [("spot", g1cc.read_mesh(DATA / "keenan" / "spot_quadrangulated.obj")),
                      ("blub", g1cc.read_mesh(DATA / "keenan" / "blub_quadrangulated.obj")),
                      ("polycube", g1cc.read_mesh(DATA / "gismo" / "polycube.obj")),
                      ("bitorus", g1cc.read_mesh(DATA / "gismo" / "bitorus.obj")),
                      ("car", g1cc.read_mesh(DATA / "opensubdiv" / "catmark_car.obj"))]

    out = ["# Results: the paper's tables and figures, reproduced", "",
           f"Generated by `docs/make_results.py` on {date.today()} ({platform.machine()}, "
           f"{platform.python_version()}). Measures as in Section 6 of the paper and `g1cc.analysis`: "
           "[[n̂]] = sqrt(Σ_e ∫_e |n̂_L − n̂_R|²) by 8-point Gauss–Legendre quadrature per edge, ⟨c_G⟩ "
           "and ⟨c_M⟩ the largest Gauss and mean curvature jumps over the same points and the edge ends. "
           "Every mesh is first prepared (`prepare`); ACC3 is built on the same prepared mesh.", ""]
    out += ["## Table 1: meshes with one EV valence (or few)", ""]
    out += table(single, "Carpets (G+Smo), OpenSubdiv's xord meshes" + (", SurfLab's eop*sct" if surflab else ""))
    out += ["", "## Table 2: complex meshes", "", "| mesh | vertices | faces | interior EVs | boundary EVs | "
            + " | ".join(f"[[n̂]] {name}" for name, _ in ROWS) + " |", "|---|---:|---:|---|---|" + "---:|" * len(ROWS)]
    for name, mesh in complex_meshes:
        surfaces = [surface_for(mesh, row) for row in ROWS]
        info = surfaces[1].mesh.info()
        fmt = lambda d: ", ".join(f"{k}:{v}" for k, v in d.items()) or "-"  # noqa: E731
        jumps = [analysis.edge_quality(s)["normal_jump_l2"] for s in surfaces]
        out.append(f"| {name} | {info['vertices']} | {info['faces']} | {fmt(info['interior_ev_by_valence'])} | "
                   f"{fmt(info['boundary_ev_by_valence'])} | " + " | ".join(f"{j:.1e}" for j in jumps) + " |")

    out += ["", "## Fig. 10: convergence to the Catmull–Clark limit", "",
            "Levels ℓ = 0..3: the mesh refined ℓ times, then each scheme built; errors are the maxima over "
            "the exact limit samples (the original mesh refined to a fixed finest level, 16 or more samples per "
            "face of the finest level built), projected by Newton iteration. Rates: least-squares slopes of "
            "−log2(error) against the refinement level of the mesh each scheme builds on (ℓ plus its "
            "preparation steps), over the distinct levels only: levels whose preparation reaches an earlier "
            "level's mesh build the same surface (the cube's G1 levels 0 and 1). Near an EV of valence N the Catmull–Clark neighbourhood shrinks by its "
            "subdominant eigenvalue λ_N per step, not by 1/2, so the attainable geometry rate there is about "
            "−2·log2(λ_N).", "",
            "| mesh | EV valences | bound −2·log2(λ_N) | " + " | ".join(f"{n} geometry / normal" for n, _ in ROWS) + " |",
            "|---|---|---|" + "---|" * len(ROWS)]
    cube = g1cc.Mesh([[x, y, z] for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)],
                     [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]])
    studies = [("cube", cube, [3]), ("polycube", complex_meshes[2][1], [3, 5, 6])]
    studies += [(f"carpet{n}", g1cc.read_mesh(DATA / "gismo" / f"ev_valence{n}_carpet.obj"), [n]) for n in (3, 5, 6, 8)]
    for name, mesh, valences in studies:
        study = analysis.convergence(mesh, levels=3)
        bound = min(-2 * math.log2(subdominant_eigenvalue(n)) for n in valences)
        out.append(f"| {name} | {', '.join(map(str, valences))} | {bound:.2f} | " + " | ".join(
            f"{study['rates'][s]['geometry']:.2f} / {study['rates'][s]['normal']:.2f}" for s, _ in ROWS) + " |")
        plot_convergence(study, IMAGES / f"convergence_{name}.png", name)
    out += ["", "![polycube](images/convergence_polycube.png)", "", "![carpet5](images/convergence_carpet5.png)", ""]
    out += remark_table()
    out += paper_figures()
    out.append(f"(generated in {time.time() - started:.0f} s)")
    (ROOT / "docs" / "results_tables.md").write_text("\n".join(out) + "\n")
    print("\n".join(out))


if __name__ == "__main__":
    sys.exit(main())
