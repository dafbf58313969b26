"""Public calls that no other test checks by value, each against a reference computed here
independently of the library: the mesh's own arrays parsed from the file by hand, the paper's
precondition counted from the faces, curvatures from the fundamental forms of `evaluate`'s
derivatives (themselves checked by finite differences), the masks' defining properties, and
the BezierView file parsed as its format says."""

import os
import pickle
from pathlib import Path

import numpy as np
import pytest

import g1cc
from conftest import DATA, edge_continuity, extraordinary_flags, fundamental_forms, side_uv

CARPET = DATA / "gismo" / "ev_valence5_carpet.obj"


def obj_faces(path):
    """The `f` lines of an OBJ file, parsed here (1-based `v`, `v/vt` or `v/vt/vn` entries)."""
    faces = []
    for line in path.read_text().splitlines():
        if line.startswith("f "):
            faces.append([int(token.split("/")[0]) - 1 for token in line.split()[1:]])
    return faces


def test_face_arrays_are_the_files_faces():
    path = g1cc.default_mesh_path()
    faces = obj_faces(path)
    mesh = g1cc.read_mesh(path)
    np.testing.assert_array_equal(mesh.face_indices, np.concatenate(faces))
    np.testing.assert_array_equal(mesh.face_offsets, np.concatenate([[0], np.cumsum([len(f) for f in faces])]))
    assert mesh.face_indices.dtype == np.int64 and repr(mesh) == f"Mesh(vertices=188, faces={len(faces)})"


def test_precondition_lists_the_faces_the_paper_forbids():
    mesh = g1cc.read_mesh(g1cc.default_mesh_path())
    faces = obj_faces(g1cc.default_mesh_path())
    ev = extraordinary_flags(mesh)
    expected_non_quads = [f for f, face in enumerate(faces) if len(face) != 4]
    expected_several = [f for f, face in enumerate(faces) if ev[face].sum() >= 2]
    found = mesh.precondition()
    assert found["non_quad_faces"] == expected_non_quads and len(expected_non_quads) == 20
    assert found["faces_with_several_evs"] == expected_several and len(expected_several) > 0
    prepared = mesh.prepare()
    assert prepared.precondition() == {"non_quad_faces": [], "faces_with_several_evs": [], "evs_with_irregular_ring": []}
    # Two EVs on one face of an all-quad mesh: the cube's faces each carry four valence-3 vertices.
    cube = g1cc.read_mesh(DATA / "gismo" / "polycube.obj")
    several = cube.precondition()["faces_with_several_evs"]
    cube_ev = extraordinary_flags(cube)
    assert several == [f for f, face in enumerate(obj_faces(DATA / "gismo" / "polycube.obj")) if cube_ev[face].sum() >= 2]


def test_surface_keeps_the_cage_it_was_given_and_names_its_scheme():
    cage = g1cc.read_mesh(g1cc.default_mesh_path())
    surface = g1cc.build(cage, "g1")
    np.testing.assert_array_equal(surface.cage.vertices, cage.vertices)
    np.testing.assert_array_equal(surface.cage.face_indices, cage.face_indices)
    assert surface.mesh.face_count == surface.patch_count != cage.face_count  # prepared: refined twice
    # The default is the paper's G1 scheme (CS-S): the same surface, bit for bit.
    assert surface.scheme == "g1" and g1cc.build(cage, "acc3").scheme == "acc3"
    np.testing.assert_array_equal(g1cc.build(cage).control_points()[0], surface.control_points()[0])
    assert repr(surface) == f"Surface(scheme='g1', patches={surface.patch_count})"
    tessellation = surface.tessellate(3)
    assert repr(tessellation) == (f"Tessellation(samples={9 * surface.patch_count}, "
                                  f"triangles={8 * surface.patch_count}, patches={surface.patch_count}, dtype=float64)")


def test_second_derivatives_are_finite_differences_of_the_first():
    surface = g1cc.build(g1cc.read_mesh(CARPET), "g1")
    rng = np.random.default_rng(3)
    p = rng.integers(0, surface.patch_count, 200)
    u, v = rng.uniform(0.05, 0.95, (2, 200))
    h = 1e-5
    d = surface.evaluate(p, u, v, derivatives=2)
    at = lambda uu, vv: surface.evaluate(p, uu, vv, derivatives=1)  # noqa: E731
    scale = np.abs(d["Pu"]).max()
    np.testing.assert_allclose(d["Puu"], (at(u + h, v)["Pu"] - at(u - h, v)["Pu"]) / (2 * h), atol=1e-5 * scale)
    np.testing.assert_allclose(d["Pvv"], (at(u, v + h)["Pv"] - at(u, v - h)["Pv"]) / (2 * h), atol=1e-5 * scale)


def test_curvatures_are_those_of_the_fundamental_forms():
    # Principal curvatures are the eigenvalues of the shape operator of the fundamental forms
    # (conftest.fundamental_forms), directions its eigenvectors mapped by (Pu, Pv).
    surface = g1cc.build(g1cc.read_mesh(DATA / "keenan" / "spot_quadrangulated.obj"), "g1")
    rng = np.random.default_rng(7)
    p = rng.integers(0, surface.patch_count, 300)
    u, v = rng.uniform(0, 1, (2, 300))
    forms = fundamental_forms(surface, p, u, v)
    d, n, shape_operator = forms["derivatives"], forms["normal"], forms["shape_operator"]
    gauss, mean = forms["gauss"], forms["mean"]
    dot = lambda a, b: np.sum(a * b, axis=1)  # noqa: E731
    ours = surface.curvatures(p, u, v)
    size = max(1.0, np.abs(mean).max())
    np.testing.assert_allclose(ours["gauss"], gauss, atol=1e-9 * size ** 2)
    np.testing.assert_allclose(ours["mean"], mean, atol=1e-9 * size)
    # The sign of `mean` follows the normal Pu × Pv; k1 ≥ k2 are mean ± sqrt(mean² − gauss).
    root = np.sqrt(np.maximum(mean ** 2 - gauss, 0))
    np.testing.assert_allclose(ours["k1"], mean + root, atol=1e-7 * size)
    np.testing.assert_allclose(ours["k2"], mean - root, atol=1e-7 * size)
    assert np.all(ours["k1"] >= ours["k2"])
    distinct = root > 1e-3 * size
    assert distinct.sum() > 250
    for key, k in (("direction1", ours["k1"]), ("direction2", ours["k2"])):
        t = ours[key][distinct]
        np.testing.assert_allclose(np.linalg.norm(t, axis=1), 1, atol=1e-12)
        np.testing.assert_allclose(dot(t, n[distinct]), 0, atol=1e-12)
        # A principal direction t = a Pu + b Pv solves S (a, b) = k (a, b).
        coefficients = np.stack([np.linalg.lstsq(np.stack([pu, pv], -1), tt, rcond=None)[0]
                                 for pu, pv, tt in zip(d["Pu"][distinct], d["Pv"][distinct], t)])
        residual = np.einsum("nij,nj->ni", shape_operator[distinct], coefficients) - k[distinct, None] * coefficients
        assert np.abs(residual).max() < 1e-6 * size * np.abs(coefficients).max(), key
    assert np.abs(dot(ours["direction1"][distinct], ours["direction2"][distinct])).max() < 1e-8


def test_a_valid_theta_gives_another_g1_surface():
    mesh = g1cc.read_mesh(CARPET)
    default, other = g1cc.build(mesh, "g1"), g1cc.build(mesh, "g1", theta=0.3)
    continuity = edge_continuity(other)
    assert continuity["angle"] < 1e-10 and continuity["gap"] < 1e-13
    differing = [k for k in range(other.patch_count)
                 if np.abs(other.control_net(k) - default.control_net(k)).max() > 1e-6]
    assert 0 < len(differing) <= 10  # only the patches around the valence-5 EV
    # θ enters through the masks: the surface's patch-1 nets are masks(5, theta=0.3) applied.
    assert np.abs(g1cc.masks(5, theta=0.3)["b21"] - g1cc.masks(5)["b21"]).max() > 1e-6


def test_edge_and_corner_interpolates_the_cages_corners():
    mesh = g1cc.read_mesh(CARPET)
    corners = np.nonzero(mesh.vertex_classes()["boundary"] & (mesh.vertex_classes()["faces"] == 1))[0]
    assert corners.size == 5  # the carpet is a pentagon of quads around its valence-5 EV
    for scheme in ("acc3", "g1"):
        sharp = g1cc.build(mesh, scheme, boundary="edge-and-corner")
        soft = g1cc.build(mesh, scheme, boundary="edge-only")
        nets = lambda s: np.concatenate([s.control_net(k).reshape(-1, 3) for k in range(s.patch_count)])  # noqa: E731
        for c in mesh.vertices[corners]:
            assert np.linalg.norm(nets(sharp) - c, axis=1).min() < 1e-14
            assert np.linalg.norm(nets(soft) - c, axis=1).min() > 1e-3
        assert edge_continuity(sharp)["gap"] < 1e-13


