"""Hostile and careless input: vertices the G1 construction has no masks for, coordinates at the
ends of double precision, and what may never happen (a panic, a non-finite number in a file)."""

import os

import numpy as np
import pytest

import g1cc
from conftest import DATA, numbers_in_file, require_module

DATA_CARPET = DATA / "gismo" / "ev_valence5_carpet.obj"

FORMATS = (".step", ".igs", ".xml", ".bv", ".vtu", ".obj", ".ply", ".stl", ".glb", ".3dm")


def pillow():
    """Two quads glued along their four edges: a closed mesh whose four vertices have valence 2."""
    vertices = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    return g1cc.Mesh(vertices, [[0, 1, 2, 3], [3, 2, 1, 0]])


def test_a_valence_2_vertex_gets_acc3_patches_in_g1_or_with_strict_a_mesh_error_naming_it():
    mesh = pillow()
    with pytest.raises(g1cc.MeshError, match=r"vertex [0-3]: an interior vertex of valence 2 has no G1 construction"):
        g1cc.build(mesh, "g1", strict=True)
    fallback = g1cc.build(mesh, "g1").valence_two_fallback
    assert sorted(fallback["vertices"].tolist()) == [0, 1, 2, 3]  # kept ids through preparation
    assert len(fallback["patches"]) > 0 and fallback["normal_angle_max_deg"] >= 0
    assert mesh.info()["valence_two_vertices"] == 4
    surface = g1cc.build(mesh, "acc3")
    points = surface.evaluate(np.arange(surface.patch_count), np.full(surface.patch_count, 0.5),
                              np.full(surface.patch_count, 0.5))["P"]
    assert np.isfinite(points).all()


def test_normals_and_curvatures_do_not_depend_on_the_size_of_the_mesh():
    # Scaling by a power of two is exact, so the unit normals keep their bits and the
    # curvatures scale exactly; before, 2^300 gave NaN normals and 2^-260 zero ones.
    mesh = g1cc.read_mesh(g1cc.default_mesh_path())
    reference = g1cc.build(mesh, "g1")
    ids = np.arange(reference.patch_count)
    u = np.linspace(0.05, 0.95, ids.size)
    expected_normals = reference.normals(ids, u, u[::-1])
    expected = reference.curvatures(ids, u, u[::-1])
    for exponent in (300, -260):
        scale = 2.0**exponent
        surface = g1cc.build(g1cc.Mesh(mesh.vertices * scale, mesh.faces), "g1")
        np.testing.assert_array_equal(surface.normals(ids, u, u[::-1]), expected_normals)
        curvatures = surface.curvatures(ids, u, u[::-1])
        np.testing.assert_array_equal(curvatures["mean"], expected["mean"] / scale)
        np.testing.assert_array_equal(curvatures["k1"], expected["k1"] / scale)
        np.testing.assert_array_equal(curvatures["direction2"], expected["direction2"])


@pytest.mark.parametrize("suffix", FORMATS + (".vtu tessellated", ".xml with S", ".html viewer", ".html report",
                                    ".obj mesh", ".off mesh", ".ply mesh"))
def test_every_writer_writes_only_finite_numbers(tmp_path, suffix):
    # Ordinary input, every file g1cc writes, every number in it read back by the format's
    # layout (conftest.numbers_in_file), and the count of numbers is what the surface holds.
    surface = g1cc.build(g1cc.read_mesh(g1cc.default_mesh_path()), "g1")
    name, _, kind = suffix.partition(" ")
    path = tmp_path / f"out{name}"
    if kind == "viewer":
        g1cc.viewer.write_html(surface, path, samples=3)
        numbers = numbers_in_file(path)
    elif kind == "report":
        require_module("pyvista")
        from g1cc.report import write_report

        write_report(g1cc.read_mesh(DATA_CARPET), path, levels=1)
        numbers = numbers_in_file(path)
    elif kind == "mesh":
        surface.mesh.write(path)
        numbers = numbers_in_file(path)
        assert numbers.size >= 3 * surface.mesh.vertex_count
    else:
        if name == ".3dm":
            require_module("rhino3dm")
        surface.save(path, samples=3, tessellated=kind == "tessellated", smoothing_matrix=kind == "with S")
        numbers = numbers_in_file(path)
        if kind == "with S":
            assert b"<SparseMatrix" in path.read_bytes()
        sampled = name in (".obj", ".ply", ".stl", ".glb") or kind == "tessellated"
        minimum = 3 * 9 * surface.patch_count if sampled else 3 * int(np.sum((surface.degrees + 1) ** 2))
        assert numbers.size >= minimum, (suffix, numbers.size, minimum)
    assert np.isfinite(numbers).all(), suffix


