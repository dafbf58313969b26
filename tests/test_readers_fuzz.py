"""Property tests: random bytes and mutated OBJ files never crash g1cc: each reads and goes on
to statistics, limit, both surfaces, evaluation and a STEP file, or raises a `MeshError`
subclass on the way; finite input never gives a non-finite point. The mutations start from a
valid mesh (the valence-5 carpet with a crease and a corner), and a fixed set of them must
mostly reach the surface, so that the property tests do exercise it."""

import random
import warnings

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import g1cc
from conftest import DATA

SAMPLE_OBJ = (DATA / "gismo" / "ev_valence5_carpet.obj").read_bytes() + b"\nt crease 2/1/0 0 1 3.0\nt corner 1/1/0 5 10\n"
PLY_HEADER = (b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
              b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n")


def read_or_mesh_error(path):
    """True when the file went all the way to a surface written as STEP."""
    try:
        mesh = g1cc.read_mesh(path, reorient=True)
    except g1cc.MeshError:
        return False
    mesh.info()
    finite = bool(np.isfinite(mesh.vertices).all() and np.abs(mesh.vertices).max(initial=0) < 1e100)
    try:
        limit = mesh.limit_points()
        assert not finite or np.isfinite(limit).all()
    except g1cc.MeshError:
        return False
    reached = False
    for scheme in ("acc3", "g1"):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", (g1cc.IgnoredTagsWarning, g1cc.FeatureApproximationWarning))
                surface = g1cc.build(mesh, scheme)
        except g1cc.MeshError:
            continue
        count = surface.patch_count
        points = surface.evaluate(np.arange(count), np.full(count, 0.3), np.full(count, 0.6), derivatives=1)
        assert not finite or all(np.isfinite(points[k]).all() for k in ("P", "Pu", "Pv")), scheme
        try:
            surface.save(path.with_suffix(".step"))
            reached = True
        except g1cc.MeshError:
            assert not finite, "finite input refused by the STEP writer"
    return reached


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=400), prefix=st.sampled_from([b"", b"OFF\n", PLY_HEADER, b"v 0 0 0\n"]),
       suffix=st.sampled_from([".obj", ".off", ".ply"]))
def test_random_bytes_never_crash(tmp_path, data, prefix, suffix):
    path = tmp_path / f"random{suffix}"
    path.write_bytes(prefix + data)
    read_or_mesh_error(path)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(edits=st.lists(st.tuples(st.integers(0, len(SAMPLE_OBJ) - 1), st.integers(0, 255),
                                st.sampled_from(["replace", "delete", "insert", "digit"])), min_size=1, max_size=10))
def test_mutated_obj_never_crashes(tmp_path, edits):
    data = bytearray(SAMPLE_OBJ)
    for at, byte, kind in edits:
        at = min(at, len(data) - 1)
        if kind == "replace":
            data[at] = byte
        elif kind == "digit":
            if chr(data[at]).isdigit():
                data[at] = ord("0") + byte % 10
        elif kind == "delete":
            del data[at]
        else:
            data.insert(at, byte)
    path = tmp_path / "mutated.obj"
    path.write_bytes(bytes(data))
    read_or_mesh_error(path)


def test_the_mutation_base_builds_and_digit_edits_mostly_reach_the_surface(tmp_path):
    path = tmp_path / "base.obj"
    path.write_bytes(SAMPLE_OBJ)
    assert read_or_mesh_error(path)
    assert g1cc.read_mesh(path).creases[0].tolist() == [[0, 1]]  # (edges, sharpness)
    digits = [i for i, b in enumerate(SAMPLE_OBJ) if chr(b).isdigit()]
    rng = random.Random(5)
    reached = 0
    for trial in range(40):
        data = bytearray(SAMPLE_OBJ)
        for _ in range(3):
            data[rng.choice(digits)] = ord(str(rng.randrange(10)))
        path.write_bytes(bytes(data))
        reached += read_or_mesh_error(path)
    assert reached >= 15, f"only {reached} of 40 digit edits reached a surface"
