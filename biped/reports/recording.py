"""A jump as a Rerun recording (``.rrd``): every link pose of every step, opening on the paper's views.

One recording per jump, application id :data:`APPLICATION_ID` and recording id the run's name, so that
reopening a rebuilt report in the viewer replaces the old recording instead of adding one. Two
timelines: ``time`` (a duration, s of simulated time) and ``step`` (the RK4 sample index).

Entities (x forward, y up, z out of the sagittal plane; m, rad):

- ``/biped/foot``, ``/biped/shank``, ``/biped/thigh``, ``/biped/torso``: a ``Transform3D`` per step,
  translation (x_i, y_i, 0) and rotation phi_i about +z, and a static box of the link's length in
  the link's own frame;
- ``/biped/joints`` (ankle, knee, hip, head end), ``/biped/com`` and its trail ``/biped/com_trail``,
  ``/biped/zmp`` and ``/biped/support_polygon`` (stance only), ``/biped/planned_foot_path`` (the
  flight's ankle path of eqs. (15)-(20), from takeoff on), ``/ground``; the points are drawn at
  z = :data:`FRONT`, in front of the bars;
- ``/strobe``: stick figures every :data:`STROBE_INTERVAL` s and at takeoff and landing (the paper's
  Figs. 3-5), seen through a visible time range;
- ``/plots/...``: ``Scalars`` (see :func:`time_series`); ``/events``: text at takeoff and landing;
- ``/mujoco/...`` (when a MuJoCo replay is given, :func:`log_replay`): the robot as MuJoCo moved it,
  drawn as a wireframe ghost over the plan (``/mujoco/<link>``), its CoM (``/mujoco/com``) and the
  floor's contact force as an arrow from the centre of pressure (``/mujoco/contact_force``,
  :data:`FORCE_SCALE` m per N); its ``step`` continues the plan's sample count through a hold.

The arrays are computed by the pure functions here (:func:`link_poses`, :func:`time_series`, ...);
:func:`log_jump` only sends them, column by column (``send_columns``), to a recording stream.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb
from rerun.components import RotationAxisAngleBatch
from rerun.encodings import Vec3DBatch

from ..analysis.checks import joint_flexion
from ..analysis.inverse_dynamics import joint_loads
from ..engine.trajectory import Trajectory
from ..io.files import write_atomically
from ..model.kinematics import PHI, X, Y, lowest_point_height, sole_points, support_polygon

#: Rerun application id of every jump's recording.
APPLICATION_ID = "biped_jump"

LINKS = ("foot", "shank", "thigh", "torso")

#: Link colours, sRGB 0-255 (saturated, so that a screenshot test can find them).
LINK_COLORS = {"foot": (230, 25, 75), "shank": (60, 180, 75), "thigh": (255, 200, 25), "torso": (0, 130, 200)}

#: Drawn thickness of each link in the sagittal plane and across it, m (drawing only, not the model).
LINK_THICKNESS = {"foot": 0.03, "shank": 0.04, "thigh": 0.05, "torso": 0.08}
LINK_DEPTH = 0.04
#: z of the points drawn over the links (joints, CoM, ZMP), m: in front of the bars, seen from +z.
FRONT = LINK_DEPTH / 2 + 0.005

#: Time between two stroboscopic stick figures, s.
STROBE_INTERVAL = 0.05

JOINTS = ("ankle", "knee", "hip", "head")
JOINT_COLOR = (40, 40, 40)
STROBE_COLOR = (110, 110, 125)
COM_COLOR = (240, 50, 230)
ZMP_COLOR = (245, 130, 48)
PLAN_COLOR = (70, 240, 240)
GROUND_COLOR = (128, 128, 128)

#: Colour of the MuJoCo ghost and of its contact-force arrow.
MUJOCO_COLOR = (90, 90, 90)
FORCE_COLOR = (220, 30, 30)
#: Length of the drawn contact force, m per N: the robot's weight (285 N by default) is drawn 0.2 m long.
FORCE_SCALE = 0.2 / 285.0

#: Time series: entity -> (legend name, colour).
SERIES = {
    "/plots/com/x": ("CoM x (m)", (128, 0, 0)),
    "/plots/com/y": ("CoM height y (m)", (240, 50, 230)),
    "/plots/zmp/x": ("ZMP x (m)", (245, 130, 48)),
    "/plots/angular_momentum": ("centroidal angular momentum (kg m^2/s)", (70, 240, 240)),
    "/plots/grf/x": ("R_x (N)", (170, 110, 40)),
    "/plots/grf/y": ("R_y (N)", (145, 30, 180)),
    "/plots/joint_angles/phi1": ("phi1 shank (rad)", (128, 128, 0)),
    "/plots/joint_angles/phi2": ("phi2 thigh (rad)", (0, 128, 128)),
    "/plots/joint_angles/phi3": ("phi3 torso (rad)", (0, 0, 128)),
    "/plots/phase": ("phase (0 stance, 1 flight)", (200, 200, 200)),
    "/plots/checks/required_friction": ("required friction |R_x|/R_y", (230, 25, 75)),
    "/plots/checks/knee_flexion": ("knee flexion (rad)", (60, 180, 75)),
    "/plots/checks/hip_flexion": ("hip flexion (rad)", (0, 130, 200)),
    "/plots/checks/lowest_point": ("lowest point of the robot (m)", (128, 128, 128)),
    "/plots/torque/ankle": ("ankle torque (N m)", (145, 30, 180)),
    "/plots/torque/knee": ("knee torque (N m)", (60, 180, 75)),
    "/plots/torque/hip": ("hip torque (N m)", (0, 130, 200)),
}


def recording_id(name: str) -> str:
    """The recording id of run ``name``: the name itself, fixed so that reopening replaces."""
    return name


# -- what is logged: pure functions of the trajectory -------------------------------------------------
def link_poses(trajectory: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """Translations (N, 4, 3), m, and rotation angles about +z (N, 4), rad, of the four links.

    Link i's frame has its origin at the link's centre of mass (x_i, y_i, 0) and its x axis along
    the link (phi_i from the +x axis).
    """
    q = np.asarray(trajectory.q)
    translations = np.zeros((len(q), 4, 3))
    translations[:, :, 0], translations[:, :, 1] = q[:, X], q[:, Y]
    return translations, q[:, PHI].copy()


def link_boxes(params) -> dict[str, tuple[float, float, float]]:
    """Half sizes (along, across, depth) of each link's box in its own frame, m."""
    return {link: (length / 2, LINK_THICKNESS[link] / 2, LINK_DEPTH / 2)
            for link, length in zip(LINKS, params.lengths)}


