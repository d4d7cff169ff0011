"""``make bench``: the compiled kernel (one jump, 10,000 jumps), the body formulation and scipy's
solve_ivp on the same jumps, in one run; error control on everywhere the engine runs.

One process, one set of configurations (``biped.analysis.sweep_sampling.sample`` with the sweep's default
ranges and a fixed seed). Measured:

- ``kernel, one jump``: :func:`biped.engine.jump.simulate` (reduced) on configuration 1, after its first call;
  the first call's cost in a fresh process, with an empty Numba cache (compile) and with a filled one
  (load), each in a subprocess;
- ``kernel, batch``: :func:`biped.analysis.batch.simulate_batch` on ``--jumps`` configurations, on 1 thread and
  on every usable core (``numba.prange`` threads: the figure for 2 cores of one machine; the sweep's
  Dask runs one such call per task);
- ``body formulation``: :func:`biped.engine.jump.simulate` with ``formulation="body"`` (Python, 12 coordinates,
  the cross-check) on ``--slow-jumps`` of them;
- ``RK45``, ``DOP853``: ``scipy.integrate.solve_ivp`` on the same reduced equations (the kernel's compiled
  right-hand sides called from Python: eqs. 12-14 with the 3 x 3 solve in stance, eqs. 17-21 in flight),
  the stance split at the profile's corner, without the projection (solve_ivp has no place for it).
  Their tolerance "matching the engine's accuracy": the loosest rtol = atol in 1e-4, 1e-5, ... whose error
  against the engine at dt/16 on the first ``--calibration`` jumps is at most the engine's own;
- the work per RK4 step, counted in the generated source (flops; sincos calls, three per RK4 stage), and
  what a scalar C loop would take for it at the cost of a flop and of libm's sin/cos measured in this
  run (compiled loops, best of 5), against the kernel's measured time.

Writes ``reports/bench.json`` and prints a table.
"""

from __future__ import annotations

import argparse
import ast
import json
import math
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numba  # noqa: E402

from biped.engine import kernel# noqa: E402
from biped.analysis.batch import simulate_batch  # noqa: E402
from biped.errors import JumpError  # noqa: E402
from biped.engine.jump import simulate  # noqa: E402
from biped.engine.kernel_api import kernel_constants  # noqa: E402
from biped.model.kinematics import centre_of_mass  # noqa: E402
from biped.model.parameters import Parameters  # noqa: E402
from biped.model.profiles import CORNER, END_VALUE  # noqa: E402
from biped.engine.outcomes import OUTCOMES  # noqa: E402
from biped.analysis.sweep_sampling import sample  # noqa: E402

#: Outcomes whose differences measure accuracy (values at takeoff and landing: m, m/s, s).
ACCURACY = ("takeoff_com_x", "takeoff_com_y", "takeoff_com_velocity_x", "takeoff_com_velocity_y", "flight_time",
            "foot_horizontal_distance")


def jump_parameters(values: dict, k: int, **changes) -> Parameters:
    return Parameters().replace(**{name: (str(v[k]) if name == "profile" else float(v[k]))
                                   for name, v in values.items()}, **changes)


def first_call(cache: str) -> float:
    """Seconds from start of a fresh process to the end of its first jump, with Numba's cache in ``cache``."""
    code = ("import time; t = time.perf_counter(); from biped.engine.jump import simulate; simulate(); "
            "print(time.perf_counter() - t)")
    env = {**os.environ, "BIPED_NUMBA_CACHE": cache, "PYTHONPATH": str(ROOT)}
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


