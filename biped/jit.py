"""The compiler of the engine: Numba's ``njit`` with its on-disk cache.

``jit(f)`` compiles ``f`` to machine code on its first call (per argument types) and stores the result
on disk, so a later process loads it instead of compiling again (README, "Speed", says how long each
takes). Functions written for plain floats (``math``) run the same under it and without it; the formulas
live in the modules named for them (``profiles``, ``gap``, ``phases``, ``linear_systems``,
``generated``) and :mod:`biped.kernel` compiles them.

Numba's cache notices a change of a function's own file but not of the functions it calls from other
files, so the cache directory is named by a hash of every source file of the package: editing any of
them starts a fresh cache (``$BIPED_NUMBA_CACHE``, default ``~/.cache/biped-numba``, holds one directory
per version).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def source_digest() -> str:
    """SHA-256 (hex) of every source file of the ``biped`` package, each by its path in the package and its
    bytes: equal for two checkouts only if their code is the same. It names the cache directory here and
    is what :func:`biped.sweep.check_workers` compares across a cluster's workers."""
    digest = hashlib.sha256()
    for path in sorted(_PACKAGE.rglob("*.py")):
        digest.update(path.relative_to(_PACKAGE).as_posix().encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def _cache_dir() -> str:
    root = Path(os.environ.get("BIPED_NUMBA_CACHE", Path.home() / ".cache" / "biped-numba"))
    return str(root / source_digest()[:16])


os.environ.setdefault("NUMBA_CACHE_DIR", _cache_dir())

import numba  # noqa: E402  (after NUMBA_CACHE_DIR: numba reads it when imported)

numba.config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]  # in case numba was imported before

#: ``error_model="numpy"``: a division by zero gives inf/nan as in NumPy (the kernel checks for them)
#: instead of raising, and lets LLVM vectorise; ``nogil``: Dask worker threads can run kernels side by side.
jit = numba.njit(cache=True, nogil=True, error_model="numpy")
