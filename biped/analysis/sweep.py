"""Parameter sweeps: sample initial angles and Ts, simulate the jumps chunk by chunk, write one ``.npz``.

``python -m biped sweep --samples N --seed S --output FILE.npz`` draws each sampled parameter uniformly
from its range (:data:`biped.analysis.sweep_sampling.DEFAULT_RANGES`, changed with ``--phi1 LO HI`` and so
on; LO = HI fixes it), simulates the jumps with :func:`biped.analysis.batch.simulate_batch`, one chunk of
``--chunk-size`` jumps at a time, in this process, on a Dask ``LocalCluster`` (``--scheduler local``) or
on a Dask cluster (``--scheduler ADDRESS``), and writes, each an array of shape (N,):

- the sampled parameters, named as the parameters (``phi1``, ``phi2``, ``phi3``, ``Ts``, ``kappa_y``,
  ``kappa_x``) and ``profile`` (strings);
- the outcomes, named as in ``results.json`` (``foot_horizontal_distance``, ``flight_time``,
  ``takeoff_com_x``, ...) and the extremes of :func:`biped.analysis.checks.summary`, NaN where the jump failed
  (:data:`biped.engine.outcomes.OUTCOMES`);
- the check flags of :func:`biped.analysis.checks.evaluate` (``ok``, ``friction_ok``, ...; False where failed;
  judged by ``paper_scale``, without the ankle's range, which the batch's outcomes do not hold);
- ``integration_error`` (the step-doubling estimate of :mod:`biped.engine.jump`) and ``dt_used`` (s);
- ``failure`` (the cause, ``""`` for a success) and ``failure_time`` (s, NaN for a success);
- ``meta``: one JSON string with the seed, the first sample, the ranges, every shared parameter and the
  code that simulated them (``code``: :func:`code_identity`).

Each chunk draws its own samples (:func:`biped.analysis.sweep_sampling.sample` with ``start``), so a Dask
task receives a few numbers, not arrays, and the file is the same, byte for byte, for any chunk size,
number of workers or cluster.
The same seed gives the same file; ``--start K --samples N`` gives rows K to K + N - 1 of the sequence,
so a sweep too large for one machine's memory runs as parts whose files concatenate to the whole.

Before any jump is simulated the sweep checks its options, the output path (:func:`check_output`), the
steps of its longest jump against the single jump's bound (:func:`longest_jump_steps`,
:data:`biped.engine.phases.MAX_STEPS`) and the memory it needs (:mod:`biped.analysis.sweep_memory`); a failed
check is exit status 2 and one line. While it runs it prints a progress line on stderr every :data:`PROGRESS_PERCENT`
percent of the jumps. SIGINT (Ctrl-C), SIGTERM or SIGHUP cancels the chunks, closes a local cluster,
writes nothing and exits 128 + the signal number with one line (:class:`biped.io.signals.SignalHold`; one
during the final write waits for the whole file). A final write that fails (a full disk) leaves the
results in a fallback file whose name is printed (:func:`write_output`).
"""

from __future__ import annotations

import json
import math
import os
import signal
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ..engine import phases
from ..errors import shorten
from ..io.outputs import OutputError, shown_path
from ..io.outputs import check_output as check_output_folder
from ..io.signals import Interrupted, SignalHold
from ..model.parameters import PROFILES, Parameters
from ..model.profiles import end_value
# biped.cli.sweep calls the memory budget through this module (its tests replace available_memory here)
from .sweep_memory import available_memory, jump_bytes, memory_needed, result_bytes, size_text  # noqa: F401
from .sweep_sampling import DEFAULT_RANGES, SAMPLED, sample

#: A progress line on stderr each time this many more percent of the jumps are done.
PROGRESS_PERCENT = 5


def longest_jump_steps(ranges: dict, profile: str, dt: float, g: float = Parameters.g) -> int:
    """RK4 steps at ``dt`` (s) of the longest jump of the sweep: :func:`biped.engine.kernel.planned_steps`, the
    count the kernel sizes a jump's arrays by and bounds (:func:`biped.engine.phases.over_step_bound`), at the
    largest Ts of ``ranges`` (both phases grow with Ts), for each profile the sweep draws.

    ``ValueError`` naming ``--Ts/--dt`` where :class:`Parameters` refuses that Ts or dt (Ts above 10 s, a
    stance of more than ``parameters.MAX_STANCE_STEPS`` steps), as for a single jump.
    """
    Ts = ranges["Ts"][1]
    profiles = PROFILES if profile == "mixed" else (profile,)
    try:
        for name in profiles:
            Parameters(Ts=Ts, dt=dt, profile=name, g=g)
    except ValueError as error:
        raise ValueError(f"--Ts/--dt: HI = {Ts} s at dt = {dt} s: {error}") from None
    from ..engine.kernel import (
        planned_steps,  # compiled (loaded from Numba's cache after the first time)
    )

    return max(planned_steps(Ts, end_value(name), dt, g) for name in profiles)


