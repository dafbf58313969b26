"""Property test: random valid cages go through build, evaluation and every writer.

A cage is a grid of cells, open, wrapped into a cylinder or closed into a torus, whose cells are
quads, pairs of triangles or hexagons (two cells merged: their shared edge gone, so vertices of
valence 3 and 2 appear), with holes, creases and corners on its edges and vertices, and its
coordinates scaled by 10^e for e in [-250, 250]. Whatever comes out, the promise of
docs/reliability.md holds: a mesh or a `MeshError`; a surface of both schemes or a `MeshError`;
finite points, derivatives, unit-or-flagged normals and finite curvatures where the normal exists;
and each format written with only finite numbers in it (read back by the format's own layout,
conftest.numbers_in_file) or refused with a `MeshError` that leaves nothing behind."""

import math
import os
import warnings

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import g1cc
from conftest import numbers_in_file

WRITTEN = (".step", ".igs", ".xml", ".bv", ".vtu", ".obj", ".ply", ".stl", ".glb")
EXPECTED_WARNINGS = (g1cc.IgnoredTagsWarning, g1cc.FeatureApproximationWarning, g1cc.DegenerateNormalsWarning)


@st.composite
def random_cages(draw):
    """(vertices, faces, creases, corners, holes) of a random grid cage (see the module doc)."""
    closure = draw(st.sampled_from(["open", "cylinder", "torus"]))
    wrap_u, wrap_v = closure != "open", closure == "torus"
    columns = draw(st.integers(3 if wrap_u else 1, 6))
    rows = draw(st.integers(3 if wrap_v else 1, 5))
    vertex_columns = columns if wrap_u else columns + 1
    vertex_rows = rows if wrap_v else rows + 1

    def vertex(i, j):
        return (i % vertex_columns) + vertex_columns * (j % vertex_rows)

    angles_u = 2 * math.pi * np.arange(vertex_columns) / columns
    angles_v = 2 * math.pi * np.arange(vertex_rows) / rows
    uu, vv = np.meshgrid(angles_u, angles_v)
    if closure == "torus":
        positions = np.stack([(3 + np.cos(vv)) * np.cos(uu), (3 + np.cos(vv)) * np.sin(uu), np.sin(vv)], -1)
    elif closure == "cylinder":
        positions = np.stack([np.cos(uu), np.sin(uu), vv / (2 * math.pi)], -1)
    else:
        positions = np.stack([uu, vv, np.zeros_like(uu)], -1)
    jitter = draw(st.lists(st.floats(-0.2, 0.2), min_size=positions.size, max_size=positions.size))
    positions = positions.reshape(-1, 3) + np.reshape(jitter, (-1, 3))
    exponent = draw(st.integers(-250, 250))
    positions = positions * 10.0**exponent + draw(st.floats(-1, 1)) * 10.0**exponent

    faces, used = [], set()
    for j in range(rows):
        for i in range(columns):
            if (i, j) in used:
                continue
            used.add((i, j))
            corners = [vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1), vertex(i, j + 1)]
            kind = draw(st.sampled_from(["quad", "quad", "quad", "triangles", "hexagon", "hole"]))
            right = ((i + 1) % columns, j) if wrap_u else (i + 1, j)
            if kind == "hexagon" and right[0] < columns and right not in used and columns > 2:
                used.add(right)
                faces.append([vertex(i, j), vertex(i + 1, j), vertex(i + 2, j), vertex(i + 2, j + 1),
                              vertex(i + 1, j + 1), vertex(i, j + 1)])
            elif kind == "triangles":
                faces += [corners[:3], [corners[0], corners[2], corners[3]]]
            elif kind == "hole" and len(faces) > 0:
                continue
            else:
                faces.append(corners)
    edges = sorted({tuple(sorted((f[k], f[(k + 1) % len(f)]))) for f in faces for k in range(len(f))})
    picked = draw(st.lists(st.sampled_from(edges), max_size=4, unique=True))
    creases = {edge: draw(st.sampled_from([0.0, 0.5, 1.0, 2.3, 10.0])) for edge in picked}
    face_vertices = sorted({v for f in faces for v in f})
    corners = {v: draw(st.sampled_from([1.0, 10.0])) for v in draw(st.lists(st.sampled_from(face_vertices), max_size=2, unique=True))}
    holes = draw(st.lists(st.integers(0, len(faces) - 1), max_size=1, unique=True))
    return positions, faces, creases, corners, holes


def check_a_surface(surface, folder, rng):
    """Evaluation finite where the cage is, and every format finite or refused with nothing left."""
    count = surface.patch_count
    ids = rng.integers(0, count, 40)
    u, v = rng.uniform(0.05, 0.95, 40), rng.uniform(0.05, 0.95, 40)
    values = surface.evaluate(ids, u, v, derivatives=2)
    assert all(np.isfinite(values[name]).all() for name in values), "a non-finite point or derivative"
    normals = surface.normals(ids, u, v)
    lengths = np.linalg.norm(normals, axis=1)
    assert np.all((np.abs(lengths - 1) < 1e-12) | (lengths == 0)), "a normal neither unit nor flagged zero"
    curvatures = surface.curvatures(ids, u, v)
    # Where the normal exists: the principal curvatures and the mean are finite; the Gauss
    # curvature scales as 1/size^2 and may overflow to infinity at 10^-250, but is never NaN.
    smooth = lengths > 0
    assert all(np.isfinite(curvatures[name][smooth]).all() for name in ("mean", "k1", "k2")), "non-finite curvature"
    assert not np.isnan(curvatures["gauss"][smooth]).any(), "NaN Gauss curvature where the normal exists"
    for suffix in WRITTEN:
        path = folder / f"surface{suffix}"
        try:
            surface.save(path, samples=2)
        except g1cc.ExportError as error:
            assert "Nothing was written" in str(error) or "beyond the largest number" in str(error), error
            assert not path.exists()
            continue
        numbers = numbers_in_file(path)
        assert numbers.size > 0 and np.isfinite(numbers).all(), suffix
        path.unlink()
    assert os.listdir(folder) == [], "a temporary file was left behind"


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(cage=random_cages(), seed=st.integers(0, 2**32 - 1))
def test_random_cages_build_evaluate_and_write_only_finite_numbers(tmp_path, cage, seed):
    vertices, faces, creases, corners, holes = cage
    rng = np.random.default_rng(seed)
    try:
        mesh = g1cc.Mesh(vertices, faces, creases=creases or None, corners=corners or None, holes=holes or None)
    except g1cc.MeshError:
        return
    mesh.info()
    for scheme in ("acc3", "g1"):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", EXPECTED_WARNINGS)
                surface = g1cc.build(mesh, scheme)
                check_a_surface(surface, tmp_path, rng)
        except g1cc.MeshError:
            continue


def test_the_random_cages_reach_the_writers_often():
    # The strategy must not mostly make meshes that are refused: of a fixed sample of cages,
    # most must give both surfaces, or the property test above would test little.
    built = []

    @settings(max_examples=40, deadline=None, database=None, derandomize=True)
    @given(cage=random_cages())
    def count(cage):
        vertices, faces, creases, corners, holes = cage
        try:
            mesh = g1cc.Mesh(vertices, faces, creases=creases or None, corners=corners or None, holes=holes or None)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", EXPECTED_WARNINGS)
                g1cc.build(mesh, "acc3"), g1cc.build(mesh, "g1")
            built.append(True)
        except g1cc.MeshError:
            built.append(False)

    count()
    assert sum(built) >= 0.6 * len(built), f"{sum(built)} of {len(built)} cages built"
