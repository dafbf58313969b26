"""Every flag of every `g1cc` command, checked by value in one process (`g1cc.cli.main`): each
flag changes what the command writes or prints in the way it says, and the file it writes is
the one the Python call with the same argument writes (that call is checked against
independent references in the other test modules). The commands and flags are read from the
parser itself, and a test fails when one of them is missing here."""

import argparse
import json
import os
import pty
import termios
import subprocess
import sys
import threading
import urllib.request
import zlib
import warnings
from pathlib import Path

import numpy as np
import pytest

import g1cc
from g1cc import cli
from conftest import DATA, require_module, without_file_header

CARPET = DATA / "gismo" / "ev_valence5_carpet.obj"
CUBE = DATA / "opensubdiv" / "catmark_cube_creases2.obj"


def g1cc_main(capsys, *args):
    """(exit status, stdout, stderr) of `g1cc ARGS`, run in this process."""
    saved = warnings.showwarning
    try:
        status = cli.main([str(a) for a in args])
    finally:
        warnings.showwarning = saved
    out, err = capsys.readouterr()
    return status, out, err


def ok(capsys, *args):
    status, out, err = g1cc_main(capsys, *args)
    assert status == 0, err
    return out


def flipped_cube(tmp_path):
    """The cube with its first face listed the other way round: an orientation error."""
    mesh = g1cc.read_mesh(DATA / "gismo" / "polycube.obj")
    faces = [list(f) for f in mesh.faces]
    faces[0] = faces[0][::-1]
    path = tmp_path / "flipped.obj"
    path.write_text("".join(f"v {float(x)!r} {float(y)!r} {float(z)!r}\n" for x, y, z in mesh.vertices)
                    + "".join("f " + " ".join(str(i + 1) for i in face) + "\n" for face in faces))
    return path, mesh


def mesh_commands(tmp_path, mesh):
    """A short, valid command line per command that reads a mesh."""
    out = tmp_path / "out"
    return {
        "info": ["info", mesh, "--json"],
        "subdivide": ["subdivide", mesh, "-o", f"{out}.obj", "--json"],
        "prepare": ["prepare", mesh, "-o", f"{out}.obj", "--json"],
        "build": ["build", mesh, "-o", f"{out}.obj", "--samples", "3", "--json"],
        "render": ["render", mesh, "-o", f"{out}.png", "--size", "64x48", "--samples", "3", "--json"],
        "view": ["view", mesh, "--html", f"{out}.html", "--samples", "3", "--json"],
        "report": ["report", mesh, "-o", f"{out}.html", "--levels", "1", "--json"],
        "analyze": ["analyze", mesh, "--strategy", "cs-s", "--json"],
        "convergence": ["convergence", mesh, "--levels", "1", "--schemes", "acc3", "--samples", "4", "--json"],
    }


def test_reorient_is_needed_by_every_command_and_fixes_the_mesh(tmp_path, capsys):
    require_module("pyvista")
    flipped, mesh = flipped_cube(tmp_path)
    for name, args in mesh_commands(tmp_path, flipped).items():
        status, out, err = g1cc_main(capsys, *args)
        assert status == 1 and "orient" in err and err.startswith("g1cc: error: "), (name, err)
        ok(capsys, *args, "--reorient")
    # What it fixes is the cube: the info and the surface equal the well-oriented cube's.
    info = json.loads(ok(capsys, "info", flipped, "--reorient", "--json"))
    assert info == mesh.info()
    ok(capsys, "build", flipped, "--reorient", "-o", tmp_path / "fixed.ply", "--samples", "3")
    fixed = g1cc.read_mesh(tmp_path / "fixed.ply").vertices
    np.testing.assert_array_equal(fixed, g1cc.build(g1cc.read_mesh(flipped, reorient=True)).tessellate(
        3, curvatures=False).positions)
    # The same surface as the well-oriented cube's (reoriented one way or the other).
    from scipy.spatial import cKDTree

    expected = g1cc.build(mesh).tessellate(3, curvatures=False).positions
    assert cKDTree(expected).query(fixed)[0].max() < 1e-12 and cKDTree(fixed).query(expected)[0].max() < 1e-12


