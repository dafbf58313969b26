"""Shared fixtures: the repo's test meshes, the optional `shared/meshes/` collection beside the
checkout (tests that sweep it skip cleanly when it is absent), generated meshes, and `require`,
which turns a missing tool into a skip on a developer's machine and into a failure under CI."""

import base64
import importlib
import json
import os
import re
import shutil
import zlib
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).parent / "data"
SHARED_MESHES = Path(os.environ.get("G1CC_SHARED", Path(__file__).resolve().parents[2] / "shared")) / "meshes"


# Under CI (the variable CI set, as `.ci/run` does) every tool the suite uses must be there: a
# test that would skip for want of OpenSubdiv, chromium, node or a reader package fails instead,
# so that a green run has checked everything. Data that is not ours (`shared/meshes/`) may be
# absent anywhere; the sweeps over it still skip.
UNDER_CI = os.environ.get("CI", "").lower() not in ("", "0", "false", "no")


def require(available: bool, what: str):
    """Skip the calling test (or module) when `available` is false, or fail it under CI;
    `what` names the missing tool and how to get it."""
    if not available:
        if UNDER_CI:
            pytest.fail(f"CI is set and {what}", pytrace=False)
        pytest.skip(what, allow_module_level=True)


def require_module(name: str):
    """The module `name`, imported; a missing one is `require`'s skip or failure."""
    try:
        return importlib.import_module(name)
    except ImportError as error:
        require(False, f"the Python module {name} is not installed ({error}); `make test` installs it")


def require_programs(*names: str):
    """Each program on PATH; a missing one is `require`'s skip or failure."""
    missing = [name for name in names if shutil.which(name) is None]
    require(not missing, f"{', '.join(missing)} not installed (scripts/install-system-packages.sh installs them)")


def without_file_header(data: bytes) -> bytes:
    """A written file's bytes less what names the file and the time of writing (the STEP
    FILE_NAME record), so that two writes of the same surface compare equal."""
    return b"\n".join(line for line in data.split(b"\n") if not line.startswith(b"FILE_NAME("))


NUMBER = re.compile(rb"(?<![A-Za-z_#])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][-+]?\d+)?")
NON_FINITE_WORD = re.compile(rb"(?i)(?<![a-z])(?:nan|inf|infinity)(?![a-z])")


def numbers_in_file(path) -> np.ndarray:
    """Every number a written file holds, read by its format's layout (written here, from the
    formats' specifications, not by the library): binary PLY and STL, GLB's float accessors,
    Rhino's control points (rhino3dm); in text formats every numeric token, where a `nan` or
    `inf` word is itself a failure."""
    path = Path(path)
    data = path.read_bytes()
    suffix = path.suffix.lower()
    if suffix == ".stl":
        count = int(np.frombuffer(data[80:84], "<u4")[0])
        records = np.frombuffer(data[84:84 + 50 * count], dtype=np.dtype([("v", "<f4", 12), ("attribute", "<u2")]))
        return records["v"].ravel().astype(float)
    if suffix == ".glb":
        json_length = int(np.frombuffer(data[12:16], "<u4")[0])
        document = json.loads(data[20:20 + json_length])
        binary = data[20 + json_length + 8:]
        values = []
        for accessor in document["accessors"]:
            if accessor["componentType"] == 5126:  # FLOAT
                view = document["bufferViews"][accessor["bufferView"]]
                start = view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
                width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[accessor["type"]]
                values.append(np.frombuffer(binary, "<f4", accessor["count"] * width, start))
        return np.concatenate(values).astype(float)
    if suffix == ".3dm":
        rhino3dm = require_module("rhino3dm")
        model = rhino3dm.File3dm.Read(str(path))
        points = []
        for item in model.Objects:
            surface = item.Geometry
            for i in range(surface.Points.CountU):
                for j in range(surface.Points.CountV):
                    p = surface.Points[i, j]
                    points.extend([p.X, p.Y, p.Z, p.W])
        return np.array(points)
    if suffix == ".html" and b"window.G1CC_DATA" in data:  # the viewer's payload (viewer_data.rs)
        text = re.search(rb'window.G1CC_DATA = "([^"]*)"; window.G1CC_DATA_LENGTH = (\d+);', data)
        return viewer_payload_numbers(zlib.decompress(base85_decode(text.group(1).decode(), int(text.group(2)))))
    if suffix == ".html":  # the report: its text, less scripts and embedded images
        data = re.sub(rb"(?s)<script.*?</script>|data:[a-z/+]+;base64,[A-Za-z0-9+/=]*", b"", data)
    if data.startswith(b"ply") and b"format binary_little_endian" in data[:200]:
        header, body = data.split(b"end_header\n", 1)
        kinds = {"double": "<f8", "float": "<f4", "int": "<i4", "uint": "<u4", "uchar": "u1"}
        values, offset = [], 0
        element = None
        layout = {}
        for line in header.decode().splitlines():
            words = line.split()
            if words[0] == "element":
                element = words[1]
                layout[element] = (int(words[2]), [])
            elif words[0] == "property":
                layout[element][1].append(words[1:])
        for name, (count, properties) in layout.items():
            if properties and properties[0][0] == "list":  # faces: uchar count, then indices
                _, count_type, index_type, _ = properties[0]
                for _ in range(count):
                    size = int(np.frombuffer(body, kinds[count_type], 1, offset)[0])
                    offset += np.dtype(kinds[count_type]).itemsize + size * np.dtype(kinds[index_type]).itemsize
                continue
            dtype = np.dtype([(p[1], kinds[p[0]]) for p in properties])
            table = np.frombuffer(body, dtype, count, offset)
            offset += dtype.itemsize * count
            values += [table[p[1]].astype(float) for p in properties]
        assert offset == len(body), "PLY body longer or shorter than its header says"
        return np.concatenate(values)
    words = NON_FINITE_WORD.findall(data)
    assert not words, f"{path.name}: non-finite words {words[:3]}"
    return np.array([float(token.replace(b"D", b"E").replace(b"d", b"e")) for token in NUMBER.findall(data)])


