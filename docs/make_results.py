#!/usr/bin/env python3
"""Regenerates docs/results_tables.md (every number docs/results.md quotes) and docs/images/
(fig1*, fig7*, fig8*, fig10_ev_convergence, convergence_*, remark_tangent_planes): our versions
of the paper's Tables 1–2, Figs. 1, 7, 8 and 10 and its Remark, from the repo's test meshes and
`shared/meshes/` when present.

    .venv/bin/python docs/make_results.py
"""

import hashlib
import platform
import sys
import time
from datetime import date
from pathlib import Path

import g1cc
import make_crease_results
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


EV_CASES = [(n, False) for n in (3, 5, 6, 8, 10)] + [(n, True) for n in (4, 5, 6, 7)]
KINDS = (("geometry", "geometry"), ("normal", "unit normal"), ("non_normalised_normal", "non-normalised normal"))


def ev_case_name(valence, boundary):
    return f"boundary, valence {valence} ({valence - 1} faces)" if boundary else f"interior, valence {valence}"


def ev_convergence_section():
    """Fig. 10 as the EV-local study (`analysis.ev_convergence`, levels 0..7): the last local
    slopes of every scheme against the rates the eigenvalues predict, the local slopes per level
    of ACC3 and CS-S, and the plots with the asymptotes drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    names = [name for name, _ in ROWS]
    lines = ["## Fig. 10: convergence next to one EV, to the asymptote", "",
             "`analysis.ev_convergence`: the cage `single_ev_cage` (one EV, 4 rings of cells over a planar fan, "
             "lifted by a cubic height) refined ℓ = 0..7 times, keeping only the EV's 4 rings at each level (which "
             "the refinement of the whole cage equals there, tested), each scheme built on that, and its patches at "
             "the EV compared with the exact limit at 17×17 limit points a face (the faces refined 4 more times). "
             "Errors are maxima; slopes are local, −log2(e_{ℓ+1}/e_ℓ). Predicted (`analysis.predicted_rates`): with "
             "λ1 ≥ λ2 the leading eigenvalues of the one-ring subdivision matrix after 1 and μ the next, geometry "
             "−log2 μ, unit normal log2(λ2/μ), non-normalised normal (∂u × ∂v in the patch's parameter) "
             "−log2(λ1·λ2).", "",
             "| EV | λ1, λ2, μ | predicted geometry / normal / non-normalised | "
             + " | ".join(f"{n} slope 6→7" for n in names) + " | CS-S / ACC3 error at ℓ = 7, geometry / normal |",
             "|---|---|---|" + "---|" * len(names) + "---|"]
    studies = {}
    for valence, boundary in EV_CASES:
        study = analysis.ev_convergence(valence, boundary, levels=7)
        studies[(valence, boundary)] = study
        predicted = study["predicted"]
        first, second = predicted["tangential"]
        failures = sum(sum(v) for v in study["projection_failures"].values())
        lines.append(f"| {ev_case_name(valence, boundary)} | {first:.4f}, {second:.4f}, {predicted['mu']:.4f} | "
                     + " / ".join(f"{predicted[k]:.2f}" for k, _ in KINDS) + " | "
                     + " | ".join(" / ".join(f"{study['slopes'][s][k][-1]:.2f}" for k, _ in KINDS) for s in names)
                     + " | " + " / ".join(f"{study['errors']['cs-s'][k][-1] / study['errors']['acc3'][k][-1]:.2f}"
                                          for k in ("geometry", "normal"))
                     + " |" + (f" <!-- {failures} projections did not converge -->" if failures else ""))
    lines += ["", "Local slopes per level (ℓ → ℓ + 1 for ℓ = 0..6), ACC3 and CS-S:", "",
              "| EV | scheme | measure | " + " | ".join(f"{k}→{k + 1}" for k in range(7)) + " | predicted |",
              "|---|---|---|" + "---:|" * 8]
    for (valence, boundary), study in studies.items():
        for scheme in ("acc3", "cs-s"):
            for kind, label in KINDS:
                lines.append(f"| {ev_case_name(valence, boundary)} | {scheme} | {label} | "
                             + " | ".join(f"{v:.2f}" for v in study["slopes"][scheme][kind])
                             + f" | {study['predicted'][kind]:.2f} |")
    shown = [(3, False), (5, False), (6, False), (8, False), (4, True), (6, True)]
    figure, axes = plt.subplots(2, 3, figsize=(12, 7), sharex=True)
    styles = {"acc3": ("tab:red", "ACC3"), "cs-s": ("tab:blue", "G1 CS-S")}
    for axis, case in zip(axes.ravel(), shown):
        study = studies[case]
        levels = np.array(study["levels"])
        for kind, marker, label in (("geometry", "o", "geometry"), ("normal", "s", "normal")):
            for scheme, (colour, name) in styles.items():
                errors = np.array(study["errors"][scheme][kind])
                axis.semilogy(levels, errors, marker=marker, color=colour, linestyle="-" if kind == "geometry" else ":",
                              label=f"{name} {label}")
            # The asymptote through CS-S's last error: e_ℓ ∝ 2^(−rate·ℓ).
            rate = study["predicted"][kind]
            last = study["errors"]["cs-s"][kind][-1]
            axis.semilogy(levels, last * 2.0 ** (-rate * (levels - levels[-1])), color="0.4", linestyle="--",
                          linewidth=1, label=f"predicted {label} rate" if case == shown[0] else None)
            axis.annotate(f"{rate:.2f}", (levels[1], last * 2.0 ** (-rate * (levels[1] - levels[-1]))), fontsize=8,
                          color="0.3")
        axis.set_title(ev_case_name(*case), fontsize=10)
        axis.grid(True, which="both", alpha=0.3)
    for axis in axes[-1]:
        axis.set_xlabel("refinement level ℓ")
    for axis in axes[:, 0]:
        axis.set_ylabel("max error next to the EV")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="lower center", ncol=5, fontsize=8)
    figure.suptitle("Fig. 10: errors next to one EV, with the asymptotes the eigenvalues predict (dashed)")
    figure.tight_layout(rect=(0, 0.07, 1, 0.97))
    figure.savefig(IMAGES / "fig10_ev_convergence.png", dpi=100)
    plt.close(figure)
    return lines + ["", "![fig10](images/fig10_ev_convergence.png)", ""], studies


def boundary_normal_section():
    """OpenSubdiv's normal at a boundary EV (Biermann et al.'s mask) against the exact one, at
    the EV of `single_ev_cage(valence, boundary=True)` refined 1–3 times; when OpenSubdiv
    (libosd-dev) and g++ are present."""
    import shutil
    import subprocess
    import tempfile

    import numpy as np

    header = Path("/usr/include/opensubdiv/far/primvarRefiner.h")
    if not header.exists() or shutil.which("g++") is None:
        return ["## OpenSubdiv's boundary-EV normal", "", "(skipped: OpenSubdiv's headers or g++ are missing)", ""]
    lines = ["## OpenSubdiv's boundary-EV normal against the exact one", "",
             "‖n̂_OSD − n̂_exact‖ at the EV of `single_ev_cage(valence, boundary=True)`, the cage refined ℓ times "
             "(`tests/opensubdiv/osd_limit.cpp`), and the fan's leading eigenvalues:", "",
             "| boundary EV | leading eigenvalues after 1 | ℓ = 1 | ℓ = 2 | ℓ = 3 |", "|---|---|---:|---:|---:|"]
    measured = {}
    with tempfile.TemporaryDirectory() as folder:
        binary = Path(folder) / "osd_limit"
        subprocess.run(["g++", "-O2", "-std=c++14", "-o", str(binary), str(ROOT / "tests" / "opensubdiv" / "osd_limit.cpp"),
                        "-losdCPU"], check=True)
        for valence in (4, 5, 6, 7):
            cage = analysis.single_ev_cage(valence, boundary=True)
            path = Path(folder) / f"fan{valence}.obj"
            cage.write(path)
            differences = []
            for levels in (1, 2, 3):
                run = subprocess.run([str(binary), str(path), str(levels)], capture_output=True, text=True, check=True)
                osd = np.loadtxt(run.stdout.splitlines()).reshape(-1, 9)
                mesh = g1cc.read_mesh(path).subdivide(levels)
                row = int(np.argmin(np.linalg.norm(osd[:, :3] - mesh.vertices[0], axis=1)))
                differences.append(float(np.linalg.norm(mesh.limit_normals()[0] - osd[row, 6:9])))
            values = analysis.subdivision_eigenvalues(valence, boundary=True)[1:5]
            measured[valence] = differences
            lines.append(f"| {ev_case_name(valence, True)} | {', '.join(f'{v:.4f}' for v in values)} | "
                         + " | ".join(f"{d:.4f}" for d in differences) + " |")
    return lines + [""], measured


def table(meshes, title):
    """Table 1's measures per strategy and mesh: (lines, {strategy: {mesh: edge_quality}})."""
    lines = [f"### {title}", "", "| strategy | measure | " + " | ".join(name for name, _ in meshes) + " |",
             "|---|---|" + "---:|" * len(meshes)]
    measured = {}
    for row in ROWS:
        qualities = [analysis.edge_quality(surface_for(mesh, row)) for _, mesh in meshes]
        measured[row[0]] = {name: q for (name, _), q in zip(meshes, qualities)}
        for key, label in (("normal_jump_l2", "[[n̂]]"), ("gauss_jump_max", "⟨c_G⟩"), ("mean_jump_max", "⟨c_M⟩")):
            lines.append(f"| {row[0]} | {label} | " + " | ".join(f"{q[key]:.1e}" for q in qualities) + " |")
    return lines, measured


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


