"""The servo level: decoupling (eq. 11) checked by forward dynamics, and its limits."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.control.osc import OperationalSpaceController
from cosmos_lang.control.so3_kernel import log3
from cosmos_lang.geometry import Pose
from cosmos_lang.geometry.rotations import exp_so3, log_so3
from cosmos_lang.setpoints import CartesianSample, ControllerConfig, GoalAttraction, NullSpaceGains, TaskGains, TaskSpace

from .conftest import GOOD, forward_dynamics_task_acceleration

FREE = dict(friction_compensation=False)  # the oracle (pin.aba) has no friction


def random_setpoint(arm, q, rng, offset_m=0.02, angle_rad=0.3):
    T = arm.tool_pose(q)
    return CartesianSample(
        T[:3, 3] + rng.uniform(-offset_m, offset_m, 3),
        exp_so3(rng.normal(size=3) * angle_rad) @ T[:3, :3],
        rng.normal(size=6) * 0.1,
        rng.normal(size=6),
    )


@pytest.mark.parametrize("q", GOOD)
def test_pose_task_end_effector_behaves_as_a_unit_mass_per_axis(arm, q):
    controller = OperationalSpaceController(arm, ControllerConfig(**FREE))
    rng = np.random.default_rng(11)
    terms = controller.evaluate_parameters(q)
    for _ in range(10):
        qd = rng.normal(size=6) * 0.5
        out = controller.servo(terms, q, qd, random_setpoint(arm, q, rng))
        assert not out.saturated
        np.testing.assert_allclose(forward_dynamics_task_acceleration(arm, q, qd, out.tau), out.F_star, atol=1e-8)


def test_the_command_is_pd_plus_feedforward_with_an_exact_orientation_error(arm):
    gains = TaskGains(kp_1_s2=(100, 50, 25, 80, 40, 20), kv_1_s=(20, 14, 10, 18, 12, 9))
    controller = OperationalSpaceController(arm, ControllerConfig(gains=gains, **FREE))
    q, qd = GOOD[0], np.full(6, 0.1)
    rng = np.random.default_rng(2)
    sp = random_setpoint(arm, q, rng, angle_rad=0.9)
    out = controller.servo(controller.evaluate_parameters(q), q, qd, sp)
    T = arm.tool_pose(q)
    error = np.concatenate([sp.position_m - T[:3, 3], log_so3(sp.rotation @ T[:3, :3].T)])
    expected = sp.acceleration + np.array(gains.kv_1_s) * (sp.velocity - arm.tool_jacobian(q) @ qd) + np.array(gains.kp_1_s2) * error
    np.testing.assert_allclose(out.error, error, atol=1e-12)
    np.testing.assert_allclose(out.F_star, expected, atol=1e-10)


def test_kernel_log_is_exact_up_to_180_degrees():
    rng = np.random.default_rng(5)
    for angle in np.concatenate([rng.uniform(0, np.pi, 200), [np.pi, np.pi - 1e-5, 1e-9, 0.0]]):
        axis = rng.normal(size=3)
        w = axis / np.linalg.norm(axis) * angle
        got = np.empty(3)
        log3(exp_so3(w), got)
        if angle < np.pi - 1e-6:
            np.testing.assert_allclose(got, w, atol=1e-8)
        else:  # at 180 degrees either opposite axis is right
            np.testing.assert_allclose(np.abs(got), np.abs(w), atol=1e-5)


@pytest.mark.parametrize("task, rows", [(TaskSpace.POSITION, [0, 1, 2]), (TaskSpace.POSITION_AXIS, None)])
def test_redundant_tasks_decouple_their_own_coordinates(arm, task, rows):
    controller = OperationalSpaceController(arm, ControllerConfig(task=task, **FREE))
    rng = np.random.default_rng(4)
    for q in GOOD:
        terms = controller.evaluate_parameters(q)
        qd = rng.normal(size=6) * 0.3
        out = controller.servo(terms, q, qd, random_setpoint(arm, q, rng))
        assert not out.saturated  # decoupling holds only within the actuator limits
        xdd = forward_dynamics_task_acceleration(arm, q, qd, out.tau)
        if task is TaskSpace.POSITION:
            np.testing.assert_allclose(xdd[:3], out.F_star[:3], atol=1e-8)
        else:
            task_xdd = np.concatenate([xdd[:3], terms.axis_basis @ xdd[3:]])
            np.testing.assert_allclose(task_xdd, out.F_star[:5], atol=1e-8)


def test_null_space_motion_does_not_disturb_the_position_task(arm):
    """N^T Gamma_0 (section 7): the posture pull changes the joints, not the tool point's acceleration."""
    q, qd = GOOD[1], np.random.default_rng(8).normal(size=6) * 0.3
    T = arm.tool_pose(q)
    sp = CartesianSample(T[:3, 3], T[:3, :3], np.zeros(6), np.zeros(6))
    plain = OperationalSpaceController(arm, ControllerConfig(task="position", null_space=NullSpaceGains(0.0), **FREE))
    posture = NullSpaceGains(kv_1_s=10.0, kp_1_s2=50.0, q_posture_rad=tuple(q + 0.5))
    pulled = OperationalSpaceController(arm, ControllerConfig(task="position", null_space=posture, **FREE))
    out_a = plain.servo(plain.evaluate_parameters(q), q, qd, sp)
    out_b = pulled.servo(pulled.evaluate_parameters(q), q, qd, sp)
    assert not (out_a.saturated or out_b.saturated)
    a, b = out_a.tau, out_b.tau
    assert np.abs(a - b).max() > 1.0  # the posture term does act
    xdd_a = forward_dynamics_task_acceleration(arm, q, qd, a)
    xdd_b = forward_dynamics_task_acceleration(arm, q, qd, b)
    np.testing.assert_allclose(xdd_a[:3], xdd_b[:3], atol=1e-8)


