"""The ``optimal`` command: ``python -m biped optimal [--robot NAME] [--distance D] [--limits NAME] [--no-robust]
[--nodes NS,NF,NL] [--starts N] [--processes P] [--landing-grf MG] [--out F.npz]``.

The optimal jump by direct collocation, as notebook 9 computes it (:mod:`biped.analysis.collocation.bound`):
the farthest jump from the safe 0.50 m jump, or with ``--distance`` the least effort for that foot travel,
solved from the farthest; ``--starts N``: the farthest jump is the best of the first N fixed starts
(:mod:`biped.analysis.collocation.starts`), each start's travel, iterations and status printed; ``--robot h1``:
the lumped Unitree H1's bound under its own limits, from its crouch (:mod:`biped.robots.optimal`). Prints the
solver's status and the jump; ``--out`` writes the solution's arrays
and the solver's status as one ``.npz``, whole or not at all. Every value is checked before the solve.
Exit status: 0 solved, 3 not converged (or the distance out of reach), 2 a bad value, 1 a failed write.
"""

from __future__ import annotations

import argparse
import json
import math
import re
from pathlib import Path

import numpy as np

from ..errors import shorten
from ..io.outputs import OutputError, check_output, shown_path
from .args import UsageError, WriteError, add_robot_arguments, parse_number, robot_and_limits

#: The fixed starts there are (biped.analysis.collocation.starts.MAX_STARTS; a test holds the two equal).
MAX_STARTS = 8

#: The failing checks named in the summary (biped.analysis.checks' flags).
CHECK_FLAGS = ("unilateral_contact", "friction_ok", "zmp_inside_support", "above_ground", "joint_limits_ok",
               "grf_ok", "torque_ok", "speed_ok", "power_ok")

#: The most intervals per phase ``--nodes`` takes (the default mesh has 12-18).
MAX_NODES = 100

_NODES = re.compile(r"\+?[0-9]+", re.ASCII)

