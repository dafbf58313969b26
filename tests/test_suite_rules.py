"""The suite's own rules: under CI a test whose tool is missing fails (it skips elsewhere, and
the skip is listed), so that a green CI run has checked everything it claims to."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

PROBE = '''
from conftest import require, require_module, require_programs

def test_needs_a_missing_program():
    require_programs("g1cc-no-such-program")

def test_needs_a_missing_module():
    require_module("g1cc_no_such_module")

def test_needs_nothing():
    require(True, "never shown")
'''


@pytest.mark.parametrize("ci, outcome", [("", "2 skipped"), ("true", "2 failed"), ("0", "2 skipped")])
def test_a_missing_tool_fails_under_ci_and_skips_elsewhere(tmp_path, ci, outcome):
    probe = tmp_path / "test_probe.py"
    probe.write_text(PROBE)
    (tmp_path / "conftest.py").write_text((Path(__file__).parent / "conftest.py").read_text())
    environment = {key: value for key, value in os.environ.items() if key != "CI"}
    environment["CI"] = ci
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider", str(probe)],
                         capture_output=True, text=True, cwd=tmp_path, env=environment, timeout=120)
    assert outcome in run.stdout and "1 passed" in run.stdout, run.stdout[-2000:]
    if outcome.endswith("skipped"):  # listed, with what is missing
        assert "g1cc-no-such-program not installed" in run.stdout and "g1cc_no_such_module is not installed" in run.stdout
    else:
        assert "CI is set and" in run.stdout


def test_ci_entry_point_sets_ci_and_the_install_script_fails_under_it(tmp_path):
    root = Path(__file__).resolve().parents[1]
    assert 'export CI="${CI:-true}"' in (root / ".ci" / "run").read_text()
    # The install script as a user who cannot install (stand-ins for `id` and `dpkg-query`
    # first on PATH: not root, nothing installed): exit 1 under CI, a warning and 0 elsewhere.
    bin_folder = tmp_path / "bin"
    bin_folder.mkdir()
    for name, body in (("id", "echo 1000"), ("dpkg-query", "exit 1")):
        (bin_folder / name).write_text(f"#!/bin/sh\n{body}\n")
        (bin_folder / name).chmod(0o755)
    script = root / "scripts" / "install-system-packages.sh"
    environment = {"PATH": f"{bin_folder}:/usr/bin:/bin", "HOME": str(tmp_path)}
    under_ci = subprocess.run(["bash", str(script)], env={**environment, "CI": "true"}, capture_output=True, text=True,
                              timeout=60)
    elsewhere = subprocess.run(["bash", str(script)], env=environment, capture_output=True, text=True, timeout=60)
    assert under_ci.returncode == 1 and "error: could not install libosd-dev" in under_ci.stderr, under_ci.stderr
    assert elsewhere.returncode == 0 and "will be skipped" in elsewhere.stderr, elsewhere.stderr