def test_goal_attraction_saturates_the_desired_velocity(arm):
    """Khatib's velocity saturation: x_d_d = (kp/kv) e clipped at v_max, F* = -kv (x_d - x_d_d)."""
    controller = OperationalSpaceController(arm, ControllerConfig(**FREE))
    q, qd = GOOD[0], np.zeros(6)
    T = arm.tool_pose(q)
    goal = Pose.from_matrix(T) @ Pose((0.3, 0.0, 0.0))
    out = controller.servo(controller.evaluate_parameters(q), q, qd, GoalAttraction(goal, v_max_m_s=0.1))
    # At rest F* = kv x_d_d; x_d_d points at the goal with the saturated speed 0.1 m/s.
    direction = (goal.position - T[:3, 3]) / np.linalg.norm(goal.position - T[:3, 3])
    np.testing.assert_allclose(out.F_star[:3], 20.0 * 0.1 * direction, atol=1e-9)
    near = Pose.from_matrix(T) @ Pose((0.001, 0.0, 0.0))
    out = controller.servo(controller.evaluate_parameters(q), q, qd, GoalAttraction(near, v_max_m_s=0.1))
    np.testing.assert_allclose(np.linalg.norm(out.F_star[:3]), 100.0 * 0.001, rtol=1e-6)  # kv (kp/kv) e = kp e


def test_torques_saturate_at_the_actuator_limits_and_say_so(arm):
    controller = OperationalSpaceController(arm, ControllerConfig(**FREE))
    q = GOOD[0]
    T = arm.tool_pose(q)
    far = CartesianSample(T[:3, 3] + [2.0, 0, 0], T[:3, :3], np.zeros(6), np.zeros(6))
    out = controller.servo(controller.evaluate_parameters(q), q, np.zeros(6), far)
    assert out.saturated
    np.testing.assert_array_less(np.abs(out.tau), arm.torque_limit + 1e-12)
    assert np.any(np.abs(out.tau_unsaturated) > arm.torque_limit)


def friction_torque(arm, q, qd, sp, gains, ticks: int = 300, stepped: bool = False, slew_1_s: float | None = None):
    """The compensation's torque after `ticks` ticks of the same input (with `slew_1_s` [1/s], the Coulomb term is slew-limited).

    `stepped`: the command before compensation has just stepped from zero to its value.
    """
    on = OperationalSpaceController(arm, ControllerConfig(gains=gains, null_space=NullSpaceGains(0.0), coulomb_slew_1_s=slew_1_s))
    off = OperationalSpaceController(arm, ControllerConfig(gains=gains, null_space=NullSpaceGains(0.0), friction_compensation=False))
    terms, state = on.evaluate_parameters(q), on.new_state()
    without = off.servo(terms, q, qd, sp).tau_unsaturated
    if not stepped:  # the command before friction compensation has been this for a while
        state[on.layout.S_TAUPREV : on.layout.S_TAUPREV + arm.dof] = without
    for _ in range(ticks):
        with_friction = on.servo(terms, q, qd, sp, state=state).tau_unsaturated
    return with_friction - without


