#!/usr/bin/env python3
"""Regenerates docs/iga_results.md and docs/images/iga_*.png: the measured half of
docs/iga.md (convergence of the biharmonic and Poisson problems, near-EV error maps, the
Laplace–Beltrami spectrum, the C1 check, assembly times, agreement with G+Smo).

    .venv/bin/python docs/make_iga_results.py
"""

import os
import platform
import subprocess
import sys
import time
from datetime import date
from pathlib import Path

import numpy as np

import g1cc
from g1cc import iga

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
IMAGES = ROOT / "docs" / "images"

# The manufactured solution u = sin(2x + 0.3) cos(1.5y).
SOLUTION = iga.SineSolution()
exact, gradient, hessian = SOLUTION.value, SOLUTION.gradient, SOLUTION.hessian


def biharmonic(surface, domain):
    return iga.solve_biharmonic(surface, SOLUTION.bilaplacian, exact, SOLUTION.normal_derivative, domain=domain)


def projection(surface, domain):
    """The L2 projection of the solution onto the space (its best approximation in L2)."""
    from scipy.sparse.linalg import spsolve

    mass = iga.mass_matrix(surface, domain=domain)
    used = np.flatnonzero(np.diff(mass.indptr) > 0)
    coefficients = np.zeros(mass.shape[0])
    coefficients[used] = spsolve(mass[used][:, used].tocsc(), iga.load_vector(surface, exact, domain=domain)[used])
    return coefficients


def poisson(surface, domain):
    return iga.solve_poisson(surface, lambda x, y, z: -SOLUTION.laplacian(x, y, z), exact, domain=domain)


def study(valence, scheme, levels, solve, sectors=None):
    """Per level: (domain patches, errors {L2, H1, H2}, errors on the EV's patches, seconds)."""
    mesh, inner = iga.planar_ev_domain(valence, 2, sectors=sectors)
    # The cage faces at the EV (the centre, vertex 0): each sector's first face.
    at_ev = [f for f in inner if 0 in mesh.faces[f]]
    rows = []
    for level in range(levels):
        started = time.time()
        surface = g1cc.build(mesh.subdivide(level, boundary="edge-and-corner") if level else mesh, scheme,
                             boundary="edge-and-corner")
        domain = iga.domain_of_faces(surface, inner, level)
        coefficients = solve(surface, domain)
        whole = iga.errors(surface, coefficients, exact, gradient, hessian, domain=domain)
        near = iga.errors(surface, coefficients, exact, gradient, hessian, domain=iga.domain_of_faces(surface, at_ev, level))
        rows.append((domain.size, whole, near, time.time() - started))
        print(f"  valence {valence} {scheme} level {level}: {domain.size} patches, L2 {whole['L2']:.2e} "
              f"({rows[-1][3]:.1f} s)", flush=True)
    return rows


def rate(rows, k, key, part=1):
    return np.log2(rows[k - 1][part][key] / rows[k][part][key]) if k else None