def check_options(samples, seed, ranges: dict, profile: str, dt: float, chunk_size: int,
                  start: int = 0, g: float = Parameters.g) -> int:
    """Raise ``ValueError`` naming the option (``--Ts`` ...) for a value the sweep cannot use; returns
    :func:`longest_jump_steps`."""
    if not samples >= 1:
        raise ValueError(f"--samples: {samples} must be at least 1")
    if not 0 <= seed < 2**63:
        raise ValueError(f"--seed: {seed} must be a non-negative integer below 2**63")
    if not 0 <= start < 2**62:
        raise ValueError(f"--start: {start} must be a non-negative integer below 2**62")
    if not chunk_size >= 1:
        raise ValueError(f"--chunk-size: {chunk_size} must be at least 1")
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"--dt: {dt} must be a positive number")
    if profile not in PROFILES + ("mixed",):
        raise ValueError(f"--profile: {shorten(repr(profile))} is not one of {', '.join(PROFILES + ('mixed',))}")
    for name, (lo, hi) in ranges.items():
        option = "--" + name.replace("_", "-")
        if name not in SAMPLED:
            raise ValueError(f"{option}: not a sampled parameter")
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError(f"{option}: {lo} {hi} must be finite")
        if lo > hi:
            raise ValueError(f"{option}: LO = {lo} is above HI = {hi}")
        if name == "Ts" and not lo >= dt:
            raise ValueError(f"{option}: LO = {lo} s must be at least dt = {dt} s")
    steps = longest_jump_steps(ranges, profile, dt, g)
    if phases.over_step_bound(steps):  # each such jump would fail as too-many-steps
        raise ValueError(f"--Ts/--dt: a jump with Ts = {ranges['Ts'][1]} s at dt = {dt} s takes {steps:,} RK4 "
                         f"steps at dt, more than a jump may take with its error control ({phases.MAX_STEPS:,} "
                         "in all); narrow --Ts or raise --dt")
    return steps


# -- output path --------------------------------------------------------------------------------------
def check_output(path) -> Path:
    """Raise ``ValueError`` naming ``--output`` unless the sweep can write its file at ``path``.

    :func:`biped.io.outputs.check_output` on its folder and name (the folder can be created and written,
    probed; the name fits the filesystem; an existing target that is not a regular file, a folder, a
    link, a fifo or a device node, is refused: never replaced), after the sweep's own refusals: an
    empty name, and a name that is a folder's (``out/``, ``.``).
    """
    text = os.fspath(path)
    if not text.strip():
        raise ValueError(f"--output: {text!r} is an empty file name")
    path = Path(text)
    if text.endswith(os.sep) or path.name in ("", ".", ".."):
        raise ValueError(f"--output: {shown_path(text)} names a folder; give the .npz file's name")
    try:
        check_output_folder(path.parent, [path.name])
    except OutputError as error:
        raise ValueError(f"--output: {error}") from None
    return path


def write_output(path: Path, arrays: dict) -> Path:
    """Write the sweep's file; returns where it went.

    ``path`` is checked again (:func:`check_output`: a device node put there during the sweep is not
    replaced). If writing it fails with an ``OSError`` (a full disk, a lost mount), the results go to a
    fallback ``<stem>.unsaved-<pid>.npz`` in the temporary folder, else beside ``path``, and
    :class:`FallbackWritten` says where; if every place fails the first error is raised.
    """
    from ..io.files import write_npz

    path = Path(path)
    try:
        check_output(path)
        write_npz(path, arrays)
        return path
    except (OSError, ValueError) as error:
        first = error
    name = f"{path.stem[:100]}.unsaved-{os.getpid()}.npz"
    for folder in (Path(tempfile.gettempdir()), path.parent):
        fallback = folder / name
        try:
            write_npz(fallback, arrays)
        except (OSError, ValueError):
            continue
        raise FallbackWritten(path, fallback, first)
    raise first


class FallbackWritten(Exception):
    """The output could not be written; the results are in ``fallback``."""

    def __init__(self, path, fallback, error):
        reason = error.strerror if isinstance(error, OSError) and error.strerror else str(error)
        super().__init__(f"could not write {shown_path(path)} ({reason}); the results are in {shown_path(fallback)}")
        self.path, self.fallback = Path(path), Path(fallback)


# -- running ------------------------------------------------------------------------------------------
def simulate_chunk(params: Parameters, seed: int, ranges: dict, profile: str, start: int,
                   size: int) -> dict[str, np.ndarray]:
    """Sample configurations ``start`` .. ``start + size - 1`` and simulate them: one Dask task.

    Returns :meth:`biped.analysis.batch.BatchResult.arrays`, each array of shape (size,).
    """
    from .batch import simulate_batch

    values = sample(size, seed, ranges, profile, start=start)
    return simulate_batch(params, chunk_size=size, **values).arrays()