# -- solve_ivp on the reduced equations -----------------------------------------------------------
def solve_ivp_jump(params: Parameters, method: str, tol: float) -> tuple[dict, int]:
    """ACCURACY outcomes of one jump integrated by solve_ivp, and the right-hand side calls."""
    from scipy.integrate import solve_ivp

    c = tuple(float(v) for v in params.model_constants)
    k = kernel.reduced_constants(c)
    g, Ts, end = params.g, params.Ts, END_VALUE[params.profile]
    _, _, chain, body, _, _, _ = kernel_constants(params)
    calls = 0

    def stance(t, x):
        nonlocal calls
        calls += 1
        s, co = kernel._trig(x[0], x[1], x[2])
        a0, a1, a2, cond = kernel._stance_rates(s, co, x[3], x[4], x[5], t, Ts, g, end, k)
        if not cond < kernel.MAX_CONDITION:
            raise JumpError("singular stance", "stance", t)
        return [x[3], x[4], x[5], a0, a1, a2]

    x = np.array(list(params.initial_angles) + [0.0, 0.0, 0.0])
    for a, b in ((0.0, CORNER * Ts), (CORNER * Ts, Ts)):
        solution = solve_ivp(stance, (a, b), x, method=method, rtol=tol, atol=tol)
        if solution.status != 0:
            raise JumpError(solution.message, "stance", a)
        x = solution.y[:, -1]
    q, qd, qdd = np.zeros((1, 12)), np.zeros((1, 12)), np.zeros((1, 12))
    s, co = kernel._trig(x[0], x[1], x[2])
    kernel._fill(q, qd, qdd, 0, x[0], x[1], x[2], s, co, x[3], x[4], x[5], 0.0, 0.0, 0.0, chain, body)
    (ox, oy), (vx, vy) = centre_of_mass(q, params)[0], centre_of_mass(qd, params)[0]
    co = kernel.gap_coefficients(ox, oy, vx, vy, g, params.kappa_x, params.kappa_y)
    Tf = co[0]
    rx, ry = (co[2], 2 * co[3], 3 * co[4], 4 * co[5]), (co[7], 2 * co[8], 3 * co[9], 4 * co[10], 5 * co[11])

    def flight(tau, th):
        nonlocal calls
        calls += 1
        s, co = kernel._trig(th[0], th[1], th[2])
        w0, w1, w2, cond = kernel._flight_rates(s, co, kernel.horner(rx, tau), kernel.horner(ry, tau), k)
        if not cond < kernel.MAX_CONDITION:
            raise JumpError("singular flight", "flight", tau)
        return [w0, w1, w2]

    solution = solve_ivp(flight, (0.0, Tf), x[:3], method=method, rtol=tol, atol=tol)
    if solution.status != 0:
        raise JumpError(solution.message, "flight", Ts)
    th = solution.y[:, -1]
    kernel._fill(q, qd, qdd, 0, th[0], th[1], th[2], *kernel._trig(th[0], th[1], th[2]), *[0.0] * 6, chain, body)
    landing_offset = centre_of_mass(q, params)[0, 0]
    return {"takeoff_com_x": ox, "takeoff_com_y": oy, "takeoff_com_velocity_x": vx, "takeoff_com_velocity_y": vy,
            "flight_time": Tf, "foot_horizontal_distance": ox + vx * Tf - landing_offset}, calls


def solve_ivp_many(values, indices, method, tol):
    out = {n: np.full(len(indices), np.nan) for n in ACCURACY}
    calls, start = 0, time.perf_counter()
    for j, k in enumerate(indices):
        try:
            outcome, n = solve_ivp_jump(jump_parameters(values, k), method, tol)
        except JumpError:
            continue
        calls += n
        for name in ACCURACY:
            out[name][j] = outcome[name]
    return out, time.perf_counter() - start, calls


def largest_difference(a: dict, b: dict, names=ACCURACY) -> float:
    """Largest |a - b| over ``names``; inf where one failed (NaN) and the other did not."""
    worst = 0.0
    for n in names:
        x, y = np.asarray(a[n], dtype=float), np.asarray(b[n], dtype=float)
        if np.any(np.isnan(x) != np.isnan(y)):
            return float("inf")
        both = ~np.isnan(x)
        worst = max(worst, float(np.max(np.abs(x[both] - y[both]), initial=0.0)))
    return worst


# -- work per step ----------------------------------------------------------------------------------
def count_work(function_name: str) -> dict:
    """Flops (+ - * /, a power counted as its multiplications) in a generated function of the kernel's
    ``compact.py`` (its sines and cosines are arguments: the kernel computes them once per state)."""
    tree = ast.parse((ROOT / "biped" / "model" / "generated" / "compact.py").read_text())
    node = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == function_name)
    flops = 0
    for sub in ast.walk(node):
        if isinstance(sub, ast.BinOp):
            if isinstance(sub.op, ast.Pow) and isinstance(sub.right, ast.Constant):
                flops += max(1, int(abs(sub.right.value)) - 1)
            else:
                flops += 1
        elif isinstance(sub, ast.UnaryOp) and isinstance(sub.op, ast.USub):
            flops += 1
    return {"flops": flops, "sincos": 0}


def work_per_jump(steps_stance: int, steps_flight: int) -> dict:
    """Flops and sincos calls (a sine and a cosine of one angle) of one jump at one dt, from the generated
    source and the kernel's structure (biped/engine/kernel.py's integrate; the outcomes' summary not counted)."""
    stance, flight = count_work("stance_reduced"), count_work("flight_reduced")
    accel = count_work("flight_reduced_acceleration")
    solve3 = {"flops": 70, "sincos": 0}  # row scaling, adjugate, determinant, condition, 3 solutions
    state = {"flops": 6, "sincos": 3}  # a stage's state (3 angles) and their sines and cosines
    project = {"flops": 33 + flight["flops"], "sincos": 0}  # the rows of flight_reduced + 33
    fill = {"flops": 60, "sincos": 0}  # body coordinates of one sample (the state's sines and cosines)
    per = lambda *parts: {k: sum(p[k] for p in parts) for k in ("flops", "sincos")}  # noqa: E731
    stance_step = per(*[stance, solve3, state] * 4, project, fill, {"flops": 40, "sincos": 0})  # + RK4 updates
    flight_step = per(*[flight, solve3, state] * 4, accel, solve3, fill, {"flops": 90, "sincos": 0})
    total = {k: steps_stance * stance_step[k] + steps_flight * flight_step[k] for k in stance_step}
    return {"stance_step": stance_step, "flight_step": flight_step, "jump": total,
            "generated": {"stance_reduced": stance, "flight_reduced": flight, "flight_reduced_acceleration": accel}}


