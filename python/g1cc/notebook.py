"""Jupyter display of meshes and surfaces: `Mesh._repr_html_` and `Surface._repr_html_` put the
interactive viewer (`g1cc view`, the same page and shading modes) inline, in a sandboxed
iframe that carries everything it needs (works offline, in one cell), above a table of the
object's numbers; `_repr_png_` gives a static render (pyvista) where no JavaScript runs.

A mesh is shown through its ACC3 surface (the fastest to build). Very large objects get the
table only, with a note: an inline page holds every patch in the notebook file.
"""

from __future__ import annotations

import html
import math

# Above this many patches the notebook shows the table only (the page carries the patches: some
# 10 bytes a B-spline patch, up to 430 a biquintic one, so 200k patches are a few MB in the file).
INLINE_PATCH_LIMIT = 200_000
# The GPU starts at the samples per patch side that make about this many points a frame (the
# page's slider changes them): quick to draw even where the browser has only software GL.
INLINE_POINTS = 50_000
VIEW_HEIGHT = 480


def _samples(patch_count: int) -> int:
    return max(2, min(8, int(math.sqrt(INLINE_POINTS / max(patch_count, 1)))))


def _table(rows: list[tuple[str, str]]) -> str:
    cells = "".join(f"<tr><th style='text-align:left;padding-right:1em'>{html.escape(k)}</th>"
                    f"<td style='text-align:left'>{html.escape(v)}</td></tr>" for k, v in rows)
    return f"<table>{cells}</table>"


def _viewer(surface) -> str:
    from g1cc.viewer import iframe_html

    return iframe_html(surface, _samples(surface.patch_count), VIEW_HEIGHT)


def surface_rows(surface) -> list[tuple[str, str]]:
    import numpy as np

    degrees = surface.degrees
    rows = [("scheme", surface.scheme), ("patches", f"{surface.patch_count} ({int(np.count_nonzero(degrees == 3))} bicubic, "
                                                      f"{int(np.count_nonzero(degrees == 5))} biquintic)"),
            ("preparation", f"{surface.preparation['steps']} Catmull-Clark step(s)"),
            ("mesh", f"{surface.mesh.vertex_count} vertices, {surface.mesh.face_count} faces")]
    fallback = surface.valence_two_fallback["vertices"]
    if fallback.size:
        rows.append(("valence 2", f"{fallback.size} vertices with ACC3 patches (C0 there)"))
    degenerate = surface.degenerate_corners()["patch"]
    if degenerate.size:
        rows.append(("degenerate corners", f"{degenerate.size} patch corners without a normal (Pu ∥ Pv)"))
    return rows


def mesh_rows(mesh) -> list[tuple[str, str]]:
    info = mesh.info()
    return [("vertices", str(info["vertices"])), ("faces", f"{info['faces']} ({', '.join(f'{k}-gons: {v}' for k, v in info['face_sizes'].items())})"),
            ("EVs", f"{info['interior_evs']} interior, {info['boundary_evs']} boundary"),
            ("components", f"{info['components']} (genus {info['genus'] if info['genus'] is not None else '-'})"),
            ("creases", f"{info['crease_edges']} edges, {info['sharp_vertices']} sharp vertices, {info['holes']} holes")]


def surface_html(surface) -> str:
    if surface.patch_count > INLINE_PATCH_LIMIT:
        note = f"(no inline view above {INLINE_PATCH_LIMIT} patches: use g1cc.viewer.serve(surface) or surface.save)"
        return _table(surface_rows(surface)) + f"<p>{html.escape(note)}</p>"
    return _viewer(surface) + _table(surface_rows(surface))


def _display_surface(mesh):
    """The ACC3 surface a mesh is shown by, or (None, why) when it cannot be built."""
    from g1cc.errors import Error
    from g1cc.surface import build

    try:
        return build(mesh, "acc3"), None
    except Error as error:
        return None, str(error)


def mesh_html(mesh) -> str:
    table = _table(mesh_rows(mesh))
    if mesh.face_count > INLINE_PATCH_LIMIT:
        return table + f"<p>(no inline view above {INLINE_PATCH_LIMIT} faces)</p>"
    surface, why = _display_surface(mesh)
    if surface is None:
        return table + f"<p>{html.escape('no view: ' + why)}</p>"
    return _viewer(surface) + table


def _png(surface) -> bytes | None:
    """A shaded render (PNG bytes), or None without pyvista (IPython then skips the format)."""
    import tempfile
    from pathlib import Path

    try:
        import pyvista  # noqa: F401
    except ImportError:
        return None
    from g1cc.render import render

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "view.png"
        render(surface, path, mode="isophotes", size=(640, 480), samples=_samples(surface.patch_count))
        return path.read_bytes()


def surface_png(surface) -> bytes | None:
    return None if surface.patch_count > INLINE_PATCH_LIMIT else _png(surface)


def mesh_png(mesh) -> bytes | None:
    if mesh.face_count > INLINE_PATCH_LIMIT:
        return None
    surface, _ = _display_surface(mesh)
    return None if surface is None else _png(surface)
