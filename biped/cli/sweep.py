"""The ``sweep`` command: ``python -m biped sweep --samples N --seed S --output FILE.npz`` (the library
half, what a sweep computes and where: :mod:`biped.analysis.sweep`).
"""

from __future__ import annotations

import argparse
import contextlib
import re
import signal
import sys
import time

import numpy as np

from ..analysis import sweep  # called through the module: tests replace its functions
from ..errors import shorten
from ..io.outputs import Interrupted, SignalHold, shown_path
from ..model.parameters import Parameters
from .args import UsageError, count, parse_number


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``sweep`` subcommand's options (its defaults are written in ``--help``)."""
    parser.add_argument("--samples", type=count, required=True, help="number of jumps to sample and simulate")
    parser.add_argument("--seed", type=count, default=0, help="seed of the random numbers (default 0)")
    parser.add_argument("--start", type=count, default=0,
                        help="first sample of the seed's sequence (default 0): parts of one large sweep")
    parser.add_argument("--output", required=True, help="the .npz file to write")
    exact = {"phi1": "pi/3-0.15 pi/3+0.05 = ", "phi2": "pi-0.1 pi+0.1 = "}
    for name in sweep.SAMPLED:
        lo, hi = sweep.DEFAULT_RANGES[name]
        unit = " (s)" if name == "Ts" else (" (rad)" if name.startswith("phi") else "")
        parser.add_argument(f"--{name.replace('_', '-')}", nargs=2, metavar=("LO", "HI"),
                            help=f"range of {name}{unit}, uniform; default {exact.get(name, '')}{lo:.6g} {hi:.6g}")
    parser.add_argument("--profile", default="paper",
                        help="paper, zero-force, or mixed (each jump draws one; default paper)")
    parser.add_argument("--dt", default=repr(Parameters().dt), help="largest RK4 step, s (default 1e-3)")
    parser.add_argument("--chunk-size", type=count, default=5000,
                        help="jumps simulated together, one Dask task (memory, not results; default 5000)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="run the chunks on a Dask cluster: a scheduler's address (tcp://host:8786) or "
                             "'local' (a LocalCluster on this machine); default: in this process")
    parser.add_argument("--workers", type=count,
                        help=f"worker processes of --scheduler local (default: the usable CPUs, here "
                             f"{sweep.usable_cpus()}); results do not depend on it")
    # "-1e-1" is a number here, not an option (argparse only knows "-1" and "-.5")
    parser._negative_number_matcher = re.compile(r"^-(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?$")

    def one_line_error(message):  # argparse's usage block would hide the one line that matters
        if len(message) > 200:
            message = message[:200] + f"... ({len(message)} characters)"
        parser.exit(2, f"{parser.prog}: error: {message}\n")

    parser.error = one_line_error


def _options(args, signals: SignalHold):
    """The checked options of ``args``: ``(ranges, params, output, steps)`` (``steps``:
    :func:`longest_jump_steps`); ``ValueError`` naming the option. A stop waits while the output's probe
    file exists (``signals`` deferred)."""
    try:
        ranges = {name: tuple(parse_number(text, "--" + name.replace("_", "-")) for text in getattr(args, name))
                  for name in sweep.SAMPLED if getattr(args, name) is not None}
        dt = parse_number(args.dt, "--dt")
    except UsageError as error:
        raise ValueError(str(error)) from None
    if args.scheduler is not None and not args.scheduler.strip():
        raise ValueError("--scheduler: empty address (a scheduler's address, or 'local')")
    if args.workers is not None:
        if args.scheduler != "local":
            raise ValueError("--workers: only with --scheduler local (a cluster has its own workers)")
        if args.workers < 1:
            raise ValueError(f"--workers: {args.workers} must be at least 1")
    steps = sweep.check_options(args.samples, args.seed, {**sweep.DEFAULT_RANGES, **ranges}, args.profile, dt,
                          args.chunk_size, args.start)
    # the shared parameters; Ts is sampled, so its own value only has to admit dt
    params = Parameters().replace(dt=dt, Ts=max(Parameters().Ts, dt))
    signals.defer()
    try:
        output = sweep.check_output(args.output)
    finally:
        signals.arm()
    return ranges, params, output, steps


