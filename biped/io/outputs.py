"""Output folders: checked before the work, and files written as one set.

Two things, used by the ``jump`` and ``sweep`` commands and by the report build:

:func:`check_output`
    Before any simulation: can this folder be created and written, are the file names within the
    filesystem's limit, is no existing target something other than a regular file? Raises
    :class:`OutputError` (a ``ValueError``) with a one-line message naming the path and the problem.

:func:`write_set`
    Write several files (a jump's ``.npz``, ``.json`` and ``.rrd``) so that they replace the old
    ones together::

        write_set(folder, {"config1.npz": write_npz_to, "config1.json": write_json_to})

    Each value is called with the path to write (a path inside a hidden staging folder, with the same
    file name as the target). :func:`write_file` is the one-file case; for one output file ``path``
    the check is ``check_output(path.parent, [path.name])``.

:func:`reading`, :func:`recover`
    Read a set under a shared lock, after completing a set a killed writer left half-committed.

How a set is written, and what is guaranteed
--------------------------------------------
1. The writer takes an exclusive ``flock`` on the output folder (concurrent writers to one folder
   take turns; the last one's set is the one left) and rolls forward any set a killed writer left
   half-committed (step 4), and removes staging folders killed writers left.
2. Every file is written into a hidden staging folder ``.biped-staging-XXXXXXXX`` in the output
   folder (same filesystem, so the moves below are renames), then ``fsync``-ed. The staged file has
   the target's own name, so no temporary suffix can push a name over the filesystem's limit.
3. A journal ``.biped-journal`` naming the staging folder and the files is written (to a temporary
   name, fsync, rename: it exists whole or not at all). A set of one file needs none: its one rename
   is atomic.
4. Each staged file is renamed onto its target, the folder is fsync-ed, the journal is removed, then
   the staging folder.

Guarantee. An exception during step 2 (a full disk: ``ENOSPC``, a writer's error), SIGINT, SIGTERM
or SIGHUP during step 2 removes the staging folder and leaves the old set untouched (for SIGTERM and
SIGHUP only where their handler is the default one and the write runs in the main thread; the signal
is then delivered again after the clean-up, so the process still ends as the signal says). SIGINT,
SIGTERM and SIGHUP arriving during steps 3-4 are held until the new set is complete, then delivered;
arriving during the check (its probe file), while the folders are made, the staging folder is created
or step 1's roll-forward runs, they are held until that is done, then act as in step 2
(:class:`biped.io.signals.SignalHold`).

Limits, honestly. POSIX renames are atomic one at a time, not three at a time. A SIGKILL (or a
power cut) during step 4, a window of a few renames, leaves some new and some old files visible
*together with the journal*; the next :func:`write_set`, :func:`recover` or :func:`reading` of that
folder completes the new set (the staged files were complete and on disk before the journal was
written). A reader that wants a consistent set therefore reads under ``with reading(folder):``; a
reader that ignores the journal may, after a SIGKILL in that window only, see a mixed set. After
a SIGKILL in step 2 a hidden staging folder stays until the next write or :func:`recover` removes it;
no visible (non-dot) file is ever partial. A target that another program turns into a folder, fifo
or socket while the set is staged stops the commit (it is checked again before each rename, which
leaves a window of microseconds) with an :class:`OutputError`; the journal completes the set once
the path is fixed. ``flock`` is advisory and may be unavailable on network filesystems (then
writers are not serialised). ``fsync`` makes the set survive a power cut where the filesystem
honours it, at the cost of a flush to the disk per file. Files of one set must share one output folder
(they may lie in its sub-folders, e.g. ``data/x.npz``); two sets should not name the same file from
different folders.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import shutil
import stat
import tempfile
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path

from ..errors import shorten, shorten_path
from .signals import Interrupted, SignalHold  # noqa: F401  (Interrupted: callers import it from here too)

JOURNAL = ".biped-journal"
STAGING_PREFIX = ".biped-staging-"
_PROBE_PREFIX = ".biped-probe-"
_STAGING_NAME_LENGTH = len(STAGING_PREFIX) + 8  # tempfile's random part is 8 characters

_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISLNK, "a symbolic link"), (stat.S_ISFIFO, "a fifo"),
          (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"))


class OutputError(ValueError):
    """An output path that cannot be written; the message is one line naming the path."""

    def __init__(self, path, problem: str):
        self.path = path
        self.problem = problem
        super().__init__(f"{shown_path(path)}: {problem}")


def shown_path(path) -> str:
    """``path`` for a one-line message: cut if long, ``repr`` if it holds a newline or bytes not UTF-8."""
    text = os.fsdecode(path)
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        text = repr(text)
    return shorten_path(text if text.isprintable() else repr(text))


# -- check before work ------------------------------------------------------------------------
def check_output(folder, names: Iterable[str] = ()) -> Path:
    """Check that ``folder`` can hold the files ``names``, before any work; return it absolute.

    Parameters
    ----------
    folder : str or os.PathLike
        The output folder; created later if missing. ``""`` is an error (it is not ``"."``).
    names : iterable of str
        File names inside it; a name may have sub-folders (``"data/run.npz"``), never ``..``.

    Raises
    ------
    OutputError
        If the folder or a folder above it is a file, cannot be created or written (a read-only
        filesystem, ``/proc``, no permission: found by creating and removing a probe), a name is
        empty or longer than the filesystem's ``NAME_MAX`` (bytes; the staging folder's name is
        checked too), a path is longer than ``PATH_MAX``, or an existing target is not a regular file
        (a folder, symbolic link, fifo, socket or device is never replaced).
    """
    if isinstance(folder, str) and folder.strip() == "":
        raise OutputError(repr(folder), "an empty path is not a folder")
    raw = os.fsencode(folder)
    if b"\0" in raw:
        raise OutputError(folder, "contains a NUL byte")
    folder = Path(os.path.abspath(os.fsdecode(raw)))
    base = _existing_base(folder)
    name_max = _pathconf(base, "PC_NAME_MAX", 255)
    path_max = _pathconf(base, "PC_PATH_MAX", 4096)
    missing = folder.relative_to(base).parts
    for part in missing:
        if len(os.fsencode(part)) > name_max:
            raise OutputError(folder, f"folder name {shorten(part)!r} is longer than the filesystem's "
                                      f"{name_max} bytes")
    _probe(folder, base, create_folder=bool(missing))
    for name in names:
        _check_name(folder, name, name_max, path_max)
    return folder


def _existing_base(folder: Path) -> Path:
    """The deepest existing folder at or above ``folder``; raises if a file is in the way."""
    for candidate in (folder, *folder.parents):
        try:
            info = os.stat(candidate)
        except FileNotFoundError:
            continue
        except NotADirectoryError:  # a file further up: found on the way up
            continue
        except OSError as error:
            if error.errno == errno.ENAMETOOLONG:  # reported below, name by name
                continue
            raise OutputError(candidate, _reason(error)) from None
        if not stat.S_ISDIR(info.st_mode):
            if candidate == folder:
                raise OutputError(folder, f"exists and is {_kind(os.lstat(candidate).st_mode, 'a file')}, "
                                          "not a folder")
            raise OutputError(folder, f"is under {candidate}, which is a file, not a folder")
        return candidate
    raise OutputError(folder, "no existing folder above it")  # pragma: no cover (/ always exists)


def _probe(folder: Path, where: Path, create_folder: bool) -> None:
    """Create and remove a file (and a folder, if ``folder`` is to be created) in ``where``; a signal waits
    until they are removed (:class:`biped.io.signals.SignalHold`, where no enclosing hold has the signals)."""
    with SignalHold(deferred=True):
        _probe_now(folder, where, create_folder)


def _probe_prefix() -> str:
    """A probe's name starts with its writer's process id, so that a reader can tell a killed writer's."""
    return f"{_PROBE_PREFIX}{os.getpid()}-"