class _Gathered:
    """The sweep's arrays, filled chunk by chunk in any order (each chunk's rows at its place)."""

    def __init__(self, n: int):
        self.n = n
        self.arrays: dict[str, np.ndarray] = {}
        self.done = 0

    def put(self, offset: int, arrays: dict) -> None:
        for name, value in arrays.items():
            target = self.arrays.get(name)
            if target is None:
                target = self.arrays[name] = np.empty(self.n, dtype=value.dtype)
            elif np.result_type(target, value) != target.dtype:  # a wider string in this chunk
                target = self.arrays[name] = target.astype(np.result_type(target, value))
            target[offset:offset + len(value)] = value
        self.done += len(next(iter(arrays.values())))


class Progress:
    """Plain progress lines on a stream (stderr): one per :data:`PROGRESS_PERCENT` percent of ``total``."""

    def __init__(self, total: int, stream=None, label: str = "sweep"):
        self.total, self.label = total, label
        self.stream = sys.stderr if stream is None else stream
        self.start = time.perf_counter()
        self.shown = 0  # last percentage printed

    def __call__(self, done: int) -> None:
        percent = 100 * done // self.total
        if done >= self.total or percent < self.shown + PROGRESS_PERCENT:
            return  # the final line is the caller's
        self.shown = percent - percent % PROGRESS_PERCENT
        elapsed = time.perf_counter() - self.start
        left = elapsed * (self.total - done) / done
        print(f"{self.label}: {percent}% ({done:,} of {self.total:,} jumps) in {elapsed:.0f} s, "
              f"about {left:.0f} s left", file=self.stream, flush=True)


def run(samples: int, seed: int = 0, ranges: dict | None = None, profile: str = "paper",
        params: Parameters | None = None, chunk_size: int = 5000, start: int = 0, client=None,
        progress=None, signals: SignalHold | None = None) -> dict[str, np.ndarray]:
    """Sample and simulate; returns the arrays the file holds (``meta`` included).

    Chunks of ``chunk_size`` jumps run one after the other in this process, or as tasks of the Dask
    ``client`` (``distributed.Client``), their results gathered in chunk order. ``progress`` is called
    with the number of jumps done after each chunk. An exception (KeyboardInterrupt too) cancels the
    chunks not yet done; so does a stop ``signals`` (the caller's :class:`biped.io.signals.SignalHold`) saw
    but compiled code swallowed (:func:`_check_stop`, after each chunk).
    """
    ranges = {**DEFAULT_RANGES, **(ranges or {})}
    params = Parameters() if params is None else params
    check_options(samples, seed, ranges, profile, params.dt, chunk_size, start, params.g)
    offsets = range(0, samples, chunk_size)
    gathered = _Gathered(samples)
    task = (params, seed, ranges, profile)
    if client is None:
        for offset in offsets:
            try:
                arrays = simulate_chunk(*task, start + offset, min(chunk_size, samples - offset))
            except MemoryError:
                raise ChunkFailed(start + offset, min(chunk_size, samples - offset), "out of memory") from None
            except Exception as error:  # noqa: BLE001 (a stop wrapped by compiled code, else re-raised)
                _check_stop(signals, error)
                raise
            _check_stop(signals)
            gathered.put(offset, arrays)
            if progress is not None:
                progress(gathered.done)
    else:
        from distributed import KilledWorker, as_completed

        futures = {client.submit(simulate_chunk, *task, start + offset, min(chunk_size, samples - offset),
                                 pure=False, key=f"biped-sweep-{seed}-{start + offset}-{os.getpid()}-{time.time_ns()}"):
                   offset for offset in offsets}
        try:
            for future in as_completed(futures):
                offset = futures.pop(future)
                try:
                    arrays = future.result()
                except (KilledWorker, MemoryError) as error:  # a worker died (out of memory?) or ran out
                    raise ChunkFailed(start + offset, min(chunk_size, samples - offset),
                                      f"{type(error).__name__}: {shorten(str(error), 120)}") from None
                gathered.put(offset, arrays)
                future.release()
                if progress is not None:
                    progress(gathered.done)
        except BaseException:
            client.cancel(list(futures), force=True)
            raise
    shared = {k: v for k, v in params.as_dict().items() if k not in ranges and k != "profile"}
    meta = {"seed": seed, "start": start, "samples": samples, "profile": profile,
            "ranges": {k: list(map(float, v)) for k, v in ranges.items()}, "parameters": shared,
            "code": code_identity()}
    return {**gathered.arrays, "meta": np.array(json.dumps(meta, sort_keys=True))}


