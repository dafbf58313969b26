"""Export layer: Rhino `.3dm` files through the `rhino3dm` package (openNURBS), one NURBS
surface per patch (polynomial: weights 1, Bézier knots `0^d 1^d` in openNURBS's convention
without the two end knots, control points `Points[i, j] = b_ij` with i along u). rhino3dm is
needed only for this format (`pip install rhino3dm`)."""

from __future__ import annotations

import os

import numpy as np

from g1cc.errors import ExportError
from g1cc.files import atomic_target


def write_3dm(surface, path: str | os.PathLike) -> None:
    """Writes every patch of `surface` as a NURBS surface of a Rhino 7 file, atomically."""
    try:
        import rhino3dm
    except ImportError:
        raise ExportError(f"{path}: writing .3dm needs the rhino3dm package: pip install 'g1cc[rhino]' (or pip install rhino3dm)") from None
    model = rhino3dm.File3dm()
    model.Settings.ModelUnitSystem = rhino3dm.UnitSystem.Millimeters
    points, offsets = surface.control_points()
    bad = np.flatnonzero(~np.isfinite(points).all(axis=1))
    if bad.size:
        patch = int(np.searchsorted(offsets, bad[0], side="right") - 1)
        raise ExportError(f"{path}: control point {int(bad[0] - offsets[patch])} of patch {patch} is not finite: the vertex "
                        "coordinates are too large (or too small) for double precision once the smoothing weights are "
                        "applied; scale the mesh towards unit size. Nothing was written")
    for k, degree in enumerate(surface.degrees):
        d = int(degree)
        nurbs = rhino3dm.NurbsSurface.Create(3, False, d + 1, d + 1, d + 1, d + 1)
        for knot in range(2 * d):
            nurbs.KnotsU[knot] = nurbs.KnotsV[knot] = 0.0 if knot < d else 1.0
        net = points[offsets[k]:offsets[k + 1]]
        for i in range(d + 1):
            for j in range(d + 1):
                x, y, z = net[i * (d + 1) + j]
                nurbs.Points[i, j] = rhino3dm.Point4d(float(x), float(y), float(z), 1.0)
        attributes = rhino3dm.ObjectAttributes()
        attributes.Name = f"patch {k}"
        model.Objects.AddSurface(nurbs, attributes)
    with atomic_target(path, ".3dm") as temporary:
        if not model.Write(temporary, 7):
            raise ExportError(f"{path}: rhino3dm could not write the file")