def shared_manifest():
    """Entries of shared/meshes/manifest.json, or [] when shared/ is not there."""
    path = SHARED_MESHES / "manifest.json"
    return json.loads(path.read_text()) if path.exists() else []


@pytest.fixture
def expected_stats():
    return json.loads((DATA / "expected_stats.json").read_text())


def torus_arrays(m: int, n: int, major: float = 3.0, minor: float = 1.0, seed: int | None = None):
    """A regular quad torus: vertex (i, j) is row i*n + j; face (i, j) is
    ((i, j), (i+1, j), (i+1, j+1), (i, j+1)), oriented outward. Optional jitter."""
    i, j = np.meshgrid(np.arange(m), np.arange(n), indexing="ij")
    phi, theta = 2 * np.pi * i / m, 2 * np.pi * j / n
    rho = major + minor * np.cos(theta)
    vertices = np.stack([rho * np.cos(phi), rho * np.sin(phi), minor * np.sin(theta)], axis=-1).reshape(-1, 3)
    if seed is not None:
        vertices = vertices + np.random.default_rng(seed).normal(scale=0.05, size=vertices.shape)
    index = lambda a, b: (a % m) * n + (b % n)  # noqa: E731
    faces = np.stack([index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)], axis=-1).reshape(-1, 4)
    return vertices, faces


def side_uv(side, t):
    """(u, v) on patch side 0 (v=0), 1 (u=1), 2 (v=1), 3 (u=0) at side parameter t."""
    side, t = np.asarray(side), np.asarray(t)
    u = np.where(side == 1, 1.0, np.where(side == 3, 0.0, t))
    v = np.where(side == 0, 0.0, np.where(side == 2, 1.0, t))
    return u, v


def edge_continuity(surface, select=None, samples=9):
    """Independent check of continuity across shared patch sides (picked by select(patch,
    side)): the largest C0 gap, C1 mismatch (inward cross derivatives opposite, along-edge
    derivatives equal) and angle between unit normals, from `evaluate` and `adjacency`."""
    adjacency = surface.adjacency
    patch, side = np.nonzero(adjacency["neighbor"] >= 0)
    if select is not None:
        keep = np.array([select(p, s) for p, s in zip(patch, side)], dtype=bool)
        patch, side = patch[keep], side[keep]
    other, other_side = adjacency["neighbor"][patch, side], adjacency["neighbor_side"][patch, side]
    flip = np.repeat(adjacency["reversed"][patch, side], samples)
    t = np.tile(np.linspace(0, 1, samples), patch.size)
    P, S, Q, QS = (np.repeat(x, samples) for x in (patch, side, other, other_side))
    TQ = np.where(flip, 1 - t, t)
    a = surface.evaluate(P, *side_uv(S, t), derivatives=1)
    b = surface.evaluate(Q, *side_uv(QS, TQ), derivatives=1)

    def cross_along(d, s):
        horizontal = ((s == 0) | (s == 2))[:, None]
        sign = np.where((s == 0) | (s == 3), 1.0, -1.0)[:, None]
        return np.where(horizontal, d["Pv"], d["Pu"]) * sign, np.where(horizontal, d["Pu"], d["Pv"])

    (ca, aa), (cb, ab) = cross_along(a, S), cross_along(b, QS)
    ab = np.where(flip[:, None], -ab, ab)
    na, nb = np.cross(a["Pu"], a["Pv"]), np.cross(b["Pu"], b["Pv"])
    na /= np.linalg.norm(na, axis=1, keepdims=True)
    nb /= np.linalg.norm(nb, axis=1, keepdims=True)
    return {
        "gap": np.linalg.norm(a["P"] - b["P"], axis=1).max(initial=0.0),
        "c1": max(np.linalg.norm(ca + cb, axis=1).max(initial=0.0), np.linalg.norm(aa - ab, axis=1).max(initial=0.0)),
        "angle": (2 * np.arcsin(np.clip(np.linalg.norm(na - nb, axis=1) / 2, 0, 1))).max(initial=0.0),
    }


