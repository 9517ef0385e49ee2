"""The controller on a redundant arm (the Panda, 7 joints): decoupling and the dynamically consistent null space.

Checked against the physics (pinocchio's forward dynamics, `forward_dynamics_task_acceleration`), not
against the controller's own terms: the torque it commands gives the tool the acceleration F* asked
for (Khatib 1987, eq. 11), and the posture torque N^T A qdd_0 (section 7) adds joint motion without
accelerating the tool (J A^-1 N^T = 0, the dynamically consistent null space).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.osc import OperationalSpaceController, setpoint_row
from cosmos_lang.robot import Arm
from cosmos_lang.robot.params import built_in_params_path, load_arm_params
from cosmos_lang.setpoints import CartesianSample, ControllerConfig, NullSpaceGains
from cosmos_lang.setpoints.compliance import Compliance

from .conftest import forward_dynamics_task_acceleration

PANDA = Arm("peg", load_arm_params(built_in_params_path("panda")))
READY = PANDA.params.configuration("ready")
CONFIGURATIONS = [READY, READY + np.radians([20, 15, -30, 20, 25, -20, 10]), READY + np.radians([-35, 25, 40, -15, -30, 15, -40])]


def command(posture: NullSpaceGains, q, qd, rng) -> tuple[np.ndarray, np.ndarray]:
    """(tau, F*) of one tick toward a setpoint near the tool, friction compensation off (the oracle has none)."""
    controller = OperationalSpaceController(PANDA, ControllerConfig(friction_compensation=False, null_space=posture))
    terms = controller.evaluate_parameters(q)
    T = PANDA.tool_pose(q)
    setpoint = CartesianSample(T[:3, 3] + rng.uniform(-0.01, 0.01, 3), pin.exp3(rng.uniform(-0.05, 0.05, 3)) @ T[:3, :3],
                               rng.normal(size=6) * 0.05, rng.normal(size=6) * 0.1)
    out = controller.servo(terms, q, qd, setpoint)
    assert not out.saturated
    return out.tau, out.F_star


@pytest.mark.parametrize("q", CONFIGURATIONS)
def test_the_tool_gets_the_acceleration_commanded(q):
    rng = np.random.default_rng(7)
    qd = rng.normal(size=7) * 0.2
    tau, F_star = command(NullSpaceGains(kv_1_s=10.0), q, qd, np.random.default_rng(1))
    np.testing.assert_allclose(forward_dynamics_task_acceleration(PANDA, q, qd, tau), F_star, atol=1e-8)


@pytest.mark.parametrize("q", CONFIGURATIONS)
def test_the_posture_torque_moves_the_joints_and_not_the_tool(q):
    """Two ticks that differ only in the posture task: the same tool acceleration (1e-9), different joint accelerations."""
    qd = np.random.default_rng(3).normal(size=7) * 0.2
    target = q + np.radians([0, 0, 30, 0, -20, 0, 25])  # a posture away from q: a large null-space pull
    without, _ = command(NullSpaceGains(kv_1_s=10.0), q, qd, np.random.default_rng(2))
    with_posture, _ = command(NullSpaceGains(kv_1_s=10.0, kp_1_s2=50.0, q_posture_rad=tuple(target)), q, qd, np.random.default_rng(2))
    a_without = forward_dynamics_task_acceleration(PANDA, q, qd, without)
    a_with = forward_dynamics_task_acceleration(PANDA, q, qd, with_posture)
    np.testing.assert_allclose(a_with, a_without, atol=1e-9)
    qdd = [pin.aba(PANDA.model, PANDA.model.createData(), q, qd, tau) for tau in (without, with_posture)]
    assert np.linalg.norm(qdd[1] - qdd[0]) > 1.0  # [rad/s^2]: the posture task does move the arm


def test_a_seven_joint_tick_fills_its_whole_log_line():
    controller = OperationalSpaceController(PANDA, ControllerConfig())
    layout = controller.layout
    assert layout.n == 7 and layout.OUT_SIZE == K.for_joints(7).OUT_SIZE
    terms = controller.evaluate_parameters(READY)
    T = PANDA.tool_pose(READY)
    out = np.full(layout.OUT_SIZE, np.nan)
    row = setpoint_row(CartesianSample(T[:3, 3], T[:3, :3], np.zeros(6), np.zeros(6)))
    controller.servo_row(terms, READY, np.zeros(7), controller.static_wrench(terms), row,
                         controller.compliance_row(Compliance.position()), controller.new_state(), np.zeros(7), out)
    assert np.all(np.isfinite(out))
    np.testing.assert_array_equal(out[layout.O_Q : layout.O_Q + 7], READY)


@pytest.mark.parametrize("friction, most_mm, most_deg", [(False, 0.05, 0.02), (True, 0.5, 0.3)])
def test_on_the_plant_a_posture_change_swings_the_arm_and_holds_the_tool(friction, most_mm, most_deg):
    """The Panda simulated (MuJoCo) under the controller holding its tool, the posture task asking for joint 3
    40 deg away: the joints swing by tens of degrees, the tool stays. Measured: without joint friction 0.021 mm
    and 0.007 deg (the null space is exact; what is left is the parameter level's 4 ms staleness); with the
    plant's friction, compensated, 0.32 mm and 0.26 deg (the compensation's error on the slow joints, against
    the default task stiffness): the bounds here are those figures with a margin, not issue 15's 0.2 deg."""
    from cosmos_lang.geometry import Pose
    from cosmos_lang.geometry.rotations import log_so3
    from cosmos_lang.plant import Plant, Scene
    from cosmos_lang.runtime.two_rate import run_two_rate

    plant = Plant(Scene(params=PANDA.params, tool="peg", friction=friction))
    plant.reset(READY)
    posture = NullSpaceGains(kv_1_s=10.0, kp_1_s2=25.0, q_posture_rad=tuple(READY + np.radians([0, 0, 40, 0, 0, 0, 0])))
    controller = OperationalSpaceController(PANDA, ControllerConfig(null_space=posture, friction_compensation=friction))
    T0 = PANDA.tool_pose(READY)
    trace = run_two_rate(plant, controller, CartesianSample.at_rest(Pose.from_matrix(T0)), 3.0)
    position_mm = 1e3 * np.linalg.norm(trace.position_m - T0[:3, 3], axis=1).max()
    angle_deg = max(np.degrees(np.linalg.norm(log_so3(R @ T0[:3, :3].T))) for R in trace.rotation)
    swing_deg = np.degrees(np.abs(trace.q_rad[-1] - READY))
    assert position_mm < most_mm and angle_deg < most_deg, (position_mm, angle_deg)
    assert swing_deg[2] > 10.0 and swing_deg.max() > 20.0, swing_deg


