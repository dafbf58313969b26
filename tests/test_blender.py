"""The Blender add-on (integrations/blender/g1cc_blender), headless: Debian's Blender in
background mode exports a generated scene (a cube with four creased edges, and Suzanne, in
millimetres) to STEP and glTF and previews the cube (tests/blender/export_scene.py).
OpenCascade reads the STEP file as the export tests do; the cage the add-on handed over has
the scene's creases, transforms and units; the files equal what g1cc writes for that cage."""

import json
import os
import subprocess
import sysconfig
import warnings
from pathlib import Path

import numpy as np
import pytest

import g1cc
from conftest import require_module, require_programs

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    require_programs("blender")
    out = tmp_path_factory.mktemp("blender")
    paths = os.pathsep.join([str(ROOT / "integrations" / "blender"), sysconfig.get_paths()["purelib"],
                             sysconfig.get_paths()["platlib"], str(Path(g1cc.__file__).parents[1])])
    run = subprocess.run(["blender", "--background", "--factory-startup", "--python", str(ROOT / "tests" / "blender" / "export_scene.py")],
                         capture_output=True, text=True, timeout=300, env={**os.environ, "G1CC_PATHS": paths, "G1CC_OUT": str(out)})
    line = next((l for l in run.stdout.splitlines() if l.startswith("G1CC-SUMMARY ")), None)
    assert run.returncode == 0 and line, run.stdout[-3000:] + run.stderr[-3000:]
    data = np.load(out / "cage.npz")
    offsets, indices = data["offsets"], data["indices"]
    faces = [indices[offsets[k]:offsets[k + 1]].tolist() for k in range(len(offsets) - 1)]
    creases = {tuple(map(int, pair)): float(s) for pair, s in zip(data["creases"], data["sharpness"])}
    cage = g1cc.Mesh(data["vertices"], faces, creases=creases)
    return out, json.loads(line[len("G1CC-SUMMARY "):]), cage


def test_the_cage_has_the_scenes_creases_transforms_and_units(exported):
    _, summary, cage = exported
    assert summary["results"] == [["FINISHED"], ["FINISHED"]] and summary["unit"] == "mm"
    pairs, sharpness = cage.creases
    # The cube's four top edges, crease 1 → sharpness 1² × 10 (infinitely sharp), in mm.
    assert len(pairs) == summary["top_edges"] == 4 and np.all(sharpness == 10.0)
    assert np.allclose(cage.vertices[pairs.ravel(), 2], 10.0)
    assert np.allclose(np.abs(cage.vertices[:summary["cube_vertices"]]), 10.0)
    # Suzanne after its rotation and translation (world coordinates from Blender itself).
    np.testing.assert_allclose(cage.vertices[summary["cube_vertices"]:][:3], summary["suzanne_world"], atol=1e-5)


def test_the_step_file_is_the_valid_shell_g1cc_writes_for_that_cage(exported, tmp_path):
    require_module("OCP")
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.TopAbs import TopAbs_FACE

    from test_export_cad import read_step, shapes

    out, _, cage = exported
    shape = read_step(out / "scene.step")
    assert BRepCheck_Analyzer(shape).IsValid()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", g1cc.FeatureApproximationWarning)
        surface = g1cc.build(cage, "g1", "cs-s")
    assert len(shapes(shape, TopAbs_FACE)) == surface.patch_count
    assert surface.preparation["features"]["cut_edges"] > 0  # the crease cut the cube's patches
    surface.save(tmp_path / "scene.step", unit="mm")  # the product is named after the file
    strip = lambda text: [l for l in text.splitlines() if not l.startswith(("FILE_NAME", "FILE_DESCRIPTION"))]  # noqa: E731
    assert strip((out / "scene.step").read_text()) == strip((tmp_path / "scene.step").read_text())


def test_gltf_export_and_the_viewport_preview(exported):
    out, summary, _ = exported
    assert (out / "cube.glb").stat().st_size > 0
    assert summary["shown"]["name"] == "cube (G1 preview)" and summary["shown"]["cube_hidden"] is True
    # A 4×4 grid of samples on each patch of the prepared cube (the crease made it 6 × 4 faces after a step or more).
    assert summary["shown"]["vertices"] > 0 and summary["shown"]["vertices"] % 16 == 0
    assert summary["restored"] == {"objects": ["cube", "suzanne"], "cube_hidden": False}
