"""Viewing layer: headless PNG renders of surfaces with PyVista/VTK (offscreen through Mesa's
EGL, no GPU or display needed): shaded, isophotes, zebra (reflection lines), Gauss and mean
curvature maps, patch layouts with boundary lines, EV markers, crease lines; whole object or
zoom on an EV; several schemes side by side.

Normals and curvatures come from the exact derivatives of the patches (the tessellation), not
from the triangles; stripes are computed per vertex and interpolated before colour mapping.
"""

from __future__ import annotations

import os

import numpy as np

from g1cc.errors import UsageError

MODES = ("shaded", "isophotes", "zebra", "gauss", "mean", "patches")
BACKGROUND = (1.0, 1.0, 1.0)
CREASE_COLOUR = (1.0, 0.45, 0.0)  # the viewer's crease colour


def _pyvista():
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    try:
        import pyvista
    except ImportError:
        raise UsageError("rendering needs the pyvista package: pip install 'g1cc[render]' (or pip install pyvista)") from None
    pyvista.OFF_SCREEN = True
    return pyvista


def _band_colormap(count: int):
    """Alternating dark and light bands, `count` of each over the scalar range: mapped from the
    continuous, interpolated scalar, so band edges are smooth curves, not triangle steps."""
    from matplotlib.colors import ListedColormap

    return ListedColormap(["#111111", "#f5f5f5"] * count)


def _patch_boundaries(tessellation, samples: int) -> np.ndarray:
    """Line segments (n, 2, 3) along every patch's four sides."""
    k = samples
    positions = tessellation.positions.reshape(-1, k, k, 3)
    sides = [positions[:, :, 0], positions[:, :, -1], positions[:, 0, :], positions[:, -1, :]]
    return np.concatenate([np.stack([side[:, :-1], side[:, 1:]], axis=2).reshape(-1, 2, 3) for side in sides])


def _crease_lines(surface, tessellation, samples: int) -> np.ndarray:
    """Line segments (n, 2, 3) along the patch sides the surface is cut along (its creases),
    each crease edge once per side, from the tessellation's own samples (vertex p k² + a k + b is
    (u, v) = (a, b)/(k − 1), so side 0 (v = 0) is [p, :, 0], 1 (u = 1) [p, -1, :], 2 (v = 1)
    [p, :, -1] and 3 (u = 0) [p, 0, :])."""
    patch, side = surface._core.crease_sides()[:2]
    positions = tessellation.positions.reshape(-1, samples, samples, 3)
    sides = np.stack([positions[:, :, 0], positions[:, -1, :], positions[:, :, -1], positions[:, 0, :]], axis=1)
    curves = sides[patch, side]
    return np.stack([curves[:, :-1], curves[:, 1:]], axis=2).reshape(-1, 2, 3)