def test_quiet_turns_the_progress_bars_off_on_a_terminal(tmp_path):
    # The bars show only when stderr is a terminal: run under a pseudo-terminal.
    def stderr_on_a_terminal(*args):
        leader, follower = pty.openpty()
        termios.tcsetwinsize(follower, (24, 100))  # a terminal with no width gets empty bars
        run = subprocess.run([sys.executable, "-m", "g1cc.cli", *map(str, args)], stdout=subprocess.PIPE,
                             stderr=follower, timeout=120)
        os.close(follower)
        chunks = []
        while True:
            try:
                chunk = os.read(leader, 65536)
            except OSError:
                break
            if not chunk:
                break
            chunks.append(chunk)
        os.close(leader)
        assert run.returncode == 0
        return b"".join(chunks).decode(errors="replace"), run.stdout
    noisy, out = stderr_on_a_terminal("build", CARPET, "-o", tmp_path / "a.obj", "--json")
    quiet, quiet_out = stderr_on_a_terminal("build", CARPET, "-o", tmp_path / "a.obj", "--json", "--quiet")
    assert "writing" in noisy and "1/1" in noisy
    assert quiet == "" and json.loads(quiet_out) == json.loads(out)


def test_every_command_takes_quiet_and_json():
    parser = cli.build_parser()
    for name, args in mesh_commands(Path("/tmp"), CARPET).items():
        for quiet in ("-q", "--quiet"):
            parsed = parser.parse_args([*map(str, args), quiet])
            assert parsed.quiet and parsed.json and not cli._show_progress(parsed), name
    for args in (["masks", "--valence", "5"], ["demo"]):
        parsed = parser.parse_args([*args, "-q"])
        assert parsed.quiet and not cli._show_progress(parsed)


@pytest.mark.parametrize("rule", ["edge-only", "edge-and-corner"])
def test_boundary_rule_of_subdivide_prepare_and_build(tmp_path, capsys, rule):
    mesh = g1cc.read_mesh(CARPET)
    corners = mesh.vertices[np.nonzero(mesh.vertex_classes()["boundary"] & (mesh.vertex_classes()["faces"] == 1))[0]]
    ok(capsys, "subdivide", CARPET, "-n", "2", "--boundary", rule, "-o", tmp_path / "fine.obj")
    fine = g1cc.read_mesh(tmp_path / "fine.obj")
    np.testing.assert_array_equal(fine.vertices, mesh.subdivide(2, boundary=rule).vertices)
    ok(capsys, "prepare", CARPET, "--boundary", rule, "-o", tmp_path / "ready.obj")
    np.testing.assert_array_equal(g1cc.read_mesh(tmp_path / "ready.obj").vertices, mesh.prepare(boundary=rule).vertices)
    ok(capsys, "build", CARPET, "--scheme", "g1", "--boundary", rule, "-o", tmp_path / "s.bv")
    surface = g1cc.build(mesh, "g1", boundary=rule)
    assert (tmp_path / "s.bv").read_bytes() == save_bytes(surface, tmp_path / "api.bv")
    # edge-and-corner keeps the cage's corners (refined and on the surface); edge-only moves them.
    nearest = np.linalg.norm(fine.vertices[:, None] - corners[None], axis=2).min(axis=0)
    assert (nearest.max() == 0) == (rule == "edge-and-corner")


def test_crease_steps_of_prepare_and_build(tmp_path, capsys):
    # Sharpness 5: 1 crease step leaves it semi-sharp (made sharp), 5 refine it away.
    path = DATA / "opensubdiv" / "catmark_cube_creases1.obj"
    mesh = g1cc.read_mesh(path)
    summary = json.loads(ok(capsys, "prepare", path, "--crease-steps", "1", "-o", tmp_path / "ready.obj", "--json"))
    assert summary["steps"] == 1 and summary["faces"] == 24
    np.testing.assert_array_equal(g1cc.read_mesh(tmp_path / "ready.obj").vertices, mesh.prepare(crease_steps=1).vertices)
    ok(capsys, "build", path, "--scheme", "g1", "--crease-steps", "5", "-o", tmp_path / "s.bv")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        surface, fewer = g1cc.build(mesh, "g1", crease_steps=5), g1cc.build(mesh, "g1")
    assert surface.patch_count == 6 * 4 ** 5
    assert (tmp_path / "s.bv").read_bytes() == save_bytes(surface, tmp_path / "api.bv")
    assert save_bytes(fewer, tmp_path / "fewer.bv") != (tmp_path / "s.bv").read_bytes()
    with pytest.raises(SystemExit) as usage:
        g1cc_main(capsys, "build", path, "--crease-steps", "11", "-o", tmp_path / "x.bv")
    assert usage.value.code == 2 and "argument --crease-steps: invalid choice: 11" in capsys.readouterr().err


def save_bytes(surface, path, **options):
    surface.save(path, **options)
    return Path(path).read_bytes()


def test_build_flags_write_what_the_python_call_writes(tmp_path, capsys):
    mesh = g1cc.read_mesh(CARPET)
    cases = [
        (["--scheme", "g1", "--theta", "0.3"], "x.bv", dict(scheme="g1", theta=0.3), {}),
        (["--scheme", "g1", "--uniform-quintic"], "x.bv", dict(scheme="g1", uniform_quintic=True), {}),
        (["--scheme", "g1", "--strategy", "ncs-as"], "x.bv", dict(scheme="g1", strategy="ncs-as"), {}),
        (["--step-schema", "ap242"], "x.step", {}, dict(schema="ap242")),
        (["--unit", "cm"], "x.step", {}, dict(unit="cm")),
        (["--unit", "m"], "x.step", {}, dict(unit="m")),
        (["--unit", "in"], "x.step", {}, dict(unit="in")),
        (["--smoothing-matrix"], "x.xml", {}, dict(smoothing_matrix=True)),
        (["--tessellated", "--samples", "4"], "x.vtu", {}, dict(tessellated=True, samples=4)),
    ]
    for folder in ("cli", "api", "default"):
        (tmp_path / folder).mkdir()
    for flags, name, build_options, save_options in cases:
        # Same file names in three folders: a STEP file names itself inside.
        ok(capsys, "build", CARPET, *flags, "-o", tmp_path / "cli" / name)
        written = (tmp_path / "cli" / name).read_bytes()
        expected = save_bytes(g1cc.build(mesh, **build_options), tmp_path / "api" / name, **save_options)
        default = save_bytes(g1cc.build(mesh, scheme=build_options.get("scheme", "acc3")), tmp_path / "default" / name)
        assert without_file_header(written) == without_file_header(expected), flags
        assert without_file_header(written) != without_file_header(default), flags
    # What the flags mean, read in the files:
    ok(capsys, "build", CARPET, "--scheme", "g1", "--uniform-quintic", "-o", tmp_path / "q.bv")
    degrees = [int(line.split()[1]) for line in (tmp_path / "q.bv").read_text().splitlines() if line.startswith("5 ")]
    assert degrees == [5] * 20
    assert "SI_UNIT(.CENTI.,.METRE.)" in ok_file(capsys, tmp_path, "--unit", "cm")
    assert "AP242" in ok_file(capsys, tmp_path, "--step-schema", "ap242")
    ok(capsys, "build", CARPET, "--smoothing-matrix", "-o", tmp_path / "s.xml")
    assert "<SparseMatrix" in (tmp_path / "s.xml").read_text()
    ok(capsys, "build", CARPET, "-o", tmp_path / "plain.xml")
    assert "<SparseMatrix" not in (tmp_path / "plain.xml").read_text()


def ok_file(capsys, tmp_path, *flags):
    ok(capsys, "build", CARPET, *flags, "-o", tmp_path / "flag.step")
    return (tmp_path / "flag.step").read_text()


def test_strict_and_no_prepare_refuse_what_they_say(tmp_path, capsys):
    pillow = tmp_path / "pillow.obj"
    g1cc.Mesh(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]), [[0, 1, 2, 3], [3, 2, 1, 0]]).write(pillow)
    summary = json.loads(ok(capsys, "build", pillow, "--scheme", "g1", "-o", tmp_path / "p.obj", "--json"))
    assert sorted(summary["valence_two_fallback"]) == [0, 1, 2, 3]
    status, out, err = g1cc_main(capsys, "build", pillow, "--scheme", "g1", "--strict", "-o", tmp_path / "p.obj")
    assert status == 1 and out == "" and "an interior vertex of valence 2 has no G1 construction" in err
    spot = g1cc.default_mesh_path()
    status, _, err = g1cc_main(capsys, "build", spot, "--no-prepare", "-o", tmp_path / "s.obj")
    assert status == 1 and "20 faces are not quads: 36, 57" in err
    summary = json.loads(ok(capsys, "build", CARPET, "--no-prepare", "-o", tmp_path / "c.obj", "--json"))
    assert summary["preparation_steps"] == 0 and summary["patches"] == 20


