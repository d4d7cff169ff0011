"""The ``jump`` command: ``python -m biped jump --config 1 [--robot NAME] [--set NAME=VALUE ...] [--output DIR]``.

One jump of :func:`biped.engine.jump.simulate` of the robot ``--robot`` (:mod:`biped.robots.registry`: the
paper's body, or the lumped Unitree H1 from its standing crouch), its outcomes printed with the robot and the
limit preset they are judged by and, with ``--output``, its files written as one set (:func:`write_outputs`).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from ..analysis.records import jump_record
from ..errors import shorten
from ..io.files import save_json, save_npz
from ..io.outputs import OutputError, check_output, shown_path, write_set
from ..model.parameters import CONFIGURATIONS, Parameters
from .args import UsageError, WriteError, add_robot_arguments, parse_number, robot_and_limits, robot_line

#: The files ``jump --output DIR`` writes, as one set: DIR/<name><suffix>.
JUMP_SUFFIXES = (".npz", ".json", ".rrd")



def add_arguments(jump: argparse.ArgumentParser) -> None:
    """The ``jump`` subcommand's options."""
    jump.add_argument("--config", default="1", help="the paper's initial configuration: 1 or 2 (default 1)")
    jump.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                      help="change a parameter (several allowed), e.g. --set Ts=0.25 --set profile=zero-force")
    jump.add_argument("--formulation", choices=("reduced", "body"), default="reduced",
                      help="joint angles (fast, default) or the paper's 12 body coordinates")
    jump.add_argument("--output",
                      help="also write DIR/<name>.npz (t, q, qd, phase, torque, grf), DIR/<name>.json "
                           "(parameters, outcomes, checks, peak torques) and DIR/<name>.rrd (Rerun); checked "
                           "before the simulation, the three files replace any old ones together")
    jump.add_argument("--name", help="file name stem in DIR (default: config1, config2)")
    jump.add_argument("--landing", action="store_true",
                      help="plan the touchdown for a landing and add the landing phase (biped.engine.landing), "
                           "with step-doubling error control over the whole jump")
    for option, default, text in (("--touchdown-height", 0.55, "CoM height over the foot at touchdown, m"),
                                  ("--drop", 0.25, "how far the CoM sinks after touchdown, m"),
                                  ("--rise", 0.0, "how far it rises again after the drop, m"),
                                  ("--rise-time", 0.6, "over how long it rises, s")):
        jump.add_argument(option, default=None, metavar="NUMBER",
                          help=f"with --landing: {text} (default {default:g})")
    add_robot_arguments(jump, "the limits the checks judge by",
                        "; h1 starts from its standing crouch H1_CROUCH, not --config's angles, unless --set gives them")

    def one_line_error(message):  # argparse's usage block would hide the one line that matters
        jump.exit(2, f"{jump.prog}: error: {message}\n")

    jump.error = one_line_error