def stick_figures(trajectory: Trajectory, indices) -> np.ndarray:
    """Segments of the stick figure at samples ``indices`` (n,): shape (n, 4, 2, 3), m.

    Per figure: the foot (heel to toe), ankle-knee, knee-hip, hip-head; z = 0.
    """
    q = np.asarray(trajectory.q)[indices]
    joints = {name: points[indices] for name, points in trajectory.joints.items()}
    sole = sole_points(q, trajectory.params)
    ends = [(sole["heel"], sole["toe"]), (joints["ankle"], joints["knee"]), (joints["knee"], joints["hip"]),
            (joints["hip"], joints["head"])]
    segments = np.zeros((len(q), 4, 2, 3))
    for k, (a, b) in enumerate(ends):
        segments[:, k, 0, :2], segments[:, k, 1, :2] = a, b
    return segments


def strobe_indices(trajectory: Trajectory, interval: float = STROBE_INTERVAL) -> np.ndarray:
    """Samples of the stroboscopic figures: the first sample at or after each multiple of ``interval``
    (s), plus takeoff and landing; sorted, (n,)."""
    t = np.asarray(trajectory.t)
    marks = np.arange(0.0, t[-1] + interval / 2, interval)
    picked = np.searchsorted(t, marks - 1e-12)
    picked = picked[picked < len(t)]
    return np.unique(np.concatenate([picked, [trajectory.takeoff_index, len(t) - 1]]))