def test_ignore_creases_on_every_mesh_command(tmp_path, capsys):
    info = json.loads(ok(capsys, "info", CUBE, "--json", "--ignore-creases"))
    assert info["crease_edges"] == 0 and json.loads(ok(capsys, "info", CUBE, "--json"))["crease_edges"] > 0
    ok(capsys, "subdivide", CUBE, "--ignore-creases", "-o", tmp_path / "smooth.obj")
    smooth = g1cc.read_mesh(CUBE).without_features().subdivide(1)
    np.testing.assert_array_equal(g1cc.read_mesh(tmp_path / "smooth.obj").vertices, smooth.vertices)


def test_render_flags(tmp_path, capsys):
    require_module("pyvista")
    import matplotlib.pyplot as plt
    from g1cc.render import render, worst_ev

    path = tmp_path / "zebra.png"
    summary = json.loads(ok(capsys, "render", CARPET, "--mode", "zebra", "--compare", "acc3,cs-s", "--ev", "-1",
                            "--size", "120x90", "--stripes", "6", "--samples", "4", "-o", path, "--json"))
    prepared = g1cc.build(g1cc.read_mesh(CARPET), "g1")
    assert summary == {"output": str(path), "mode": "zebra", "schemes": ["acc3", "cs-s"], "ev": worst_ev(prepared),
                       "size": [240, 90]}
    assert prepared.mesh.vertex_classes()["valence"][summary["ev"]] == 5
    image = plt.imread(path)
    assert image.shape[:2] == (90, 240)
    surfaces = [g1cc.surface.rebuild(prepared, "acc3"), g1cc.surface.rebuild(prepared, "g1", "cs-s")]
    render(surfaces, tmp_path / "api.png", mode="zebra", size=(120, 90), ev=summary["ev"], samples=4, stripes=6,
           titles=["ACC3", "CS-S"])
    np.testing.assert_array_equal(image, plt.imread(tmp_path / "api.png"))
    ok(capsys, "render", CARPET, "--mode", "zebra", "--compare", "acc3,cs-s", "--ev", str(summary["ev"]), "--size",
       "120x90", "--stripes", "12", "--samples", "4", "-o", tmp_path / "twelve.png")
    assert not np.array_equal(image, plt.imread(tmp_path / "twelve.png"))
    status, _, err = g1cc_main(capsys, "render", CARPET, "--size", "9x9", "-o", path)
    assert status == 1 and "between 16 and 8192" in err
    # --creases draws the cut sides in orange, as render(creases=True) does.
    plain, drawn = tmp_path / "plain.png", tmp_path / "creases.png"
    ok(capsys, "render", CUBE, "--size", "120x90", "--samples", "4", "-o", plain)
    ok(capsys, "render", CUBE, "--size", "120x90", "--samples", "4", "--creases", "-o", drawn)
    render(g1cc.build(g1cc.read_mesh(CUBE), "g1"), tmp_path / "api_creases.png", size=(120, 90), samples=4, creases=True)
    np.testing.assert_array_equal(plt.imread(drawn), plt.imread(tmp_path / "api_creases.png"))
    assert not np.array_equal(plt.imread(plain), plt.imread(drawn))


