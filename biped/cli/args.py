"""What the commands share: a user's mistake as :class:`UsageError` (exit status 2, one line), a failed
write as :class:`WriteError` (exit status 1), the grammar of numbers and counts typed on the command line,
and the ``--robot`` and ``--limits`` options of the commands that take a robot.
"""

from __future__ import annotations

import argparse
import math
import re

from ..errors import shorten

#: A number as a user types it: ASCII digits, an optional sign, point and exponent (``0.2``, ``-1e-1``,
#: ``.5``), or inf/nan (refused later, by name). Python's ``float`` also reads "٠.٢" (Arabic-Indic
#: digits), "0.2_0" (underscores) and surrounding whitespace; none of them is taken here.
_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|[+-]?(?:inf|infinity|nan)",
                     re.IGNORECASE)


class UsageError(Exception):
    """A bad value on the command line: exit status 2 with a one-line message."""


def parse_number(text: str, name: str) -> float:
    """An ASCII decimal number (see ``_NUMBER``) as a float; else :class:`UsageError` naming ``name``.

    Shared by the ``jump`` and ``sweep`` commands; a long value is cut in the message.
    """
    if not isinstance(text, str) or not text.isascii() or _NUMBER.fullmatch(text) is None:
        raise UsageError(f"{name}: {shorten(repr(text))} is not a number (ASCII digits, e.g. 0.2 or -1e-1)")
    value = float(text)
    if math.isinf(value) and "inf" not in text.lower():
        raise UsageError(f"{name}: {shorten(text)} is too large for a floating-point number")
    return value


class WriteError(Exception):
    """Writing the outputs failed after the work (a full disk...): exit status 1, nothing half-written."""


_INTEGER = re.compile(r"\+?[0-9]+", re.ASCII)


def count(text: str) -> int:
    """An ASCII non-negative integer (``5000``), else ``argparse.ArgumentTypeError``."""
    if not _INTEGER.fullmatch(text):
        raise argparse.ArgumentTypeError(f"{shorten(repr(text))} is not a whole number (digits 0-9)")
    return int(text)


def add_robot_arguments(parser: argparse.ArgumentParser, limits_text: str, robot_text: str = "") -> None:
    """``--robot NAME`` (:data:`biped.robots.registry.ROBOTS`) and ``--limits NAME`` (a preset of
    :mod:`biped.analysis.limits`, by default the robot's own: :func:`robot_and_limits`); ``robot_text`` ends
    the robot's help, ``limits_text`` starts the limits'. Shared by ``jump``, ``design`` and ``optimal``."""
    from ..robots.registry import ROBOTS

    parser.add_argument("--robot", default="paper", metavar="NAME",
                        help="the robot, its body and its start (biped.robots.registry): "
                             + "; ".join(f"{r.name}: {r.about}" for r in ROBOTS.values())
                             + f" (default paper{robot_text})")
    parser.add_argument("--limits", default=None, metavar="NAME",
                        help=f"{limits_text}, a preset of biped.analysis.limits (default the robot's: "
                             + ", ".join(f"{r.limits} for {r.name}" for r in ROBOTS.values())
                             + "; paper_scale: two H1 legs' motors on this project's body; h1: the Unitree H1's own)")


def robot_and_limits(args):
    """The :class:`biped.robots.registry.Robot` of ``--robot`` and the preset name of ``--limits`` (the
    robot's own when not given); a UsageError naming the known robots for an unknown one."""
    from ..robots.registry import robot

    try:
        chosen = robot(getattr(args, "robot", "paper"))
    except ValueError as error:
        raise UsageError(f"--{error}") from None
    limits = getattr(args, "limits", None)
    return chosen, chosen.limits if limits is None else limits


def robot_line(chosen, limits: str) -> str:
    """One line naming the robot and the limit preset the printed numbers belong to."""
    return f"robot {chosen.name} ({chosen.about}), judged by the {limits} limits"