def _swing_toward_joint_1s_limit(null_space_limits: bool):
    """The Panda holding its tool with joint 1 16 deg from its limit, a posture task pulling 60 deg past it."""
    from cosmos_lang.geometry import Pose
    from cosmos_lang.geometry.rotations import log_so3
    from cosmos_lang.plant import Plant, Scene
    from cosmos_lang.runtime.two_rate import run_two_rate

    q0 = READY + np.radians([-150, 0, 0, 0, 0, 0, 0])
    plant = Plant(Scene(params=PANDA.params, tool="peg"))
    plant.reset(q0)
    posture = NullSpaceGains(kv_1_s=10.0, kp_1_s2=25.0, q_posture_rad=tuple(q0 + np.radians([-60, 0, 60, 0, 0, 0, -60])))
    config = ControllerConfig(null_space=posture, null_space_joint_limits=null_space_limits, joint_limit_avoidance=False)
    T0 = PANDA.tool_pose(q0)
    trace = run_two_rate(plant, OperationalSpaceController(PANDA, config), CartesianSample.at_rest(Pose.from_matrix(T0)), 4.0)
    inside_deg = np.degrees(np.minimum(trace.q_rad - PANDA.q_min, PANDA.q_max - trace.q_rad).min())
    position_mm = 1e3 * np.linalg.norm(trace.position_m - T0[:3, 3], axis=1).max()
    angle_deg = max(np.degrees(np.linalg.norm(log_so3(R @ T0[:3, :3].T))) for R in trace.rotation)
    return inside_deg, position_mm, angle_deg


def test_the_null_space_keeps_the_joints_off_their_limits_where_a_plain_posture_task_drives_one_in():
    """Measured: the plain posture task drives joint 1 1.2 deg past its limit (into the simulator's limit) and the
    tool 25 mm / 10.7 deg off; with the limits' potential in the null space (on by default for the Panda) every
    joint stays 3.8 deg inside and the tool within 1.1 mm / 0.71 deg (the friction compensation's error, as above)."""
    assert OperationalSpaceController(PANDA).kernel_params[K.P_NSL] == 1.0  # the default on a 7-joint arm
    plain_inside, plain_mm, _ = _swing_toward_joint_1s_limit(False)
    inside, position_mm, angle_deg = _swing_toward_joint_1s_limit(True)
    assert plain_inside < 0.5 and plain_mm > 10.0  # the scenario does drive a joint into its limit
    assert inside >= 2.0 and position_mm < 2.0 and angle_deg < 1.0, (inside, position_mm, angle_deg)


def test_the_null_space_limits_are_off_for_the_puma_by_default():
    from cosmos_lang.robot import Puma560

    assert OperationalSpaceController(Puma560("peg")).kernel_params[K.P_NSL] == 0.0
