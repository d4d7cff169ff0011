"""Command line: ``python -m biped jump --config 1 [--set NAME=VALUE ...] [--output DIR]``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import JumpError
from .parameters import CONFIGURATIONS, Parameters
from .results import jump_record, write_json, write_npz


class UsageError(Exception):
    """A bad value on the command line: exit status 2 with a one-line message."""


def parse_assignment(text: str) -> tuple[str, object]:
    """``NAME=VALUE`` -> (name, value); numbers become floats, ``profile`` stays a string."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise UsageError(f"--set {text!r}: expected NAME=VALUE")
    if name not in Parameters.names():
        raise UsageError(f"{name}: unknown parameter (known: {' '.join(Parameters.names())})")
    if name == "profile":
        return name, value
    try:
        return name, float(value)
    except ValueError:
        raise UsageError(f"{name}: {value!r} is not a number") from None


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m biped", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    jump = commands.add_parser("jump", help="simulate one jump and print its outcomes")
    jump.add_argument("--config", default="1", help="the paper's initial configuration: 1 or 2 (default 1)")
    jump.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                      help="change a parameter (several allowed), e.g. --set Ts=0.25 --set profile=zero-force")
    jump.add_argument("--formulation", choices=("reduced", "body"), default="reduced",
                      help="joint angles (fast, default) or the paper's 12 body coordinates")
    jump.add_argument("--output", type=Path,
                      help="also write DIR/<name>.npz (t, q, qd, phase, torque, grf), DIR/<name>.json "
                           "(parameters, outcomes, checks, peak torques) and DIR/<name>.rrd (Rerun)")
    jump.add_argument("--name", help="file name stem in DIR (default: config1, config2)")

    def one_line_error(message):  # argparse's usage block would hide the one line that matters
        jump.exit(2, f"{jump.prog}: error: {message}\n")

    jump.error = one_line_error
    from . import sweep  # its options and the documented default ranges

    sweep.add_arguments(commands.add_parser("sweep", help="sample many jumps, simulate them, write one .npz",
                                            description=sweep.__doc__.split("\n\n")[0]))
    return parser


def jump_parameters(args) -> Parameters:
    config = args.config if str(args.config).startswith("config") else f"config{args.config}"
    if config not in CONFIGURATIONS:
        raise UsageError(f"config: unknown configuration {args.config!r}; expected 1 or 2")
    changes = dict(parse_assignment(text) for text in args.set)
    try:
        return Parameters.configuration(config, **changes)
    except ValueError as error:
        raise UsageError(str(error)) from None


def format_outcomes(record: dict) -> str:
    takeoff = record["takeoff"]
    lines = [
        f"takeoff at t = {takeoff['t']:.4f} s: CoM ({takeoff['com'][0]:.4f}, {takeoff['com'][1]:.4f}) m, "
        f"velocity ({takeoff['com_velocity'][0]:.4f}, {takeoff['com_velocity'][1]:.4f}) m/s",
        f"flight time               {record['flight_time']:.4f} s",
        f"foot horizontal distance  {record['foot_horizontal_distance']:.4f} m",
        f"foot max height           {record['foot_max_height']:.4f} m",
        f"CoM max height            {record['com_max_height']:.4f} m",
        f"max constraint residual   {record['max_constraint_residual']:.2e} m",
        f"max |angular momentum|    {record['max_abs_angular_momentum']:.2e} kg m^2/s",
        f"max |ZMP| (stance)        {record['max_abs_zmp']:.2e} m",
    ]
    return "\n".join(lines)


def run_jump(args) -> int:
    from .jump import simulate

    params = jump_parameters(args)
    name = args.name or (f"config{args.config}" if not str(args.config).startswith("config") else args.config)
    if not name or "/" in name or "\\" in name or name in (".", ".."):
        raise UsageError(f"--name: {name!r} must be a plain file name stem, without a folder")
    if args.output is not None and args.output.exists() and not args.output.is_dir():
        raise UsageError(f"--output: {args.output} exists and is not a directory")
    trajectory = simulate(params, args.formulation)
    record = jump_record(trajectory)
    print(format_outcomes(record))
    if args.output is not None:
        write_outputs(args.output, name, trajectory, record)
        print(f"wrote {args.output / name}.npz, .json, .rrd")
    return 0


def write_outputs(directory: Path, name: str, trajectory, record) -> None:
    """Every file of one jump, each written whole or not at all: .npz, .json and the Rerun .rrd."""
    from .inverse_dynamics import joint_loads
    from .recording import write_recording  # imports rerun, which only this output needs

    loads = joint_loads(trajectory)
    write_npz(directory / f"{name}.npz", {**trajectory.arrays(), "torque": loads.torque, "grf": loads.grf})
    write_json(directory / f"{name}.json", record)
    write_recording(trajectory, directory / f"{name}.rrd", name)


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.command == "jump":
            return run_jump(args)
        if args.command == "sweep":
            from .sweep import main as run_sweep
            return run_sweep(args)
    except UsageError as error:
        print(f"python -m biped: error: {error}", file=sys.stderr)
        return 2
    except JumpError as error:
        print(f"python -m biped: {error}", file=sys.stderr)
        return 1
    return 0