def _stale_probe(path: Path) -> bool:
    """``path`` is a probe whose writer is no longer running (SIGKILL cannot wait for the probe's removal)."""
    pid = path.name[len(_PROBE_PREFIX):].split("-", 1)[0]
    if not pid.isdigit():
        return False
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return True
    except OSError:  # running, another user's
        return False
    return False


def _probe_now(folder: Path, where: Path, create_folder: bool) -> None:
    try:
        if create_folder:
            probe = tempfile.mkdtemp(prefix=_probe_prefix(), dir=where)
            try:
                fd, name = tempfile.mkstemp(dir=probe)
                os.close(fd)
                os.unlink(name)
            finally:
                os.rmdir(probe)
        else:
            fd, name = tempfile.mkstemp(prefix=_probe_prefix(), dir=where)
            os.close(fd)
            os.unlink(name)
    except OSError as error:
        place = "here" if where == folder else f"in {shorten_path(str(where))}"
        raise OutputError(folder, f"cannot write {place} ({_reason(error)})") from None


def _check_name(folder: Path, name: str, name_max: int, path_max: int) -> None:
    if not isinstance(name, str) or name.strip() == "" or "\0" in name:
        raise OutputError(folder / str(name), "not a usable file name")
    parts = Path(name).parts
    if Path(name).is_absolute() or any(p in (".", "..") for p in parts):
        raise OutputError(name, "must be a name inside the output folder, without '..'")
    for part in parts:
        if len(os.fsencode(part)) > name_max:
            raise OutputError(folder / name, f"file name is {len(os.fsencode(part))} bytes, longer than the "
                                             f"filesystem's {name_max}")
    staged = len(os.fsencode(str(folder / name))) + _STAGING_NAME_LENGTH + 1
    if staged >= path_max:
        raise OutputError(folder / name, f"path is longer than the filesystem's {path_max} bytes "
                                         "(with the staging folder)")
    target = folder
    for i, part in enumerate(parts):
        target = target / part
        try:
            mode = os.lstat(target).st_mode
        except FileNotFoundError:
            return
        except OSError as error:
            raise OutputError(target, _reason(error)) from None
        last = i == len(parts) - 1
        if last and not stat.S_ISREG(mode):
            raise OutputError(target, f"exists and is {_kind(mode, 'not a regular file')}; it is never replaced")
        if not last and not stat.S_ISDIR(mode):
            raise OutputError(folder / name, f"is under {target}, which is not a folder")


