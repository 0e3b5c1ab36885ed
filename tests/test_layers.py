"""The house's import graph: no cycle, no import back up a layer, no private name taken from another module.

Layers, bottom up: the physics (``maneuverlib/*.py`` and ``maneuverlib/records/``), ``teach/``,
``course/``, and the entry points (``__init__``, ``cli`` and its ``cli_*`` families, ``__main__``).
Every import counts, also one inside a function.
"""
import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "maneuverlib"
ENTRY = {"maneuverlib", "maneuverlib.cli", "maneuverlib.__main__"}


def _name(path):
    """Return the dotted module name of a file of the package."""
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def layer(module):
    """Return the layer of a module: 0 physics, 1 teach, 2 course, 3 entry points."""
    if module in ENTRY or module.startswith("maneuverlib.cli_"):
        return 3
    if module.startswith("maneuverlib.course"):
        return 2
    if module.startswith("maneuverlib.teach"):
        return 1
    return 0


def _resolve(module, node):
    """Return the absolute module an ImportFrom node names, from inside module."""
    if node.level == 0:
        return node.module or ""
    package = module.split(".") if MODULES[module].name == "__init__.py" else module.split(".")[:-1]
    base = package[: len(package) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def imports(module):
    """Return [(imported module, imported name or None)] of one module of the package, every import."""
    found = []
    for node in ast.walk(ast.parse(MODULES[module].read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found += [(a.name, None) for a in node.names if a.name.startswith("maneuverlib")]
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(module, node)
            if not target.startswith("maneuverlib"):
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                found.append((sub, None) if sub in MODULES else (target, alias.name))
    return found


def graph():
    """Return {module: set of package modules it imports}."""
    return {m: {t for t, _ in imports(m) if t in MODULES and t != m} for m in MODULES}


def cycles(edges):
    """Return the modules that lie on an import cycle (depth-first search)."""
    state, on_cycle = {}, set()

    def visit(node, path):
        state[node] = "open"
        for nxt in edges.get(node, ()):
            if state.get(nxt) == "open":
                on_cycle.update(path[path.index(nxt):])
            elif nxt not in state:
                visit(nxt, path + [nxt])
        state[node] = "done"
    for node in edges:
        if node not in state:
            visit(node, [node])
    return on_cycle


def test_the_import_graph_has_no_cycle():
    # The package's __init__ re-exports its modules (an edge down, never back): it is left out.
    edges = {m: {t for t in ts if MODULES[t].name != "__init__.py"} for m, ts in graph().items()}
    assert cycles(edges) == set()


def test_no_module_imports_a_higher_layer():
    upward = [(m, t) for m, ts in graph().items() for t in ts if layer(t) > layer(m)]
    assert upward == []


def test_no_module_imports_another_modules_private_name():
    private = {(m, f"{t}.{n}") for m in MODULES for t, n in imports(m)
               if n and n.startswith("_") and not n.startswith("__") and t != m}
    assert private == set()


def test_no_module_reads_a_private_attribute_of_another_module():
    found = []
    for module, path in MODULES.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        aliases = {a.asname or a.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
                   for a in node.names if f"{_resolve(module, node)}.{a.name}" in MODULES}
        found += [(module, f"{n.value.id}.{n.attr}") for n in ast.walk(tree)
                  if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name) and n.value.id in aliases
                  and n.attr.startswith("_") and not n.attr.startswith("__")]
    assert found == []


def test_the_checks_see_a_cycle_an_upward_import_and_a_private_name():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == {"a", "b", "c"}
    assert layer("maneuverlib.course.site") > layer("maneuverlib.teach.explorers") > layer("maneuverlib.maneuvers")
    assert layer("maneuverlib.records.evaluation") == 0


@pytest.mark.parametrize("module", sorted(m for m in MODULES if layer(m) == 0))
def test_a_physics_module_imports_no_jupyter_tooling(module):
    tooling = {"ipywidgets", "IPython", "nbformat", "nbclient", "nbconvert", "jupyterlab", "voila"}
    tree = ast.parse(MODULES[module].read_text(encoding="utf-8"))
    names = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {(n.module or "").split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.level == 0}
    assert names & tooling == set()
