"""Command line: ``python -m biped jump ...``, ``python -m biped sweep ...``, ``python -m biped design ...``,
``python -m biped optimal ...`` and ``python -m biped robot ...`` (``--help`` for each).

The entry point: parses the command, runs it (:mod:`biped.cli.jump`, :mod:`biped.cli.sweep`) and
turns what went wrong into an exit status and one line (:mod:`biped.cli.args`).
"""

from __future__ import annotations

import argparse
import sys

from ..analysis import sweep
from ..errors import JumpError
from . import design as design_command
from . import jump as jump_command
from . import optimal as optimal_command
from . import robot as robot_command
from . import sweep as sweep_command
from .args import UsageError, WriteError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m biped", description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    jump_command.add_arguments(commands.add_parser("jump", help="simulate one jump and print its outcomes"))
    sweep_command.add_arguments(commands.add_parser("sweep", help="sample many jumps, simulate them, write one .npz",
                                                    description=sweep.__doc__.split("\n\n")[0]))
    design_command.add_arguments(commands.add_parser("design", help="search the safest jump of a given foot travel "
                                                     "(exit 3 when none is safe)"))
    optimal_command.add_arguments(commands.add_parser("optimal", help="the optimal jump by direct collocation: the "
                                                      "farthest, or the least effort for a distance (exit 3 when "
                                                      "not solved)", description=optimal_command.DESCRIPTION))
    robot_command.add_arguments(commands.add_parser("robot", help="lump a MuJoCo model into the four planar links and "
                                                    "print them", description=robot_command.DESCRIPTION))
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.command == "jump":
            try:
                return jump_command.run_jump(args)
            except KeyboardInterrupt:  # Ctrl-C: one line, as for any other stop (the set is old or new)
                print("python -m biped: interrupted", file=sys.stderr)
                return 130
        if args.command == "design":
            return design_command.run_design(args)
        if args.command == "optimal":
            try:
                return optimal_command.run_optimal(args)
            except KeyboardInterrupt:  # a solve of minutes: Ctrl-C ends it with one line, nothing written
                print("python -m biped: interrupted", file=sys.stderr)
                return 130
        if args.command == "sweep":
            return sweep_command.main(args)
        if args.command == "robot":
            return robot_command.run_robot(args)
    except UsageError as error:
        print(f"python -m biped: error: {error}", file=sys.stderr)
        return 2
    except (JumpError, WriteError) as error:
        print(f"python -m biped: {error}", file=sys.stderr)
        return 1
    return 0
