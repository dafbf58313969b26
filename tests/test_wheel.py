"""The wheel as a user installs it: `maturin build` (what `make wheel` runs) makes an abi3 wheel
holding the package, its data and its type information; installed into a clean virtual
environment with no extras, the command line works, and the commands that need an extra say
which in one line."""

import os
import subprocess
import sys
import venv
import zipfile
from pathlib import Path

import pytest

from conftest import DATA, require_programs

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    require_programs("cargo")
    folder = tmp_path_factory.mktemp("wheel")
    maturin = Path(sys.executable).parent / "maturin"
    build = subprocess.run([str(maturin), "build", "--release", "--quiet", "--out", str(folder)], cwd=ROOT,
                           capture_output=True, text=True, timeout=1200)
    assert build.returncode == 0, build.stderr[-3000:]
    wheel = next(folder.glob("g1cc-*.whl"))
    environment = folder / "venv"
    venv.create(environment, with_pip=True)
    python = environment / "bin" / "python"
    install = subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", str(wheel)],
                             capture_output=True, text=True, timeout=900)
    assert install.returncode == 0, install.stderr[-3000:]
    return wheel, environment


def run(environment, *args, cwd=None):
    env = {key: value for key, value in os.environ.items() if key not in ("PYTHONPATH", "VIRTUAL_ENV")}
    return subprocess.run([str(environment / "bin" / "g1cc"), *map(str, args)], capture_output=True, text=True,
                          timeout=300, cwd=cwd, env=env)


def test_the_wheel_is_abi3_and_carries_data_and_types(installed):
    wheel, _ = installed
    assert "-cp311-abi3-" in wheel.name
    names = set(zipfile.ZipFile(wheel).namelist())
    for expected in ("g1cc/py.typed", "g1cc/_core.pyi", "g1cc/viewer_assets/three.module.min.js",
                     "g1cc/viewer_assets/viewer.js", "g1cc/data/spot_control_mesh.obj", "g1cc/iga.py", "g1cc/batch.py"):
        assert expected in names, expected
    assert any(n.startswith("g1cc/_core.") and n.endswith(".so") for n in names)


def test_the_installed_cli_works_without_extras(installed, tmp_path):
    _, environment = installed
    assert run(environment, "--version").stdout.startswith("g1cc ")
    info = run(environment, "info", DATA / "gismo" / "ev_valence5_carpet.obj", "--json")
    assert info.returncode == 0 and '"interior_evs": 1' in info.stdout
    build = run(environment, "build", DATA / "gismo" / "ev_valence5_carpet.obj", "--scheme", "g1",
                "-o", tmp_path / "carpet.step", "-o", tmp_path / "carpet.glb")
    assert build.returncode == 0, build.stderr
    assert (tmp_path / "carpet.step").stat().st_size > 0 and (tmp_path / "carpet.glb").stat().st_size > 0
    demo = run(environment, "demo", "--output-dir", tmp_path / "demo")
    assert demo.returncode == 0, demo.stderr
    assert sorted(p.name for p in (tmp_path / "demo").iterdir()) == ["spot_g1.glb", "spot_g1.step", "spot_report.html"]
    for args, extra in ((("render", DATA / "gismo" / "ev_valence5_carpet.obj", "-o", tmp_path / "x.png"), "render"),
                        (("batch", DATA / "gismo" / "ev_valence5_carpet.obj", "-o", tmp_path / "batch"), "batch"),
                        (("build", DATA / "gismo" / "ev_valence5_carpet.obj", "-o", tmp_path / "x.3dm"), "rhino")):
        result = run(environment, *args)
        assert result.returncode == 1 and f"pip install 'g1cc[{extra}]'" in result.stderr, result.stderr
        assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr
