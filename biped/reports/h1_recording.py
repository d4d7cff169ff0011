"""A 3D replay on the Menagerie H1 as a Rerun recording (``.rrd``): the robot drawn with its own meshes, posed
per body and frame, beside the planar plan it was driven by (notebook 10).

Entities, in MuJoCo's frame (z up, x forward, y to the robot's left; m):

- ``/h1/<k>_<body>``: each visual mesh of the model (:func:`biped.mujoco.h1_meshes.meshes`, MuJoCo's compiled
  vertices of the vendored STL files) as a static ``Mesh3D`` in its geom's frame, and a ``Transform3D`` per
  frame (:func:`biped.mujoco.h1_meshes.poses`);
- ``/plan``: the planar plan's stick figure (the sole, ankle, knee, hip and head) in the sagittal plane
  y = :data:`GHOST_SIDE`, beside the robot, one line strip a frame (its last posture held after its end);
- ``/floor``: lines every 0.5 m.

One timeline, ``time``: s on the replay's clock (the plan's, negative while the robot settles), a frame
every 1 / ``fps`` s. Same application id as the planar recordings (:mod:`biped.reports.recording`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr

from ..io.files import write_atomically
from ..model.kinematics import joint_points, sole_points
from ..mujoco.h1_meshes import meshes, poses
from .recording import save_stream

#: m, the plane of the plan's ghost: half a metre to the robot's right.
GHOST_SIDE = -0.5
#: The ghost's colour.
GHOST_COLOR = (40, 40, 40)
#: The darkest a mesh is drawn (:func:`shade`).
DARKEST = 0.35
#: Frames per second of the recording by default.
FPS = 50.0


def shade(rgba) -> np.ndarray:
    """The drawn colour (rgba in [0, 1]) of a mesh of model colour ``rgba``: each of r, g, b lifted to
    :data:`DARKEST` + (1 - :data:`DARKEST`) x its value, so that the H1's black parts show their
    shape under the viewer's light instead of a silhouette; alpha kept."""
    rgba = np.clip(np.asarray(rgba, dtype=float), 0.0, 1.0)
    return np.append(DARKEST + (1.0 - DARKEST) * rgba[:3], rgba[3])


def frame_indices(t, fps: float = FPS) -> np.ndarray:
    """The samples of ``t`` (increasing, s) nearest each 1 / ``fps`` s from its first, the last included."""
    t = np.asarray(t, dtype=float)
    if not (np.isfinite(fps) and fps > 0):
        raise ValueError(f"fps: {fps!r} must be a positive number of frames per second")
    wanted = np.append(np.arange(t[0], t[-1], 1.0 / fps), t[-1])
    return np.unique(np.clip(np.searchsorted(t, wanted - 1e-12), 0, len(t) - 1))


def ghost_strips(t, q, params, times) -> np.ndarray:
    """The planar plan ``q`` (N, 12) at ``t`` (N,) s of the body ``params``, at ``times`` (s; held at its
    ends), as 3D line strips (F, 6, 3), m: toe, heel, ankle, knee, hip, head, in the plane y =
    :data:`GHOST_SIDE`."""
    t, q = np.asarray(t, dtype=float), np.asarray(q, dtype=float)
    k = np.clip(np.searchsorted(t, np.asarray(times) - 1e-12), 0, len(t) - 1)
    sole, joints = sole_points(q[k], params), joint_points(q[k], params)
    points = [sole["toe"], sole["heel"]] + [joints[j] for j in ("ankle", "knee", "hip", "head")]
    xy = np.stack(points, axis=1)  # (F, 6, 2)
    return np.concatenate([xy[..., :1], np.full(xy.shape[:2] + (1,), GHOST_SIDE), xy[..., 1:]], axis=2)


def log_h1(stream: rr.RecordingStream, model, run, plan=None, fps: float = FPS) -> None:
    """Send the replay ``run`` (a :class:`biped.mujoco.h1_world.Replay3D` of ``model``) and, given, its
    ``plan`` ((t (N,) s, q (N, 12), the planar body's Parameters)) to ``stream`` (module docstring)."""
    frames = frame_indices(run.t, fps)
    t = np.asarray(run.t)[frames]
    at = [rr.TimeColumn("time", duration=t)]
    static = lambda path, value: stream.log(path, value, static=True)  # noqa: E731
    static("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP)
    x0, x1 = float(np.min(run.qpos[:, 0])) - 1.0, float(np.max(run.qpos[:, 0])) + 1.0
    lines = [[[x, -1.0, 0.0], [x, 1.0, 0.0]] for x in np.arange(np.floor(x0 * 2) / 2, x1, 0.5)]
    static("/floor", rr.LineStrips3D(lines + [[[x0, y, 0.0], [x1, y, 0.0]] for y in (-1.0, 0.0, 1.0)],
                                     colors=[(150, 150, 150)], radii=[0.003]))
    drawn = meshes(model)
    positions, quaternions = poses(model, run.qpos[frames], drawn.geoms)
    for k, body in enumerate(drawn.bodies):
        path = f"/h1/{k:02d}_{body}"
        colour = np.round(255 * shade(drawn.colours[k])).astype(np.uint8)
        static(path, rr.Mesh3D(vertex_positions=drawn.vertices[k], triangle_indices=drawn.faces[k],
                               albedo_factor=colour))
        stream.send_columns(path, at, rr.Transform3D.columns(translation=positions[:, k],
                                                              quaternion=quaternions[:, k]))
    if plan is not None:
        static("/plan", rr.LineStrips3D.from_fields(colors=[GHOST_COLOR], radii=[0.012], labels=["the plan"]))
        strips = ghost_strips(*plan, t)
        stream.send_columns("/plan", at, rr.LineStrips3D.columns(strips=list(strips)))


def write_h1_recording(path, model, run, plan=None, name: str | None = None, fps: float = FPS) -> Path:
    """Write the recording of :func:`log_h1` to the ``.rrd`` file ``path`` as a whole or not at all
    (:func:`biped.io.files.write_atomically`); ``name`` (default: the file's stem) is its name and id."""
    path = Path(path)
    name = path.stem if name is None else name

    def send(stream):
        stream.send_recording_name(name)
        log_h1(stream, model, run, plan, fps)

    write_atomically(path, lambda tmp: save_stream(tmp, name, send))
    return path