def test_a_slewed_coulomb_term_changes_by_at_most_its_slew_per_tick(arm):
    q, qd = GOOD[0], np.array([0.5, -0.5, 0.2, 0.1, -0.1, 0.3])
    T = arm.tool_pose(q)
    cruising = CartesianSample(T[:3, 3], T[:3, :3], arm.tool_jacobian(q) @ qd, np.zeros(6))
    gains = TaskGains(kp_1_s2=(0.0,) * 6, kv_1_s=(20.0,) * 6)
    links, cfg = arm.params.links, ControllerConfig(coulomb_slew_1_s=5.0)
    viscous = np.array([l.viscous_Nms for l in links]) * qd
    target = np.array([l.coulomb_Nm for l in links]) * np.sign(qd)
    slew_per_tick = cfg.coulomb_slew_1_s * np.asarray(arm.torque_limit) / cfg.servo_rate_hz  # [N m]
    for ticks in (1, 2, 5):
        coulomb = friction_torque(arm, q, qd, cruising, gains, ticks, slew_1_s=5.0) - viscous
        np.testing.assert_allclose(coulomb, np.clip(target, -ticks * slew_per_tick, ticks * slew_per_tick), rtol=1e-6, atol=1e-9)
    # A command that steps anyway takes the Coulomb term along: within the step it may move as far.
    coulomb = friction_torque(arm, q, qd, cruising, gains, 1, stepped=True, slew_1_s=5.0) - viscous
    off = OperationalSpaceController(arm, ControllerConfig(gains=gains, null_space=NullSpaceGains(0.0), friction_compensation=False))
    step = np.abs(off.servo(off.evaluate_parameters(q), q, qd, cruising).tau_unsaturated)  # from zero
    np.testing.assert_allclose(coulomb, np.clip(target, -np.maximum(step, slew_per_tick), np.maximum(step, slew_per_tick)), rtol=1e-6, atol=1e-9)


def test_friction_compensation_is_viscous_plus_coulomb_along_the_steady_motion(arm):
    q, qd = GOOD[0], np.array([0.5, -0.5, 0.2, 0.1, -0.1, 0.3])
    T = arm.tool_pose(q)
    v = arm.tool_jacobian(q) @ qd
    cruising = CartesianSample(T[:3, 3], T[:3, :3], v, np.zeros(6))  # moving as desired: qdd* = 0
    no_feedback = TaskGains(kp_1_s2=(0.0,) * 6, kv_1_s=(20.0,) * 6)
    extra = friction_torque(arm, q, qd, cruising, no_feedback)
    links = arm.params.links
    expected = [l.viscous_Nms * w + l.coulomb_Nm * np.sign(w) for l, w in zip(links, qd)]
    np.testing.assert_allclose(extra, expected, rtol=1e-6)


def test_coulomb_compensation_of_a_joint_at_rest_follows_the_commanded_acceleration(arm):
    q = GOOD[0]
    T = arm.tool_pose(q)
    push_x = CartesianSample(T[:3, 3] + [0.05, 0, 0], T[:3, :3], np.zeros(6), np.zeros(6))
    extra = friction_torque(arm, q, np.zeros(6), push_x, TaskGains())
    controller = OperationalSpaceController(arm, ControllerConfig(friction_compensation=False, null_space=NullSpaceGains(0.0)))
    terms = controller.evaluate_parameters(q)
    tau_motion = terms.JT_Lambda @ controller.servo(terms, q, np.zeros(6), push_x).F_star[:6]
    qdd_star = terms.A_inv @ tau_motion
    cfg = ControllerConfig()
    coulomb = np.array([l.coulomb_Nm for l in arm.params.links])
    np.testing.assert_allclose(extra, coulomb * np.tanh(cfg.coulomb_horizon_s * qdd_star / cfg.coulomb_smoothing_rad_s), rtol=1e-9, atol=1e-12)
    assert np.abs(extra).max() > 1.0  # it does act


def test_joint_rate_limit_damps_only_beyond_the_limit(arm):
    cfg = ControllerConfig(joint_velocity_limit_rad_s=1.0, **FREE)
    controller = OperationalSpaceController(arm, cfg)
    q = GOOD[0]
    T = arm.tool_pose(q)
    sp = CartesianSample(T[:3, 3], T[:3, :3], np.zeros(6), np.zeros(6))
    terms = controller.evaluate_parameters(q)
    slow, fast = np.array([0.9, 0, 0, 0, 0, 0]), np.array([1.2, 0, 0, 0, 0, 0])
    reference = OperationalSpaceController(arm, ControllerConfig(joint_velocity_limit_rad_s=10.0, **FREE))
    assert np.allclose(controller.servo(terms, q, slow, sp).tau_unsaturated, reference.servo(terms, q, slow, sp).tau_unsaturated)
    diff = controller.servo(terms, q, fast, sp).tau_unsaturated - reference.servo(terms, q, fast, sp).tau_unsaturated
    A11 = arm.mass_matrix(q)[0, 0]
    assert diff[0] == pytest.approx(-cfg.joint_velocity_damping_1_s * A11 * 0.2, rel=1e-9)
    assert np.allclose(diff[1:], 0.0)