def fundamental_forms(surface, patch, u, v):
    """Gauss and mean curvature, unit normal and shape operator at the points, computed here
    from `evaluate`'s derivatives by the first and second fundamental forms (the library's own
    curvature code is not used): S = I⁻¹ II in the basis (Pu, Pv), n = Pu × Pv normalised;
    NaN where Pu and Pv are (nearly) parallel."""
    d = surface.evaluate(patch, u, v, derivatives=2)
    n = np.cross(d["Pu"], d["Pv"])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    dot = lambda a, b: np.sum(a * b, axis=1)  # noqa: E731
    E, F, G = dot(d["Pu"], d["Pu"]), dot(d["Pu"], d["Pv"]), dot(d["Pv"], d["Pv"])
    L, M, N = dot(d["Puu"], n), dot(d["Puv"], n), dot(d["Pvv"], n)
    first = np.stack([np.stack([E, F], -1), np.stack([F, G], -1)], -2)
    second = np.stack([np.stack([L, M], -1), np.stack([M, N], -1)], -2)
    # Where Pu ∥ Pv (a degenerate corner) there is no shape operator, and near it (sine of the
    # angle under 1e-5) this formula loses every digit: NaN there.
    regular = E * G - F * F > 1e-10 * (E * G + 1e-300)
    shape_operator = np.full(first.shape, np.nan)
    shape_operator[regular] = np.linalg.solve(first[regular], second[regular])
    gauss = np.full(E.shape, np.nan)
    gauss[regular] = np.linalg.det(shape_operator[regular])
    return {"gauss": gauss, "mean": np.trace(shape_operator, axis1=1, axis2=2) / 2,
            "normal": n, "shape_operator": shape_operator, "derivatives": d}


def extraordinary_flags(mesh):
    """Per vertex: interior with valence != 4, or on the boundary with 3+ faces (computed here
    from the vertex classes, independently of the library's own flag)."""
    classes = mesh.vertex_classes()
    faces, boundary = classes["faces"], classes["boundary"]
    return classes["used"] & np.where(boundary, faces >= 3, faces != 4)


def base85_decode(text: str, length: int) -> bytes:
    """The inverse of `g1cc.viewer.base85`, written here independently."""
    alphabet = [c for c in map(chr, range(33, 127)) if c not in "\"'\\<>&`"][:85]
    digit = {c: i for i, c in enumerate(alphabet)}
    out = bytearray()
    for g in range(0, len(text), 5):
        n = 0
        for c in text[g:g + 5]:
            n = 85 * n + digit[c]
        out += n.to_bytes(4, "big")
    return bytes(out[:length])


def viewer_payload_numbers(payload: bytes) -> np.ndarray:
    """Every float of the viewer's data (export/viewer_data.rs, version 2): centre, curvature
    ranges, vertices, nets and EV points; the layout's sizes are checked on the way."""
    assert payload[:8] == b"G1CCVIEW"
    version, v, p, b, n3, n5, e = (int(x) for x in np.frombuffer(payload, "<u4", 7, 8))
    assert version == 2 and b + n3 + n5 == p
    centre = np.frombuffer(payload, "<f8", 3, 36)
    ranges = np.frombuffer(payload, "<f4", 2, 60)
    start = 68 + -(-p // 4) * 4 + 64 * b
    floats = np.frombuffer(payload, "<f4", 3 * v + 48 * n3 + 108 * n5 + 3 * e, start)
    assert start + 4 * len(floats) == len(payload)
    return np.concatenate([centre, ranges, floats]).astype(float)