class ChunkFailed(RuntimeError):
    """A chunk could not be simulated for want of memory (or its worker died); nothing is written."""

    def __init__(self, first: int, size: int, reason: str):
        super().__init__(f"the chunk of rows {first:,} to {first + size - 1:,} failed ({reason}); nothing "
                         "written: try a smaller --chunk-size")


def usable_cpus() -> int:
    """The cores this process may run on (its CPU affinity; the CPU count where that is unknown)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def _check_stop(signals: SignalHold | None, error: BaseException | None = None) -> None:
    """Raise :class:`biped.io.signals.Interrupted` if a stop came: compiled code that calls back into Python
    (Numba) turns the handler's exception into a ``SystemError`` (``error``, whose causes hold it) or
    swallows it; the sweep looks again after each chunk (``signals.requested``)."""
    while error is not None:
        if isinstance(error, Interrupted):
            raise Interrupted(error.signum) from None
        error = error.__cause__ or error.__context__
    if signals is not None and signals.requested is not None:
        raise Interrupted(signals.requested)


def _ignore_sigint() -> None:
    """Run in a local worker's main thread (``Client.run``): SIGINT is the client's to handle."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def connect(scheduler: str, workers: int | None):
    """``(client, cluster)`` for ``--scheduler``: ``"local"`` starts a ``LocalCluster`` of ``workers``
    processes of one thread each (cluster returned to be closed), else ``Client(scheduler)``."""
    import logging
    import warnings

    import dask
    from distributed import Client, LocalCluster

    # one core per worker process: a compiled engine's own threads (Numba's) would oversubscribe the cores
    dask.config.set({"distributed.nanny.pre-spawn-environ.NUMBA_NUM_THREADS": 1,
                     "distributed.admin.system-monitor.gil.enabled": False})
    if scheduler == "local":
        # the scheduler's HTTP routes take port 8787 even with the dashboard off, and move to another port
        # with a UserWarning when a second cluster holds it: nothing a sweep's user needs to read
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Port .* is already in use", category=UserWarning)
            # CRITICAL: a worker that loses its scheduler while the cluster closes after Ctrl-C logs an
            # ERROR with a traceback; a chunk's own failure still reaches the client through its future
            cluster = LocalCluster(n_workers=workers or usable_cpus(), threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=logging.CRITICAL)
        try:
            client = Client(cluster)
            # Ctrl-C in a terminal goes to the whole process group: only this process takes it (and
            # closes the cluster), or each worker would print its own KeyboardInterrupt traceback
            client.run(_ignore_sigint)
        except BaseException:
            close_cluster(None, cluster)
            raise
        return client, cluster
    return Client(scheduler, timeout="10s"), None


def code_identity() -> dict[str, str]:
    """The code a jump's numbers depend on: ``biped`` (:func:`biped.sources.source_digest`, every source file
    of the package), NumPy's and Numba's versions. Equal on two machines only if they simulate alike
    (checked for every worker of a cluster before any work) and written into the sweep's ``meta``."""
    import numba

    from ..sources import source_digest

    return {"biped": source_digest(), "numpy": np.__version__, "numba": numba.__version__}


def check_workers(client, chunk_bytes: int = 0) -> None:
    """``ValueError`` naming a worker whose ``biped``, NumPy or Numba differs from this one
    (:func:`code_identity`), when the cluster has no worker, or when a worker's memory limit is below
    ``chunk_bytes`` (one chunk)."""
    try:
        digests = client.run(code_identity)
    except Exception as error:  # noqa: BLE001 (a worker without biped cannot even unpickle the call)
        raise ValueError(f"--scheduler: the workers cannot run biped: {type(error).__name__}: "
                         f"{shorten(str(error), 120)}") from None
    if not digests:
        raise ValueError("--scheduler: the cluster has no worker")
    mine = code_identity()
    other = sorted(w for w, d in digests.items() if d != mine)
    if other:
        raise ValueError(f"--scheduler: {len(other)} of {len(digests)} workers (first {other[0]}) run another "
                         "biped, NumPy or Numba than this machine; install the same checkout and environment.txt there")
    limits = [w.get("memory_limit") or 0 for w in client.scheduler_info()["workers"].values()]
    small = [x for x in limits if 0 < x < chunk_bytes]
    if small:
        raise ValueError(f"--chunk-size: a chunk of about {size_text(chunk_bytes)} is more than a worker's "
                         f"memory limit, {size_text(min(small))}; shrink --chunk-size")


def close_cluster(client, cluster) -> None:
    """Close a Dask client and a local cluster quietly (its workers are ended)."""
    import logging

    if client is None and cluster is None:
        return
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    for thing in (client, cluster):
        if thing is not None:
            try:
                thing.close()
            except Exception:  # noqa: BLE001 (closing after an interrupt may find it half closed)
                pass