#: What ``--help`` says above the options.
DESCRIPTION = ("The optimal jump by direct collocation, as notebook 9 computes it: the farthest jump from the safe "
               "0.50 m jump of docs/safe-jump.md, or with --distance the least effort for that foot travel, solved "
               "from the farthest. Every value is checked before the solve. Exit status: 0 solved, 3 not converged "
               "(or the distance out of reach), 2 a bad value (nothing written), 1 a failed write.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``optimal`` subcommand's options."""
    parser.add_argument("--distance", metavar="D",
                        help="foot travel, m: the least-effort jump of that travel (solved from the farthest "
                             "jump, as notebook 9 does); omitted: the farthest jump")
    add_robot_arguments(parser, "the limits the jump is solved under", "; h1 is solved in stages from its crouch")
    parser.add_argument("--robust", action=argparse.BooleanOptionalAction, default=True,
                        help="the margins a perturbed robot's feedback needs (ROBUST) and a rest with the CoM "
                             "within 5 cm of the foot centre, as notebook 9 (default); --no-robust: the checks' "
                             "margins only (the bound on the paper's family)")
    parser.add_argument("--nodes", default="16,12,18", metavar="NS,NF,NL",
                        help="collocation intervals per phase: stance, flight, landing (default 16,12,18; "
                             "4,4,5 is a coarse mesh that solves in a minute)")
    parser.add_argument("--starts", default="1", metavar="N",
                        help=f"the farthest jump as the best of the first N of {MAX_STARTS} fixed starts (the safe "
                             "jump, then seeded perturbations of it; docs/optimal.md), solved in parallel "
                             "(default 1: the safe jump alone)")
    parser.add_argument("--processes", metavar="P",
                        help="processes for --starts (default: one per usable core, at most one per start; "
                             "the answer is the same for any number)")
    parser.add_argument("--landing-grf", metavar="MG",
                        help="the landing's vertical ground force planned under this ceiling, in m g (at most "
                             "the limits' max_grf, e.g. 2.5-3 under paper_scale's 3.5; default: the margins' share "
                             "of max_grf)")
    parser.add_argument("--out", metavar="F.npz",
                        help="write the solution's arrays and the solver's status (iterations, converged, "
                             "constraint violation, travel) to F.npz, in a folder that exists")

    def one_line_error(message):  # argparse's usage block would hide the one line that matters
        parser.exit(2, f"{parser.prog}: error: {message}\n")

    parser.error = one_line_error


def parse_distance(text) -> float | None:
    """``--distance`` as a positive, finite number of metres (None if not given)."""
    if text is None:
        return None
    value = parse_number(text, "--distance")
    if not (math.isfinite(value) and value > 0):
        raise UsageError(f"--distance: {shorten(text)} must be a positive distance, m")
    return value


def parse_count(text, name: str, top: int | None = None) -> int | None:
    """``--starts`` or ``--processes``: a whole number from 1 (to ``top``); None if not given."""
    if text is None:
        return None
    if not (isinstance(text, str) and _NODES.fullmatch(text.strip())) or int(text) < 1:
        raise UsageError(f"--{name}: {shorten(repr(text))} must be a whole number from 1"
                         + (f" to {top}" if top else ""))
    if top is not None and int(text) > top:
        raise UsageError(f"--{name}: {shorten(text)} is more than the {top} there are")
    return int(text)


def parse_landing_grf(text) -> float | None:
    """``--landing-grf MG``: a positive, finite force in m g (None if not given)."""
    if text is None:
        return None
    value = parse_number(text, "--landing-grf")
    if not (math.isfinite(value) and value > 0):
        raise UsageError(f"--landing-grf: {shorten(text)} must be a positive force, m g")
    return value


def parse_nodes(text: str) -> tuple:
    """``--nodes NS,NF,NL``: three whole numbers from 2 to :data:`MAX_NODES`."""
    parts = text.split(",") if isinstance(text, str) else []
    if len(parts) != 3 or not all(_NODES.fullmatch(p.strip()) for p in parts):
        raise UsageError(f"--nodes: {shorten(repr(text))} must be three whole numbers, e.g. 16,12,18")
    nodes = tuple(int(p) for p in parts)
    if not all(2 <= n <= MAX_NODES for n in nodes):
        raise UsageError(f"--nodes: {shorten(text)}: each must be from 2 to {MAX_NODES}")
    return nodes


def parse_out(text) -> Path | None:
    """``--out F.npz``: a file name ending in .npz in a folder that exists and can be written (checked
    now, so that a solve of minutes is not lost to a typo)."""
    if text is None:
        return None
    path = Path(text)
    if text.strip() == "" or path.name in ("", ".", "..") or path.suffix != ".npz":
        raise UsageError(f"--out: {shown_path(text)} must be a file name ending in .npz")
    if not path.parent.is_dir():
        raise UsageError(f"--out: the folder {shown_path(path.parent)} does not exist")
    try:
        return check_output(path.parent, [path.name]) / path.name
    except OutputError as error:
        raise UsageError(f"--out: {error}") from None


def parse_problems(args):
    """The problems to solve (:func:`biped.analysis.collocation.bound.problems`) from the options, each
    checked against the robot (a margin the preset leaves no room for is refused before the solve)."""
    from ..analysis.collocation.transcription import bounds
    from ..analysis.limits import preset
    from ..robots import optimal

    distance = parse_distance(args.distance)
    chosen, limits_name = robot_and_limits(args)
    name = chosen.name
    try:
        limits = preset(limits_name)
    except ValueError as error:
        raise UsageError(f"--{error}") from None
    nodes = parse_nodes(args.nodes)
    landing_grf = parse_landing_grf(args.landing_grf)
    params = optimal.parameters(name)
    stages = optimal.problems(name, distance, limits=limits, robust=args.robust, nodes=nodes, landing_grf=landing_grf)
    for problem in stages:
        try:
            bounds(params, problem)
        except ValueError as error:
            option = "--landing-grf" if str(error).startswith("landing_grf") else f"--limits {limits_name}"
            raise UsageError(f"{option}: {error}") from None
    return params, stages


def run_optimal(args) -> int:
    from ..robots import optimal

    params, stages = parse_problems(args)
    chosen, limits_name = robot_and_limits(args)
    name = chosen.name
    starts = parse_count(args.starts, "starts", MAX_STARTS)
    if name != "paper" and starts != 1:
        raise UsageError(f"--starts: the fixed starts are the paper's body's; --robot {name} has one start")
    processes = parse_count(args.processes, "processes")
    out = parse_out(args.out)
    source = optimal.start(name)[2] if starts == 1 else f"the best of {starts} starts"
    print(f"robot {chosen.name}, judged by the {limits_name} limits", flush=True)
    print(f"solving {describe(stages[-1])} on a {'/'.join(map(str, stages[0].nodes))} mesh from {source}",
          flush=True)
    solutions = optimal.solve(name, stages, starts=starts, processes=processes)
    if starts > 1:
        print(format_starts(solutions[0].solver))
    violations = []
    for problem, solution in zip(stages, solutions):
        violations.append(violation(params, problem, solution))
        print(format_solution(describe(problem), solution, violations[-1], check(params, problem, solution)))
    if len(solutions) < len(stages):  # the distance is beyond the farthest jump
        print(f"no jump of {stages[-1].travel:g} m within these limits: the farthest reaches "
              f"{solutions[-1].travel:.4f} m")
        return 3
    if out is not None:
        write(out, stages[-1], solutions[-1], violations[-1])
        print(f"wrote {shown_path(out)}")
    return 0 if solutions[-1].converged else 3


def format_starts(solver: dict) -> str:
    """One line per start (travel, iterations, status) and the best's, with how many starts reached it."""
    lines = [f"  start {k} ({r['label']}): travel {r['travel']:.6f} m, {r['iterations']} iterations, {r['status']}"
             for k, r in enumerate(solver["starts"])]
    lines.append(f"best: {solver['start']}, reached by {solver['agree']} of {len(solver['starts'])} starts "
                 "(travel within 1e-6 m)")
    return "\n".join(lines)


def describe(problem) -> str:
    return "the farthest jump" if problem.objective == "travel" else f"the least effort for {problem.travel:g} m"


def violation(params, problem, solution) -> float:
    """The largest constraint violation at the solution (the program built again and evaluated)."""
    from ..analysis.collocation.transcription import constraint_violation

    return constraint_violation(params, problem, solution)


def check(params, problem, solution) -> dict | None:
    """The checks of the solution resampled at dt (:func:`biped.analysis.checks.check_jump`), None if
    the solve did not converge (a stopped iterate is no jump)."""
    from ..analysis.checks import check_jump
    from ..analysis.collocation.reading import trajectory

    return check_jump(trajectory(solution, params), problem.limits) if solution.converged else None


def format_solution(label: str, solution, constraint_violation: float, checks: dict | None) -> str:
    """A few lines: the solver's status, the travel, phases and effort, the checks' verdict."""
    s = solution.solver
    lines = [f"{label}: {'converged' if solution.converged else 'NOT CONVERGED'} ({s['status']}), "
             f"{s['iterations']} iterations, {s['seconds']:.1f} s; constraint violation {constraint_violation:.1e}",
             f"  travel {solution.travel:.4f} m; phases {', '.join(f'{d:.3f}' for d in solution.durations)} s "
             f"(stance, flight, landing); effort {solution.effort:.4f} s"]
    if checks is not None:
        failed = [k for k in CHECK_FLAGS if k in checks and not checks[k]]
        lines.append(f"  checks resampled at dt: {'pass' if checks['ok'] else 'FAIL: ' + ', '.join(failed)}")
    return "\n".join(lines)


def write(path: Path, problem, solution, constraint_violation: float) -> None:
    """The solution's arrays (:data:`biped.analysis.collocation.solution.ARRAYS`, durations, travel,
    effort) and the solver's status (converged, iterations, constraint_violation, status, objective,
    seconds; ``solver`` and ``problem`` as JSON text) to ``path``, whole or not at all."""
    from ..analysis.collocation.solution import ARRAYS
    from ..io.files import write_npz

    s = solution.solver
    arrays = {**{k: getattr(solution, k) for k in ARRAYS}, "durations": np.array(solution.durations),
              "travel": np.float64(solution.travel), "effort": np.float64(solution.effort),
              "converged": np.bool_(solution.converged), "iterations": np.int64(s["iterations"]),
              "constraint_violation": np.float64(constraint_violation), "status": np.str_(s["status"]),
              "objective": np.float64(s["objective"]), "seconds": np.float64(s["seconds"]),
              "solver": np.str_(json.dumps(s)), "problem": np.str_(json.dumps(problem.as_dict()))}
    try:
        write_npz(path, arrays)
    except OutputError as error:  # the folder changed since the check
        raise UsageError(f"--out: {error}") from None
    except OSError as error:
        raise WriteError(f"--out: could not write {shown_path(path)} ({error.strerror or error}); "
                         "any previous file is kept") from None
