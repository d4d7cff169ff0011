"""The compiler of the engine: Numba's ``njit`` with its on-disk cache.

``jit(f)`` compiles ``f`` to machine code on its first call (per argument types) and stores the result
on disk, so a later process loads it instead of compiling again (docs/speed.md says how long each
takes). Functions written for plain floats (``math``) run the same under it and without it; the formulas
live in the modules named for them (``profiles``, ``gap``, ``phases``, ``linear_systems``,
``generated``) and :mod:`biped.engine.kernel` compiles them.

Numba's cache notices a change of a function's own file but not of the functions it calls from other
files, so the cache directory is named by a hash of the modules with compiled code and of every module
they import (:func:`biped.sources.compiled_digest`): editing one of them starts a fresh cache, editing
a module outside them (figures, landing, notebooks' helpers) keeps it (``$BIPED_NUMBA_CACHE``, default
``~/.cache/biped-numba``, holds one directory per version).
"""

from __future__ import annotations

import os
from pathlib import Path

from .sources import compiled_digest


def _cache_dir() -> str:
    root = Path(os.environ.get("BIPED_NUMBA_CACHE", Path.home() / ".cache" / "biped-numba"))
    return str(root / compiled_digest()[:16])


os.environ.setdefault("NUMBA_CACHE_DIR", _cache_dir())

import numba  # noqa: E402  (after NUMBA_CACHE_DIR: numba reads it when imported)

numba.config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]  # in case numba was imported before

#: ``error_model="numpy"``: a division by zero gives inf/nan as in NumPy (the kernel checks for them)
#: instead of raising, and lets LLVM vectorise; ``nogil``: Dask worker threads can run kernels side by side.
jit = numba.njit(cache=True, nogil=True, error_model="numpy")