def convergence_table(title, cases):
    lines = [f"## {title}", "", "| case | level | patches | L2 | rate | H1 | rate | H2 | rate |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for label, rows in cases:
        for k, (patches, errors, _, _) in enumerate(rows):
            cells = []
            for key in ("L2", "H1", "H2"):
                r = rate(rows, k, key)
                cells += [f"{errors[key]:.2e}", "" if r is None else f"{r:.2f}"]
            lines.append(f"| {label} | {k} | {patches} | " + " | ".join(cells) + " |")
    return lines + [""]


def near_ev_table(cases):
    lines = ["## Where the error is: the EV's cage faces against the whole domain (finest level)", "",
             "| case | EV faces' share of the domain | share of L2² | share of H1² | share of H2² | H2 rate on the EV faces | H2 rate elsewhere |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for label, rows, ev_fraction in cases:
        whole, near = rows[-1][1], rows[-1][2]
        share = {key: (near[key] / whole[key]) ** 2 for key in ("L2", "H1", "H2")}
        before_whole, before_near = rows[-2][1], rows[-2][2]
        rest = lambda errors, near_errors: np.sqrt(max(errors["H2"] ** 2 - near_errors["H2"] ** 2, 1e-300))  # noqa: E731
        rate_rest = np.log2(rest(before_whole, before_near) / rest(whole, near))
        lines.append(f"| {label} | {ev_fraction:.1%} | {share['L2']:.1%} | {share['H1']:.1%} | {share['H2']:.1%} | "
                     f"{rate(rows, len(rows) - 1, 'H2', part=2):.2f} | {rate_rest:.2f} |")
    return lines + [""]


def plot_convergence(cases, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    for axis, key, optimal in zip(axes, ("L2", "H1", "H2"), (4, 3, 2)):
        for label, rows in cases:
            h = 2.0 ** -np.arange(len(rows))
            axis.loglog(h, [r[1][key] for r in rows], "--o" if "ACC3" in label else "-o", label=label, markersize=4)
        h = 2.0 ** -np.arange(len(cases[0][1]))
        axis.loglog(h, cases[0][1][-1][1][key] * (h / h[-1]) ** optimal, ":", color="gray", label=f"h^{optimal}")
        axis.set_xlabel("h (cage spacing / 2^level)")
        axis.set_title(f"{key} error")
        axis.invert_xaxis()
        axis.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    figure.suptitle("Biharmonic equation Δ²u = f, clamped, planar domains with one interior EV")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def plot_error_maps(path, valence=5, level=3):
    """|u − u_h| and |∇²(u − u_h)| on the domain, G1 against ACC3."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mesh, inner = iga.planar_ev_domain(valence, 2)
    fine = mesh.subdivide(level, boundary="edge-and-corner")
    figure, axes = plt.subplots(2, 2, figsize=(10, 9))
    for column, scheme in enumerate(("g1", "acc3")):
        surface = g1cc.build(fine, scheme, boundary="edge-and-corner")
        domain = iga.domain_of_faces(surface, inner, level)
        coefficients = biharmonic(surface, domain)
        t = (np.arange(6) + 0.5) / 6
        u, v = (g.ravel() for g in np.meshgrid(t, t, indexing="ij"))
        ids = np.repeat(domain, u.size)
        uu, vv = np.tile(u, domain.size), np.tile(v, domain.size)
        f = iga.evaluate(surface, coefficients, ids, uu, vv)
        points = surface.evaluate(ids, uu, vv)["P"]
        x, y, z = points.T
        maps = (np.abs(f["value"] - exact(x, y, z)), np.linalg.norm((f["hessian"] - hessian(x, y, z)).reshape(-1, 9), axis=1))
        for row, (values, name) in enumerate(zip(maps, ("|u − u_h|", "|∇²(u − u_h)|"))):
            axis = axes[row, column]
            drawn = axis.scatter(x, y, c=np.log10(np.maximum(values, 1e-12)), s=2, cmap="magma")
            axis.set_aspect("equal")
            axis.set_title(f"{scheme.upper()}, level {level}: log10 {name}")
            figure.colorbar(drawn, ax=axis, shrink=0.8)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


def spectrum_table(meshes, levels, count=8):
    lines = ["## Laplace–Beltrami spectrum on closed surfaces (G1, eigsh shift-invert)", "",
             "| surface | level | patches | λ0 | λ1 … λ7 | constant eigenvector: max deviation | seconds |", "|---|---:|---:|---:|---|---:|---:|"]
    for name, mesh in meshes:
        for level in range(levels):
            started = time.time()
            surface = g1cc.build(mesh.subdivide(level) if level else mesh, "g1")
            values, vectors = iga.laplace_beltrami_eigenpairs(surface, count)
            constant = vectors[:, 0] / vectors[:, 0].mean()
            lines.append(f"| {name} | {level} | {surface.patch_count} | {values[0]:.1e} | "
                         + ", ".join(f"{v:.6f}" for v in values[1:]) + f" | {np.abs(constant - 1).max():.1e} | {time.time() - started:.1f} |")
            print(f"  spectrum {name} level {level}", flush=True)
    return lines + [""]


def gradient_jump(surface, coefficients, samples=7):
    adjacency = surface.adjacency
    patch, side = np.nonzero(adjacency["neighbor"] >= 0)
    t = np.tile(np.linspace(0, 1, samples)[1:-1], patch.size)
    sides = np.repeat(side, samples - 2)
    other, other_side = (np.repeat(adjacency[k][patch, side], samples - 2) for k in ("neighbor", "neighbor_side"))
    reversed_ = np.repeat(adjacency["reversed"][patch, side], samples - 2)

    def uv(s, t):
        return np.where(s == 1, 1.0, np.where(s == 3, 0.0, t)), np.where(s == 0, 0.0, np.where(s == 2, 1.0, t))

    ours = iga.evaluate(surface, coefficients, np.repeat(patch, samples - 2), *uv(sides, t))["gradient"]
    theirs = iga.evaluate(surface, coefficients, other, *uv(other_side, np.where(reversed_, 1 - t, t)))["gradient"]
    return np.linalg.norm(ours - theirs, axis=1).max() / max(np.abs(ours).max(), np.abs(theirs).max())


def c1_table():
    lines = ["## C1 check: largest jump of the surface gradient across patch edges (relative to the largest gradient)", "",
             "Random coefficients (two draws) and single basis functions (three vertices), 5 points inside each edge.", "",
             "| mesh | G1 | ACC3 |", "|---|---:|---:|"]
    meshes = [("carpet3", "gismo/ev_valence3_carpet.obj"), ("carpet5", "gismo/ev_valence5_carpet.obj"),
              ("carpet6", "gismo/ev_valence6_carpet.obj"), ("carpet10", "gismo/ev_valence10_carpet.obj"),
              ("xord_boundary (boundary EVs 4–7)", "opensubdiv/catmark_xord_boundary.obj"),
              ("spot", "keenan/spot_quadrangulated.obj"), ("bitorus", "gismo/bitorus.obj")]
    for label, name in meshes:
        mesh = g1cc.read_mesh(DATA / name)
        cells = []
        for scheme in ("g1", "acc3"):
            surface = g1cc.build(mesh, scheme, boundary="edge-and-corner")
            n = iga.dimension(surface)
            rng = np.random.default_rng(1)
            draws = [rng.standard_normal(n) for _ in range(2)] + [np.eye(n)[w] for w in (0, n // 3, n - 1)]
            cells.append(f"{max(gradient_jump(surface, c) for c in draws):.1e}")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines + [""]


def timing_table():
    """Assembly of the three matrices on Blub refined twice, one and all threads, in fresh
    processes (RAYON_NUM_THREADS), with a digest of the values to show they are the same bits."""
    script = ("import time, hashlib, g1cc; from g1cc import iga;"
              f"s = g1cc.build(g1cc.read_mesh({str(DATA / 'keenan/blub_quadrangulated.obj')!r}).subdivide(2), 'g1');"
              "iga.mass_matrix(s);"  # warm: the B-spline grids are found once per surface
              "t = time.perf_counter(); m = iga.matrices(s); t = time.perf_counter() - t;"
              "print(s.patch_count, m['mass'].shape[0], m['mass'].nnz, t,"
              " hashlib.sha256(b''.join(m[k].data.tobytes() for k in m)).hexdigest()[:16])")
    lines = ["## Assembly time (mass, stiffness and bilaplacian together)", "",
             "| surface | patches | functions | nonzeros | threads | seconds | digest of the values |", "|---|---:|---:|---:|---:|---:|---|"]
    for threads in (1, os.cpu_count()):
        out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                             env={**os.environ, "RAYON_NUM_THREADS": str(threads)}).stdout.split()
        lines.append(f"| Blub refined twice | {out[0]} | {out[1]} | {out[2]} | {threads} | {float(out[3]):.2f} | `{out[4]}` |")
    return lines + [""]


def gismo_table():
    """Our matrices against G+Smo's own assembly over our exported multipatch and S."""
    try:
        import pygismo  # noqa: F401
    except ImportError:
        return ["(pygismo is not installed: the comparison with G+Smo was not run.)", ""]
    lines = ["## Against G+Smo (pygismo): its assembly over our multipatch and S", "",
             "| domain | matrix | largest difference / largest entry: both 20 points a direction | G+Smo's default rule (degree + 1) against ours (degree + 2) |",
             "|---|---|---:|---:|"]
    for valence in (4, 5, 6):
        mesh, _ = iga.planar_ev_domain(valence, 2)
        surface = g1cc.build(mesh, "g1", boundary="edge-and-corner")
        theirs, theirs_default = iga.gismo_matrices(surface, extra_points=16), iga.gismo_matrices(surface)
        ours, ours_default = iga.matrices(surface, ["mass", "bilaplacian"], quadrature=20), iga.matrices(surface, ["mass", "bilaplacian"])
        for name in ("mass", "bilaplacian"):
            scale = abs(ours[name]).max()
            lines.append(f"| valence {valence} | {name} | {abs(theirs[name] - ours[name]).max() / scale:.1e} | "
                         f"{abs(theirs_default[name] - ours_default[name]).max() / scale:.1e} |")
    return lines + [""]


def main():
    started = time.time()
    out = ["# Isogeometric analysis: measured results", "",
           f"Generated by `docs/make_iga_results.py` on {date.today()} ({platform.machine()}, {os.cpu_count()} cores, "
           f"Python {platform.python_version()}); the method and the reading of these numbers are in "
           "[iga.md](iga.md). Manufactured solution u = sin(2x + 0.3) cos(1.5y) on the planar domains of "
           "`iga.planar_ev_domain` (2×2 cells a sector, one ghost ring), refined `level` times; rates are log2 of "
           "successive errors (h halves each level). Optimal for bicubic C2 splines: 4 (L2), 3 (H1), 2 (H2).", ""]
    print("biharmonic, interior EVs", flush=True)
    interior = [("regular (valence 4)", study(4, "g1", 5, biharmonic))]
    for valence in (3, 5, 6):
        interior.append((f"G1, valence {valence}", study(valence, "g1", 6, biharmonic)))
    for valence in (5, 6):
        interior.append((f"ACC3, valence {valence}", study(valence, "acc3", 5, biharmonic)))
    out += convergence_table("Biharmonic Δ²u = f, clamped, one interior EV", interior)
    plot_convergence(interior, IMAGES / "iga_biharmonic_convergence.png")
    out += ["![convergence](images/iga_biharmonic_convergence.png)", ""]
    # The EV's cage faces: one of each sector's 2×2, a quarter of the domain's faces.
    out += near_ev_table([(label, rows, 1 / 4) for label, rows in interior[1:]])
    print("error maps", flush=True)
    plot_error_maps(IMAGES / "iga_error_maps.png")
    out += ["![error maps](images/iga_error_maps.png)", ""]
    print("biharmonic, boundary", flush=True)
    boundary = [("L2 projection, regular boundary", study(4, "g1", 5, projection, sectors=2)),
                ("regular boundary (2 sectors of 90°)", study(4, "g1", 5, biharmonic, sectors=2)),
                ("boundary EV, 4 edges (3 sectors of 60°)", study(6, "g1", 5, biharmonic, sectors=3)),
                ("boundary EV, 5 edges (4 sectors of 45°)", study(8, "g1", 5, biharmonic, sectors=4))]
    out += convergence_table("Biharmonic, clamped, with a boundary under Catmull–Clark's boundary rules (G1)", boundary)
    print("poisson", flush=True)
    out += convergence_table("Poisson −Δu = f, Dirichlet", [("regular (valence 4)", study(4, "g1", 5, poisson)),
                                                              ("G1, valence 5", study(5, "g1", 5, poisson)),
                                                              ("ACC3, valence 5", study(5, "acc3", 5, poisson))])
    print("spectra", flush=True)
    i, j = np.meshgrid(np.arange(12), np.arange(8), indexing="ij")
    phi, theta = 2 * np.pi * i / 12, 2 * np.pi * j / 8
    vertices = np.stack([(3 + np.cos(theta)) * np.cos(phi), (3 + np.cos(theta)) * np.sin(phi), np.sin(theta)], -1).reshape(-1, 3)
    index = lambda a, b: (a % 12) * 8 + (b % 8)  # noqa: E731
    faces = np.stack([index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)], -1).reshape(-1, 4)
    out += spectrum_table([("spot", g1cc.read_mesh(DATA / "keenan/spot_quadrangulated.obj")),
                           ("bitorus (genus 2)", g1cc.read_mesh(DATA / "gismo/bitorus.obj")),
                           ("torus 12×8 (genus 1)", g1cc.Mesh(vertices, faces))], 3)
    print("C1, timing, G+Smo", flush=True)
    out += c1_table() + timing_table() + gismo_table()
    out += [f"Total time of this script: {time.time() - started:.0f} s.", ""]
    (ROOT / "docs" / "iga_results.md").write_text("\n".join(out))
    print(f"done in {time.time() - started:.0f} s")


if __name__ == "__main__":
    main()