def test_view_writes_the_page_or_serves_it(tmp_path, capsys):
    page = tmp_path / "view.html"
    assert json.loads(ok(capsys, "view", CARPET, "--html", page, "--samples", "3", "--json")) == {"output": str(page)}
    surface = g1cc.build(g1cc.read_mesh(CARPET), "g1")
    g1cc.viewer.write_html(surface, tmp_path / "api.html", samples=3)
    assert page.read_bytes() == (tmp_path / "api.html").read_bytes()
    # Served: --no-browser announces the address; the page and the surface's data are there.
    run = subprocess.Popen([sys.executable, "-m", "g1cc.cli", "view", str(CARPET), "--no-browser", "--samples", "3"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = [None]
        reader = threading.Thread(target=lambda: line.__setitem__(0, run.stdout.readline()), daemon=True)
        reader.start()
        reader.join(60)
        assert line[0] and line[0].startswith("g1cc viewer at http://127.0.0.1:"), line[0]
        url = line[0].split()[3]
        index = urllib.request.urlopen(url, timeout=10).read().decode()
        assert "viewer.js" in index
        data = urllib.request.urlopen(url + "surface.bin", timeout=10).read()
        assert zlib.decompress(data) == surface._core.viewer_bytes(*g1cc.viewer.curvature_ranges(surface))
        cage = np.frombuffer(urllib.request.urlopen(url + "cage.bin", timeout=10).read(), "<f4").reshape(-1, 3)
        assert cage.shape == surface.cage.vertices.shape
    finally:
        run.terminate()
        run.wait(10)


def test_report_json_carries_the_numbers_of_the_page(tmp_path, capsys):
    require_module("pyvista")
    path = tmp_path / "report.html"
    numbers = json.loads(ok(capsys, "report", CARPET, "-o", path, "--levels", "1", "--json"))
    assert numbers["output"] == str(path)
    quality = g1cc.analysis.edge_quality(g1cc.build(g1cc.read_mesh(CARPET), "g1"))
    assert numbers["quality"]["cs-s"]["normal_jump_l2"] == pytest.approx(quality["normal_jump_l2"], rel=1e-12)
    text = path.read_text()
    assert f"{numbers['quality']['acc3']['normal_jump_l2']:.2e}" in text
    assert text.count("data:image/png;base64,") >= 3


def test_analyze_acc3_alone(capsys):
    payload = json.loads(ok(capsys, "analyze", CARPET, "--scheme", "acc3", "--json"))
    schemes = payload[str(CARPET)]["schemes"]
    assert list(schemes) == ["acc3"]
    prepared = g1cc.build(g1cc.read_mesh(CARPET), "g1")
    expected = g1cc.analysis.edge_quality(g1cc.surface.rebuild(prepared, "acc3"))
    assert schemes["acc3"]["normal_jump_l2"] == expected["normal_jump_l2"] > 1e-4


def test_analyze_text_prints_the_json_numbers(capsys):
    table = ok(capsys, "analyze", CARPET, "--strategy", "cs-s", "--limit", "--samples", "4")
    payload = json.loads(ok(capsys, "analyze", CARPET, "--strategy", "cs-s", "--limit", "--samples", "4", "--json"))
    entry = payload[str(CARPET)]["schemes"]["cs-s"]
    rows = {line[10:18].strip(): line[18:].strip() for line in table.splitlines() if line.startswith("cs-s ")}
    assert rows["[[n]]"] == f"{entry['normal_jump_l2']:.2e}"
    assert rows["<c_G>"] == f"{entry['gauss_jump_max']:.2e}"
    assert rows["<c_M>"] == f"{entry['mean_jump_max']:.2e}"
    assert rows["limit d"] == f"{entry['limit']['geometry_max']:.2e}"
    assert rows["limit n"] == f"{entry['limit']['normal_max']:.2e}"


def test_convergence_json_and_plot_are_the_study(tmp_path, capsys):
    import matplotlib.pyplot as plt

    plot = tmp_path / "rates.png"
    payload = json.loads(ok(capsys, "convergence", CARPET, "--levels", "1", "--schemes", "acc3,cs-s", "--samples", "4",
                            "--plot", plot, "--json"))
    study = g1cc.analysis.convergence(g1cc.read_mesh(CARPET), levels=1, schemes=("acc3", "cs-s"), samples_per_face=4)
    assert payload == json.loads(json.dumps(study))
    assert payload["levels"] == [0, 1] and all(e > 0 for e in payload["errors"]["acc3"]["geometry"])
    image = plt.imread(plot)
    assert image.shape[0] > 200 and image.shape[1] > 200 and len(np.unique(image.reshape(-1, image.shape[-1]), axis=0)) > 20
    text = ok(capsys, "convergence", CARPET, "--levels", "1", "--schemes", "acc3,cs-s", "--samples", "4")
    for scheme in ("acc3", "cs-s"):
        line = next(l for l in text.splitlines() if l.startswith(f"{scheme} ") and "geometry" in l)
        assert line.split()[-1] == f"{study['rates'][scheme]['geometry']:.2f}"


def test_masks_text_and_theta_print_the_masks(capsys):
    text = ok(capsys, "masks", "--valence", "5", "--theta", "0.3")
    expected = g1cc.masks(5, theta=0.3)
    row = next(l for l in text.splitlines() if l.startswith("b21 "))
    np.testing.assert_allclose([float(w) for w in row.split()[1:]], expected["b21"], atol=5e-6)
    assert "theta 0.3" in text.splitlines()[0]


def test_every_flag_of_every_command_is_in_this_module():
    source = Path(__file__).read_text() + (Path(__file__).parent / "test_cli.py").read_text()
    parser = cli.build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices
    missing = []
    for name, sub in commands.items():
        if f'"{name}"' not in source:
            missing.append(name)
        for action in sub._actions:
            flags = [o for o in action.option_strings if o not in ("-h", "--help")]
            if flags and not any(f'"{o}"' in source for o in flags):
                missing.append(f"{name} {'/'.join(flags)}")
    assert not missing, f"commands or flags no test runs: {missing}"


def test_convergence_json_is_standard_json_with_null_for_a_rate_that_cannot_be_fitted(capsys):
    spot = g1cc.default_mesh_path()
    text = ok(capsys, "convergence", spot, "--levels", "2", "--schemes", "acc3,cs-s", "--samples", "4", "--json")
    payload = json.loads(text, parse_constant=lambda name: pytest.fail(f"non-standard JSON constant {name}"))
    assert payload["rates"]["cs-s"] == {"geometry": None, "normal": None} and payload["rates"]["acc3"]["geometry"] > 0
    table = ok(capsys, "convergence", spot, "--levels", "2", "--schemes", "acc3,cs-s", "--samples", "4")
    assert "note: cs-s: levels 0-2 build the same surface (preparation refines to mesh level 2)" in table


def test_batch_flags(capsys, tmp_path):
    require_module("dask")
    folder = tmp_path / "in"
    folder.mkdir()
    for name in ("ev_valence5_carpet", "ev_valence3_carpet"):
        (folder / f"{name}.obj").write_bytes((DATA / "gismo" / f"{name}.obj").read_bytes())
    out = tmp_path / "out"
    # --format and --samples: tessellations of 3×3 samples a patch, as Surface.save writes them.
    text = ok(capsys, "batch", folder / "*.obj", "-o", out, "--format", "ply,glb", "--samples", "3", "--workers", "2",
              "--scheme", "acc3", "--boundary", "edge-and-corner")
    assert text.startswith("2 meshes: 2 converted")
    surface = g1cc.build(g1cc.read_mesh(folder / "ev_valence3_carpet.obj"), "acc3", boundary="edge-and-corner")
    surface.save(tmp_path / "expected.ply", samples=3)
    assert without_file_header((out / "ev_valence3_carpet.ply").read_bytes()) == without_file_header((tmp_path / "expected.ply").read_bytes())
    assert (out / "ev_valence5_carpet.glb").exists()
    # Up to date now; --force converts again; --scheduler synchronous runs in this process.
    assert ok(capsys, "batch", folder / "*.obj", "-o", out, "--format", "ply,glb", "--samples", "3", "--scheme", "acc3",
              "--boundary", "edge-and-corner", "--scheduler", "synchronous").startswith("2 meshes: 0 converted, 2 up to date")
    forced = json.loads(ok(capsys, "batch", folder / "*.obj", "-o", out, "--format", "ply,glb", "--scheme", "acc3",
                           "--scheduler", "synchronous", "--force", "--json"))
    assert forced["converted"] == 2 and forced["up to date"] == 0
    with pytest.raises(SystemExit) as usage:
        g1cc_main(capsys, "batch", folder / "*.obj", "-o", out, "--workers", "0")
    assert usage.value.code == 2 and "must be at least 1, not 0" in capsys.readouterr().err
