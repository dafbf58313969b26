#!/usr/bin/env python3
"""Regenerates docs/results_tables.md (every number docs/results.md quotes) and docs/images/
(fig1*, fig7*, fig8*, fig10_ev_convergence, convergence_*, remark_tangent_planes): our versions
of the paper's Tables 1–2, Figs. 1, 7, 8 and 10 and its Remark, from the repo's test meshes and
`shared/meshes/` when present.

    .venv/bin/python docs/make_results.py
"""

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
    return lines + ["", "![fig10](images/fig10_ev_convergence.png)", ""]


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
            lines.append(f"| {ev_case_name(valence, True)} | {', '.join(f'{v:.4f}' for v in values)} | "
                         + " | ".join(f"{d:.4f}" for d in differences) + " |")
    return lines + [""]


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

    out += ev_convergence_section()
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
    for name, mesh, valences in studies:
        study = analysis.convergence(mesh, levels=3)
        rates = [analysis.predicted_rates(n) for n in valences]
        slowest = min(r["geometry"] for r in rates), min(r["normal"] for r in rates)
        out.append(f"| {name} | {', '.join(map(str, valences))} | {slowest[0]:.2f} / {slowest[1]:.2f} | " + " | ".join(
            f"{study['rates'][s]['geometry']:.2f} / {study['rates'][s]['normal']:.2f}" for s, _ in ROWS) + " |")
        plot_convergence(study, IMAGES / f"convergence_{name}.png", name)
    out += ["", "![polycube](images/convergence_polycube.png)", "", "![carpet5](images/convergence_carpet5.png)", ""]
    out += boundary_normal_section()
    out += remark_table()
    out += paper_figures()
    out.append(f"(generated in {time.time() - started:.0f} s)")
    (ROOT / "docs" / "results_tables.md").write_text("\n".join(out) + "\n")
    print("\n".join(out))


if __name__ == "__main__":
    sys.exit(main())