@pytest.mark.parametrize("suffix", FORMATS)
def test_no_writer_writes_a_non_finite_number(tmp_path, suffix):
    # 1e308 is finite, but the smoothing weights carry the control points past the largest
    # double: every writer refuses with an error naming the file, and writes nothing.
    if suffix == ".3dm":
        require_module("rhino3dm")
    mesh = g1cc.read_mesh(g1cc.default_mesh_path())
    surface = g1cc.build(g1cc.Mesh(mesh.vertices * 1e308, mesh.faces), "g1")
    points, _ = surface.control_points()
    assert not np.isfinite(points).all()
    target = tmp_path / f"surface{suffix}"
    with pytest.raises(g1cc.ExportError, match=r"surface\.\w+: .*not finite.*Nothing was written"):
        surface.save(target)
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("suffix", FORMATS + (".html",))
def test_single_precision_formats_refuse_what_they_cannot_store(tmp_path, suffix):
    # 1e39 is a finite double but beyond the largest float: STL, glTF and the viewer store
    # floats, and would write infinity. They refuse, naming the sample (the viewer: the mesh
    # vertex, since it carries the patches); the others write it.
    if suffix == ".3dm":
        require_module("rhino3dm")
    mesh = g1cc.read_mesh(DATA_CARPET)
    surface = g1cc.build(g1cc.Mesh(mesh.vertices * 1e39, mesh.faces), "g1")
    target = tmp_path / f"surface{suffix}"
    save = (lambda: g1cc.viewer.write_html(surface, target, samples=3)) if suffix == ".html" else (
        lambda: surface.save(target, samples=3))
    if suffix in (".stl", ".glb", ".html"):
        with pytest.raises(g1cc.ExportError, match=r"surface\.(stl|glb|html): (the viewer.s data: the position of vertex \d+|the position of "
                                                 r"tessellation sample 0 \(patch 0\)) is -?\d\.\d+e3[89], beyond "
                                                 r"the largest number this format stores \(single precision"):
            save()
        assert os.listdir(tmp_path) == []
    else:
        save()
        numbers = numbers_in_file(target)
        assert np.isfinite(numbers).all() and np.abs(numbers).max() > 1e38


def test_a_rust_panic_becomes_an_internal_error_that_except_exception_catches():
    # The test hook panics inside a rayon task with the GIL released, as a defect would.
    with pytest.raises(g1cc.InternalError, match=r"internal error in g1cc \(.*deliberate panic.*\); this is a bug"):
        g1cc._core._panic_for_tests()
    assert issubclass(g1cc.InternalError, Exception) and not issubclass(g1cc.InternalError, g1cc.MeshError)
    try:
        g1cc._core._panic_for_tests()
    except Exception:  # noqa: BLE001 (the point: a plain `except Exception` sees it)
        pass
    # The library still works afterwards.
    assert g1cc.build(pillow(), "acc3").patch_count > 0


@pytest.mark.parametrize("call, error, match", [
    (lambda s, m: s.tessellate(10**6), ValueError, "more than 2\\^32 vertices"),
    (lambda s, m: s.save("never.ply", samples=10**5), g1cc.UsageError, "more than 2\\^32 vertices"),
    (lambda s, m: s.save("never.ply", samples=-5), ValueError, "samples must be at least 2, not -5"),
    (lambda s, m: s.evaluate_grid(1000), MemoryError, r"would need 392\.7 GiB, but this machine has"),
    (lambda s, m: m.subdivide(10**9), MemoryError, "Catmull-Clark steps of a mesh of 180 faces would need more than 10\\^38 ids"),
    (lambda s, m: m.subdivide(12), MemoryError, "would need 12280922112 ids, but ids are 32-bit"),
    (lambda s, m: g1cc.masks(2**40), ValueError, "valence must be between 3 and 4096"),
    (lambda s, m: g1cc.analysis.convergence(m, levels=-1), ValueError, "levels must be an integer of at least 1"),
    (lambda s, m: g1cc.analysis.convergence(m, levels=10), MemoryError,
     r"sampling the limit of face 0 \(of \d+\) with its neighbours refined \d+ times would need \d+\.\d GiB"),
])
def test_sizes_beyond_the_machine_are_refused_before_anything_is_allocated(call, error, match, tmp_path, monkeypatch):
    # Each of these aborted the process ("memory allocation of ... bytes failed") or printed NaN.
    monkeypatch.chdir(tmp_path)
    mesh = g1cc.read_mesh(g1cc.default_mesh_path())
    surface = g1cc.build(mesh, "g1")
    if "GiB" in match and os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") > 300 * 2**30:
        pytest.skip("this machine could hold the grid")
    with pytest.raises(error, match=match):
        call(surface, mesh)
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("suffix", [".step", ".ply", ".3dm", ".obj"])
def test_writes_go_through_links_keep_modes_and_name_the_target_on_failure(tmp_path, suffix):
    if suffix == ".3dm":
        require_module("rhino3dm")
    surface = g1cc.build(pillow(), "acc3")
    real = tmp_path / f"real{suffix}"
    real.write_text("old")
    os.chmod(real, 0o600)
    link = tmp_path / f"link{suffix}"
    link.symlink_to(real.name)
    stale = tmp_path / f".g1cc-real{suffix}.abc123.tmp"
    stale.write_text("left by a killed writer")
    os.utime(stale, (0, 0))
    surface.save(link)
    assert link.is_symlink() and os.readlink(link) == real.name
    assert real.read_bytes() != b"old" and (os.stat(real).st_mode & 0o777) == 0o600
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([real.name, link.name])
    # A folder that is a file fails for every user, root included; the error names the
    # target, not a temporary file (it said "cannot read ... .tmpXXXX").
    (tmp_path / "plain").write_text("not a folder")
    with pytest.raises(OSError, match=f"plain/out{suffix}: cannot write"):
        surface.save(tmp_path / "plain" / f"out{suffix}")