CREASE_RENDERS = [  # (mesh, mode, size of each view, caption)
    ("tent_creases0", "isophotes", (420, 320),
     "semi-sharp creases (sharpness 2): two refinement steps, after which they are smooth (nothing is cut) and "
     "have shaped the refined control points"),
    ("cube_creases2", "shaded", (420, 320), "infinitely sharp creases and corners: one curve per crease, corners "
     "interpolated, the corner fans G1 across their inner edges"),
    ("inf_crease0", "isophotes", (420, 320), "darts: crease chains that end inside the surface, smooth in the patches"),
    ("car", "isophotes", (640, 420), "OpenSubdiv's car, 1575 faces, creases of sharpness 6 (made infinitely sharp "
     "after 3 steps; `crease_steps=6` refines them away)"),
]


def crease_renders() -> list[str]:
    """Tagged OpenSubdiv meshes, ACC3 next to G1 CS-S, with the creases the surface is cut
    along drawn as orange lines, into docs/images/creases_*.png; the markdown."""
    import warnings

    from g1cc.render import render

    lines = ["Renders (`g1cc render MESH --mode isophotes --compare acc3,cs-s --creases`), ACC3 left, G1 CS-S right, "
             "creases in orange: isophotes break along the creases and stay continuous elsewhere (on ACC3 they "
             "bend at the patch edges around the EVs).", ""]
    for name, mode, size, caption in CREASE_RENDERS:
        mesh = g1cc.read_mesh(DATA / "opensubdiv" / f"catmark_{name}.obj")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the approximations are counted in the table above
            pair = [g1cc.build(mesh, "acc3"), g1cc.build(mesh, "g1")]
        render(pair, IMAGES / f"creases_{name}.png", mode=mode, size=size, titles=["ACC3", "G1 CS-S"],
               samples=8 if pair[1].patch_count > 4000 else 20, stripes=16, markers=False, creases=True)
        lines += [f"`catmark_{name}` ({mode}): {caption}.", "", f"![{name}](images/creases_{name}.png)", ""]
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
    valences, trailing, measured = list(range(3, 17)), [], {}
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
        measured[n] = {"trailing": unit[2:], "plane_angle": remark["angles_deg"][0], "normal_angle": angle}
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
    return lines + ["", "![remark](images/remark_tangent_planes.png)", ""], measured