def parse_assignment(text: str) -> tuple[str, object]:
    """``NAME=VALUE`` -> (name, value); numbers become floats, ``profile`` stays a string."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise UsageError(f"--set {shorten(repr(text))}: expected NAME=VALUE")
    if name not in Parameters.names():
        raise UsageError(f"{shorten(name)}: unknown parameter (known: {' '.join(Parameters.names())})")
    if name == "profile":
        return name, value
    return name, parse_number(value, name)


def parse_assignments(texts) -> dict:
    """Every ``--set NAME=VALUE`` as one mapping; the same NAME twice is an error (which one is meant?)."""
    changes = {}
    for text in texts:
        name, value = parse_assignment(text)
        if name in changes:
            raise UsageError(f"--set {name}: given twice; give each parameter once")
        changes[name] = value
    return changes


def jump_parameters(args) -> Parameters:
    config = args.config if str(args.config).startswith("config") else f"config{args.config}"
    if config not in CONFIGURATIONS:
        raise UsageError(f"config: unknown configuration {args.config!r}; expected 1 or 2")
    chosen, _ = robot_and_limits(args)
    changes = parse_assignments(args.set)
    try:
        if chosen.name == "paper":
            return Parameters.configuration(config, **changes)
        from ..robots.registry import robot_parameters

        return robot_parameters(chosen.name, Parameters.configuration(config), **changes)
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


def landing_plan(args):
    """The ``LandingPlan`` of ``--landing`` and its options; None without ``--landing`` (its options are
    then an error: they would be ignored)."""
    from ..engine.landing import LandingPlan

    given = {name: getattr(args, name) for name in ("touchdown_height", "drop", "rise", "rise_time")
             if getattr(args, name, None) is not None}
    if not getattr(args, "landing", False):
        if given:
            option = "--" + next(iter(given)).replace("_", "-")
            raise UsageError(f"{option}: only with --landing")
        return None
    values = {name: parse_number(text, name.replace("_", "-")) for name, text in given.items()}
    try:
        return LandingPlan(**values)
    except ValueError as error:
        raise UsageError(str(error)) from None


def jump_limits(args):
    """The :class:`biped.analysis.limits.CheckLimits` of ``--limits`` (default the robot's preset)."""
    from ..analysis.limits import preset

    try:
        return preset(robot_and_limits(args)[1])
    except ValueError as error:
        raise UsageError(f"--{error}") from None


def format_checks(record: dict, weight: float) -> str:
    """The verdict of the checks, the landing force in weights (``weight`` m g, N) and the integration
    error."""
    checks = record["checks"]
    flags = ("unilateral_contact", "friction_ok", "zmp_inside_support", "above_ground", "joint_limits_ok", "grf_ok",
             "torque_ok", "speed_ok", "power_ok", "ankle_range_ok")
    failed = [k for k in flags if k in checks and not checks[k]]
    lines = [f"checks                    {'ok' if checks['ok'] else 'FAIL: ' + ', '.join(failed)}",
             f"peak ground force         {checks['max_vertical_grf_averaged'] / weight:.2f} m g "
             f"(over {checks['limits']['grf_window'] * 1e3:g} ms; limit {checks['limits']['max_grf']:g})"]
    error = record.get("integration_error")
    lines.append("integration error         " + (f"{error['estimate']:.1e} (in {error['largest_in']}, dt "
                                                 f"{error['dt']:g} s)" if error else "not estimated"))
    return "\n".join(lines)


def run_jump(args) -> int:
    from ..engine.jump import simulate

    params = jump_parameters(args)
    plan = landing_plan(args)
    limits = jump_limits(args)
    name = jump_name(args)
    folder = None
    if args.output is not None:  # every output checked before the simulation
        if args.output == "":
            raise UsageError("--output: an empty path; give a folder (\".\" for this one)")
        try:
            os.path.abspath(args.output).encode("utf-8")
        except UnicodeEncodeError:  # Rerun takes only UTF-8 paths
            raise UsageError(f"--output: {shown_path(args.output)} is not valid UTF-8 text") from None
        try:
            folder = check_output(args.output, [name + suffix for suffix in JUMP_SUFFIXES])
        except OutputError as error:
            raise UsageError(f"--output: {error}") from None
    trajectory = simulate(params, args.formulation, landing=plan)
    chosen, limits_name = robot_and_limits(args)
    record = {**jump_record(trajectory, limits), "robot": chosen.name}
    print(robot_line(chosen, limits_name))
    print(format_outcomes(record))
    print(format_checks(record, params.total_mass * params.g))
    if folder is not None:
        try:
            write_outputs(folder, name, trajectory, record)
        except OutputError as error:  # the folder changed since the check
            raise UsageError(f"--output: {error}") from None
        except OSError as error:
            raise WriteError(f"--output: could not write {shown_path(folder / name)}.* "
                             f"({error.strerror or error}); the folder keeps its previous files") from None
        print(f"wrote {shown_path(folder / name)}.npz, .json, .rrd")
    return 0


def jump_name(args) -> str:
    """The file name stem: ``--name`` or the configuration's name; a plain, non-empty file name."""
    config = str(args.config)
    name = args.name if args.name is not None else config if config.startswith("config") else f"config{config}"
    if name.strip() == "" or "/" in name or "\\" in name or name in (".", "..") or not name.isprintable():
        raise UsageError(f"--name: {shorten(repr(name))} must be a plain file name stem, without a folder")
    return name


def write_outputs(directory: Path, name: str, trajectory, record) -> None:
    """Every file of one jump as one set (:func:`biped.io.outputs.write_set`): .npz, .json and the Rerun .rrd."""
    from ..analysis.inverse_dynamics import joint_loads

    # Rerun logs a failed write (a full disk) from its own threads; the failure is reported here, once.
    os.environ.setdefault("RUST_LOG", "off")
    from ..reports.recording import (
        save_recording,  # imports rerun, which only this output needs
    )

    loads = joint_loads(trajectory)
    arrays = {**trajectory.arrays(), "torque": loads.torque, "grf": loads.grf}
    write_set(directory, {
        f"{name}.npz": lambda path: save_npz(path, arrays),
        f"{name}.json": lambda path: save_json(path, record),
        f"{name}.rrd": lambda path: save_recording(trajectory, path, name),
    })
