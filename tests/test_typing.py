"""Type information (py.typed, the stub of g1cc._core): the stub declares exactly the compiled
module's names, and mypy sees the public API's types, in user code that uses it well and in
code that does not."""

import ast
import subprocess
import sys
from pathlib import Path

import g1cc
from g1cc import _core
from conftest import DATA, require_module

PACKAGE = Path(g1cc.__file__).parent


def stub_names():
    """Top-level names of _core.pyi, and the members of each class in it."""
    tree = ast.parse((PACKAGE / "_core.pyi").read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and not node.target.id.startswith("_"):
            top.add(node.target.id)
        if isinstance(node, ast.ClassDef):
            members[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
    return top, members


def test_the_stub_declares_exactly_the_compiled_modules_names():
    assert (PACKAGE / "py.typed").exists()
    top, members = stub_names()
    runtime = {name for name in dir(_core) if not name.startswith("__")}
    assert top == runtime, f"in the module only: {sorted(runtime - top)}; in the stub only: {sorted(top - runtime)}"
    for cls in ("Mesh", "Surface"):
        declared = members[cls] - {"__init__"}
        actual = {name for name in dir(getattr(_core, cls)) if not name.startswith("__")}
        assert declared == actual, f"{cls}: in the module only {sorted(actual - declared)}, in the stub only {sorted(declared - actual)}"


def test_mypy_sees_the_public_api(tmp_path):
    require_module("mypy")
    good = tmp_path / "good.py"
    good.write_text(f"""
import numpy as np
import g1cc
from g1cc import iga

mesh: g1cc.Mesh = g1cc.read_mesh({str(DATA / "gismo" / "ev_valence5_carpet.obj")!r})
surface: g1cc.Surface = g1cc.build(mesh, "g1", strategy="cs-s")
count: int = surface.patch_count
values: dict = surface.evaluate(np.zeros(3, dtype=np.int64), np.full(3, 0.5), np.full(3, 0.5), derivatives=1)
forms: dict = iga.matrices(surface)
""")
    bad = tmp_path / "bad.py"
    bad.write_text("""
import g1cc

surface = g1cc.build(g1cc.read_mesh("cage.obj"), "g1")
surface.patch_count.upper()
g1cc.read_mesh(3.5, reorient="yes")
""")
    command = [sys.executable, "-m", "mypy", "--follow-imports=silent", "--no-error-summary", "--cache-dir", str(tmp_path / "cache")]
    run = subprocess.run([*command, str(good)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    run = subprocess.run([*command, str(bad)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 1
    assert '"int" has no attribute "upper"' in run.stdout
    assert 'Argument 1 to "read_mesh" has incompatible type "float"' in run.stdout
    assert 'Argument "reorient" to "read_mesh" has incompatible type "str"' in run.stdout
