"""Solve the farthest jump (biped.analysis.collocation) from the safe 0.50 m jump of docs/safe-jump.md and
judge it: the checks resampled at dt, the defects, the time. Usage:
    python bench/optimal_solve.py OUT.json [nodes_s nodes_f nodes_l] [objective]
"""

import json
import sys
import time

import numpy as np

from types import SimpleNamespace

from biped.analysis.collocation import bound as _bound
from biped.analysis.collocation import guess as _guess
from biped.analysis.collocation import problem as _problem
from biped.analysis.collocation import reading as _reading
from biped.analysis.collocation import solution as _solution
from biped.analysis.collocation import solve as _solve
from biped.analysis.checks import check_jump
from biped.engine.jump import simulate
from biped.engine.landing import LandingPlan
from biped.model.parameters import Parameters

SAFE, SAFE_PLAN = _bound.SAFE_JUMP, _bound.SAFE_PLAN  # notebook 9's start (docs/safe-jump.md)

# the collocation's names this script uses, under one prefix
op = SimpleNamespace(H1=_problem.H1, Problem=_problem.Problem, guess_from_trajectory=_guess.guess_from_trajectory,
                     guess_from_solution=_guess.guess_from_solution, Solution=_solution.Solution,
                     solve_staged=_solve.solve_staged, trajectory=_reading.trajectory, defects=_reading.defects,
                     active_constraints=_reading.active_constraints)

FAILED = ("unilateral_contact", "friction_ok", "zmp_inside_support", "above_ground", "joint_limits_ok",
          "grf_ok", "torque_ok", "speed_ok", "power_ok")


def main():
    out = sys.argv[1]
    nodes = tuple(int(x) for x in sys.argv[2:5]) if len(sys.argv) >= 5 else op.Problem().nodes
    objective = sys.argv[5] if len(sys.argv) >= 6 else "travel"
    safe = simulate(Parameters.configuration(1, **SAFE), landing=LandingPlan(**SAFE_PLAN))
    params = Parameters.configuration(1)
    guess = op.guess_from_trajectory(safe, label="safe_0.50")
    durations = json.loads(sys.argv[6]) if len(sys.argv) >= 7 else op.Problem().durations
    max_iter = int(sys.argv[7]) if len(sys.argv) >= 8 else op.Problem().max_iter
    problem = op.Problem(objective=objective, travel=1.0 if objective == "effort" else None, nodes=nodes,
                         durations=tuple(map(tuple, durations)), max_iter=max_iter)
    start = time.process_time()
    if len(sys.argv) >= 9:  # warm start from an earlier answer of this script
        guess = op.guess_from_solution(op.Solution.from_dict(json.load(open(sys.argv[8]))["solution"]))
    sol = op.solve_staged(params, problem, guess, start_travel=None)
    cpu = time.process_time() - start
    r = op.trajectory(sol, params)
    c = check_jump(r, op.H1)
    d = op.defects(sol, params)
    rec = {"nodes": nodes, "solver": sol.solver, "cpu": cpu, "travel": sol.travel, "durations": sol.durations,
           "checks_ok": c["ok"], "failed": [k for k in FAILED if not c[k]],
           "checks": {k: v for k, v in c.items() if isinstance(v, (int, float, bool))}, "defects": d,
           "solution": sol.as_dict()}
    json.dump(rec, open(out, "w"), default=float)
    print(json.dumps({k: rec[k] for k in ("nodes", "cpu", "travel", "durations", "checks_ok", "failed")}, default=float))
    print("solver", {k: sol.solver[k] for k in ("converged", "status", "iterations", "seconds")})
    print("checks", {k: round(v, 4) for k, v in rec["checks"].items() if isinstance(v, float)})
    if sol.converged:
        print("active", op.active_constraints(sol, params, problem))
    print("defects", d["max_position"], d["max_rate"], {k: v["max_position"] for k, v in d["by_phase"].items()})


if __name__ == "__main__":
    main()
