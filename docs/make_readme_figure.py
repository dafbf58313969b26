#!/usr/bin/env python3
"""Draws docs/images/spot.png for the README: the Spot cage and its prepared mesh (two
Catmull-Clark steps), shaded by the exact limit normals. Needs matplotlib (not a g1cc
dependency): `.venv/bin/pip install matplotlib && .venv/bin/python docs/make_readme_figure.py`."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

import g1cc  # noqa: E402

LIGHT = np.array([-0.5, 0.6, 0.9]) / np.linalg.norm([-0.5, 0.6, 0.9])


def draw(axis, mesh, normals, title, edge_width):
    faces = mesh.faces if isinstance(mesh.faces, list) else list(mesh.faces)
    polygons = [mesh.vertices[f] for f in faces]
    shade = np.array([0.5 + 0.5 * (normals[f].mean(axis=0) @ LIGHT) for f in faces])
    colours = plt.cm.bone(0.15 + 0.8 * shade)
    axis.add_collection3d(Poly3DCollection(polygons, facecolors=colours, edgecolors="#203040", linewidths=edge_width))
    low, high = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    centre, radius = (low + high) / 2, (high - low).max() / 2
    for setter, c in zip((axis.set_xlim, axis.set_ylim, axis.set_zlim), centre):
        setter(c - radius, c + radius)
    axis.view_init(elev=15, azim=-60, vertical_axis="y")
    axis.set_axis_off()
    axis.set_title(title, fontsize=11)


def main():
    cage = g1cc.read_mesh(g1cc.default_mesh_path())
    prepared, report = cage.prepare(report=True)
    figure = plt.figure(figsize=(9, 4.2), dpi=110)
    draw(figure.add_subplot(1, 2, 1, projection="3d"), cage, cage.limit_normals(),
         f"Spot cage: {cage.face_count} faces, 80 EVs", 0.6)
    draw(figure.add_subplot(1, 2, 2, projection="3d"), prepared, prepared.limit_normals(),
         f"prepared ({report['steps']} Catmull-Clark steps): {prepared.face_count} quads", 0.15)
    figure.tight_layout()
    out = Path(__file__).parent / "images" / "spot.png"
    figure.savefig(out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