def reflected(labels, valence):
    """Index map of the mirror through patch 1's diagonal: e_i ↔ e_(3−i), f_i ↔ f_(2−i) (mod N,
    1-based), (i, j) ↔ (j, i), v fixed."""
    position = {label: k for k, label in enumerate(labels)}
    image = []
    for label in labels:
        if label == "v":
            image.append(position["v"])
        elif label[0] == "e":
            image.append(position[f"e{(3 - int(label[1:]) - 1) % valence + 1}"])
        elif label[0] == "f":
            image.append(position[f"f{(2 - int(label[1:]) - 1) % valence + 1}"])
        else:
            i, j = label.strip("()").split(",")
            image.append(position[f"({j},{i})"])
    return np.array(image)


@pytest.mark.parametrize("valence", [3, 5, 6, 8])
def test_every_strategys_masks_have_its_defining_properties(valence):
    acc5 = g1cc.masks(valence, "acc5")
    mirror = reflected(acc5["labels"], valence)
    for strategy in ("cs-s", "cs-as", "ncs-s", "ncs-as"):
        masks = g1cc.masks(valence, strategy)
        keys = [k for k in masks if k != "labels"]
        assert len(keys) == 36
        for key in keys:
            assert abs(masks[key].sum() - 1) < 1e-13, (strategy, key)  # partition of unity
        # The limit point and the masks away from the EV are ACC5's in every strategy.
        np.testing.assert_allclose(masks["b00"], acc5["b00"], atol=1e-15)
        np.testing.assert_allclose(masks["b55"], acc5["b55"], atol=1e-15)
        # NCS keeps ACC5's twist mask M11; CS changes it (eq. 17).
        if strategy.startswith("ncs"):
            np.testing.assert_allclose(masks["b11"], acc5["b11"], atol=1e-15)
        elif valence != 3:
            assert np.abs(masks["b11"] - acc5["b11"]).max() > 1e-4, strategy
        # S: mirror-symmetric (b_ij is b_ji reflected); AS (θ = 0) is not, at orders 3 and 4.
        asymmetry = max(np.abs(masks[f"b{i}{j}"] - masks[f"b{j}{i}"][mirror]).max() for i in range(6) for j in range(6))
        if strategy.endswith("-s"):
            assert asymmetry < 1e-13, (strategy, asymmetry)
        else:
            assert asymmetry > 1e-4, (strategy, asymmetry)


def test_bezierview_file_holds_every_control_net(tmp_path):
    surface = g1cc.build(g1cc.read_mesh(CARPET), "g1")
    path = tmp_path / "carpet.bv"
    surface.save(path)
    lines = path.read_text().split("\n")
    k, line = 0, 0
    while line < len(lines) and lines[line].strip():
        kind, degree, degree_v = map(int, lines[line].split())
        assert kind == 5 and degree == degree_v == surface.degrees[k]
        points = np.array([list(map(float, lines[line + 1 + r].split())) for r in range((degree + 1) ** 2)])
        np.testing.assert_array_equal(points.reshape(degree + 1, degree + 1, 3), surface.control_net(k))
        line += 1 + (degree + 1) ** 2
        k += 1
    assert k == surface.patch_count and np.isfinite(points).all()


def test_crease_measures_equal_normals_compared_here():
    surface = g1cc.build(g1cc.read_mesh(DATA / "opensubdiv" / "catmark_cube_creases2.obj"), "g1")
    creases = g1cc.analysis.crease_quality(surface, quadrature=5)
    assert creases["patch"].size > 0
    assert g1cc.analysis.edge_quality(surface, quadrature=5)["creases"]["c0_gap_max"] == creases["c0_gap_max"]
    nodes = (np.polynomial.legendre.leggauss(5)[0] + 1) / 2
    t = np.tile(nodes, creases["patch"].size)
    t_other = np.where(np.repeat(creases["reversed"], 5), 1 - t, t)
    here = (np.repeat(creases["patch"], 5), *side_uv(np.repeat(creases["side"], 5), t))
    there = (np.repeat(creases["neighbor"], 5), *side_uv(np.repeat(creases["neighbor_side"], 5), t_other))
    gap = np.linalg.norm(surface.evaluate(*here)["P"] - surface.evaluate(*there)["P"], axis=1)
    assert creases["c0_gap_max"] <= 1e-14 and gap.max() <= 1e-14  # one curve: C0 at round-off
    cosine = np.sum(surface.normals(*here) * surface.normals(*there), axis=1).clip(-1, 1)
    angle = np.degrees(np.arccos(cosine)).reshape(-1, 5)
    np.testing.assert_allclose(creases["normal_angle_max_deg"], angle.max(axis=1), atol=1e-6)
    np.testing.assert_allclose(creases["normal_angle_min_deg"], angle.min(axis=1), atol=1e-6)
    assert angle.min() > 1  # sharp everywhere along the creases


