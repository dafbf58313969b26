"""The `g1cc` command line as a user meets it: output, --json, exit codes, errors on stderr."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import g1cc
from conftest import DATA, require_module, without_file_header

G1CC = [sys.executable, "-m", "g1cc.cli"]


def run(*args, check=True):
    result = subprocess.run([*G1CC, *map(str, args)], capture_output=True, text=True, timeout=120)
    if check:
        assert result.returncode == 0, result.stderr
    return result


def test_info_json_uses_manifest_keys(expected_stats):
    result = run("info", DATA / "gismo" / "bitorus.obj", "--json")
    info = json.loads(result.stdout)
    for key, value in expected_stats["gismo/bitorus.obj"]["stats"].items():
        assert info[key] == value, key
    assert info["genus"] == 2 and info["precondition_ok"] is True and info["prepare_steps"] == 0


def test_info_text_names_the_paper_quantities():
    out = run("info", g1cc.default_mesh_path()).stdout
    assert "interior EVs  80 (valence:count 3:52, 5:24, 6:4)" in out
    assert "prepare takes 2 Catmull-Clark step(s)" in out


def test_subdivide_and_prepare_write_meshes(tmp_path):
    out = tmp_path / "fine.ply"
    result = run("subdivide", DATA / "gismo" / "ev_valence5_carpet.obj", "-n", "2", "-o", out, "--json")
    assert json.loads(result.stdout) == {"output": str(out), "levels": 2, "vertices": 361, "faces": 320}
    assert g1cc.read_mesh(out).face_count == 320
    ready = tmp_path / "ready.obj"
    result = run("prepare", g1cc.default_mesh_path(), "-o", ready)
    assert "after 2 Catmull-Clark step(s)" in result.stdout
    assert g1cc.read_mesh(ready).info()["precondition_ok"]


@pytest.mark.parametrize("args, words", [
    (["subdivide", DATA / "gismo" / "bitorus.obj", "-n", "-1", "-o", "x.obj"], "argument -n/--levels: must be at least 0, not -1"),
    (["build", DATA / "gismo" / "bitorus.obj", "-o", "x.ply", "--samples", "-5"], "argument --samples: must be at least 2, not -5"),
    (["convergence", DATA / "gismo" / "bitorus.obj", "--levels", "-1"], "argument --levels: must be at least 1, not -1"),
    (["masks", "--valence", "two"], "argument --valence: 'two' is not an integer"),
])
def test_usage_errors_exit_2_with_the_argument_named(args, words):
    result = run(*args, check=False)
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr.strip().splitlines()[-1].endswith(words) and "Traceback" not in result.stderr


@pytest.mark.parametrize(
    "args, words",
    [
        (["info", "missing.obj"], "cannot read"),
        (["info", DATA / "opensubdiv" / "catmark_fan.obj"], "catmark_fan.obj:56: non-manifold edge"),
    ],
)
def test_errors_are_one_line_on_stderr(args, words):
    result = run(*args, check=False)
    assert result.returncode == 1
    assert result.stdout == ""
    assert words in result.stderr and "Traceback" not in result.stderr
    assert result.stderr.startswith("g1cc: error: ")


def test_bad_usage_exits_2_and_help_has_examples():
    assert run("frobnicate", check=False).returncode == 2
    help_text = run("--help").stdout
    assert "examples:" in help_text and "g1cc info spot.obj --json" in help_text
    assert "example:" in run("subdivide", "--help").stdout


def test_demo_builds_spot_and_reports_the_g1_error(tmp_path):
    require_module("pyvista")
    result = run("demo", "--output-dir", tmp_path, "--json")
    payload = json.loads(result.stdout)
    assert payload["preparation_steps"] == 2 and payload["patches"] == 2928
    assert payload["measures"]["cs-s"]["normal_jump_l2"] < 1e-10 < payload["measures"]["acc3"]["normal_jump_l2"]
    assert all(Path(p).exists() for p in payload["written"])
    report = (tmp_path / "spot_report.html").read_text()
    assert report.count("data:image/png;base64,") == 4
    for scheme in ("acc3", "cs-s"):  # the page shows the numbers the command printed
        assert f"{payload['measures'][scheme]['normal_jump_l2']:.2e}" in report
    step = g1cc.build(g1cc.read_mesh(g1cc.default_mesh_path()), "g1")
    (tmp_path / "api").mkdir()
    step.save(tmp_path / "api" / "spot_g1.step")  # the same name: a STEP file names itself inside
    assert without_file_header((tmp_path / "spot_g1.step").read_bytes()) == without_file_header(
        (tmp_path / "api" / "spot_g1.step").read_bytes())


def test_analyze_and_convergence_commands(tmp_path):
    carpet = DATA / "gismo" / "ev_valence5_carpet.obj"
    table = run("analyze", carpet, DATA / "gismo" / "bitorus.obj").stdout
    both = json.loads(run("analyze", carpet, DATA / "gismo" / "bitorus.obj", "--json").stdout)
    # Table 2: one row per mesh, its vertex and face counts, then [[n]] per scheme.
    rows = {line.split()[0]: line.split() for line in table.split("Table 2")[1].splitlines()[2:]}
    for path, entry in both.items():
        row = rows[Path(path).stem]
        assert [int(row[1]), int(row[2])] == [entry["info"]["vertices"], entry["info"]["faces"]]
        assert row[-5:] == [f"{entry['schemes'][s]['normal_jump_l2']:.2e}" for s in ("acc3", "cs-s", "cs-as", "ncs-s", "ncs-as")]
    payload = json.loads(run("analyze", carpet, "--strategy", "cs-s", "--limit", "--json").stdout)
    entry = payload[str(carpet)]["schemes"]["cs-s"]
    assert entry["normal_jump_l2"] < 1e-12 and entry["limit"]["projection_failures"] == 0
    plot = tmp_path / "rates.png"
    out = run("convergence", carpet, "--levels", "1", "--schemes", "acc3,cs-s", "--plot", plot).stdout
    assert out.splitlines()[-1] == f"wrote {plot}"  # values: test_cli_flags.test_convergence_json_and_plot_are_the_study


def test_console_script_is_installed():
    script = Path(sys.executable).parent / "g1cc"
    assert script.exists()
    assert subprocess.run([script, "--help"], capture_output=True, timeout=60).returncode == 0


def test_build_writes_tessellations(tmp_path):
    ply, obj = tmp_path / "spot.ply", tmp_path / "spot.obj"
    result = run("build", g1cc.default_mesh_path(), "--scheme", "acc3", "-o", ply, "-o", obj, "--samples", "3", "--json")
    summary = json.loads(result.stdout)
    assert summary["patches"] == 732 and summary["preparation_steps"] == 1
    assert g1cc.read_mesh(ply).face_count == 732 * 8
    failed = run("build", g1cc.default_mesh_path(), "-o", tmp_path / "x.xyz", check=False)
    assert failed.returncode == 1 and "unknown output format" in failed.stderr


def test_masks_command_prints_example_1():
    result = run("masks", "--valence", "6", "--json")
    payload = json.loads(result.stdout)
    b10 = [w * 660 for w in payload["masks"]["b10"][:13]]
    assert [round(w, 9) for w in b10] == [360, 76, 58, 22, 4, 22, 58, 19, 10, 1, 1, 10, 19]
    assert payload["labels"][0] == "v" and len(payload["labels"]) == 20
    text = run("masks", "--valence", "5", "--strategy", "acc3").stdout
    assert "b33" in text and "b44" not in text
    bad = run("masks", "--valence", "5", "--theta", "-1", check=False)
    assert bad.returncode == 1 and "no solution" in bad.stderr


def test_build_g1_from_the_command_line(tmp_path):
    out = tmp_path / "g1.ply"
    result = run("build", DATA / "gismo" / "ev_valence5_carpet.obj", "--scheme", "g1", "--strategy", "ncs-s",
                 "-o", out, "--json")
    summary = json.loads(result.stdout)
    assert summary["scheme"] == "g1" and summary["strategy"] == "ncs-s" and summary["patches"] == 20


def test_ignored_tags_are_one_warning_line_on_stderr(tmp_path):
    cube = (DATA / "opensubdiv" / "catmark_cube_creases1.obj").read_text()
    tagged = tmp_path / "cube.obj"
    tagged.write_text(cube + "t vertexedit 1/0/0 3\n")
    result = run("build", tagged, "-o", tmp_path / "cube.step")
    warnings = [line for line in result.stderr.splitlines() if line.startswith("g1cc: warning: ")]
    # The creases are applied (sharpness 5: made infinitely sharp after 3 steps, said so).
    assert len(warnings) == 2 and result.stderr.count("\n") == 2
    assert "not applied (vertexedit ×1)" in warnings[0]
    assert "semi-sharp crease edges still sharp after 3 steps were made infinitely sharp" in warnings[1]


def test_ignore_creases_builds_the_smooth_surface_on_purpose(tmp_path):
    result = run("build", DATA / "opensubdiv" / "catmark_cube_creases2.obj", "--ignore-creases", "-o",
                 tmp_path / "cube.obj", "--json")
    assert result.stderr == ""
    creased = run("build", DATA / "opensubdiv" / "catmark_cube_creases2.obj", "-o", tmp_path / "sharp.obj", "--json")
    smooth, sharp = (g1cc.read_mesh(tmp_path / name).vertices for name in ("cube.obj", "sharp.obj"))
    cage = np.abs(g1cc.read_mesh(DATA / "opensubdiv" / "catmark_cube_creases2.obj").vertices).max()
    # The creased cube reaches out to its cage's corners (interpolated); the smooth one shrinks.
    assert np.abs(sharp).max() == pytest.approx(cage, abs=1e-12) and np.abs(smooth).max() < 0.9 * cage


def test_version_is_the_installed_distributions():
    from importlib.metadata import version

    result = run("--version")
    assert result.stdout.strip() == f"g1cc {version('g1cc')}" == f"g1cc {g1cc.__version__}"


def test_a_missing_optional_package_names_the_extra_that_installs_it(tmp_path):
    # pyvista made unimportable in a child process: the render command says how to get it.
    blocker = tmp_path / "pyvista.py"
    blocker.write_text("raise ImportError('blocked for the test')\n")
    import os

    result = subprocess.run([*G1CC, "render", str(DATA / "gismo" / "ev_valence5_carpet.obj"), "-o", str(tmp_path / "x.png")],
                            capture_output=True, text=True, timeout=120,
                            env={**os.environ, "PYTHONPATH": str(tmp_path)})
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert result.stderr.strip() == ("g1cc: error: rendering needs the pyvista package: pip install 'g1cc[render]' "
                                     "(or pip install pyvista)")


def test_demo_without_pyvista_writes_everything_and_the_report_shows_the_viewer(tmp_path):
    import os

    blocker = tmp_path / "blocked" / "pyvista.py"
    blocker.parent.mkdir()
    blocker.write_text("raise ImportError('blocked for the test')\n")
    out = tmp_path / "demo"
    result = subprocess.run([*G1CC, "demo", "--output-dir", str(out)], capture_output=True, text=True, timeout=300,
                            env={**os.environ, "PYTHONPATH": str(blocker.parent)})
    assert result.returncode == 0, result.stderr
    assert result.stderr.strip() == ("g1cc: warning: the report's renders need the pyvista package: pip install "
                                     "'g1cc[render]' (or pip install pyvista); it shows the interactive viewer instead")
    assert sorted(p.name for p in out.iterdir()) == ["spot_g1.glb", "spot_g1.step", "spot_report.html"]
    report = (out / "spot_report.html").read_text()
    assert report.count("<iframe srcdoc=") == 1 and "G1CC_DATA" in report and "data:image/png" in report  # the plot
    assert "Isophotes, whole object" not in report


def test_pinch_vertices_are_split_and_reported_or_with_keep_pinches_refused(tmp_path):
    # Two quads meeting only at vertex 0 (a bowtie): two fans, so two vertices after the split.
    path = tmp_path / "bowtie.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0 0\nv -1 -1 0\nv 0 -1 0\nf 1 2 3 4\nf 1 5 6 7\n")
    info = json.loads(run("info", path, "--json").stdout)
    assert (info["pinch_vertices_split"], info["pinch_copies"], info["vertices"], info["components"]) == (1, 1, 8, 2)
    assert "pinches       1 vertices where fans of faces meet, split into 2 (one per fan)" in run("info", path).stdout
    refused = run("info", path, "--keep-pinches", check=False)
    assert refused.returncode == 1
    assert refused.stderr.strip().splitlines() == [f"g1cc: error: {path}:1: non-manifold vertex 0: two or more separate fans "
                                                   "of faces meet there"]
