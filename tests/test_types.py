"""mypy passes on the package (the configuration is pyproject's [tool.mypy]; the cache lives in build/), and
every public function of the physics and the command line has type hints (mypy alone passes unhinted code)."""
import ast
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
UNHINTED_YET = {"plots.py"}  # the shared figures (issue 23's file this round)


def test_mypy_passes_on_the_package():
    mypy = shutil.which("mypy", path=str(Path(sys.executable).parent)) or shutil.which("mypy")
    assert mypy, "mypy is a test dependency (pip install -e '.[test]')"
    run = subprocess.run([mypy], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-2000:]


def _public_functions(path):
    """Return [(qualified name, ast node)] of a module's public functions and its public classes' methods."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = []
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and not node.name.startswith("_"):
            found.append((node.name, node))
        elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            found += [(f"{node.name}.{f.name}", f) for f in node.body
                      if isinstance(f, ast.FunctionDef) and not f.name.startswith("_")]
    return found


def _unhinted(node):
    """Return the names of a function's parameters without a hint, and "return" if it has no return hint."""
    args = node.args
    params = [a for a in args.posonlyargs + args.args + args.kwonlyargs if a.arg not in ("self", "cls")]
    params += [a for a in (args.vararg, args.kwarg) if a is not None]
    missing = [a.arg for a in params if a.annotation is None]
    return missing + ([] if node.returns is not None else ["return"])


def test_every_public_function_of_the_physics_has_type_hints():
    # The physics and the command line; teach/ and course/ (the extras) and UNHINTED_YET are not yet hinted.
    package = ROOT / "maneuverlib"
    files = [p for p in sorted(package.glob("*.py")) + sorted((package / "records").glob("*.py"))
             if p.name not in UNHINTED_YET]
    missing = {f"{p.relative_to(ROOT)}::{name}": gaps for p in files
               for name, node in _public_functions(p) if (gaps := _unhinted(node))}
    assert missing == {}


def test_the_hint_check_finds_a_missing_hint(tmp_path):
    module = tmp_path / "m.py"
    module.write_text("def f(a: int, b) -> int:\n    return a\n\n\ndef g(a: int):\n    return a\n\n\n"
                      "def _private(a):\n    return a\n\n\n"
                      "class C:\n    def m(self, x: int) -> int:\n        return x\n")
    assert {name: _unhinted(node) for name, node in _public_functions(module)} == {
        "f": ["b"], "g": ["return"], "C.m": []}