def _scalars(mode, tessellation, view_direction, stripes):
    n = tessellation.normals
    if mode == "isophotes":
        return n @ view_direction, "isophotes"
    if mode == "zebra":
        reflected = view_direction - 2 * (n @ view_direction)[:, None] * n
        up = np.array([0.0, 0.0, 1.0]) if abs(view_direction[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
        return reflected @ up, "zebra"
    if mode in ("gauss", "mean"):
        return getattr(tessellation, mode), f"{mode} curvature"
    if mode == "patches":
        rng = np.random.default_rng(12345)
        return rng.random(int(tessellation.patch_ids.max()) + 1)[tessellation.patch_ids], "patch"
    return None, None


def _add_surface(plotter, pyvista, surface, mode, samples, stripes, view_direction, ev_points, clip, creases):
    tessellation = surface.tessellate(samples)
    faces = np.hstack([np.full((len(tessellation.triangles), 1), 3), tessellation.triangles]).ravel()
    mesh = pyvista.PolyData(tessellation.positions, faces)
    mesh.point_data["Normals"] = tessellation.normals
    mesh.GetPointData().SetActiveNormals("Normals")
    scalars, title = _scalars(mode, tessellation, view_direction, stripes)
    if scalars is None:
        plotter.add_mesh(mesh, color=(0.85, 0.87, 0.9), smooth_shading=True, specular=0.3)
    elif mode in ("isophotes", "zebra"):
        mesh.point_data[title] = scalars
        plotter.add_mesh(mesh, scalars=title, cmap=_band_colormap(stripes), clim=(-1.0, 1.0), n_colors=2 * stripes,
                         interpolate_before_map=True, show_scalar_bar=False, lighting=False, smooth_shading=True)
    elif mode == "patches":
        mesh.point_data[title] = scalars
        plotter.add_mesh(mesh, scalars=title, cmap="tab20", show_scalar_bar=False, smooth_shading=True)
        lines = _patch_boundaries(tessellation, samples)
        plotter.add_lines(lines.reshape(-1, 3), color="black", width=1.5)
    else:
        mesh.point_data[title] = scalars
        finite = scalars[np.isfinite(scalars)]
        limit = np.percentile(np.abs(finite), clip) if finite.size else 1.0
        limit = float(limit) if limit > 0 else 1.0
        plotter.add_mesh(mesh, scalars=title, cmap="coolwarm", clim=(-limit, limit), smooth_shading=True,
                         interpolate_before_map=True, scalar_bar_args={"title": f"{title} (clipped at ±{limit:.3g})",
                                                                       "fmt": "%.2g"})
    if creases:
        lines = _crease_lines(surface, tessellation, samples)
        if len(lines):
            plotter.add_lines(lines.reshape(-1, 3), color=CREASE_COLOUR, width=3.0)
    if ev_points is not None and len(ev_points):
        plotter.add_points(ev_points, color="red", point_size=9, render_points_as_spheres=True)


def ev_points(surface) -> np.ndarray:
    """Limit points of the extraordinary vertices of the surface's mesh."""
    classes = surface.mesh.vertex_classes()
    return surface.mesh.limit_points()[classes["extraordinary"]]


def worst_ev(surface) -> int | None:
    """The EV of highest valence (ties: lowest id), or None."""
    classes = surface.mesh.vertex_classes()
    evs = np.nonzero(classes["extraordinary"])[0]
    if not evs.size:
        return None
    return int(evs[np.argmax(classes["valence"][evs])])


def render(surfaces, path, mode="shaded", size=(800, 600), ev=None, samples=12, stripes=12, markers=True,
           titles=None, clip=98.0, creases=False) -> None:
    """Writes a PNG of one surface, or of several side by side with the same camera.

    surfaces: a Surface or a list of them; mode: one of MODES; size: (width, height) of each
    view; ev: a vertex id of the surfaces' mesh to zoom on (None: the whole object); samples per
    patch side; stripes for isophotes and zebra; markers: EV points in red; clip: the percentile
    of |curvature| that bounds the symmetric colour range; creases: draw the sides the surface
    is cut along (its infinitely sharp creases) as orange lines.
    """
    if mode not in MODES:
        raise UsageError(f"unknown render mode {mode!r}; use one of {', '.join(MODES)}")
    surfaces = list(surfaces) if isinstance(surfaces, (list, tuple)) else [surfaces]
    pyvista = _pyvista()
    width, height = size
    plotter = pyvista.Plotter(off_screen=True, shape=(1, len(surfaces)), window_size=(width * len(surfaces), height),
                              border=False)
    plotter.set_background(BACKGROUND)
    first = surfaces[0]
    vertices = first.mesh.vertices
    centre = 0.5 * (vertices.min(axis=0) + vertices.max(axis=0))
    radius = 0.5 * np.linalg.norm(np.ptp(vertices, axis=0))
    if ev is not None:
        if not 0 <= ev < first.mesh.vertex_count:
            raise IndexError(f"vertex {ev} is out of range (the mesh has {first.mesh.vertex_count} vertices)")
        focus = first.mesh.limit_points()[ev]
        normal = first.mesh.limit_normals()[ev]
        ring = first.mesh.one_ring(ev)["edge_neighbors"]
        reach = 2.5 * np.linalg.norm(first.mesh.vertices[ring] - first.mesh.vertices[ev], axis=1).max()
        position = focus + 1.6 * reach * (normal if np.linalg.norm(normal) > 0 else np.array([0, 0, 1.0]))
    else:
        focus = centre
        position = centre + radius * np.array([1.6, -2.2, 1.3])
    view_direction = (focus - position) / np.linalg.norm(focus - position)
    for column, surface in enumerate(surfaces):
        plotter.subplot(0, column)
        points = ev_points(surface) if markers else None
        _add_surface(plotter, pyvista, surface, mode, samples, stripes, -view_direction, points, clip, creases)
        up = (0, 0, 1) if abs(view_direction[2]) < 0.9 else (0, 1, 0)
        plotter.camera_position = [tuple(position), tuple(focus), up]
        if ev is not None:
            plotter.camera.view_angle = 30.0
        if titles:
            plotter.add_text(titles[column], font_size=10, color="black")
    plotter.enable_anti_aliasing("ssaa")
    plotter.screenshot(os.fspath(path))
    plotter.close()
