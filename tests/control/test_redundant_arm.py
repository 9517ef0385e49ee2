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


def test_the_null_space_limits_are_on_for_the_panda_and_off_for_the_puma_by_default():
    from cosmos_lang.robot import Puma560

    assert OperationalSpaceController(PANDA).kernel_params[K.P_NSL] == 1.0
    assert OperationalSpaceController(Puma560("peg")).kernel_params[K.P_NSL] == 0.0
    assert OperationalSpaceController(PANDA, ControllerConfig(null_space_joint_limits=False)).kernel_params[K.P_NSL] == 0.0


@pytest.mark.parametrize("q", CONFIGURATIONS)
def test_a_link_repulsion_through_the_null_space_does_not_move_the_tool(q):
    """`null_space_torque` (control/avoidance.py): N^T tau, from the parameter level's packed terms. The tool's
    acceleration is the same with and without it (1e-9), the joints' is not."""
    from cosmos_lang.control.avoidance import null_space_torque

    controller = OperationalSpaceController(PANDA, ControllerConfig(friction_compensation=False))
    terms, L = controller.evaluate_parameters(q), controller.layout
    push = np.random.default_rng(5).normal(size=7) * 5.0  # [N m] a link's repulsion, J_p^T F_p
    projected = np.zeros(7)
    null_space_torque(terms.packed, L.T_NTA, L.T_AINV, 7, push, projected)
    qd = np.zeros(7)
    gravity = PANDA.gravity(q)
    np.testing.assert_allclose(forward_dynamics_task_acceleration(PANDA, q, qd, gravity + projected),
                               forward_dynamics_task_acceleration(PANDA, q, qd, gravity), atol=1e-9)
    assert np.linalg.norm(pin.aba(PANDA.model, PANDA.model.createData(), q, qd, gravity + projected)) > 1.0


def test_the_avoidance_splits_the_links_repulsion_on_the_panda_only():
    """The post of program 12 beside the Panda's elbow: the elbow's pairs go to the null space, none to the task;
    the PUMA (no joints to spare) keeps the paper's composition."""
    from cosmos_lang.control.avoidance import Avoidance
    from cosmos_lang.geometry.pose import Pose
    from cosmos_lang.geometry.shapes import Cylinder, PlacedShape
    from cosmos_lang.robot import Puma560
    from cosmos_lang.control import avoidance_kernel as A
    from cosmos_lang.setpoints.obstacles import Obstacle, eta_for

    post = Obstacle("post", (PlacedShape(Cylinder(0.03, 0.2), Pose()),), Pose((0.05, 0.09, 0.8)), rho0_m=0.08,
                    eta=eta_for(30.0, 0.02, 0.08))
    q = READY + np.radians([10, 20, 10, 10, 0, 0, 0])
    avoidance = Avoidance(PANDA, [post])
    assert avoidance.links_in_null_space
    terms = avoidance.evaluate(q, 0.0)
    assert terms.count and np.all(terms.pairs[: terms.count, A.PA_LINK] < 6)  # the upper arm and the elbow
    task, null = np.zeros(7), np.zeros(7)
    avoidance.torque(q, 0.0, terms, task, null)
    whole = np.zeros(7)
    Avoidance(PANDA, [post], ControllerConfig(null_space_link_avoidance=False)).torque(q, 0.0, terms, whole)
    assert np.linalg.norm(null) > 0.0 and np.all(task == 0.0)
    np.testing.assert_allclose(task + null, whole, rtol=1e-12, atol=1e-12)
    assert not Avoidance(Puma560("peg"), [post]).links_in_null_space


def test_the_force_axes_free_gate_is_shorter_on_the_panda():
    """docs/controller.md, "Force axes out of contact": 0.1 s on the PUMA, 20 ms on an arm with joints to spare."""
    from cosmos_lang.robot import Puma560

    assert OperationalSpaceController(PANDA).kernel_params[K.P_FREE_AFTER] == 0.02
    assert OperationalSpaceController(Puma560("peg")).kernel_params[K.P_FREE_AFTER] == 0.1
    assert OperationalSpaceController(PANDA, ControllerConfig(force_free_after_s=0.05)).kernel_params[K.P_FREE_AFTER] == 0.05
    with pytest.raises(ValueError, match="force_free_after_s must be > 0"):
        ControllerConfig(force_free_after_s=0.0)
