"""The ``design`` command: ``python -m biped design --distance D [--obstacle H] [--robot NAME] [--limits NAME]
[--simulations N]``.

:func:`biped.analysis.design.design` for the target on the body of ``--robot`` (:mod:`biped.robots.registry`;
judged by default by its own limit preset), its search bounded by a count of whole simulations
(``--simulations``, the API's default :data:`biped.analysis.design.SIMULATIONS`; the answer is the same on
every machine) or, when asked, by wall time (``--budget SECONDS``, whose answer depends on the machine),
cached by its inputs and the designer's source
(:func:`biped.io.cache.cached`, folder ``--cache``; the key holds the robot's name and its whole body), its
answer printed: safe or not, the margin and the limit that binds, the parameters and the landing plan, and
the robot and limits it belongs to.
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

from ..analysis.design import SAMPLES, SIMULATIONS
from .args import UsageError, add_robot_arguments, count, parse_number, robot_and_limits, robot_line

#: Where the answers are kept unless ``--cache`` says otherwise.
DEFAULT_CACHE = Path(os.environ.get("BIPED_DESIGN_CACHE", Path.home() / ".cache" / "biped-design"))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--distance", required=True, metavar="D", help="foot travel to reach, m")
    parser.add_argument("--obstacle", default="0", metavar="H",
                        help="height of a thin wall half way, m, that the foot must clear (default 0: none)")
    add_robot_arguments(parser, "the limits the answer must keep", "; h1 starts from its standing crouch H1_CROUCH")
    bound = parser.add_mutually_exclusive_group()
    bound.add_argument("--simulations", type=count, metavar="N",
                       help=f"whole simulations of the search (default {SIMULATIONS}): a count, so that the answer "
                            "does not depend on the machine")
    bound.add_argument("--budget", metavar="SECONDS",
                       help="bound the search by wall time instead (the answer then depends on the machine's speed)")
    parser.add_argument("--samples", type=count, default=SAMPLES, help=f"candidates screened (default {SAMPLES})")
    parser.add_argument("--seed", type=count, default=0, help="seed of the candidates (default 0)")
    parser.add_argument("--family", default="torso", choices=("torso", "paper"),
                        help="the landing searched: torso (the torso-pitch landing, default) or paper "
                             "(ZMP at the foot centre, H_cm = 0)")
    parser.add_argument("--cache", default=str(DEFAULT_CACHE),
                        help=f"folder of the stored answers (default {DEFAULT_CACHE}; '' for none)")


def run_design(args) -> int:
    from ..analysis import design as designer
    from ..analysis.limits import preset
    from ..io.cache import cached
    from ..model.parameters import Parameters
    from ..robots.registry import robot_parameters

    D = parse_number(args.distance, "distance")
    H = parse_number(args.obstacle, "obstacle")
    budget = None if args.budget is None else parse_number(args.budget, "budget")
    simulations = SIMULATIONS if args.simulations is None and budget is None else args.simulations
    chosen, limits_name = robot_and_limits(args)
    try:
        limits = preset(limits_name)
    except ValueError as error:
        raise UsageError(f"--{error}") from None
    for name, value, ok, wanted in (("distance", D, 0 < D < math.inf, "positive and finite, m"),
                                    ("obstacle", H, 0 <= H < math.inf, ">= 0 and finite, m"),
                                    ("budget", budget, budget is None or 0 < budget < math.inf,
                                     "positive and finite, s"),
                                    ("simulations", simulations, simulations is None or simulations > 0, "positive"),
                                    ("samples", args.samples, args.samples > 0, "positive")):
        if not ok:
            raise UsageError(f"--{name}: {value!r} must be {wanted}")
    base = None if chosen.name == "paper" else robot_parameters(chosen.name)  # paper: the designer's default
    key = {"D": D, "H": H, "limits": limits.as_dict(), "simulations": simulations, "budget": budget,
           "samples": args.samples, "seed": args.seed, "family": args.family, "robot": chosen.name,
           "body": (Parameters() if base is None else base).as_dict()}
    stem = "design_" + ("" if chosen.name == "paper" else f"{chosen.name}_")  # the paper's files keep their name
    file_name = f"{stem}D{D:g}_H{H:g}_{limits_name}_s{args.seed}_{args.family}"
    row = cached(args.cache, file_name, key,
                 lambda: designer.design(D, obstacle=H, limits=limits, base=base, simulations=simulations,
                                         budget=budget, samples=args.samples, seed=args.seed,
                                         family=args.family).row(),
                 modules=["biped.analysis.design", "biped.engine.torso_landing"])
    print(format_design(row))
    print(robot_line(chosen, limits_name))
    return 0 if row["feasible"] else 3


def format_design(row: dict) -> str:
    """The answer in a few lines."""
    lines = [("SAFE: " if row["feasible"] else "NOT SAFE: ") + row["message"],
             f"screened {row['screened']}, {row['reaching']} reach it by the screen, {row['simulated']} simulated, "
             f"{row['seconds']:.1f} s"]
    if row.get("parameters"):
        p = row["parameters"]
        lines.append("parameters: " + ", ".join(f"{k}={p[k]:.4g}" if isinstance(p[k], float) else f"{k}={p[k]}"
                                                for k in ("phi1", "phi2", "phi3", "Ts", "profile", "kappa_y", "kappa_x")))
        names = ("touchdown_height", "drop", "rise", "rise_time", "torso", "touchdown_offset", "settle_time",
                 "torso_time")  # the last four: the torso-pitch landing's (absent from the other's plan)
        plan = row["plan"]
        lines.append("landing: " + ", ".join(f"{k}={plan[k]:.4g}" if isinstance(plan[k], float) else f"{k}={plan[k]}"
                                             for k in names if plan.get(k) is not None))
        lines.append(f"travel {row['travel']:.3f} m, flight {row['flight_time']:.3f} s, margin {row['margin']:.3f} "
                     f"(binds: {row['binding']})")
        worst = sorted(row["margins"].items(), key=lambda kv: kv[1])[:4]
        lines.append("closest limits: " + ", ".join(f"{k} {v:.3f}" for k, v in worst))
    return "\n".join(lines)