def planned_foot_path(trajectory: Trajectory) -> np.ndarray:
    """The ankle path planned at takeoff, (n_f, 2), m: ballistic CoM (eqs. 15-16) minus the gap
    polynomials (eqs. 19-20), at the takeoff and flight samples (:attr:`Trajectory.planned_foot`)."""
    return trajectory.planned_foot


def time_series(trajectory: Trajectory) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every plotted quantity: entity path -> (sample indices (n,), values (n,)).

    CoM x and y (m), ZMP x (m, stance samples of ``zmp_mask`` only), centroidal angular momentum
    (kg m^2/s), ground reaction force R_x and R_y (N), joint angles phi1-phi3 (rad) and the phase; the
    physical checks over time (:mod:`biped.analysis.checks`: required friction on the loaded stance samples, knee
    and hip flexion, the lowest point's height) and the joint torques (:mod:`biped.analysis.inverse_dynamics`).
    """
    every = np.arange(len(trajectory.t))
    q = np.asarray(trajectory.q)
    loaded = np.flatnonzero(trajectory.loaded)
    flexion = joint_flexion(q)
    torque = joint_loads(trajectory).torque
    return {
        "/plots/checks/required_friction": (loaded, np.abs(trajectory.grf[loaded, 0]) / trajectory.grf[loaded, 1]),
        "/plots/checks/knee_flexion": (every, flexion[:, 0]),
        "/plots/checks/hip_flexion": (every, flexion[:, 1]),
        "/plots/checks/lowest_point": (every, lowest_point_height(q, trajectory.params)),
        "/plots/torque/ankle": (every, torque[:, 0]),
        "/plots/torque/knee": (every, torque[:, 1]),
        "/plots/torque/hip": (every, torque[:, 2]),
        "/plots/com/x": (every, trajectory.com[:, 0]),
        "/plots/com/y": (every, trajectory.com[:, 1]),
        "/plots/zmp/x": (np.flatnonzero(trajectory.zmp_mask), trajectory.zmp),
        "/plots/angular_momentum": (every, trajectory.angular_momentum),
        "/plots/grf/x": (every, trajectory.grf[:, 0]),
        "/plots/grf/y": (every, trajectory.grf[:, 1]),
        "/plots/joint_angles/phi1": (every, q[:, PHI[1]]),
        "/plots/joint_angles/phi2": (every, q[:, PHI[2]]),
        "/plots/joint_angles/phi3": (every, q[:, PHI[3]]),
        "/plots/phase": (every, np.asarray(trajectory.phase, dtype=float)),
    }


def events(trajectory: Trajectory) -> list[tuple[int, str]]:
    """Text annotations: (sample index, text) at takeoff and at landing."""
    k, last = trajectory.takeoff_index, trajectory.touchdown_index
    c, v = trajectory.com[k], trajectory.com_velocity[k]
    marks = [
        (k, f"takeoff at t = {trajectory.t[k]:.4f} s: CoM ({c[0]:.3f}, {c[1]:.3f}) m, "
            f"velocity ({v[0]:.3f}, {v[1]:.3f}) m/s"),
        (last, f"landing at t = {trajectory.t[last]:.4f} s: flight time {trajectory.flight_time:.4f} s, "
               f"foot travel {trajectory.foot_horizontal_distance:.3f} m, "
               f"peak foot height {trajectory.foot_max_height:.3f} m"),
    ]
    end = len(trajectory.t) - 1
    if end > last:  # a landing phase (biped.engine.landing)
        offset = trajectory.com[end, 0] - trajectory.foot[end, 0]
        marks.append((end, f"at rest at t = {trajectory.t[end]:.4f} s: CoM {offset:.1e} m from the foot centre, "
                           f"{trajectory.com[end, 1]:.3f} m high"))
    return marks


def scene_bounds(trajectory: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners (2,) of everything drawn in the sagittal plane, m."""
    points = np.concatenate([p for p in trajectory.joints.values()] + [trajectory.foot, trajectory.com])
    return np.minimum(points.min(axis=0), [0.0, 0.0]), points.max(axis=0)


# -- the blueprint ------------------------------------------------------------------------------------
def blueprint(trajectory: Trajectory) -> rrb.Blueprint:
    """The layout a recording opens on.

    Left: the robot in a 3D view looking along -z (y up, ground at the bottom) and, below, the
    stroboscopic stick figures up to the time cursor; right: CoM height, ZMP (on the support
    polygon's range), angular momentum and ground reaction force against time, then joint angles,
    CoM x, phase and the events in tabs.
    """
    low, high = scene_bounds(trajectory)
    centre = (low + high) / 2
    eye = rrb.EyeControls3D(position=(centre[0], centre[1], 1.2 * float(np.max(high - low))),
                            look_target=(centre[0], centre[1], 0.0), eye_up=(0.0, 1.0, 0.0))
    up_to_cursor = rrb.VisibleTimeRange("time", start=rrb.TimeRangeBoundary.infinite(),
                                        end=rrb.TimeRangeBoundary.cursor_relative(seconds=0.0))
    robot = rrb.Spatial3DView(name="robot", origin="/", contents=["/ground/**", "/biped/**", "/mujoco/**"],
                              eye_controls=eye, line_grid=rrb.LineGrid3D(visible=False),
                              overrides={"/biped/com_trail": rrb.VisibleTimeRanges([up_to_cursor])})
    strobe = rrb.Spatial3DView(name="stick figures (Figs. 3-5)", origin="/",
                               contents=["/ground/**", "/strobe/**", "/biped/planned_foot_path"],
                               eye_controls=eye, line_grid=rrb.LineGrid3D(visible=False),
                               time_ranges=up_to_cursor)
    half_foot = 1.2 * support_polygon(trajectory.params)[1]  # the plot's range: the sole's half and a fifth

    def plot(name, *contents, **options):
        return rrb.TimeSeriesView(name=name, origin="/plots", contents=list(contents), **options)

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(robot, strobe, row_shares=[3, 2]),
            rrb.Vertical(
                plot("CoM height (m)", "/plots/com/y"),
                plot("ZMP x (m), support polygon's range", "/plots/zmp/**",
                     axis_y=rrb.ScalarAxis(range=(-half_foot, half_foot))),
                plot("centroidal angular momentum (kg m^2/s)", "/plots/angular_momentum"),
                plot("ground reaction force (N)", "/plots/grf/**"),
                rrb.Tabs(plot("joint angles (rad)", "/plots/joint_angles/**"), plot("CoM x (m)", "/plots/com/x"),
                         plot("phase", "/plots/phase"), rrb.TextLogView(name="events", origin="/events")),
                rrb.Tabs(plot("joint torques (N m)", "/plots/torque/**"),
                         plot("required friction", "/plots/checks/required_friction"),
                         plot("knee and hip flexion (rad)", "/plots/checks/knee_flexion", "/plots/checks/hip_flexion"),
                         plot("lowest point (m)", "/plots/checks/lowest_point")),
            ),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline="time", state="collapsed"),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
    )


# -- logging ------------------------------------------------------------------------------------------
def new_stream(name: str) -> rr.RecordingStream:
    """A recording stream of its own (never the global one) for run ``name``.

    Recording properties are not sent automatically, as they carry the wall-clock start time; only
    the recording's name is.
    """
    return rr.RecordingStream(APPLICATION_ID, recording_id=recording_id(name), send_properties=False)


def log_jump(trajectory: Trajectory, stream: rr.RecordingStream, name: str) -> None:
    """Send the whole jump to ``stream``: static geometry, then one column batch per entity."""
    t = np.asarray(trajectory.t)
    n = len(t)
    params = trajectory.params

    def at(indices):
        indices = np.asarray(indices)
        return [rr.TimeColumn("step", sequence=indices), rr.TimeColumn("time", duration=t[indices])]

    every = np.arange(n)
    send = stream.send_columns
    static = lambda path, value: stream.log(path, value, static=True)  # noqa: E731

    stream.send_recording_name(name)
    static("/", rr.ViewCoordinates.RIGHT_HAND_Y_UP)
    low, high = scene_bounds(trajectory)
    span = np.array([low[0] - 0.5, high[0] + 0.5])
    static("/ground", rr.LineStrips3D([[[span[0], 0.0, 0.0], [span[1], 0.0, 0.0]]], colors=[GROUND_COLOR],
                                      radii=[0.006]))

    translations, angles = link_poses(trajectory)
    for i, (link, half) in enumerate(link_boxes(params).items()):
        path = f"/biped/{link}"
        static(path, rr.Boxes3D(half_sizes=[half], colors=[LINK_COLORS[link]], fill_mode="solid", labels=[link],
                                show_labels=False))
        send(path, at(every), rr.Transform3D.columns(translation=translations[:, i],
                                                     rotation_axis_angle=_about_z(angles[:, i])))

    joints = np.stack([trajectory.joints[j] for j in JOINTS], axis=1)  # (N, 4, 2)
    joints3 = np.concatenate([joints, np.full((n, 4, 1), FRONT)], axis=2).reshape(-1, 3)
    static("/biped/joints", rr.Points3D.from_fields(labels=list(JOINTS), colors=[JOINT_COLOR] * 4,
                                                   radii=[0.022, 0.022, 0.022, 0.018], show_labels=False))
    send("/biped/joints", at(every), rr.Points3D.columns(positions=joints3).partition(np.full(n, 4)))

    com3 = np.column_stack([trajectory.com, np.full(n, FRONT)])
    static("/biped/com", rr.Points3D.from_fields(colors=[COM_COLOR], radii=[0.03], labels=["CoM"]))
    send("/biped/com", at(every), rr.Points3D.columns(positions=com3))
    static("/biped/com_trail", rr.Points3D.from_fields(colors=[COM_COLOR], radii=[0.006]))
    send("/biped/com_trail", at(every), rr.Points3D.columns(positions=com3))

    # The ZMP and the support polygon exist in stance only: an empty batch after the stance clears them.
    zmp_steps = np.flatnonzero(trajectory.zmp_mask)
    end = zmp_steps[-1] + 1
    clear = [end] if end < n else []  # with a landing phase (biped.engine.landing) the ZMP lasts to the end
    foot_x = (trajectory.q[:, 0] - trajectory.support_frame_q[:, 0])[zmp_steps]  # ZMP from the foot centre
    zmp3 = np.column_stack([trajectory.zmp + foot_x, np.zeros(len(zmp_steps)), np.full(len(zmp_steps), FRONT)])
    static("/biped/zmp", rr.Points3D.from_fields(colors=[ZMP_COLOR], radii=[0.025], labels=["ZMP"]))
    send("/biped/zmp", at(np.append(zmp_steps, clear).astype(int)),
         rr.Points3D.columns(positions=zmp3).partition(np.append(np.ones(len(zmp_steps), int), [0] * len(clear))))
    end = min(end, trajectory.takeoff_index + 1)  # the stance's support polygon
    back, front = support_polygon(params)  # the sole's ends about its centre, the stance's origin
    polygon = [[back, 0.0, -LINK_DEPTH], [front, 0.0, -LINK_DEPTH], [front, 0.0, LINK_DEPTH],
               [back, 0.0, LINK_DEPTH], [back, 0.0, -LINK_DEPTH]]
    static("/biped/support_polygon", rr.LineStrips3D.from_fields(colors=[ZMP_COLOR], radii=[0.008]))
    send("/biped/support_polygon", at([0, end]), rr.LineStrips3D.columns(strips=[polygon]).partition([1, 0]))

    k = trajectory.takeoff_index
    path = planned_foot_path(trajectory)
    plan = np.column_stack([path, np.zeros(len(path))])
    static("/biped/planned_foot_path", rr.LineStrips3D.from_fields(colors=[PLAN_COLOR], radii=[0.005],
                                                                   labels=["planned foot path"]))
    send("/biped/planned_foot_path", at([k]), rr.LineStrips3D.columns(strips=[plan]))

    strobe = strobe_indices(trajectory)
    segments = stick_figures(trajectory, strobe)
    static("/strobe", rr.LineStrips3D.from_fields(colors=[STROBE_COLOR], radii=[0.006]))
    send("/strobe", at(strobe),
         rr.LineStrips3D.columns(strips=list(segments.reshape(-1, 2, 3))).partition(np.full(len(strobe), 4)))

    for path, (steps, values) in time_series(trajectory).items():
        label, color = SERIES[path]
        static(path, rr.SeriesLines(names=[label], colors=[color], widths=[1.5]))
        send(path, at(steps), rr.Scalars.columns(scalars=values))

    steps, texts = zip(*events(trajectory))
    send("/events", at(list(steps)), rr.TextLog.columns(text=list(texts), level=["INFO"] * len(texts)))


_AXIS_ANGLE_TYPE = RotationAxisAngleBatch([rr.RotationAxisAngle(axis=(0.0, 0.0, 1.0), radians=0.0)]
                                          ).as_arrow_array().type


def _about_z(angles) -> pa.Array:
    """Rotations by ``angles`` (n,), rad, about +z as one Arrow array: one Python object per step
    (``rr.RotationAxisAngle``) would cost more than the rest of the recording."""
    axes = Vec3DBatch(np.broadcast_to([0.0, 0.0, 1.0], (len(angles), 3))).as_arrow_array()
    return pa.StructArray.from_arrays([axes, pa.array(np.asarray(angles, dtype=np.float32))],
                                      fields=list(_AXIS_ANGLE_TYPE))


def log_replay(run, stream: rr.RecordingStream) -> None:
    """Send a MuJoCo replay (:class:`biped.mujoco.replay.Replay`) under ``/mujoco``: ghost links, CoM
    and the contact force (see the module's text)."""
    n = len(run.t)
    at = [rr.TimeColumn("step", sequence=np.arange(n)), rr.TimeColumn("time", duration=np.asarray(run.t))]
    static = lambda path, value: stream.log(path, value, static=True)  # noqa: E731
    for i, (link, half) in enumerate(link_boxes(run.params).items()):
        path = f"/mujoco/{link}"
        static(path, rr.Boxes3D(half_sizes=[half], colors=[MUJOCO_COLOR], fill_mode="majorwireframe",
                                labels=[f"MuJoCo {link}"], show_labels=False))
        translation = np.column_stack([run.q[:, X[i]], run.q[:, Y[i]], np.zeros(n)])
        stream.send_columns(path, at, rr.Transform3D.columns(translation=translation,
                                                              rotation_axis_angle=_about_z(run.q[:, PHI[i]])))
    com3 = np.column_stack([run.com, np.full(n, FRONT)])
    static("/mujoco/com", rr.Points3D.from_fields(colors=[MUJOCO_COLOR], radii=[0.025], labels=["MuJoCo CoM"]))
    stream.send_columns("/mujoco/com", at, rr.Points3D.columns(positions=com3))
    touching = np.linalg.norm(run.grf, axis=1) > 0
    origins = np.column_stack([run.cop, np.zeros(n), np.full(n, FRONT)])[touching]
    vectors = np.column_stack([run.grf * FORCE_SCALE, np.zeros(n)])[touching]
    static("/mujoco/contact_force", rr.Arrows3D.from_fields(colors=[FORCE_COLOR], radii=[0.008]))
    stream.send_columns("/mujoco/contact_force", at,
                        rr.Arrows3D.columns(origins=origins, vectors=vectors).partition(touching.astype(int)))


def write_recording(trajectory: Trajectory, path, name: str | None = None, replay=None) -> Path:
    """Write the jump to the ``.rrd`` file ``path``, blueprint embedded; return the path.

    ``replay``: a MuJoCo replay of the jump (:mod:`biped.mujoco.replay`), drawn beside the plan under
    ``/mujoco`` (:func:`log_replay`).

    The file is written under a staged name and then moved into place
    (:func:`biped.io.files.write_atomically`), so a partial recording is never seen under ``path``.
    ``name`` (default: the file's stem) is the recording's name and id.
    """
    path = Path(path)
    write_atomically(path, lambda tmp: save_recording(trajectory, tmp, path.stem if name is None else name,
                                                      replay=replay))
    return path


def save_recording(trajectory: Trajectory, path, name: str, replay=None) -> None:
    """Write the recording to ``path`` directly (inside a set of files: :func:`biped.io.outputs.write_set`);
    ``replay`` as in :func:`write_recording`.

    Rerun's file writer runs in a thread of its own and reports a failed write (a full disk) only as a
    ``RuntimeError`` from ``flush`` and a log line; here it is an ``OSError`` (``ENOSPC`` when the disk
    is full, also when it filled up while the file was closed, which Rerun does not report).
    """
    def send(stream):
        stream.send_blueprint(blueprint(trajectory), make_active=True, make_default=True)
        log_jump(trajectory, stream, name)
        if replay is not None:
            log_replay(replay, stream)

    save_stream(path, name, send)


def save_stream(path, name: str, send) -> None:
    """Open run ``name``'s stream (:func:`new_stream`) on the file ``path``, let ``send(stream)`` log to it,
    flush and close it; a failed write is an ``OSError`` (see :func:`save_recording`)."""
    stream = new_stream(name)
    stream.save(path)
    try:
        send(stream)
        try:
            stream.flush()
        except RuntimeError as error:  # the file writer's thread failed
            raise _write_error(path, error) from None
    finally:
        stream.disconnect()
    if _disk_full(path):
        raise _write_error(path, "the disk filled up")


def _disk_full(path) -> bool:
    stats = os.statvfs(Path(path).parent)
    return (stats.f_bfree if os.geteuid() == 0 else stats.f_bavail) == 0  # root may use reserved blocks


def _write_error(path, error) -> OSError:
    if _disk_full(path):
        return OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
    return OSError(errno.EIO, f"the recording could not be written ({error})", str(path))


#: Where the notebook viewer's JavaScript and WebAssembly come from unless ``RERUN_NOTEBOOK_ASSET`` says
#: otherwise: a small server in the kernel, on localhost, serving the files of the installed ``rerun-notebook``
#: package (pinned at rerun-sdk's version in environment.txt). The package's own default is a CDN.
NOTEBOOK_ASSETS = "serve-local"


def show(trajectory: Trajectory, name: str, *, width: int = 1100, height: int = 700):
    """Show the jump inline in a notebook with the ``rerun-notebook`` widget, offline; never blocks, so it
    is safe under papermill.

    The widget's JavaScript and its 67 MB of WebAssembly are served from this machine
    (:data:`NOTEBOOK_ASSETS`), not from Rerun's CDN, so the viewer draws without internet. The data goes to a
    stream of its own (same application and recording id as the file): the notebook viewer replaces a
    stream's sinks, so it must not share one with :func:`write_recording`.
    """
    os.environ.setdefault("RERUN_NOTEBOOK_ASSET", NOTEBOOK_ASSETS)
    import rerun_notebook

    if str(rerun_notebook.ESM_MOD).startswith("https://app.rerun.io"):
        raise RuntimeError("rerun_notebook was imported before biped.reports.recording.show and loads the viewer "
                           "from app.rerun.io: restart the kernel, or set RERUN_NOTEBOOK_ASSET=serve-local first")
    stream = new_stream(name)
    rr.notebook_show(width=width, height=height, blueprint=blueprint(trajectory), recording=stream)
    log_jump(trajectory, stream, name)
    return None
