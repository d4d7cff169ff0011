"""Files written whole or not at all, with bytes that depend on their contents only: JSON and ``.npz``.

``save_*`` write a path directly (a member of a set of :func:`biped.io.outputs.write_set`); ``write_*`` write
one file atomically (:func:`biped.io.outputs.write_file`: staged, then moved into place).
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np

from .outputs import write_file


def write_atomically(path: Path, write) -> None:
    """Call ``write(staged_path)``, then move the file into place: no partial file is ever seen.

    The one-file case of :func:`biped.io.outputs.write_set` (the path is checked first; an existing
    folder, fifo or device is never replaced).
    """
    write_file(path, write)


def save_json(path: Path, data) -> None:
    """Write ``data`` as indented JSON to ``path`` directly (inside a set: :func:`biped.io.outputs.write_set`)."""
    Path(path).write_text(json.dumps(data, indent=2) + "\n")


def save_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """An uncompressed .npz (``numpy.load`` reads it) whose bytes depend on the arrays only.

    ``numpy.savez`` stamps each member with the time of writing; here every member is dated 1980-01-01.
    Written to ``path`` directly (inside a set: :func:`biped.io.outputs.write_set`).
    """
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_STORED) as archive:
        for key, value in arrays.items():
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.external_attr = 0o644 << 16
            with archive.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.asanyarray(value), allow_pickle=False)


def write_json(path: Path, data) -> None:
    """:func:`save_json`, whole or not at all."""
    write_file(path, lambda p: save_json(p, data))


def write_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """:func:`save_npz`, whole or not at all."""
    write_file(path, lambda p: save_npz(p, arrays))
