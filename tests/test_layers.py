"""The package's layers: which subpackage of biped/ may import which, and no import cycle (issue 16).

Every import statement of every module is read from the source (``ast``; imports inside functions
included, since a cycle hidden in a function is still a cycle), resolved to the biped modules it names,
and held against :data:`ALLOWED`. docs/layout.md draws the same picture for a reader.
"""

import ast
from pathlib import Path

import pytest

from biped.sources import ROOT, imported, module_file, module_name

PACKAGE = ROOT / "biped"

#: layer -> the layers its modules may import (besides their own). "base" is biped/'s top-level modules
#: (errors, jit, sources), which every layer may use; "entry" is biped/__main__.py.
ALLOWED = {
    "base": set(),
    "io": {"base"},
    "model": {"base"},
    "engine": {"model", "base"},
    "analysis": {"engine", "model", "io", "base"},
    "mujoco": {"analysis", "engine", "model", "base"},
    "reports": {"mujoco", "analysis", "engine", "model", "io", "base"},
    "robots": {"analysis", "model", "base"},
    "cli": {"robots", "reports", "mujoco", "analysis", "engine", "model", "io", "base"},
    "entry": {"cli"},
}

#: At most this many modules at biped/'s top level (the issue's "done when").
MAX_TOP_LEVEL = 8


def layer(name: str) -> str:
    """biped.engine.kernel -> "engine"; biped.errors, biped -> "base"; biped.__main__ -> "entry"."""
    parts = name.split(".")
    if name == "biped.__main__":
        return "entry"
    if len(parts) == 2 and (PACKAGE / f"{parts[1]}.py").exists() or name == "biped":
        return "base"
    return parts[1]


def modules() -> dict[str, Path]:
    return {module_name(path): path for path in sorted(PACKAGE.rglob("*.py"))}


def imports_of(name: str, path: Path) -> set[str]:
    """The biped modules (by name, files that exist) that the module's source imports, anywhere in it."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for target in imported(ast.parse(path.read_text()), package):
        file = module_file(target)
        if file is not None and module_name(file) != name:
            found.add(module_name(file))
    return found


def graph() -> dict[str, set[str]]:
    return {name: imports_of(name, path) for name, path in modules().items()}


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one member (Tarjan), each sorted."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def test_every_module_is_in_a_known_layer():
    unknown = {name for name in modules() if layer(name) not in ALLOWED}
    assert not unknown, f"modules outside the layers of ALLOWED: {sorted(unknown)}"


def test_imports_run_one_way():
    wrong = [f"{name} imports {target} ({layer(name)} -> {layer(target)})"
             for name, targets in graph().items() for target in sorted(targets)
             if layer(target) != layer(name) and layer(target) not in ALLOWED[layer(name)]]
    assert not wrong, "imports against the layers:\n" + "\n".join(wrong)


def test_no_cycle_between_modules():
    assert cycles(graph()) == []


def test_no_cycle_between_layers():
    edges = {}
    for name, targets in graph().items():
        edges.setdefault(layer(name), set()).update(layer(t) for t in targets if layer(t) != layer(name))
    assert cycles(edges) == []
    assert cycles({k: set(v) for k, v in ALLOWED.items()}) == []  # the rule itself is a hierarchy


@pytest.mark.parametrize("edges, expected", [
    ({"a": {"b"}, "b": {"a"}}, [["a", "b"]]),
    ({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}, [["a", "b", "c"]]),
    ({"a": {"b"}, "b": {"c"}, "c": set()}, []),
])
def test_the_cycle_finder_finds_cycles(edges, expected):
    assert cycles(edges) == expected


def test_a_lazy_import_counts(tmp_path):
    """An import inside a function is an edge of the graph like any other."""
    source = "def f():\n    from ..engine import jump\n    return jump\n"
    names = imported(ast.parse(source), "biped.model")
    assert "biped.engine.jump" in names


def test_subpackages_only_document():
    """Each subpackage's __init__.py is a docstring and nothing else: no re-exports, which would widen
    Numba's cache key and every notebook's rebuild set (biped.sources.module_files follows them)."""
    for init in PACKAGE.rglob("__init__.py"):
        tree = ast.parse(init.read_text())
        assert len(tree.body) == 1 and isinstance(tree.body[0], ast.Expr), init
        assert isinstance(tree.body[0].value, ast.Constant) and isinstance(tree.body[0].value.value, str), init


def test_few_modules_at_the_top():
    top = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert len(top) <= MAX_TOP_LEVEL, top


#: At most this many lines in any module of biped/ (generated ones included): a module holds one idea.
MAX_LINES = 500


def test_no_module_is_longer_than_the_limit():
    long = {module_name(path): n for path in PACKAGE.rglob("*.py")
            if (n := len(path.read_text().splitlines())) > MAX_LINES}
    assert not long, f"modules over {MAX_LINES} lines: {long}"