def _kind(mode: int, default: str) -> str:
    return next((kind for test, kind in _KINDS if test(mode)), default)


def _reason(error: OSError) -> str:
    if error.errno == errno.EROFS:
        return "read-only filesystem"
    if error.errno in (errno.EACCES, errno.EPERM):
        return "permission denied"
    if error.errno == errno.ENOENT:
        return "no new file can be made on this filesystem, e.g. /proc"
    return error.strerror or str(error)


def _pathconf(path: Path, name: str, default: int) -> int:
    try:
        return os.pathconf(path, name)
    except (OSError, ValueError):
        return default


# -- writing a set ----------------------------------------------------------------------------
def write_file(path, write: Callable[[Path], object]) -> Path:
    """Write one file whole or not at all: ``write(staged_path)``, then a rename (see :func:`write_set`)."""
    path = Path(path)
    return write_set(path.parent, {path.name: write})[0]


def write_set(folder, files: Mapping[str, Callable[[Path], object]], remove: Iterable[str] = ()) -> list[Path]:
    """Write the files ``files`` into ``folder`` so that they replace the old ones together.

    Parameters
    ----------
    folder : str or os.PathLike
        The output folder, created if missing; checked first with :func:`check_output`.
    files : mapping of name -> callable
        ``files[name](path)`` writes the file; ``path`` is a staged path with the same file name.
    remove : iterable of str
        Names to delete as part of the same change (files a set no longer has).

    Returns
    -------
    list of Path
        The targets, in the order of ``files``.

    Raises
    ------
    OutputError
        From :func:`check_output`, or if a callable wrote no file.
    OSError
        A write that failed (``ENOSPC``...); the folder then holds its old set, unchanged.
    """
    names = list(files)
    remove = [name for name in remove if name not in files]
    # deferred: the check's probe, the folders made and a killed writer's roll-forward finish before a signal acts
    with SignalHold(deferred=True) as signals:
        folder = check_output(folder, names + remove)
        created = _make_folders(folder)
        with _locked(folder, exclusive=True):
            _recover_locked(folder)
            return _stage_and_commit(folder, files, names, remove, created, signals)


def _stage_and_commit(folder: Path, files, names: list, remove: list, created: list, signals: SignalHold):
    """Steps 2-4 of :func:`write_set`, under its lock and its :class:`biped.io.signals.SignalHold` (deferred on entry)."""
    staging, made = None, []
    try:
        for name in names:  # again, under the lock: a folder or fifo made since is never replaced
            _check_name(folder, name, 1 << 30, 1 << 30)
        staging = Path(tempfile.mkdtemp(prefix=STAGING_PREFIX, dir=folder))  # deferred: never made but unknown
        signals.arm()  # a signal held so far acts now; the staging and the folders made go with it
        for name in names:
            staged = staging / name
            staged.parent.mkdir(parents=True, exist_ok=True)
            files[name](staged)
            if not staged.is_file():
                raise OutputError(staged, "the writer made no file")
            _fsync_file(staged)
            parent = (folder / name).parent
            if not parent.exists():
                signals.defer()  # each folder it makes is in ``made`` before a signal acts
                made += _make_folders(parent)
                signals.arm()
        signals.defer()  # from here on the new set is committed whole before any signal acts
        journal = {"staging": staging.name, "files": names, "remove": remove}
        if len(names) + len(remove) > 1:  # one rename is atomic by itself: no journal needed
            _fsync_tree(staging)
            _write_journal(folder, journal)
        _roll_forward(folder, journal)
    except BaseException:
        signals.defer()
        if (folder / JOURNAL).exists():  # a rename failed mid-commit: the journal completes it later
            raise
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
        for path in reversed(made + created):
            with contextlib.suppress(OSError):
                path.rmdir()
        raise
    return [folder / name for name in names]