def _check_memory(args, params, Ts: float, steps: int) -> int:
    """``ValueError`` with the estimate when the sweep does not fit in this machine's memory (naming
    ``--Ts/--dt`` when its longest jumps, ``steps`` RK4 steps at Ts = ``Ts`` s, alone do not); returns the
    bytes one chunk needs on a worker (for :func:`sweep.check_workers`). In this process a chunk runs its jumps
    on Numba's threads, on a worker on one (``NUMBA_NUM_THREADS=1``, docs/sweeps.md)."""
    import numba

    per_jump = sweep.result_bytes(params, args.profile)
    here = (args.workers or sweep.usable_cpus()) if args.scheduler == "local" else (1 if args.scheduler is None else 0)
    threads = numba.get_num_threads() if args.scheduler is None else 1
    need = sweep.memory_needed(args.samples, args.chunk_size, per_jump, here, steps, threads)
    have = sweep.available_memory()
    running = here * min(threads, args.chunk_size, args.samples)  # jumps running at once on this machine
    if running * sweep.jump_bytes(steps) > have:
        raise ValueError(
            f"--Ts/--dt: a jump with Ts = {Ts} s at dt = {params.dt} s ({steps:,} RK4 steps at dt) holds up to "
            f"{sweep.size_text(sweep.jump_bytes(steps))} while it runs, {running} run at once here, "
            f"{sweep.size_text(have)} available; narrow --Ts or raise --dt")
    if need["here"] > have:
        raise ValueError(
            f"--samples: {args.samples:,} jumps need about {sweep.size_text(need['here'])} of memory here "
            f"({per_jump} B a jump of results, {sweep.size_text(need['chunk'])} a chunk of {args.chunk_size:,}), "
            f"{sweep.size_text(have)} available; run it in parts (--start, --samples) or shrink --chunk-size")
    return need["chunk"]


def main(args) -> int:
    """Run the ``sweep`` subcommand from parsed ``args``; exit status 2 for a bad option, 1 for a failed
    write (results in a fallback file), 128 + signal number when stopped (:class:`SignalHold`: SIGINT,
    SIGTERM, SIGHUP where their handlers are the default ones)."""
    prog = "python -m biped sweep"
    client = cluster = None
    wrote = None  # the file the results went to, once written whole
    start = time.perf_counter()
    with SignalHold() as signals:
        try:
            try:
                ranges, params, output, steps = _options(args, signals)
                Ts = {**sweep.DEFAULT_RANGES, **ranges}["Ts"][1]
                chunk = _check_memory(args, params, Ts, steps)  # before a cluster is started
                if args.scheduler is not None:
                    try:
                        client, cluster = sweep.connect(args.scheduler, args.workers)
                    except (OSError, TimeoutError, ValueError) as error:
                        raise ValueError(f"--scheduler: cannot reach {shorten(repr(args.scheduler))}: "
                                         f"{shorten(str(error), 160)}") from None
                    sweep.check_workers(client, chunk)
            except ValueError as error:
                print(f"{prog}: error: {error}", file=sys.stderr)
                return 2
            try:
                arrays = sweep.run(args.samples, args.seed, ranges, args.profile, params, args.chunk_size,
                                   args.start, client, progress=sweep.Progress(args.samples), signals=signals)
            except sweep.ChunkFailed as error:
                print(f"{prog}: error: {error}", file=sys.stderr)
                return 1
            sweep.close_cluster(client, cluster)
            client = cluster = None
            signals.defer()  # a stop now waits for the whole file: "was it written?" has one answer
            failed = None
            try:
                wrote = sweep.write_output(output, arrays)
            except sweep.FallbackWritten as error:
                wrote, failed = error.fallback, str(error)
            except (OSError, ValueError) as error:
                reason = error.strerror if isinstance(error, OSError) and error.strerror else str(error)
                failed = (f"could not write {shorten(repr(str(output)), 200)} nor a fallback ({reason}); "
                          "the results are lost")
            signals.arm()  # a stop that came during the write acts now
            if failed is not None:
                print(f"{prog}: error: {failed}", file=sys.stderr)
                return 1
        except KeyboardInterrupt as stop:
            signals.handled()  # the exit status says it; a second stop would only cut the clean-up short
            signum = stop.signum if isinstance(stop, Interrupted) else signal.SIGINT
            sweep.close_cluster(client, cluster)
            done = f"{shown_path(wrote)} was written whole" if wrote is not None else "nothing written"
            with contextlib.suppress(OSError):  # after SIGHUP the terminal may be gone (EIO)
                print(f"{prog}: stopped by {signal.Signals(signum).name} after {time.perf_counter() - start:.1f} "
                      f"s; {done}", file=sys.stderr)
            return 128 + signum
        finally:
            sweep.close_cluster(client, cluster)
    failure = arrays["failure"]
    causes, counts = np.unique(failure[failure != ""], return_counts=True)
    failed = ", ".join(f"{c} {k}" for c, k in zip(causes, counts)) or "none"
    print(f"wrote {output}: {len(failure)} jumps in {time.perf_counter() - start:.1f} s, "
          f"{int((failure == '').sum())} simulated, {int(arrays['ok'].sum())} pass every check; failed: {failed}")
    return 0
