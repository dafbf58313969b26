"""Property tests: random bytes and mutated OBJ files never crash a reader; they either read
or raise a `MeshError` subclass."""

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import g1cc
from conftest import DATA

SAMPLE_OBJ = (DATA / "gismo" / "ev_valence5_carpet.obj").read_bytes()[:2000] + b"\nt crease 2/1/0 1 2 3.0\n"
PLY_HEADER = (b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
              b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n")


def read_or_mesh_error(path):
    try:
        mesh = g1cc.read_mesh(path, reorient=True)
    except g1cc.MeshError:
        return
    mesh.info()
    mesh.limit_points()


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=400), prefix=st.sampled_from([b"", b"OFF\n", PLY_HEADER, b"v 0 0 0\n"]),
       suffix=st.sampled_from([".obj", ".off", ".ply"]))
def test_random_bytes_never_crash(tmp_path, data, prefix, suffix):
    path = tmp_path / f"random{suffix}"
    path.write_bytes(prefix + data)
    read_or_mesh_error(path)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(edits=st.lists(st.tuples(st.integers(0, len(SAMPLE_OBJ) - 1), st.integers(0, 255),
                                st.sampled_from(["replace", "delete", "insert"])), min_size=1, max_size=10))
def test_mutated_obj_never_crashes(tmp_path, edits):
    data = bytearray(SAMPLE_OBJ)
    for at, byte, kind in edits:
        at = min(at, len(data) - 1)
        if kind == "replace":
            data[at] = byte
        elif kind == "delete":
            del data[at]
        else:
            data.insert(at, byte)
    path = tmp_path / "mutated.obj"
    path.write_bytes(bytes(data))
    read_or_mesh_error(path)