def results_page(m):
    """docs/results.md: the paper's claims one by one, each with what we measured (every number
    from `m`, the measurements of `main`) and whether it is reproduced."""
    strategies = [name for name, strategy in ROWS if strategy]
    t1, t2, ev = m["table1"], m["table2"], m["ev"]
    # SurfLab's eop*sct meshes are planar: every measure is 0 there, for every scheme.
    curved = [mesh for mesh in t1["acc3"] if not mesh.startswith("eop")]
    planar = [mesh for mesh in t1["acc3"] if mesh.startswith("eop")]
    planar_max = max((t1[s][mesh][k] for s in t1 for mesh in planar for k in ("normal_jump_l2", "gauss_jump_max")), default=0.0)
    g1_jumps = [t1[s][mesh]["normal_jump_l2"] for s in strategies for mesh in curved]
    acc3_jumps = [t1["acc3"][mesh]["normal_jump_l2"] for mesh in curved] + [t2[n]["jumps"]["acc3"] for n in t2]
    best = {mesh: min(strategies, key=lambda s: t1[s][mesh]["gauss_jump_max"]) for mesh in curved}
    best_text = ", ".join(f"{mesh} {name.upper()}" for mesh, name in best.items())
    cg = lambda s, mesh: t1[s][mesh]["gauss_jump_max"]  # noqa: E731
    span = lambda values: f"{min(values):.1e} … {max(values):.1e}"  # noqa: E731
    complex_g1 = "; ".join(f"{name} {span([t2[name]['jumps'][s] for s in strategies])}" for name in t2)
    slope = lambda case, scheme, kind: ev[case]["slopes"][scheme][kind][-1]  # noqa: E731
    predicted = lambda case, kind: ev[case]["predicted"][kind]  # noqa: E731
    within = lambda case, kind: all(abs(slope(case, s, kind) - predicted(case, kind)) <= 0.15 for s in ("acc3", "cs-s"))  # noqa: E731
    interior = [case for case in ev if not case[1]]
    ratio = lambda case, kind: ev[case]["errors"]["cs-s"][kind][-1] / ev[case]["errors"]["acc3"][kind][-1]  # noqa: E731
    geometry_list = ", ".join(f"{slope(c, 'cs-s', 'geometry'):.2f} at N = {c[0]} ({predicted(c, 'geometry'):.2f})" for c in interior)
    cube, polycube = m["whole"]["cube"], m["whole"]["polycube"]
    remark = m["remark"]
    # At N = 4 the two planes coincide (the regular case): the ranges are over the others.
    trailing = [v["trailing"] for n, v in remark.items() if n != 4]
    plane = {n: v["plane_angle"] for n, v in remark.items()}
    normal_angles = [v["normal_angle"] for n, v in remark.items() if n != 4]
    five, six, three = (5, False), (6, False), (3, False)
    osd = m["osd_boundary"]
    crease_rows = [line for line in m["creases"] if line.startswith("| ") and not line.startswith("| mesh")]
    crease_cells = [[cell.strip() for cell in line.strip("|").split("|")] for line in crease_rows]
    gaps = [float(c[10]) for c in crease_cells]
    smooth = [float(c[12]) for c in crease_cells]
    failures = sum(int(c[16]) for c in crease_cells)
    acc3_geometry = ", ".join(f"{slope(c, 'acc3', 'geometry'):.2f} at N = {c[0]}" for c in interior)
    acc3_normal = ", ".join(f"{slope(c, 'acc3', 'normal'):.2f} at N = {c[0]}" for c in interior)
    verdict = lambda ok: "**reproduced**" if ok else "**not reproduced**"  # noqa: E731

    rows = [
        ("The G1 surface is G1 across every edge: [[n̂]] 1e-15 … 4e-11 (Tables 1–2)",
         f"[[n̂]] of the four strategies {span(g1_jumps)} on Table 1's curved meshes; {complex_g1} (`results_tables.md`, "
         f"Tables 1–2)" + (f"; on SurfLab's planar eop*sct meshes every measure of every scheme is at most {planar_max:.0e}" if planar else ""),
         verdict(max(g1_jumps) < 1e-10)),
        ("ACC3 is only C0 next to EVs (Section 3, Fig. 1)",
         f"ACC3 [[n̂]] {span(acc3_jumps)} on the same meshes; Fig. 1's isophotes break at its EV patch edges",
         verdict(min(acc3_jumps) > 1e-6)),
        ("The surface interpolates the Catmull–Clark limit at the EVs (Section 1)",
         "every patch corner of ACC3 and of the G1 strategies is its vertex's exact limit point to 1e-12 of the mesh "
         "size (`tests/test_analysis.py::test_every_patch_corner_is_the_limit_point_of_its_vertex`)", "**reproduced**"),
        ("CS-S gives the smoothest surfaces; the AS strategies rotate the patches around the EV (Section 6.1, Figs. 7–8)",
         f"on `xord_interior` ⟨c_G⟩ is {cg('cs-s', 'xord_interior'):.2g} for CS-S against {cg('cs-as', 'xord_interior'):.2g} "
         f"(CS-AS) and {cg('ncs-as', 'xord_interior'):.2g} (NCS-AS); Figs. 7–8 show the rotated isophotes of the AS "
         f"strategies. But CS-S's ⟨c_G⟩ is larger than ACC3's on carpet8 ({cg('cs-s', 'carpet8'):.2g} against "
         f"{cg('acc3', 'carpet8'):.2g}), carpet10 ({cg('cs-s', 'carpet10'):.2g} against {cg('acc3', 'carpet10'):.2g}) and "
         f"`xord_boundary` ({cg('cs-s', 'xord_boundary'):.2g} against {cg('acc3', 'xord_boundary'):.2g}): next to a "
         "high-valence or boundary EV the biquintic patches' curvature varies more across their edges than ACC3's",
         f"**partly reproduced**: the G1 strategy of least ⟨c_G⟩ is {best_text}; CS-S is not better than ACC3 everywhere"),
        ("NCS-S is slightly better than CS-S on meshes with sudden slope changes (Section 6.1)",
         f"on the sharply bent `xord_boundary` NCS-S has ⟨c_G⟩ {cg('ncs-s', 'xord_boundary'):.2g} against CS-S "
         f"{cg('cs-s', 'xord_boundary'):.2g}; on the smooth carpet5 it is the worst ({cg('ncs-s', 'carpet5'):.2g} against "
         f"{cg('cs-s', 'carpet5'):.2g})", verdict(cg('ncs-s', 'xord_boundary') < cg('cs-s', 'xord_boundary'))),
        ("Table 1's ⟨c_M⟩ values",
         f"the paper's mean curvature is κ1 + κ2: `edge_quality(s)[\"mean_jump_max_sum\"]` is that convention, "
         f"{m['mean_sum_ratio']:.3f}× our ⟨c_M⟩ with (κ1 + κ2)/2; the tables here keep ours",
         "**convention identified**"),
        ("The G1 surface converges quadratically to the Catmull–Clark limit (abstract, Section 6.3)",
         f"next to one EV (levels 0–7, `ev_convergence`) the CS-S geometry rate is {geometry_list}: the "
         "predicted −log2 μ_N, μ_N the first eigenvalue after the tangential pair (the k = 2 mode for N ≥ 5, 1/6 "
         f"for N = 3). Quadratic or better only at valence 3; over whole meshes four levels give "
         f"{cube['rates']['cs-s']['geometry']:.2f} on the cube and {polycube['rates']['cs-s']['geometry']:.2f} on the "
         "polycube, fits that have not reached the asymptote of their slowest EV",
         "**refuted as a general rate**: it is the eigenvalue's, the same for G1 and ACC3"),
        ("ACC3's geometry error converges with rate 1.5, slower than G1's (Section 6.3)",
         f"ACC3 reaches the same asymptote as CS-S at every valence ({acc3_geometry}); "
         f"the G1 surface is closer by a constant factor: at level 7 its error is {ratio(five, 'geometry'):.2f}× ACC3's "
         f"at N = 5, {ratio(six, 'geometry'):.2f}× at N = 6 and {ratio(three, 'geometry'):.2f}× at N = 3",
         "**refuted**: equal rates, a smaller constant for G1 (1.5 is the valence-5 rate of both)"),
        ("The unit-normal error converges with rate 0.7 (Section 6.3)",
         f"log2(λ_5/μ_5) = {predicted(five, 'normal'):.2f} at valence 5, measured {slope(five, 'cs-s', 'normal'):.2f} (CS-S) "
         f"and {slope(five, 'acc3', 'normal'):.2f} (ACC3); {predicted(six, 'normal'):.2f} at valence 6 "
         f"(measured {slope(six, 'cs-s', 'normal'):.2f}); {predicted(three, 'normal'):.2f} at valence 3 (measured "
         f"{slope(three, 'cs-s', 'normal'):.2f}). Our earlier 1.2 came from a four-level whole-mesh fit",
         verdict(within(five, "normal")) + " at valence 5; the rate depends on the valence"),
        ("The non-normalised normal converges with rate 1.5 (Section 6.3)",
         f"∂u × ∂v in the patch's parameter against the limit's: −log2(λ1·λ2) = {predicted(six, 'non_normalised_normal'):.2f} "
         f"at valence 6 (measured {slope(six, 'cs-s', 'non_normalised_normal'):.2f}), "
         f"{predicted(five, 'non_normalised_normal'):.2f} at valence 5 (measured {slope(five, 'cs-s', 'non_normalised_normal'):.2f}). "
         "It measures how fast the EV's faces shrink, not how well the tangent plane is approximated: the "
         "relative error does not converge (no polynomial patch reproduces the characteristic map)",
         "**reproduced** at valence 6, with the reason"),
        ("ACC3's normal error oscillates and does not converge (Section 6.3)",
         f"ACC3's unit-normal error converges at the same rate as CS-S's ({acc3_normal}), "
         f"{1 / ratio(five, 'normal'):.1f}× larger than CS-S's at valence 5, level 7",
         "**refuted**"),
        ("Remark (Section 6.3): two trailing singular values of D = [T_u, T_v, ∂_u, ∂_v] are small",
         f"with unit columns σ3, σ4 are {min(min(t) for t in trailing):.3f} … {max(max(t) for t in trailing):.3f} for "
         f"N = 3..16 but 4 (at N = 4: {max(remark[4]['trailing']):.0e}, the planes coincide); the two planes are {plane[5]:.1f}° apart at N = 5, {plane[3]:.1f}° at N = 3, "
         f"{plane[16]:.1f}° at N = 16; on random cages the patch normal at the EV is {min(normal_angles):.1f}–"
         f"{max(normal_angles):.1f}° from the limit's", "**reproduced**: close, not equal"),
        ("Boundary EVs (Section 5.4) are G1 like interior ones",
         f"[[n̂]] on `xord_boundary` (boundary EVs of 3 to 5 faces) {span([t1[s]['xord_boundary']['normal_jump_l2'] for s in strategies])}; "
         f"next to a boundary EV the rates follow the same eigenvalue rule where the spectrum is simple "
         f"(valence 4: geometry {slope((4, True), 'cs-s', 'geometry'):.2f}, predicted {predicted((4, True), 'geometry'):.2f}; "
         "still approaching it at level 7)", "**reproduced**"),
        ("Few control points: 16 or 36 per patch (Section 1)",
         "bicubic patches on regular faces, biquintic next to EVs (`Surface.degrees`); the builds' speed is in "
         "`docs/performance.md`", "**reproduced**"),
    ]
    lines = ["# Reproducing the paper's measurements", "",
             "Every number on this page is measured by `docs/make_results.py` (`.venv/bin/python docs/make_results.py`, "
             "a few minutes), which writes this page, the detailed tables in `docs/results_tables.md` and the figures in "
             "`docs/images/`. Measures are those of Section 6 of the paper, defined in `g1cc.analysis`.", "",
             "## The paper's claims, one by one", "",
             "| claim of the paper | what we measured | verdict |", "|---|---|---|"]
    lines += [f"| {claim} | {what} | {judged} |" for claim, what, judged in rows]
    lines += ["", "## Convergence next to an EV: the theory, corrected by measurement", "",
              "Near an EV the refined neighbourhood is a sum of eigen-components of the subdivision matrix "
              "(`analysis.subdivision_matrix`, the one-ring's, 2N + 1 vertices). After the eigenvalue 1, the two leading "
              "eigenvalues λ1 ≥ λ2 span the tangent plane; a distance measured by projection does not see them, and "
              "the next eigenvalue μ leads what no polynomial patch reproduces. Hence geometry −log2 μ, unit normal "
              "log2(λ2/μ), non-normalised normal −log2(λ1·λ2) (`analysis.predicted_rates`). Measured with "
              "`analysis.ev_convergence` (levels 0–7, dense samples at the EV's faces; table and plots in "
              "`results_tables.md`):", ""]
    lines += ["| EV | predicted geometry / normal | CS-S last slope | ACC3 last slope | within ±0.15 |", "|---|---|---|---|---|"]
    for case in ev:
        ok = within(case, "geometry") and within(case, "normal")
        lines.append(f"| {ev_case_name(*case)} | {predicted(case, 'geometry'):.2f} / {predicted(case, 'normal'):.2f} | "
                     f"{slope(case, 'cs-s', 'geometry'):.2f} / {slope(case, 'cs-s', 'normal'):.2f} | "
                     f"{slope(case, 'acc3', 'geometry'):.2f} / {slope(case, 'acc3', 'normal'):.2f} | {'yes' if ok else 'no'} |")
    lines += ["",
              f"- **The hypothesis min(2, −log2 μ_N) with μ_N the k = 2 eigenvalue is confirmed for N ≥ 5 and refuted at "
              f"N = 3.** There the k = 2 mode is the k = 1 mode (λ_3 = {ev[three]['predicted']['tangential'][0]:.4f}, "
              f"tangential), the next eigenvalue is the k = 0 block's μ_3 = {ev[three]['predicted']['mu']:.4f} = 1/6, and both "
              f"schemes converge at {slope(three, 'acc3', 'geometry'):.2f}–{slope(three, 'cs-s', 'geometry'):.2f}, faster than "
              "2: no cap at 2 applies, since the patches reproduce the quadratic terms (eigenvalue 1/4) exactly.",
              "- **The tests** (`tests/test_analysis.py::test_ev_convergence_reaches_the_rates_the_eigenvalues_predict`) "
              "assert the last local slope within ±0.15 of the prediction for CS-S and ACC3 at N = 3, 5, 6, for all "
              "three measures.",
              "- **Boundary EVs** converge more slowly to their asymptote (two different tangential eigenvalues, "
              "λ1 and the boundary curve's 1/2). With 4 faces (valence 5) the eigenvalue 1/2 is double and defective "
              "(one eigenvector, `tests/test_analysis.py`), so the expansion has ℓ·2^−ℓ terms and the simple rule "
              "does not apply; with 5 faces or more the two leading eigenvalues both exceed the boundary curve's 1/2 "
              "and the limit has no tangent plane in the classical sense at the EV (docs/conventions.md); there the "
              "geometry rate is −log2(1/2) = 1.",
              "- **Whole-mesh studies** (`analysis.convergence`, four levels) do not reach these asymptotes: their fits "
              f"(cube {cube['rates']['cs-s']['geometry']:.2f}, polycube {polycube['rates']['cs-s']['geometry']:.2f} for "
              "CS-S geometry) mix the pre-asymptotic levels of every EV. Levels that build the same surface (G1 on the "
              "cube, whose EVs are adjacent, needs one preparation step; Spot needs two) are named by the study, the CLI "
              "and the report, and left out of the rates.", ""]
    lines += ["## OpenSubdiv's normal at boundary EVs", "",
              "OpenSubdiv computes the normal at a boundary EV with 3 or more faces from Biermann et al.'s mask, which "
              "is not a limit tangent of the standard rules; g1cc uses the exact eigenvector (docs/conventions.md). The "
              "difference depends on the mesh and shrinks with refinement; it is not a bound. At the EV of "
              "`single_ev_cage(valence, boundary=True)`:", ""]
    if osd:
        lines += ["| boundary EV | refined once | twice | three times |", "|---|---:|---:|---:|"]
        lines += [f"| {ev_case_name(v, True)} | " + " | ".join(f"{d:.4f}" for d in diffs) + " |" for v, diffs in osd.items()]
    else:
        lines += ["(not measured here: OpenSubdiv's headers or g++ are missing)"]
    lines += ["", "## Creased meshes", "",
              "Every tagged OpenSubdiv mesh of the repo and of `shared/meshes/opensubdiv/` (up to 2000 cage faces), "
              "built with both schemes (`docs/make_crease_results.py`; the rules are in docs/conventions.md, "
              "\"Creases, corners and holes\"). *steps*: Catmull–Clark steps of preparation (semi-sharp creases, at "
              "most 3, the default `crease_steps`, then the precondition); *cut*: crease edges the patches are cut along; *made sharp*: crease "
              "edges still semi-sharp after those steps, made infinitely sharp; *dart edges smoothed* and *corners "
              "smoothed*: features the patches pass by (`preparation[\"features\"]`); *crease C0 gap*: largest gap "
              "across a crease at 4 Gauss points per edge over the bounding-box diagonal; *crease angle min*: "
              "smallest normal angle across a crease; *smooth-edge angle*: largest normal angle across the other "
              "edges of the G1 surface (corners included); *limit dist.*: `limit_distance` (16 samples per "
              "patch, 4 beyond 20k patches), largest and rms, over the diagonal, against the creased limit of "
              "`Surface.mesh` (whose creases made sharp are infinitely sharp).", "",
              f"Creases are one curve (gaps ≤ {max(gaps):.0e} of the diagonal), the G1 surface is G1 elsewhere to "
              f"{max(smooth):.0e} rad, and {failures} projections did not converge. The distance to the creased limit is "
              "of the order of the untagged meshes' except where the patches pass a feature by: darts, sharp vertices "
              "on no crease, and Chaikin creasing (not applied, warned).", ""]
    lines += m["creases"]
    lines += [""] + m["crease_renders"]
    lines += ["## Independent limit check", "",
              "`tests/test_opensubdiv.py` compares our refined vertices, limit points and normals with OpenSubdiv's "
              "`Far::PrimvarRefinerReal<double>::Limit` on the shared meshes and the repo's; the documented "
              "differences (valence-2 vertices, boundary-EV normals, darts) are in docs/conventions.md.", ""]
    return stamped("\n".join(lines) + "\n")