def test_obj_byte_order_marks_and_line_continuations_are_read(tmp_path):
    path = tmp_path / "continued.obj"
    path.write_bytes(b"\xef\xbb\xbfv 0 0 0\nv 1 0 0\nv 1 1 \\\n 0\nv 0 1 0\nf 1 2 \\\n3 4\nf 1 2 9\n")
    with pytest.raises(g1cc.MeshError, match=r"continued\.obj:8: face index 9 is out of range"):
        g1cc.read_mesh(path)  # the line of the bad face, counted in physical lines
    path.write_bytes(b"\xef\xbb\xbfv 0 0 0\nv 1 0 0\nv 1 1 \\\n 0\nv 0 1 0\nf 1 2 \\\n3 4 \\")
    mesh = g1cc.read_mesh(path)
    np.testing.assert_array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2, 3]])


def test_complex_or_text_coordinates_are_refused_not_truncated():
    faces = [[0, 1, 2, 3], [3, 2, 1, 0]]
    with pytest.raises(g1cc.MeshError, match="vertices must be real numbers, not complex128"):
        g1cc.Mesh(np.zeros((4, 3)) + 1j, faces)
    with pytest.raises(g1cc.MeshError, match="vertices must be real numbers"):
        g1cc.Mesh([["0", "0", "0"]] * 4, faces)
    surface = g1cc.build(pillow(), "acc3")
    with pytest.raises(g1cc.MeshError, match="vertices must be real numbers"):
        surface.update(np.zeros((4, 3), dtype=complex))


CTRL_C_CHILD = """
import os, signal, threading, time
import numpy as np
import g1cc
surface = g1cc.build(g1cc.read_mesh(g1cc.default_mesh_path()), "g1")
rng = np.random.default_rng(0)
probe = 1_000_000
ids = rng.integers(0, surface.patch_count, probe); u = rng.random(probe); v = rng.random(probe)
start = time.perf_counter(); surface.curvatures(ids, u, v); per_point = (time.perf_counter() - start) / probe
n = int(min(3.0 / per_point, 12_000_000))
ids = rng.integers(0, surface.patch_count, n); u = rng.random(n); v = rng.random(n)
expected = n * per_point
sent = []
def interrupt():
    time.sleep(min(0.3, expected / 4))
    sent.append(time.perf_counter())
    os.kill(os.getpid(), signal.SIGINT)
threading.Thread(target=interrupt).start()
try:
    surface.curvatures(ids, u, v)
    print("finished", expected)
except KeyboardInterrupt:
    print("interrupted", time.perf_counter() - sent[0], expected)
"""


def test_ctrl_c_interrupts_a_long_evaluation_promptly():
    # One call of up to 12M points (about 2 s here) answers SIGINT with KeyboardInterrupt within
    # half a second: the points are evaluated in parts with the signals checked between them.
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-c", CTRL_C_CHILD], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    outcome, latency, expected = result.stdout.split()
    assert outcome == "interrupted", f"the call ran to its end ({expected} s) through the interrupt"
    assert float(latency) < 0.5, f"{latency} s from SIGINT to KeyboardInterrupt"


def test_tags_that_a_build_does_not_apply_are_named_in_a_warning(tmp_path):
    # Ignored input must not look applied: a face-varying tag is not applied.

    path = tmp_path / "tagged.obj"
    path.write_text((DATA / "opensubdiv" / "catmark_cube_creases2.obj").read_text()
                    + "t facevaryinginterpolateboundary 1/0/0 1\n")
    with pytest.warns(g1cc.IgnoredTagsWarning,
                      match=r"not applied \(facevaryinginterpolateboundary ×1\): creases, corners, holes"):
        g1cc.build(g1cc.read_mesh(path), "g1")
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        g1cc.build(pillow(), "acc3")  # no tags, no warning