def recover(folder) -> None:
    """Complete a set a killed writer left half-committed, and remove stale staging folders and the probes
    of writers no longer running."""
    folder = Path(folder)
    if folder.is_dir():
        with _locked(folder, exclusive=True):
            _recover_locked(folder)


@contextlib.contextmanager
def reading(folder):
    """``with reading(folder):`` read a set that no writer is changing meanwhile (a shared lock)."""
    folder = Path(folder)
    recover(folder)
    with _locked(folder, exclusive=False):
        yield folder


def leftovers(folder) -> list[Path]:
    """The staging folders, journal and probes left in ``folder`` (none after a clean write)."""
    folder = Path(folder)
    return sorted(p for p in folder.iterdir()
                  if p.name.startswith((STAGING_PREFIX, JOURNAL, _PROBE_PREFIX)))


def _recover_locked(folder: Path) -> None:
    path = folder / JOURNAL
    if path.exists():
        try:
            journal = json.loads(path.read_text())
        except ValueError:  # cannot happen (the journal is renamed into place whole); never guess
            raise OutputError(path, "journal is unreadable; remove it and check the folder by hand") from None
        _roll_forward(folder, journal)
    for stale in folder.glob(JOURNAL + ".*"):
        stale.unlink()
    for stale in folder.glob(STAGING_PREFIX + "*"):  # every live writer holds the lock we hold
        shutil.rmtree(stale, ignore_errors=True)
    for probe in folder.glob(_PROBE_PREFIX + "*"):  # a probe is made without the lock: only a dead writer's
        if _stale_probe(probe):
            shutil.rmtree(probe, ignore_errors=True) if probe.is_dir() else probe.unlink(missing_ok=True)


def _roll_forward(folder: Path, journal: dict) -> None:
    """Rename every staged file into place (idempotent: a file already moved is skipped)."""
    staging = folder / journal["staging"]
    parents = {folder}
    for name in journal["files"]:
        staged, target = staging / name, folder / name
        if staged.exists():
            target.parent.mkdir(parents=True, exist_ok=True)
            try:
                mode = os.lstat(target).st_mode
            except FileNotFoundError:
                mode = stat.S_IFREG
            try:
                if not stat.S_ISREG(mode):  # made since the check: a fifo or socket would be replaced
                    raise OSError(errno.EEXIST, f"it is now {_kind(mode, 'not a regular file')}")
                os.replace(staged, target)
            except OSError as error:
                raise OutputError(target, f"cannot complete the set ({_reason(error)}); the journal "
                                          f"{JOURNAL} will complete it once the path is fixed") from None
        parents.add(target.parent)
    for name in journal.get("remove", ()):
        with contextlib.suppress(FileNotFoundError):
            (folder / name).unlink()
        parents.add((folder / name).parent)
    for parent in parents:
        _fsync_dir(parent)
    with contextlib.suppress(FileNotFoundError):  # a set of one file has no journal
        (folder / JOURNAL).unlink()
        _fsync_dir(folder)
    shutil.rmtree(staging, ignore_errors=True)


def _write_journal(folder: Path, journal: dict) -> None:
    tmp = folder / f"{JOURNAL}.{os.getpid()}"
    with open(tmp, "w") as file:
        json.dump(journal, file)
        file.flush()
        os.fsync(file.fileno())
    os.replace(tmp, folder / JOURNAL)
    _fsync_dir(folder)


def _make_folders(folder: Path) -> list[Path]:
    """Create ``folder`` and its missing parents; return those created, outermost first."""
    missing = [p for p in (folder, *folder.parents) if not p.exists()][::-1]
    for path in missing:
        with contextlib.suppress(FileExistsError):
            path.mkdir()
    return missing


def _fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):  # some filesystems refuse fsync on a folder
        _fsync_file(path)


def _fsync_tree(root: Path) -> None:
    for here, _, _ in os.walk(root, topdown=False):
        _fsync_dir(Path(here))


@contextlib.contextmanager
def _locked(folder: Path, exclusive: bool):
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
        except OSError as error:  # e.g. a network filesystem without flock: writers are not serialised
            if error.errno not in (errno.ENOLCK, errno.EOPNOTSUPP, errno.EBADF, errno.EINVAL):
                raise
        yield
    finally:
        os.close(fd)  # releases the lock
