"""``make bench``: the batched engine, the single-jump path and scipy's solve_ivp on the same jumps.

One process, one set of configurations (``biped.sweep.sample`` with the sweep's default ranges and a
fixed seed). Methods:

- ``batched``: :func:`biped.batch.simulate_batch` on all ``--jumps`` configurations, in 1 process and
  in ``--workers`` processes;
- ``single``: :func:`biped.jump.simulate` in a loop over the first ``--slow-jumps`` of them that the
  engine found resolved (``BatchResult.resolved``: an unresolved jump is round-off noise, on which no
  two methods agree);
- ``RK45``, ``DOP853``: ``scipy.integrate.solve_ivp`` on the same configurations, through the
  single-jump path itself with its RK4 driver swapped for ``solve_ivp``: the same generated scalar
  equations and linear solves, the same phases (stance split at the profile's corner, then the
  flight), output at the same sample times, the same post-processing. ``solve_ivp`` has no place for
  the stance's projection, so it goes without.

Tolerances "matching this engine's accuracy": the engine's error is measured against itself at dt/16
(RK4: 65536 times smaller); for each solve_ivp method the loosest rtol = atol in 1e-4, 1e-5, ... whose
error (against the same reference, on the first ``--calibration`` configurations) is at most the
engine's is used (a jump that fails, e.g. the stance's takeoff-velocity check at loose tolerances,
counts as an infinite error). Errors are the largest absolute difference over :data:`ACCURACY`
(takeoff and landing values: m, m/s, s).

Writes ``reports/bench.json`` and prints a table; ratios are against the single-jump path. If
``bench/bench_recording.py`` defines ``bench_recording()`` (seconds to record one jump), it is run too.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import biped.stance  # noqa: E402
from biped import checks  # noqa: E402
from biped.batch import OUTCOMES, simulate_batch  # noqa: E402
from biped.errors import JumpError  # noqa: E402
from biped.jump import simulate  # noqa: E402
from biped.parameters import Parameters  # noqa: E402
from biped.sweep import sample  # noqa: E402

#: Outcomes whose differences measure accuracy: values at takeoff (t = Ts) and landing (Tf), which do not
#: depend on the sample grid (a maximum over samples does, by up to ~g dt^2/8 at the apex).
ACCURACY = ("takeoff_com_x", "takeoff_com_y", "takeoff_com_velocity_x", "takeoff_com_velocity_y", "flight_time",
            "foot_horizontal_distance")
COMPARED = tuple(name for name in OUTCOMES if name != "max_link_rate")


def jump_parameters(values: dict, k: int, **changes) -> Parameters:
    return Parameters().replace(**{name: (str(v[k]) if name == "profile" else float(v[k]))
                                   for name, v in values.items()}, **changes)


def outcomes_of(trajectory) -> dict:
    """:data:`biped.batch.OUTCOMES` (but max_link_rate) of one trajectory of the single-jump path."""
    values = dict(trajectory.outcomes())
    takeoff = values.pop("takeoff")
    values.update(takeoff_t=takeoff["t"], takeoff_com_x=takeoff["com"][0], takeoff_com_y=takeoff["com"][1],
                  takeoff_com_velocity_x=takeoff["com_velocity"][0], takeoff_com_velocity_y=takeoff["com_velocity"][1])
    values.update(checks.summary(trajectory))
    return values


class SolveIvp:
    """A stand-in for :func:`biped.rk4.integrate` that integrates with ``scipy.integrate.solve_ivp``.

    Each run of equal steps in ``times`` is one ``solve_ivp`` call (the stance's two segments split at
    the profile's corner, the flight one), with output at ``times``. Counts right-hand side calls.
    """

    def __init__(self, method: str, tol: float):
        self.method, self.tol, self.evaluations = method, tol, 0

    def __call__(self, f, times, x0, check=None, project=None, floats=False):
        from scipy.integrate import solve_ivp

        if floats:  # the single path's rates then take and return lists of floats
            f = (lambda rates: lambda t, y: rates(t, y.tolist()))(f)

        times = np.asarray(times, dtype=float)
        steps = np.diff(times)
        breaks = [0] + [k for k in range(1, len(steps)) if not np.isclose(steps[k], steps[k - 1], rtol=1e-9)]
        breaks.append(len(times) - 1)
        out = np.empty((len(times),) + np.shape(x0))
        out[0] = x = np.asarray(x0, dtype=float)
        for a, b in zip(breaks[:-1], breaks[1:]):
            solution = solve_ivp(f, (times[a], times[b]), x, method=self.method, t_eval=times[a:b + 1],
                                 rtol=self.tol, atol=self.tol)
            if solution.status != 0:
                raise JumpError(f"solve_ivp {self.method}: {solution.message}", "?", float(times[a]))
            self.evaluations += solution.nfev
            out[a:b + 1] = solution.y.T
            x = out[b]
            if check is not None:
                check(times[b], x)
        return out


@contextlib.contextmanager
def integrator(replacement):
    """Run the single-jump path with ``replacement`` in place of its RK4 driver."""
    original = biped.stance.integrate
    biped.stance.integrate = replacement
    try:
        yield replacement
    finally:
        biped.stance.integrate = original


def single_path(values: dict, indices, replacement=None) -> tuple[dict, float, int]:
    """Outcome arrays of the single-jump path (NaN where it raised), seconds, rhs calls."""
    result = {name: np.full(len(indices), np.nan) for name in COMPARED}
    context = integrator(replacement) if replacement is not None else contextlib.nullcontext()
    start = time.perf_counter()
    with context:
        for j, k in enumerate(indices):
            try:
                outcome = outcomes_of(simulate(jump_parameters(values, k)))
            except JumpError:
                continue
            for name in COMPARED:
                result[name][j] = outcome[name]
    seconds = time.perf_counter() - start
    return result, seconds, getattr(replacement, "evaluations", 0)


def largest_difference(a: dict, b: dict, names=ACCURACY, rows=None) -> float:
    """Largest |a - b| over ``names`` and ``rows``; inf where one failed (NaN) and the other did not."""
    rows = slice(None) if rows is None else rows
    worst = 0.0
    for n in names:
        x, y = np.asarray(a[n], dtype=float)[rows], np.asarray(b[n], dtype=float)[rows]
        if np.any(np.isnan(x) != np.isnan(y)):
            return float("inf")
        both = ~np.isnan(x)
        worst = max(worst, float(np.max(np.abs(x[both] - y[both]), initial=0.0)))
    return worst


def calibrate(values, indices, method, reference, target) -> tuple[float, float, list]:
    """The loosest tolerance 10^-k whose error on ``indices`` is at most ``target``."""
    tried = []
    for k in range(4, 14):
        tol = 10.0**-k
        outcome, _, _ = single_path(values, indices, SolveIvp(method, tol))
        error = largest_difference(outcome, reference)
        tried.append({"tol": tol, "error": error})
        if error <= target:
            return tol, error, tried
    return tol, error, tried


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--jumps", type=int, default=10_000, help="configurations for the batched engine")
    parser.add_argument("--slow-jumps", type=int, default=50, help="of those, run by the one-jump methods")
    parser.add_argument("--calibration", type=int, default=10, help="of those, used to choose solve_ivp's tolerance")
    parser.add_argument("--workers", type=int, default=len(os.sched_getaffinity(0)))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", type=Path, default=ROOT / "reports" / "bench.json")
    args = parser.parse_args(argv)
    values = sample(args.jumps, args.seed)
    methods = {}

    def record(name, jumps, seconds, outcome=None, **extra):
        methods[name] = {"jumps": int(jumps), "seconds": seconds, "jumps_per_second": jumps / seconds, **extra}
        if outcome is not None:
            methods[name]["max_difference_to_batched"] = largest_difference(outcome, engine_slow)
            methods[name]["max_difference_to_batched_by_outcome"] = {
                n: largest_difference(outcome, engine_slow, names=(n,)) for n in COMPARED}
        print(f"  {name}: {jumps} jumps in {seconds:.2f} s", file=sys.stderr)

    print("bench: batched engine", file=sys.stderr)
    simulate_batch(Parameters(), **{k: v[:50] for k, v in values.items()})  # warm-up
    start = time.perf_counter()
    result = simulate_batch(Parameters(), **values)
    record("batched, 1 process", args.jumps, time.perf_counter() - start)
    engine = {n: result.outcomes[n] for n in COMPARED}
    slow = np.flatnonzero(result.ok & result.resolved)[:args.slow_jumps]  # indices into the configurations
    engine_slow = {n: engine[n][slow] for n in COMPARED}
    calibration = np.arange(min(args.calibration, len(slow)))  # positions in slow
    start = time.perf_counter()
    parallel = simulate_batch(Parameters(), workers=args.workers, chunk_size=-(-args.jumps // args.workers), **values)
    record(f"batched, {args.workers} processes", args.jumps, time.perf_counter() - start)
    assert all(np.array_equal(parallel.outcomes[n], engine[n], equal_nan=True) for n in COMPARED)

    print("bench: single-jump path", file=sys.stderr)
    single, seconds, _ = single_path(values, slow)
    record("single-jump path (RK4)", len(slow), seconds, single)

    print("bench: accuracy of the engine (reference: the engine at dt/16)", file=sys.stderr)
    some = {k: v[slow] for k, v in values.items()}
    fine = simulate_batch(Parameters(dt=Parameters().dt / 16), **some)
    reference = {n: fine.outcomes[n] for n in COMPARED}
    engine_error = largest_difference(engine_slow, reference, rows=calibration)
    engine_error_all = largest_difference(engine_slow, reference)
    reference_calibration = {n: reference[n][calibration] for n in COMPARED}
    for method in ("RK45", "DOP853"):
        print(f"bench: solve_ivp {method}: choosing the tolerance", file=sys.stderr)
        tol, error, tried = calibrate(values, slow[calibration], method, reference_calibration, engine_error)
        print(f"bench: solve_ivp {method} at rtol = atol = {tol:g}", file=sys.stderr)
        outcome, seconds, evaluations = single_path(values, slow, SolveIvp(method, tol))
        record(f"solve_ivp {method}", len(slow), seconds, outcome, tol=tol, calibration_error=error,
               error_to_reference=largest_difference(outcome, reference), tolerances_tried=tried,
               rhs_evaluations_per_jump=evaluations / len(slow))

    recording = None
    if (ROOT / "bench" / "bench_recording.py").exists():
        spec = importlib.util.spec_from_file_location("bench_recording", ROOT / "bench" / "bench_recording.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        if hasattr(module, "bench_recording"):
            print("bench: recording", file=sys.stderr)
            recording = float(module.bench_recording())

    base = methods["single-jump path (RK4)"]["jumps_per_second"]
    for entry in methods.values():
        entry["speedup_vs_single"] = entry["jumps_per_second"] / base
    report = {
        "configurations": {"seed": args.seed, "jumps": args.jumps, "slow_jumps": len(slow),
                           "calibration_jumps": len(calibration), "ranges": "biped.sweep.DEFAULT_RANGES",
                           "dt": Parameters().dt, "failed_in_batched": int((~result.ok).sum()),
                           "unresolved_in_batched": int((result.ok & ~result.resolved).sum()),
                           "slow_indices": slow.tolist()},
        "engine_error_to_dt_over_16": {"calibration": engine_error, "slow_jumps": engine_error_all},
        "methods": methods,
        "recording_seconds_per_jump": recording,
        "machine": {"cpus": os.cpu_count(), "usable_cpus": len(os.sched_getaffinity(0)),
                    "python": platform.python_version(), "numpy": np.__version__,
                    "load_average_at_end": os.getloadavg()},
        "accuracy_outcomes": list(ACCURACY),
    }
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(report, indent=2) + "\n")

    print(f"\n{'method':<28} {'jumps':>6} {'jumps/s':>10} {'vs single':>10} {'max |d outcome| vs batched':>27}")
    for name, entry in methods.items():
        diff = entry.get("max_difference_to_batched")
        print(f"{name:<28} {entry['jumps']:>6} {entry['jumps_per_second']:>10.1f} {entry['speedup_vs_single']:>9.1f}x "
              f"{'' if diff is None else f'{diff:.1e}':>27}")
    print("max |d outcome|: largest difference in the takeoff and landing outcomes (m, m/s, s) on the same jumps")
    print(f"engine error vs dt/16: {engine_error_all:.1e}; solve_ivp tolerances: "
          + ", ".join(f"{m} {methods[f'solve_ivp {m}']['tol']:g}" for m in ("RK45", "DOP853")))
    if recording is not None:
        print(f"recording one jump: {recording:.3f} s (target < 0.2 s)")
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
