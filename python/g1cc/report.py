"""Viewing layer: one self-contained HTML report of a mesh: its statistics (Table 2 of the
paper), the quality of every scheme (Table 1: [[n̂]], ⟨c_G⟩, ⟨c_M⟩, distance to the limit), the
convergence plot (Fig. 10) and ACC3 against G1 renders of the whole object and of its
highest-valence EV (Fig. 1). Images are embedded as base64 PNG."""

from __future__ import annotations

import base64
import html
import os
import tempfile
import warnings
from pathlib import Path

from g1cc import analysis
from g1cc.files import write_text_atomically
from g1cc.surface import build, rebuild



def _image(path: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _histogram(counts: dict) -> str:
    return ", ".join(f"{k}:{v}" for k, v in counts.items()) or "–"


def _can_render() -> bool:
    try:
        import pyvista  # noqa: F401
    except ImportError:
        return False
    return True


def write_report(mesh, path: str | os.PathLike, *, levels: int = 2, name: str = "mesh", progress=None) -> dict:
    """Writes the report of `mesh` to `path` (atomically) and returns its numbers."""
    from g1cc.plots import plot_convergence
    from g1cc.render import render, worst_ev

    step = progress or (lambda: None)
    g1 = build(mesh, "g1")
    prepared = g1.mesh
    surfaces = {scheme: rebuild(g1, "acc3") if scheme == "acc3" else rebuild(g1, "g1", scheme) for scheme in analysis.SCHEME_NAMES}
    step()
    quality = {}
    for scheme, surface in surfaces.items():
        edges = analysis.edge_quality(surface)
        limit = analysis.limit_distance(surface, samples_per_face=16)
        quality[scheme] = {"normal_jump_l2": edges["normal_jump_l2"], "gauss_jump_max": edges["gauss_jump_max"],
                           "mean_jump_max": edges["mean_jump_max"], "normal_angle_max_deg": edges["normal_angle_max_deg"],
                           "limit_geometry_max_relative": limit["geometry_max_relative"], "limit_normal_max": limit["normal_max"],
                           "projection_failures": limit["projection_failures"]}
    step()
    study = analysis.convergence(mesh, levels=levels, schemes=("acc3", "cs-s", "ncs-s"))
    step()
    info, prepared_info = mesh.info(), prepared.info()
    ev = worst_ev(surfaces["cs-s"])
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        plot_convergence(study, folder / "convergence.png", name)
        images = {"convergence": _image(folder / "convergence.png")}
        if _can_render():
            pair = [surfaces["acc3"], surfaces["cs-s"]]
            render(pair, folder / "whole.png", mode="isophotes", size=(520, 420), titles=["ACC3", "G1 CS-S"])
            images["whole"] = _image(folder / "whole.png")
            if ev is not None:
                render(pair, folder / "ev.png", mode="zebra", size=(520, 420), ev=ev, titles=["ACC3", "G1 CS-S"], samples=20)
                render(pair, folder / "ev_mean.png", mode="mean", size=(520, 420), ev=ev, titles=["ACC3", "G1 CS-S"], samples=20)
                images["ev"], images["ev_mean"] = _image(folder / "ev.png"), _image(folder / "ev_mean.png")
        else:
            warnings.warn("the report's renders need the pyvista package: pip install 'g1cc[render]' (or pip install "
                          "pyvista); it shows the interactive viewer instead", stacklevel=2)
    step()

    rows = "".join(
        f"<tr><td>{s}</td><td>{q['normal_jump_l2']:.2e}</td><td>{q['normal_angle_max_deg']:.2e}</td>"
        f"<td>{q['gauss_jump_max']:.2e}</td><td>{q['mean_jump_max']:.2e}</td><td>{q['limit_geometry_max_relative']:.2e}</td>"
        f"<td>{q['limit_normal_max']:.2e}</td><td>{q['projection_failures']}</td></tr>" for s, q in quality.items())
    rate = lambda value: f"{value:.2f}" if value == value else "n/a"  # noqa: E731 (NaN: one mesh level)
    rates = "".join(f"<tr><td>{s}</td><td>{rate(r['geometry'])}</td><td>{rate(r['normal'])}</td></tr>"
                    for s, r in study["rates"].items())
    notes = "".join(f"<p>{html.escape(note)}.</p>" for note in (analysis.coinciding_note(study, s) for s in study["rates"]) if note)
    if "whole" not in images:
        from g1cc.viewer import iframe_html

        pictures = ("<h2>G1 CS-S surface</h2><p>Interactive (isophotes, zebra, curvature, patches); the static "
                    "renders need the render extra (pyvista).</p>" + iframe_html(surfaces["cs-s"], 4, 520))
    else:
        pictures = f"<h2>Isophotes, whole object</h2><img src=\"{images['whole']}\">\n" + (
            f"<h2>At the highest-valence EV (vertex {ev}, valence {prepared.vertex_classes()['valence'][ev]})</h2>"
            f"<p>Reflection lines and mean curvature.</p><img src=\"{images['ev']}\"><img src=\"{images['ev_mean']}\">"
            if ev is not None else "<p>The mesh has no extraordinary vertex.</p>")
    page = f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>g1cc report: {html.escape(name)}</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:4px 8px;text-align:right}}td:first-child{{text-align:left}}img{{max-width:100%}}</style>
</head><body>
<h1>g1cc report: {html.escape(name)}</h1>
<h2>Mesh (Table 2)</h2>
<table><tr><th></th><th>vertices</th><th>faces</th><th>face sizes</th><th>interior EVs</th><th>boundary EVs</th><th>genus</th></tr>
<tr><td>input</td><td>{info['vertices']}</td><td>{info['faces']}</td><td>{_histogram(info['face_sizes'])}</td>
<td>{_histogram(info['interior_ev_by_valence'])}</td><td>{_histogram(info['boundary_ev_by_valence'])}</td><td>{info['genus']}</td></tr>
<tr><td>prepared ({g1.preparation['steps']} steps)</td><td>{prepared_info['vertices']}</td><td>{prepared_info['faces']}</td>
<td>{_histogram(prepared_info['face_sizes'])}</td><td>{_histogram(prepared_info['interior_ev_by_valence'])}</td>
<td>{_histogram(prepared_info['boundary_ev_by_valence'])}</td><td>{prepared_info['genus']}</td></tr></table>
<h2>Quality of every scheme (Table 1)</h2>
<table><tr><th>scheme</th><th>[[n̂]]</th><th>max normal angle (deg)</th><th>⟨c_G⟩</th><th>⟨c_M⟩</th>
<th>distance to limit / diagonal</th><th>normal error</th><th>projection failures</th></tr>{rows}</table>
<h2>Convergence to the Catmull–Clark limit (Fig. 10)</h2>
<img src="{images['convergence']}"><table><tr><th>scheme</th><th>geometry rate</th><th>normal rate</th></tr>{rates}</table>{notes}
{pictures}
<p>Measures as in Section 6 of Marsala, Mantzaflaris &amp; Mourrain (CAGD 99, 2022); see g1cc's docs/results.md.</p>
</body></html>
"""
    write_text_atomically(path, page)
    return {"quality": quality, "rates": study["rates"], "ev": ev, "preparation_steps": g1.preparation["steps"]}
