"""The one MuJoCo simulation layer (biped/mujoco/sim.py): one stepping loop, controllers as values, the
perturbation as a value, the campaign's parallel trials equal to its serial ones."""

import ast
import re
from pathlib import Path

import numpy as np
import pytest

from biped.engine.jump import simulate
from biped.engine.landing import LandingPlan
from biped.model.parameters import Parameters
from biped.mujoco import campaign as cp
from biped.mujoco import sim
from biped.mujoco.gains import HOLD, TRACKING
from biped.mujoco.mjcf import build, generalized
from biped.mujoco.replay import replay
from biped.mujoco.weighing import Stand

PACKAGE = Path(__file__).resolve().parents[1] / "biped"


def _sources():
    return {p.relative_to(PACKAGE).as_posix(): p.read_text() for p in PACKAGE.rglob("*.py")}


def test_one_function_steps_mujoco():
    """Only biped/mujoco/sim.py calls MuJoCo's steppers (mj_step, mj_RungeKutta, mj_Euler, mj_implicit),
    and only in one function, ``run``."""
    stepping = re.compile(r"\bmj_(step|step1|step2|RungeKutta|Euler|implicit)\s*\(")
    found = {name for name, text in _sources().items() if stepping.search(text)}
    assert found == {"mujoco/sim.py"}, found
    tree = ast.parse((PACKAGE / "mujoco" / "sim.py").read_text())
    callers = {f.name for f in ast.walk(tree) if isinstance(f, ast.FunctionDef)
               and stepping.search(ast.get_source_segment((PACKAGE / "mujoco" / "sim.py").read_text(), f) or "")}
    assert callers == {"run"}, callers


def test_no_module_imports_anothers_private_name():
    """No module of biped/ imports a private (underscored) name from another module."""
    bad = []
    for name, text in _sources().items():
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.ImportFrom):
                bad += [f"{name}: {node.module}.{a.name}" for a in node.names if a.name.startswith("_")]
    assert not bad, bad


@pytest.fixture(scope="module")
def landing_jump():
    p = Parameters.configuration(2, kappa_y=0.5, dt=2e-3)
    return simulate(p, landing=LandingPlan(touchdown_height=0.5, drop=0.25, rest_tolerance=1e-4), error_control=False)


def test_a_perturbation_is_a_checked_value():
    world = sim.Perturbation(torso_mass_factor=1.1, delay=0.001, mu=0.7, floor_shift=0.01,
                             initial_angle_error=(0.01, 0.0, -0.01))
    p = Parameters()
    model = world.model_params(p)
    assert model.m3 == p.m3 * 1.1 and model.I3 == p.I3 * 1.1 and model.m2 == p.m2
    assert world.robot(p).mu == 0.7
    q0 = np.zeros(12)
    q0[[5, 8, 11]] = (1.0, 2.0, 1.5)
    start = world.start(q0)
    assert np.allclose(np.cumsum(start[2:6])[1:], (1.01, 2.0, 1.49))
    unknown = sim.Perturbation(joint_damping=(0.5, 1.0, 2.0), armature=(0.01, 0.02, 0.03)).robot(p).model
    assert np.array_equal(unknown.dof_damping, [0, 0, 0, 0.5, 1.0, 2.0])  # the hinges' dofs, not the root's
    assert np.array_equal(unknown.dof_armature, [0, 0, 0, 0.01, 0.02, 0.03])
    assert not np.any(world.robot(p).model.dof_damping) and not np.any(world.robot(p).model.dof_armature)
    for bad, name in (({"torso_mass_factor": 0.0}, "torso_mass_factor"), ({"delay": -1e-3}, "delay"),
                      ({"delay": np.nan}, "delay"), ({"floor_shift": 0.6}, "floor_shift"), ({"mu": -1.0}, "mu"),
                      ({"initial_angle_error": (0.1, 0.2)}, "initial_angle_error"),
                      ({"joint_damping": (1.0, -0.1, 0.0)}, "joint_damping"), ({"joint_damping": 1.0}, "joint_damping"),
                      ({"armature": (0.0, np.inf, 0.0)}, "armature"), ({"armature": (0.1, 0.1)}, "armature")):
        with pytest.raises(ValueError, match=name):
            sim.Perturbation(**bad)


def test_the_delay_line_applies_each_command_delay_seconds_later():
    line = sim.DelayLine(0.002, np.zeros(3))
    out = [line(k * 1e-3, np.full(3, float(k)))[0] for k in range(6)]
    assert out == [0.0, 0.0, 0.0, 1.0, 2.0, 3.0]  # before the first command arrives, the resting torques
    assert sim.DelayLine(0.0, None)(0.5, np.ones(3)) is not None


def test_a_replay_records_the_state_controls_and_contacts_of_every_sample(landing_jump):
    run = replay(landing_jump, feedback=TRACKING, hold_time=0.05)
    n = len(run.t)
    assert run.qpos.shape == run.qvel.shape == run.ctrl.shape == (n, 6) and run.held
    np.testing.assert_allclose(generalized(run.q), run.qpos, atol=1e-12)  # the body coordinates are MuJoCo's
    hold = slice(run.plan_end, None)
    assert np.allclose(run.ctrl[hold, 3:], generalized(landing_jump.q[-1])[0][3:])  # the servos hold the end
    assert np.all(np.diff(run.t) > 0)


def test_standing_still_through_the_loop_reads_the_weight(landing_jump):
    """The Stand controller, run by the loop: the mean floor force it reads is the robot's weight."""
    p = landing_jump.params
    robot = build(p)
    posture = generalized(landing_jump.q[-1])[0]
    d = robot.data()
    torque = sim.static_torques(robot, posture)
    sim.preload(robot, d, posture, torque, 0.0)
    stand = Stand(posture, torque, HOLD, steps=2000, window=400)
    run = sim.run(robot, d, stand)
    assert len(run.t) == 2001 and len(stand.readings) == 400
    assert np.mean(stand.readings) == pytest.approx(p.total_mass * p.g, abs=0.05 * p.g)


def test_the_campaign_in_parallel_is_the_serial_campaign(landing_jump):
    """Each trial depends on its seed alone: two workers give the records of one, in seed order."""
    serial = cp.campaign(landing_jump, 2, first_seed=3, workers=1)
    parallel = cp.campaign(landing_jump, 2, first_seed=3, workers=2)
    assert [r["seed"] for r in parallel] == [3, 4]
    assert parallel == serial
    with pytest.raises(ValueError, match="workers"):
        cp.campaign(landing_jump, 2, workers=0)
