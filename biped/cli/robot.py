"""The ``robot`` command: ``python -m biped robot [--mjcf FILE] [--json]``.

Lumps a MuJoCo model into the paper's four planar links through the Unitree H1's mapping
(:func:`biped.robots.lump.lump`, :data:`biped.robots.h1.MAPPING`) and prints the result: a table with units,
or with ``--json`` one JSON object (:meth:`biped.robots.body.LumpedBody.as_dict`). Without ``--mjcf`` the
vendored H1 (``robots/unitree_h1/scene.xml``). Exit status: 0 done, 2 a file that does not load or a joint
the mapping does not name (one line naming it).
"""

from __future__ import annotations

import argparse
import json

from .args import UsageError

DESCRIPTION = ("Lump a MuJoCo model (MJCF) into the paper's four planar links -- foot, shank, thigh, torso; both "
               "legs summed, arms and head in the torso -- through the Unitree H1's joint mapping, and print the "
               "masses, lengths, CoMs, inertias, sole, joint ranges and torque limits. Exit status: 0 done, 2 a "
               "file that does not load or a joint the mapping does not name.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``robot`` subcommand's options."""
    parser.add_argument("--mjcf", metavar="FILE",
                        help="the MJCF file (default: the vendored Unitree H1, robots/unitree_h1/scene.xml); its "
                             "joints must be the H1's (biped.robots.h1.MAPPING)")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the table")

    def one_line_error(message):
        parser.exit(2, f"{parser.prog}: error: {message}\n")

    parser.error = one_line_error


def table(body) -> str:
    """The lumped robot as lines of text with units."""
    from ..robots.mapping import FLEXION_NAMES, JOINTS, LINKS

    lines = [f"{body.source} at its {body.pose}; {body.joint_map.legs} legs as one",
             f"{'link':<7}{'mass kg':>10}{'length m':>10}{'CoM along m':>13}{'across m':>10}"
             f"{'I_CoM kg m^2':>14}  bodies"]
    for i, link in enumerate(LINKS):
        lines.append(f"{link:<7}{body.mass[i]:>10.4f}{body.length[i]:>10.4f}{body.com_along[i]:>13.4f}"
                     f"{body.com_across[i]:>10.4f}{body.inertia[i]:>14.5f}  {len(body.bodies[i])}: "
                     f"{', '.join(body.bodies[i])}")
    shank, thigh = body.com_fraction
    lines += [f"total {body.total_mass:.4f} kg; the shank's CoM {shank:.3f} of the way from ankle to knee, the "
              f"thigh's {thigh:.3f} from knee to hip",
              "along: from the link's lower joint (foot, shank: ankle; thigh: knee; torso: hip) along the link; "
              "across: turned +90 deg",
              f"ankle {body.ankle_height:.4f} m above the sole; sole from {body.heel:.4f} m behind to "
              f"{body.toe:.4f} m ahead of the ankle",
              f"{'joint':<7}{'robot joint':<17}{'robot = sign rel + offset':>27}{'range rad':>17}"
              f"{'torque/leg N m':>17}  planar range rad"]
    flexion = body.flexion_ranges()
    for k, joint in enumerate(JOINTS):
        rng, torque = body.joint_range[k], body.torque_limit[k]
        shown = "none" if rng is None else f"{rng[0]:.3f}..{rng[1]:.3f}"
        limit = "none" if torque is None else f"{torque[0]:.1f}..{torque[1]:.1f}"
        planar = "none" if flexion[joint] is None else f"{flexion[joint][0]:.4f}..{flexion[joint][1]:.4f}"
        lines.append(f"{joint:<7}{body.joint_names[k]:<17}{body.joint_map.sign[k]:>+14.0f} rel "
                     f"{body.joint_map.offset[k]:>+8.4f}  {shown:>17}{limit:>17}  {planar} ({FLEXION_NAMES[k]})")
    lines.append("rel: the link above's angle minus the link below's; the planar torque is the legs' sum")
    return "\n".join(lines)


def run_robot(args) -> int:
    """Lump and print; a :class:`~biped.robots.mapping.RobotModelError` becomes a UsageError (exit 2)."""
    from ..robots import h1
    from ..robots.lump import lump
    from ..robots.mapping import RobotModelError

    try:
        body = lump(h1.MJCF if args.mjcf is None else args.mjcf, h1.MAPPING)
    except RobotModelError as error:
        raise UsageError(f"robot: {error}") from None
    print(json.dumps(body.as_dict(), indent=1) if args.json else table(body))
    return 0