def stamped(body: str) -> str:
    """The page with a first line naming its generator and the hashes of the script and of the
    page below it, which `tests/test_docs.py` checks: a page edited by hand, or a script changed
    without regenerating, fails there."""
    script = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:16]
    page = hashlib.sha256(body.encode()).hexdigest()[:16]
    return f"<!-- generated by docs/make_results.py: script {script}, page {page}; edit the script, not this page -->\n" + body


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
    measured = {}
    out = ["# Results: the paper's tables and figures, reproduced", "",
           f"Generated by `docs/make_results.py` on {date.today()} ({platform.machine()}, "
           f"{platform.python_version()}), with `docs/results.md`, which quotes these tables. Measures as in Section 6 "
           "of the paper and `g1cc.analysis`: [[n̂]] = sqrt(Σ_e ∫_e |n̂_L − n̂_R|²) by 8-point Gauss–Legendre "
           "quadrature per edge, ⟨c_G⟩ and ⟨c_M⟩ the largest Gauss and mean curvature jumps over the same points and "
           "the edge ends (⟨c_M⟩ with the mean curvature (κ1 + κ2)/2). Every mesh is first prepared (`prepare`); "
           "ACC3 is built on the same prepared mesh.", ""]
    out += ["## Table 1: meshes with one EV valence (or few)", ""]
    lines, measured["table1"] = table(single, "Carpets (G+Smo), OpenSubdiv's xord meshes" + (", SurfLab's eop*sct" if surflab else ""))
    out += lines
    out += ["", "## Table 2: complex meshes", "", "| mesh | vertices | faces | interior EVs | boundary EVs | "
            + " | ".join(f"[[n̂]] {name}" for name, _ in ROWS) + " |", "|---|---:|---:|---|---|" + "---:|" * len(ROWS)]
    measured["table2"] = {}
    for name, mesh in complex_meshes:
        surfaces = [surface_for(mesh, row) for row in ROWS]
        info = surfaces[1].mesh.info()
        fmt = lambda d: ", ".join(f"{k}:{v}" for k, v in d.items()) or "-"  # noqa: E731
        jumps = [analysis.edge_quality(s)["normal_jump_l2"] for s in surfaces]
        measured["table2"][name] = {"jumps": dict(zip((n for n, _ in ROWS), jumps)), "patches": surfaces[1].patch_count}
        out.append(f"| {name} | {info['vertices']} | {info['faces']} | {fmt(info['interior_ev_by_valence'])} | "
                   f"{fmt(info['boundary_ev_by_valence'])} | " + " | ".join(f"{j:.1e}" for j in jumps) + " |")
    carpet5 = surface_for(single[1][1], ("cs-s", "cs-s"))
    quality = analysis.edge_quality(carpet5)
    measured["mean_sum_ratio"] = quality["mean_jump_max_sum"] / quality["mean_jump_max"]

    lines, measured["ev"] = ev_convergence_section()
    out += lines
    out += ["## Convergence of whole meshes", "",
            "Levels ℓ = 0..3: the mesh refined ℓ times, then each scheme built; errors are the maxima over "
            "the exact limit samples (the original mesh refined to a fixed finest level, 16 or more samples per "
            "face of the finest level built), projected by Newton iteration. Rates: least-squares slopes of "
            "−log2(error) against the refinement level of the mesh each scheme builds on (ℓ plus its "
            "preparation steps), over the distinct levels only: levels whose preparation reaches an earlier "
            "level's mesh build the same surface (the cube's G1 levels 0 and 1). *Asymptotic*: the slowest of "
            "the mesh's EVs by `analysis.predicted_rates` (interior EVs; the carpets' boundary is regular); four "
            "levels do not reach it (see the EV-local study above).", "",
            "| mesh | EV valences | asymptotic geometry / normal | " + " | ".join(f"{n} geometry / normal" for n, _ in ROWS) + " |",
            "|---|---|---|" + "---|" * len(ROWS)]
    cube = g1cc.Mesh([[x, y, z] for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)],
                     [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]])
    studies = [("cube", cube, [3]), ("polycube", complex_meshes[2][1], [3, 5, 6])]
    studies += [(f"carpet{n}", g1cc.read_mesh(DATA / "gismo" / f"ev_valence{n}_carpet.obj"), [n]) for n in (3, 5, 6, 8)]
    measured["whole"] = {}
    for name, mesh, valences in studies:
        study = analysis.convergence(mesh, levels=3)
        measured["whole"][name] = study
        rates = [analysis.predicted_rates(n) for n in valences]
        slowest = min(r["geometry"] for r in rates), min(r["normal"] for r in rates)
        out.append(f"| {name} | {', '.join(map(str, valences))} | {slowest[0]:.2f} / {slowest[1]:.2f} | " + " | ".join(
            f"{study['rates'][s]['geometry']:.2f} / {study['rates'][s]['normal']:.2f}" for s, _ in ROWS) + " |")
        plot_convergence(study, IMAGES / f"convergence_{name}.png", name)
    out += ["", "![polycube](images/convergence_polycube.png)", "", "![carpet5](images/convergence_carpet5.png)", ""]
    lines, measured["osd_boundary"] = boundary_normal_section()
    out += lines
    lines, measured["remark"] = remark_table()
    out += lines
    out += paper_figures()
    measured["creases"] = make_crease_results.table()
    measured["crease_renders"] = crease_renders()
    out.append(f"(generated in {time.time() - started:.0f} s)")
    (ROOT / "docs" / "results_tables.md").write_text("\n".join(out) + "\n")
    (ROOT / "docs" / "results.md").write_text(results_page(measured))
    print(f"wrote docs/results_tables.md, docs/results.md and docs/images/ in {time.time() - started:.0f} s")


if __name__ == "__main__":
    sys.exit(main())