def test_ev_points_are_the_patch_corners_at_the_evs():
    from g1cc.render import ev_points

    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "polycube.obj"), "g1")
    points = ev_points(surface)
    assert len(points) == extraordinary_flags(surface.mesh).sum() > 8
    corners = np.concatenate([surface.control_net(k)[[0, 0, -1, -1], [0, -1, 0, -1]] for k in range(surface.patch_count)])
    assert all(np.linalg.norm(corners - p, axis=1).min() < 1e-14 for p in points)


def test_convergence_plot_draws_every_scheme(tmp_path):
    import matplotlib.pyplot as plt
    from g1cc.plots import plot_convergence

    study = {"levels": [0, 1, 2], "errors": {"acc3": {"geometry": [1e-1, 2e-2, 4e-3], "normal": [1.0, 0.5, 0.25]},
                                            "cs-s": {"geometry": [1e-2, 1e-3, 1e-4], "normal": [0.1, 0.01, 0.001]}},
             "rates": {"acc3": {"geometry": 2.32, "normal": 1.0}, "cs-s": {"geometry": 3.32, "normal": 3.32}}}
    path = tmp_path / "rates.png"
    plot_convergence(study, path, "test")
    image = plt.imread(path)
    assert image.shape[:2] == (418, 990)  # 9 × 3.8 inches at 110 dpi
    # Both schemes' lines, in matplotlib's first two colours (C0 blue, C1 orange), are drawn.
    for colour in ((0.12, 0.47, 0.71), (1.0, 0.5, 0.05)):
        assert (np.abs(image[..., :3] - colour).max(axis=-1) < 0.05).sum() > 200, colour


def test_atomic_writes_keep_the_old_file_until_they_succeed(tmp_path):
    from g1cc.files import TEMPORARY_PREFIX, atomic_target, write_text_atomically

    path = tmp_path / "page.html"
    path.write_text("old")
    path.chmod(0o640)
    with pytest.raises(RuntimeError):
        with atomic_target(path, ".html") as temporary:
            Path(temporary).write_text("half")
            raise RuntimeError("the writer failed")
    assert path.read_text() == "old" and os.listdir(tmp_path) == ["page.html"]
    write_text_atomically(path, "new")
    assert path.read_text() == "new" and (path.stat().st_mode & 0o777) == 0o640
    assert not [name for name in os.listdir(tmp_path) if name.startswith(TEMPORARY_PREFIX)]


# Public names checked elsewhere under another spelling, or through the command line.
CHECKED_ELSEWHERE = {
    "g1cc.viewer.serve": "test_cli_flags.test_view_writes_the_page_or_serves_it (g1cc view --no-browser)",
    "g1cc.rhino.write_3dm": "test_export_rhino (Surface.save to .3dm)",
}


def test_every_public_name_is_used_by_a_test():
    import importlib
    import inspect
    import re

    source = "\n".join(path.read_text() for path in Path(__file__).parent.glob("test_*.py"))
    missing = []
    for module_name in ("g1cc", "g1cc.analysis", "g1cc.batch", "g1cc.iga", "g1cc.viewer", "g1cc.render", "g1cc.report", "g1cc.plots",
                        "g1cc.rhino", "g1cc.schemes", "g1cc.files", "g1cc.sample_data"):
        module = importlib.import_module(module_name)
        for name in getattr(module, "__all__", [n for n in vars(module) if not n.startswith("_")]):
            value = getattr(module, name)
            if inspect.ismodule(value) or (module_name != "g1cc" and getattr(value, "__module__", module_name) != module_name):
                continue
            if not (callable(value) or inspect.isclass(value)):
                continue  # constants
            qualified = f"{module_name}.{name}"
            if qualified not in CHECKED_ELSEWHERE and not re.search(rf"\b{name}\b", source):
                missing.append(qualified)
            if inspect.isclass(value) and not issubclass(value, BaseException):
                for attribute in (a for a in vars(value) if not a.startswith("_") or a == "__repr__"):
                    if not re.search(rf"\.{attribute}\b|\brepr\(", source):
                        missing.append(f"{qualified}.{attribute}")
    assert not missing, f"public names no test uses: {missing}"


def test_every_subpackage_is_reachable_from_the_package():
    # As numpy and scipy do: `import g1cc` then `g1cc.render`, without importing pyvista until then.
    import subprocess
    import sys

    code = ("import sys, g1cc; heavy = [m for m in ('pyvista', 'matplotlib', 'rhino3dm') if m in sys.modules]; "
            "names = ['analysis', 'batch', 'cli', 'errors', 'files', 'iga', 'mesh', 'plots', 'render', 'report', 'rhino', 'schemes', "
            "'surface', 'viewer']; assert all(n in dir(g1cc) for n in names); "
            "assert all(getattr(g1cc, n).__name__ == 'g1cc.' + n for n in names); print(heavy)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "[]"  # nothing heavy imported by `import g1cc` itself
    with pytest.raises(AttributeError, match="has no attribute 'nonesuch'"):
        g1cc.nonesuch  # noqa: B018


def test_every_error_family_has_its_class_under_g1cc_error(tmp_path):
    # One call per layer that refuses, and the classes it must raise: the family's own, its
    # built-in base (what code caught before the families), and g1cc.Error.
    mesh = g1cc.read_mesh(g1cc.default_mesh_path())  # needs one step to be all quads
    surface = g1cc.build(mesh, "g1")
    nan_cage = g1cc.build(g1cc.Mesh(np.full((4, 3), 1e308), [[0, 1, 2, 3]]), "acc3")
    cases = [
        (lambda: g1cc.read_mesh(tmp_path / "missing.obj"), g1cc.MeshReadError, ValueError, "missing.obj: cannot read"),
        (lambda: g1cc.Mesh(np.zeros((3, 3)), [[0, 1, 5]]), g1cc.InvalidFaceError, ValueError, "vertex index 5 is out of range"),
        (lambda: g1cc.build(mesh, "acc3", prepare=False), g1cc.BuildError, g1cc.MeshError, "ACC3 needs an all-quad mesh"),
        (lambda: surface.save(tmp_path / "s.dwg"), g1cc.ExportError, ValueError, "cannot save a surface as .dwg"),
        (lambda: nan_cage.save(tmp_path / "s.stl"), g1cc.ExportError, ValueError, "beyond the largest number"),
        (lambda: surface.save(tmp_path / "no" / "s.step"), g1cc.WriteError, OSError, "s.step: cannot write"),
        (lambda: surface.save(tmp_path / "s.step", unit="km"), g1cc.UsageError, ValueError, "unit must be 'mm'"),
        (lambda: surface.update(np.zeros((3, 3))), g1cc.UsageError, ValueError, "expected 188 cage positions"),
        (lambda: surface.evaluate_grid(60000), g1cc.UsageError, ValueError, "at most 4294967296 points"),
    ]
    for call, family, builtin, message in cases:
        with pytest.raises(family, match=message) as raised:
            call()
        assert isinstance(raised.value, builtin) and isinstance(raised.value, g1cc.Error), family
        # Dask's workers send errors back pickled: the class and message survive, also through
        # unpicklers that make the instance with `cls.__new__(cls)` and set its attributes
        # (tblib's, which Dask installs: it failed on a WriteError whose ValueError came first).
        back = pickle.loads(pickle.dumps(raised.value))
        assert type(back) is type(raised.value) and str(back) == str(raised.value)
        made = type(raised.value).__new__(type(raised.value))
        made.args = raised.value.args
        assert str(made) == str(raised.value)
    # Export and usage errors are not mesh errors; build errors are (the mesh is what to change).
    assert not issubclass(g1cc.ExportError, g1cc.MeshError) and not issubclass(g1cc.UsageError, g1cc.MeshError)
    assert issubclass(g1cc.TooLargeError, MemoryError) and not issubclass(g1cc.InternalError, g1cc.Error)
    assert {cls.__module__ for cls in (g1cc.Error, g1cc.BuildError, g1cc.WriteError, g1cc.TooLargeError)} == {"g1cc"}
