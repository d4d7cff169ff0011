"""The JAX prototype of the kernel (the candidate not chosen), kept runnable for the comparison in
docs/speed.md.

The same reduced jump as :func:`biped.engine.kernel.integrate` (stance with the projection, flight with the gap
polynomials, the generated systems of ``biped/model/generated/scalar_*.py`` evaluated with ``jax.numpy``),
``jax.jit`` + ``jax.vmap`` in float64, the ``paper`` profile, and the step doubling of the error control
as two runs (dt and dt/2). ``vmap`` needs one trip count for every jump, so each loop runs the largest step
count of the batch with a zero step (h = 0) past a jump's own. Outcomes: the takeoff state and the foot's
horizontal distance. Measures compile time (and JAX's persistent compilation cache across processes), one
jump, 10,000 jumps, peak memory, and the gradient of the foot distance with respect to phi1 against a
finite difference.

JAX is not in environment.txt (the engine is Numba's). To run this, in a separate environment::

    python3 -m venv /tmp/jaxenv && /tmp/jaxenv/bin/pip install numpy==2.4.6 numba==0.68.1 jax==0.10.2 jaxlib==0.10.2
    /tmp/jaxenv/bin/python bench/jax_prototype.py [--jumps 10000]

(jax 0.10.2 is the newest release for Python 3.11.) It imports from ``biped`` only parameters, gap, phases,
kinematics' CoM coefficients and the sweep's sampling; gap and kinematics need Numba importable (they
decorate functions with it; nothing here compiles them).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def setup(cache_dir: str | None = None):
    import jax

    jax.config.update("jax_enable_x64", True)
    jax.config.update("jax_platforms", "cpu")
    if cache_dir:
        jax.config.update("jax_compilation_cache_dir", cache_dir)
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
        jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    return jax


def build(jax, params, ns_max: int, nf_max: int):
    """The jitted single jump ``jump(phi (3,), Ts, dt) -> outcomes (7,)`` with static trip counts."""
    import jax.numpy as jnp

    from biped.engine import phases
    from biped.model import gap
    from biped.model.kinematics import com_chain

    generated: dict = {}  # the two reduced systems' generated source, with jax.numpy's sin and cos
    for name in ("stance_reduced", "flight_reduced"):
        path = ROOT / "biped" / "model" / "generated" / f"scalar_{name}.py"
        source = path.read_text().replace("from math import cos, sin", "from jax.numpy import cos, sin")
        exec(compile(source, f"{path.name} (jax)", "exec"), generated)
    c = tuple(float(v) for v in params.model_constants)
    g = params.g
    K = com_chain(params).tolist()  # CoM from the ankle, per u_j

    def solve(entries):
        A = jnp.stack([jnp.asarray(e, dtype=jnp.float64) for e in entries[:9]]).reshape(3, 3)
        b = jnp.stack([jnp.asarray(e, dtype=jnp.float64) for e in entries[9:]])
        return jnp.linalg.solve(A, b)

    def acceleration(t, Ts):
        s = (t - 0.9 * Ts) / (0.1 * Ts)
        return jnp.where(s <= 0.0, 2.0 * g, g * s + 2.0 * g * (1.0 - s))

    def vertical_velocity(t, Ts):
        corner, width = 0.9 * Ts, 0.1 * Ts
        s = (t - corner) / width
        return jnp.where(t <= corner, 2.0 * g * t, 2.0 * g * corner + width * g * (s * s / 2.0 + 2.0 * (s - s * s / 2.0)))

    def stance_rates(t, x, Ts):
        a = solve(generated["stance_reduced"](tuple(x[:3]), tuple(x[3:]), acceleration(t, Ts), c))
        return jnp.concatenate([x[3:], a])

    def jump(phi, Ts, dt):
        corner = 0.9 * Ts
        n1 = jnp.maximum(1, jnp.ceil(corner / dt - 1e-9))
        n2 = jnp.maximum(1, jnp.ceil((Ts - corner) / dt - 1e-9))
        ns = n1 + n2

        def t_of(j):
            return jnp.where(j <= n1, corner * j / n1, corner + (Ts - corner) * (j - n1) / n2)

        def stance_step(j, x):
            t0, t1 = t_of(j), t_of(jnp.minimum(j + 1, ns))
            h = jnp.where(j < ns, t1 - t0, 0.0)
            k1 = stance_rates(t0, x, Ts)
            k2 = stance_rates(t0 + h / 2, x + h / 2 * k1, Ts)
            k3 = stance_rates(t0 + h / 2, x + h / 2 * k2, Ts)
            k4 = stance_rates(t0 + h, x + h * k3, Ts)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            rows = generated["flight_reduced"](tuple(x[:3]), 0.0, 0.0, c)
            w = phases.project_rates(x[3], x[4], x[5], *rows[3:9], vertical_velocity(t1, Ts))
            return jnp.concatenate([x[:3], jnp.stack(w)])

        x = jax.lax.fori_loop(0, ns_max, stance_step, jnp.concatenate([phi, jnp.zeros(3)]))
        th, w = x[:3], x[3:]
        ox = sum(K[j] * jnp.cos(th[j]) for j in range(3))
        oy = sum(K[j] * jnp.sin(th[j]) for j in range(3))
        vx = -sum(K[j] * jnp.sin(th[j]) * w[j] for j in range(3))
        vy = sum(K[j] * jnp.cos(th[j]) * w[j] for j in range(3))
        co = gap.coefficients(ox, oy, vx, vy, g, params.kappa_x, params.kappa_y)
        Tf = co[0]
        rx, ry = (co[2], 2 * co[3], 3 * co[4], 4 * co[5]), (co[7], 2 * co[8], 3 * co[9], 4 * co[10], 5 * co[11])
        nf = jnp.maximum(1, jnp.ceil(Tf / dt - 1e-9))

        def rates(tau, th):
            return solve(generated["flight_reduced"](tuple(th), gap.horner(rx, tau), gap.horner(ry, tau), c))

        def flight_step(j, th):
            tau = Tf * j / nf
            h = jnp.where(j < nf, Tf / nf, 0.0)
            k1 = rates(tau, th)
            k2 = rates(tau + h / 2, th + h / 2 * k1)
            k3 = rates(tau + h / 2, th + h / 2 * k2)
            k4 = rates(tau + h, th + h * k3)
            return th + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

        landing = jax.lax.fori_loop(0, nf_max, flight_step, th)
        distance = ox + vx * Tf - sum(K[j] * jnp.cos(landing[j]) for j in range(3))
        return jnp.stack([ox, oy, vx, vy, Tf, distance])

    return jax.jit(jump)


def step_counts(values, params, dt):
    """Largest stance and flight step counts of the batch at dt (the flight at the planned takeoff velocity)."""
    from biped.model.profiles import stance_steps, vertical_velocity

    ns = max(sum(stance_steps(float(Ts), dt)) for Ts in values["Ts"])
    nf = max(math.ceil(2 * vertical_velocity(float(Ts), float(Ts), params.g, 1.0) / params.g / dt) + 1
             for Ts in values["Ts"])
    return ns, nf


def first_call(cache: str) -> float:
    code = ("import sys, time; t = time.perf_counter(); sys.path.insert(0, %r); import jax_prototype as j; "
            "j.one_jump(%r); print(time.perf_counter() - t)") % (str(ROOT / "bench"), cache)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def one_jump(cache=None):
    """Configuration 1 at dt and dt/2 (a fresh process's first call: compile or load from the cache)."""
    jax = setup(cache)
    import jax.numpy as jnp

    from biped.model.parameters import Parameters

    p = Parameters()
    values = {"Ts": [p.Ts]}
    out = []
    for dt in (p.dt, p.dt / 2):
        f = build(jax, p, *step_counts(values, p, dt))
        out.append(f(jnp.array(p.initial_angles), p.Ts, dt).block_until_ready())
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--jumps", type=int, default=10_000)
    parser.add_argument("--output", type=Path, default=ROOT / "reports" / "bench_jax.json")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as cache:
        cold, warm = first_call(cache), first_call(cache)
    jax = setup()
    import jax.numpy as jnp
    import numpy as np

    from biped.model.parameters import Parameters
    from biped.analysis.sweep_sampling import sample

    p = Parameters()
    values = sample(args.jumps, 0)
    values = {k: v for k, v in values.items() if k in ("phi1", "phi2", "phi3", "Ts")}
    report = {"first_call_seconds": {"compile_empty_cache": cold, "load_filled_cache": warm}}
    # one jump (dt and dt/2), after the first call
    single = {}
    for dt in (p.dt, p.dt / 2):
        single[dt] = build(jax, p, *step_counts({"Ts": [p.Ts]}, p, dt))
        single[dt](jnp.array(p.initial_angles), p.Ts, dt).block_until_ready()
    start = time.perf_counter()
    for _ in range(10):
        for dt, f in single.items():
            outcome = f(jnp.array(p.initial_angles), p.Ts, dt).block_until_ready()
    report["one_jump_seconds"] = (time.perf_counter() - start) / 10
    report["config1_foot_horizontal_distance_dt_over_2"] = float(outcome[5])
    # the batch, vmapped
    phi = jnp.array(np.stack([values["phi1"], values["phi2"], values["phi3"]], axis=1))
    Ts = jnp.array(values["Ts"])
    batched = {}
    start = time.perf_counter()
    for dt in (p.dt, p.dt / 2):
        f = build(jax, p, *step_counts(values, p, dt))
        batched[dt] = jax.jit(jax.vmap(f, in_axes=(0, 0, None)))
        batched[dt](phi[:2], Ts[:2], dt).block_until_ready()
    report["batch_compile_seconds"] = time.perf_counter() - start
    start = time.perf_counter()
    results = [batched[dt](phi, Ts, dt).block_until_ready() for dt in (p.dt, p.dt / 2)]
    report["batch_seconds"] = time.perf_counter() - start
    report["batch_jumps"] = args.jumps
    report["batch_largest_estimate"] = float(jnp.nanmax(jnp.abs(results[0] - results[1])) * 16 / 15)
    report["peak_resident_memory_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    # exact gradient through the simulation against a central difference
    f = single[p.dt]
    distance = lambda phi1: f(jnp.array([phi1, p.phi2, p.phi3]), p.Ts, p.dt)[5]  # noqa: E731
    gradient = float(jax.grad(distance)(p.phi1))
    h = 1e-6
    difference = float((distance(p.phi1 + h) - distance(p.phi1 - h)) / (2 * h))
    start = time.perf_counter()
    jax.grad(distance)(p.phi1 + 1e-3).block_until_ready()
    report["gradient"] = {"d_distance_d_phi1": gradient, "central_difference": difference,
                          "grad_seconds_after_compile": time.perf_counter() - start}
    report["machine"] = {"jax": jax.__version__, "usable_cpus": len(os.sched_getaffinity(0)),
                         "load_average_at_end": os.getloadavg()}
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