@numba.njit(cache=False)
def _sincos_loop(n, x):
    total = 0.0
    for i in range(n):  # three independent angles per iteration, as the kernel's stages have
        a, b, c = x + 1e-3 * i, x - 2e-3 * i, 0.5 * x + 1e-3 * i
        total += math.sin(a) + math.cos(a) + math.sin(b) + math.cos(b) + math.sin(c) + math.cos(c)
    return total


@numba.njit(cache=False)
def _flop_loop(n, x):
    a, b, c, d = x, 2.0 * x, 3.0 * x, 4.0 * x
    for _ in range(n):  # four independent multiply-add chains (a scalar core's instruction-level parallelism)
        a, b, c, d = a * 0.999 + 1e-3, b * 0.999 + 1e-3, c * 0.999 + 1e-3, d * 0.999 + 1e-3
    return a + b + c + d


def unit_costs() -> dict:
    """Measured here: seconds per sincos call (libm's, three independent angles at a time) and per flop
    (scalar, four independent chains), each the best of 5 process-time runs."""
    _sincos_loop(10, 0.1), _flop_loop(10, 0.1)
    best = {"sincos": math.inf, "flop": math.inf}
    for _ in range(5):
        start = time.process_time()
        _sincos_loop(2_000_000, 0.1)
        best["sincos"] = min(best["sincos"], (time.process_time() - start) / 6e6)
        start = time.process_time()
        _flop_loop(10_000_000, 0.1)
        best["flop"] = min(best["flop"], (time.process_time() - start) / 8e7)
    return best


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--jumps", type=int, default=10_000, help="configurations for the batch")
    parser.add_argument("--slow-jumps", type=int, default=20, help="of those, run by the Python methods")
    parser.add_argument("--calibration", type=int, default=10, help="of those, used to choose solve_ivp's tolerance")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", type=Path, default=ROOT / "reports" / "bench.json")
    args = parser.parse_args(argv)
    values = sample(args.jumps, args.seed)
    report = {"methods": {}}
    methods = report["methods"]
    cores = len(os.sched_getaffinity(0))

    print("bench: first call in a fresh process (empty cache, then filled cache)", file=sys.stderr)
    with tempfile.TemporaryDirectory() as cache:
        cold, warm = first_call(cache), first_call(cache)
    report["first_call_seconds"] = {"compile_empty_cache": cold, "load_filled_cache": warm}

    print("bench: one jump", file=sys.stderr)
    simulate()
    times = []
    for _ in range(30):
        start = time.perf_counter()
        one = simulate()
        times.append(time.perf_counter() - start)
    one_jump = float(np.median(times))
    methods["kernel, one jump (simulate)"] = {"jumps": 1, "seconds": one_jump, "jumps_per_second": 1 / one_jump,
                                              "rk4_steps": one.integration_error["rk4_steps"]}

    print("bench: batch", file=sys.stderr)
    simulate_batch(Parameters(), **{k: v[:20] for k, v in values.items()})  # the parallel kernel's first call
    results = {}
    for threads in sorted({1, cores}):
        numba.set_num_threads(threads)
        start = time.perf_counter()
        results[threads] = simulate_batch(Parameters(), **values)
        seconds = time.perf_counter() - start
        methods[f"kernel, batch, {threads} thread{'s' if threads > 1 else ''}"] = {
            "jumps": args.jumps, "seconds": seconds, "jumps_per_second": args.jumps / seconds}
    numba.set_num_threads(cores)
    result = results[1]
    assert all(np.array_equal(results[cores].outcomes[n], result.outcomes[n], equal_nan=True) for n in OUTCOMES)
    report["batch"] = {"failed": {str(c): int(k) for c, k in zip(*np.unique(result.failure[~result.ok],
                                                                             return_counts=True))},
                       "refined": int(np.sum(result.ok & (result.dt_used < Parameters().dt))),
                       "largest_integration_error": float(np.nanmax(result.integration_error[result.ok])),
                       "rk4_steps_per_jump_at_dt": int(methods["kernel, one jump (simulate)"]["rk4_steps"] / 3)}
    report["peak_resident_memory_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024

    slow = np.flatnonzero(result.ok)[:args.slow_jumps]
    engine = {n: result.outcomes[n][slow] for n in ACCURACY}
    print("bench: body formulation (Python)", file=sys.stderr)
    start = time.perf_counter()
    for k in slow[:5]:
        simulate(jump_parameters(values, k), "body")
    seconds = (time.perf_counter() - start) / min(5, len(slow))
    methods["body formulation (Python), one jump"] = {"jumps": 1, "seconds": seconds, "jumps_per_second": 1 / seconds}

    print("bench: accuracy (reference: the kernel at dt/16)", file=sys.stderr)
    fine = simulate_batch(Parameters(dt=Parameters().dt / 16), **{k: v[slow] for k, v in values.items()})
    reference = {n: fine.outcomes[n] for n in ACCURACY}
    calibration = slice(0, args.calibration)
    engine_error = largest_difference({n: v[calibration] for n, v in engine.items()},
                                      {n: v[calibration] for n, v in reference.items()})
    report["engine_error_to_dt_over_16"] = largest_difference(engine, reference)
    for method in ("RK45", "DOP853"):
        print(f"bench: solve_ivp {method}", file=sys.stderr)
        tried = []
        for k in range(4, 14):
            tol = 10.0 ** -k
            outcome, _, _ = solve_ivp_many(values, slow[calibration], method, tol)
            error = largest_difference(outcome, {n: v[calibration] for n, v in reference.items()})
            tried.append({"tol": tol, "error": error})
            if error <= engine_error:
                break
        outcome, seconds, calls = solve_ivp_many(values, slow, method, tol)
        methods[f"solve_ivp {method}"] = {"jumps": len(slow), "seconds": seconds, "jumps_per_second": len(slow) / seconds,
                                          "tol": tol, "error_to_reference": largest_difference(outcome, reference),
                                          "rhs_calls_per_jump": calls / len(slow), "tolerances_tried": tried}

    steps_stance = int(one.takeoff_index)
    steps_flight = len(one.t) - 1 - steps_stance
    work = work_per_jump(steps_stance, steps_flight)
    doubling = 3  # the jump at dt and at dt/2
    flops, trig = doubling * work["jump"]["flops"], doubling * work["jump"]["sincos"]
    unit = unit_costs()  # a scalar C loop doing this work: libm's sincos and scalar flops as measured here
    c_estimate = flops * unit["flop"] + trig * 2 * unit["sincos"]
    report["work"] = {**work, "with_error_control": {"flops": flops, "sincos": trig},
                      "seconds_per_sin_or_cos": unit["sincos"], "seconds_per_flop": unit["flop"],
                      "scalar_c_estimate_seconds": c_estimate,
                      "kernel_seconds_same_jump": one_jump}  # the counted jump is the one-jump row's
    base = methods["body formulation (Python), one jump"]["jumps_per_second"]
    for entry in methods.values():
        entry["speedup_vs_body"] = entry["jumps_per_second"] / base
    report["configurations"] = {"seed": args.seed, "jumps": args.jumps, "slow_jumps": len(slow),
                                "ranges": "biped.analysis.sweep_sampling.DEFAULT_RANGES", "dt": Parameters().dt, "tol": Parameters().tol}
    report["machine"] = {"cpus": os.cpu_count(), "usable_cpus": cores, "python": platform.python_version(),
                         "numpy": np.__version__, "numba": numba.__version__, "load_average_at_end": os.getloadavg()}
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(report, indent=2) + "\n")

    print(f"\n{'method':<40} {'jumps':>6} {'ms/jump':>9} {'vs body':>9}")
    for name, entry in methods.items():
        print(f"{name:<40} {entry['jumps']:>6} {1e3 / entry['jumps_per_second']:>9.3f} {entry['speedup_vs_body']:>8.0f}x")
    print(f"first call: {cold:.1f} s compiling (empty cache), {warm:.2f} s with the cache filled")
    print(f"engine error vs dt/16 (takeoff/landing outcomes): {report['engine_error_to_dt_over_16']:.1e}; solve_ivp "
          "tolerances: " + ", ".join(f"{m} {methods[f'solve_ivp {m}']['tol']:g}" for m in ("RK45", "DOP853")))
    print(f"work per jump with error control: {flops:.3g} flops, {trig:.3g} sincos (measured: "
          f"{unit['flop'] * 1e9:.2f} ns a flop, {unit['sincos'] * 1e9:.1f} ns a sin or cos); scalar C estimate "
          f"{c_estimate * 1e3:.3f} ms (RK4 steps only), kernel {one_jump * 1e3:.3f} ms (all of simulate)")
    print(f"peak resident memory {report['peak_resident_memory_mb']:.0f} MB; wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
