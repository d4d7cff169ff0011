"""Results of long computations kept on disk, keyed by their inputs and by the source code that computes
them, so that rerunning a notebook for a figure's sake does not compute them again.

``cached(folder, name, key, compute, modules)`` returns ``compute()``'s JSON value, stored as
``folder/<name>.json`` beside the SHA-256 of ``key`` (the inputs, JSON) and of the source of ``modules``
and every ``biped`` module they import (:func:`biped.sources.module_files`); a stored value whose hash differs is
computed again. So editing a figure's style in ``biped/reports/figures.py`` (imported by no computing module)
keeps notebook 6's obstacle searches, while editing ``biped/analysis/inverse_problem.py`` or anything it imports
redoes them. ``folder`` empty: no cache, ``compute()`` each time.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from ..sources import files_digest, module_files
from .files import write_json


def fingerprint(key, modules) -> str:
    """SHA-256 of the inputs ``key`` (JSON) and of the source of ``modules`` with what they import."""
    return hashlib.sha256((json.dumps(key, sort_keys=True) + files_digest(module_files(modules))).encode()).hexdigest()


def cached(folder, name: str, key, compute, modules):
    """``compute()`` (a JSON value), or the one stored under ``folder/name.json`` for the same
    :func:`fingerprint`; see the module docstring."""
    if not folder:
        return compute()
    path = Path(folder) / f"{name}.json"
    stamp = fingerprint(key, modules)
    if path.is_file():
        try:
            stored = json.loads(path.read_text())
            if stored.get("fingerprint") == stamp:
                return stored["value"]
        except (ValueError, KeyError, AttributeError):
            pass  # unreadable: compute again
    value = compute()
    write_json(path, {"fingerprint": stamp, "key": key, "value": value})
    return value
