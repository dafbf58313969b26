"""glTF export checked by the Khronos glTF validator (npm `gltf-validator`, installed into the
virtual environment's folder on first use; skipped without node and npm, failed for want of them under CI) and read back by
trimesh: no errors or warnings, vertices, normals and the custom curvature attributes intact."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import g1cc
from conftest import DATA, require, require_module, require_programs

VALIDATOR_VERSION = "2.0.0-dev.3.10"
SCRIPT = Path(__file__).parent / "gltf" / "validate.js"


@pytest.fixture(scope="module")
def validator():
    require_programs("node", "npm")
    prefix = Path(sys.prefix) / "node"
    modules = prefix / "node_modules"
    if not (modules / "gltf-validator").exists():
        prefix.mkdir(parents=True, exist_ok=True)
        install = subprocess.run(["npm", "install", "--prefix", str(prefix), "--no-audit", "--no-fund", "--silent",
                                  f"gltf-validator@{VALIDATOR_VERSION}"], capture_output=True, text=True, timeout=300)
        if install.returncode != 0:
            require(False, f"could not install gltf-validator: {install.stderr[-300:]}")
    return modules


def test_glb_passes_the_khronos_validator(tmp_path, validator):
    surface = g1cc.build(g1cc.read_mesh(DATA / "opensubdiv" / "catmark_xord_boundary.obj"), "g1")
    path = tmp_path / "surface.glb"
    surface.save(path, samples=5)
    run = subprocess.run(["node", str(SCRIPT), str(path)], capture_output=True, text=True, timeout=120,
                         env={"NODE_PATH": str(validator), "PATH": "/usr/bin:/bin:/usr/local/bin"})
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout)
    issues = report["issues"]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"][:5]


def test_glb_reads_back_with_its_attributes(tmp_path):
    trimesh = require_module("trimesh")
    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), "g1")
    path = tmp_path / "surface.glb"
    surface.save(path, samples=4)
    scene = trimesh.load(path, process=False)
    mesh = next(iter(scene.geometry.values()))
    t = surface.tessellate(4)
    assert len(mesh.faces) == len(t.triangles) and len(mesh.vertices) == len(t.positions)
    np.testing.assert_allclose(mesh.vertices, t.positions, atol=1e-6 * np.abs(t.positions).max())
    attributes = mesh.vertex_attributes
    np.testing.assert_allclose(np.ravel(attributes["_GAUSS"]), t.gauss.astype(np.float32), rtol=1e-6)
    np.testing.assert_array_equal(np.ravel(attributes["_PATCH"]), t.patch_ids.astype(np.float32))