def test_zero_normals_are_never_silent():
    # Every vertex in one place: every patch collapses, its tangents vanish, its normals are zero.
    mesh = pillow()
    surface = g1cc.build(g1cc.Mesh(np.zeros((4, 3)), mesh.faces), "acc3")
    ids = np.arange(surface.patch_count)
    with pytest.warns(g1cc.DegenerateNormalsWarning, match=rf"{ids.size} of {ids.size} normals are zero"):
        normals = surface.normals(ids, np.full(ids.size, 0.5), np.full(ids.size, 0.5))
    assert not normals.any()
    with pytest.warns(g1cc.DegenerateNormalsWarning, match="normals are zero"):
        surface.tessellate(3)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        healthy = g1cc.build(mesh, "acc3")
        healthy.normals(ids, np.full(ids.size, 0.5), np.full(ids.size, 0.5))


def test_an_address_space_limit_is_a_memory_error_that_names_it():
    # Under `ulimit -v` an allocation beyond the limit fails, and Rust aborts the process on a
    # failed allocation: the size check must see the limit (less what the process holds).
    import subprocess
    import sys

    child = (
        "import resource, g1cc\n"
        "surface = g1cc.build(g1cc.read_mesh(g1cc.default_mesh_path()), 'g1')\n"
        "used = int(open('/proc/self/status').read().split('VmSize:')[1].split()[0]) * 1024\n"
        "resource.setrlimit(resource.RLIMIT_AS, (used + 2**30, resource.RLIM_INFINITY))\n"
        "try:\n"
        "    surface.tessellate(300)\n"
        "except MemoryError as error:\n"
        "    print(error)\n"
    )
    result = subprocess.run([sys.executable, "-c", child], capture_output=True, text=True, timeout=120,
                            env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    assert result.returncode == 0, result.stderr[-2000:]
    assert "under its address-space limit (ulimit -v)" in result.stdout, result.stdout


LIMIT_CTRL_C_CHILD = """
import os, signal, threading, time
import g1cc
surface = g1cc.build(g1cc.read_mesh(g1cc.default_mesh_path()), "acc3")
sent = []
def interrupt():
    time.sleep(2.0)
    sent.append(time.perf_counter())
    os.kill(os.getpid(), signal.SIGINT)
threading.Thread(target=interrupt).start()
start = time.perf_counter()
try:
    result = surface._core.limit_distance(8)  # 4^8 samples a face, in chunks: minutes of work
    print("finished", result["samples"], time.perf_counter() - start)
except KeyboardInterrupt:
    print("interrupted", time.perf_counter() - sent[0])
"""


def test_ctrl_c_interrupts_a_long_limit_sampling_between_its_chunks():
    # A limit distance too large to sample at once is sampled chunk by chunk (a second or so
    # each here), with the signals checked between chunks.
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-c", LIMIT_CTRL_C_CHILD], capture_output=True, text=True, timeout=300,
                            env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    assert result.returncode == 0, result.stderr[-2000:]
    outcome, latency, *_ = result.stdout.split()
    assert outcome == "interrupted", f"the sampling ran to its end: {result.stdout}"
    assert float(latency) < 20, f"{latency} s from SIGINT to KeyboardInterrupt"


def _disk(n):
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return g1cc.Mesh(np.c_[np.cos(t), np.sin(t), 0.1 * np.sin(3 * t)], [list(range(n))])


_BIG_FACE_CHILD = """
import numpy as np, g1cc
n = 20_000
t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
surface = g1cc.build(g1cc.Mesh(np.c_[np.cos(t), np.sin(t), 0.1 * np.sin(3 * t)], [list(range(n))]), scheme="acc3")
assert surface.patch_count == n
# VmHWM is this program's own peak (ru_maxrss would keep the forking parent's across exec).
print(next(int(line.split()[1]) for line in open("/proc/self/status") if line.startswith("VmHWM")) // 1024)
"""


def test_a_face_of_many_vertices_builds_in_linear_memory_or_is_refused_naming_it():
    # 20 000 vertices in one face: once refined, 20 000 patches around one vertex, each over its
    # 40 001-vertex ring. A stencil of its own each would be 3.2 GB; shared, the whole process
    # (numpy and g1cc imported) stays under 400 MiB. Run alone, so the peak is this build's.
    import subprocess
    import sys

    child = subprocess.run([sys.executable, "-c", _BIG_FACE_CHILD], capture_output=True, text=True, timeout=120)
    assert child.returncode == 0, child.stderr
    assert int(child.stdout) < 400, f"peak {child.stdout.strip()} MiB"
    # Beyond the G1 scheme's limit: a clear error naming the face.
    with pytest.raises(g1cc.MeshError, match=r"face 0: 16385 vertices, .*at most 16384 faces at a vertex.*scheme 'acc3'"):
        g1cc.build(_disk(16_385), scheme="g1")
