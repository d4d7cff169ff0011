"""The package's source files: which ``biped`` modules a module imports, and digests of sources.

Read from the source text (``ast``), nothing imported: :mod:`biped.jit` names Numba's cache by
:func:`compiled_digest` before Numba loads, :mod:`biped.io.cache` keys stored results by the modules that
computed them, ``tools/notebook_deps.py`` makes the report build's dependencies, and the sweep compares
:func:`source_digest` across a cluster's workers.
"""

from __future__ import annotations

import ast
import hashlib
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def module_file(name: str) -> Path | None:
    """``biped.x.y`` -> its source file (None for a module outside the package)."""
    if name != "biped" and not name.startswith("biped."):
        return None
    base = ROOT.joinpath(*name.split("."))
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.exists():
            return candidate
    return None


def imported(tree: ast.AST, package: str) -> set[str]:
    """Absolute names of the modules a parsed source imports (``package``: the source's own package)."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(parts + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)  # `from . import x` imports x
    return names


def module_files(names) -> set[Path]:
    """Source files of the ``biped`` modules ``names`` and of every ``biped`` module they import,
    transitively (read from the source: ``import`` and ``from ... import``, relative ones resolved)."""
    files, todo = set(), list(names)
    while todo:
        path = module_file(todo.pop())
        if path is None or path in files:
            continue
        files.add(path)
        module = module_name(path)
        package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
        todo.extend(imported(ast.parse(path.read_text()), package))
        parts = package.split(".")
        todo.extend(".".join(parts[:k]) for k in range(1, len(parts) + 1))  # packages run their __init__
    return files


def module_name(path: Path) -> str:
    """A source file of the repository -> its module's name (``biped/x/__init__.py`` -> ``biped.x``)."""
    return ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")


def files_digest(files) -> str:
    """SHA-256 (hex) of source files, each by its path in the repository and its bytes."""
    digest = hashlib.sha256()
    for path in sorted(files):
        digest.update(path.relative_to(ROOT).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def source_digest() -> str:
    """Digest of every source file of the ``biped`` package: equal for two checkouts only if their code is
    the same (what :func:`biped.analysis.sweep.check_workers` compares across a cluster's workers)."""
    return files_digest((ROOT / "biped").rglob("*.py"))


#: A module with code Numba compiles: a ``@jit`` or ``jit(...)`` of biped.jit, or a ``register_jitable``.
COMPILED = re.compile(r"^\s*@(jit|register_jitable|numba\.njit)\b|^\w+ = jit\(", re.M)


def compiled_modules() -> list[str]:
    """The ``biped`` modules with code Numba compiles (:data:`COMPILED`), by name."""
    names = []
    for path in sorted((ROOT / "biped").rglob("*.py")):
        if COMPILED.search(path.read_text()):
            names.append(module_name(path))
    return names


def compiled_digest() -> str:
    """Digest of the modules Numba compiles and of every ``biped`` module they import: compiled code can
    only call what its module imports, so an edit elsewhere (figures, notebooks' helpers) leaves it."""
    return files_digest(module_files(compiled_modules()))
