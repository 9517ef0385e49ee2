"""Force control in a compliance frame: sensing, selection, force commands, decoupling (section 9)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.osc import VELOCITY_LIMIT_GAIN_1_S, OperationalSpaceController
from cosmos_lang.geometry import Pose
from cosmos_lang.geometry.transforms import rotx, rotz
from cosmos_lang.setpoints import CartesianSample, ControllerConfig
from cosmos_lang.setpoints.compliance import Compliance, ForceGains

from .conftest import GOOD

FREE = dict(friction_compensation=False)


def flange_reading(arm, q, force_on_env_world, point_world):
    """What the wrist sensor reads (flange on tool, sensor axes, about its origin) when the tool,
    at rest, pushes the environment with `force_on_env_world` at `point_world` (tool statics)."""
    T_s = arm.flange_pose(q)
    R_s, p_s = T_s[:3, :3], T_s[:3, 3]
    mass, com_flange, _ = arm.tool.mass_properties()
    weight = mass * np.array(arm.params.gravity_m_s2)
    com = p_s + R_s @ com_flange
    # flange + weight + environment-on-tool = 0, forces and moments about p_s
    F_flange = -weight + force_on_env_world
    M_flange = -np.cross(com - p_s, weight) + np.cross(point_world - p_s, force_on_env_world)
    return np.concatenate([R_s.T @ F_flange, R_s.T @ M_flange])


@pytest.fixture()
def controller(arm):
    return OperationalSpaceController(arm, ControllerConfig(**FREE))


def test_sensed_wrench_is_what_the_robot_applies_in_the_frame(arm, controller):
    q = GOOD[0]
    terms = controller.evaluate_parameters(q)
    T = arm.tool_pose(q)
    frame = Pose.from_matrix(np.block([[rotz(0.4)[:3, :3] @ rotx(0.3)[:3, :3], np.array([[0.5], [0.1], [0.3]])], [np.zeros((1, 3)), 1.0]]))
    F = np.array([3.0, -7.0, 12.0])  # robot on environment, at the tool point
    raw = flange_reading(arm, q, F, T[:3, 3])
    out = controller.servo(terms, q, np.zeros(6), CartesianSample.at_rest(Pose.from_matrix(T)), wrench_raw=raw, compliance=Compliance(frame=frame))
    R_c, o_c = frame.rotation, frame.position
    np.testing.assert_allclose(out.wrench[:3], R_c.T @ F, atol=1e-9)
    np.testing.assert_allclose(out.wrench[3:], R_c.T @ np.cross(T[:3, 3] - o_c, F), atol=1e-9)


def test_at_rest_out_of_contact_nothing_is_sensed_and_taring_removes_a_bias(arm, controller):
    q = GOOD[1]
    terms = controller.evaluate_parameters(q)
    bias = np.array([0.7, -1.1, 2.0, 0.05, -0.03, 0.02])
    raw = controller.static_wrench(terms) + bias
    hold = CartesianSample.at_rest(Pose.from_matrix(arm.tool_pose(q)))
    state = controller.new_state()
    assert np.abs(controller.servo(terms, q, np.zeros(6), hold, wrench_raw=raw, state=state.copy()).wrench).max() > 0.5
    controller.tare(terms, q, np.zeros(6), raw, state)
    np.testing.assert_allclose(state[K.S_BIAS : K.S_BIAS + 6], bias, atol=1e-9)
    np.testing.assert_allclose(controller.servo(terms, q, np.zeros(6), hold, wrench_raw=raw, state=state).wrench, 0.0, atol=1e-9)
    with pytest.raises(ValueError, match="static"):  # beyond a creep (osc.CREEP_RATE_RAD_S): motion, not a bias
        controller.tare(terms, q, np.full(6, 0.02), raw, state)


def test_motion_commands_do_not_leak_into_force_axes(arm, controller):
    """Omega F*: a large position error along a force axis produces no command along it."""
    q = GOOD[0]
    terms = controller.evaluate_parameters(q)
    T = arm.tool_pose(q)
    frame = Pose.from_matrix(np.block([[rotx(0.7)[:3, :3], T[:3, 3:4]], [np.zeros((1, 3)), 1.0]]))
    z_force = Compliance(frame=frame, force_axes=(False, False, True, False, False, False), wrench_N=(0, 0, 0, 0, 0, 0), force_gains=ForceGains(kp=0, ki_1_s=0))
    off = CartesianSample(T[:3, 3] + frame.rotation @ [0.0, 0.0, 0.05], T[:3, :3], np.zeros(6), np.zeros(6))
    out = controller.servo(terms, q, np.zeros(6), off, compliance=z_force)
    z_world = frame.rotation[:, 2]
    assert abs(out.F_star[:3] @ z_world) < 1e-9
    np.testing.assert_allclose(out.selection, [1, 1, 0, 1, 1, 1])


def test_a_force_axis_applies_its_desired_force_through_the_operational_force(arm):
    """At rest and in balance (sensed = desired), Gamma = J^T F_d on top of gravity: the force is exerted."""
    controller = OperationalSpaceController(arm, ControllerConfig(**FREE))
    q = GOOD[0]
    terms = controller.evaluate_parameters(q)
    T = arm.tool_pose(q)
    down = Pose(tuple(T[:3, 3]), (0.0, 1.0, 0.0, 0.0))  # z into the surface
    press = Compliance(frame=down, force_axes=(False, False, True, False, False, False), wrench_N=(0, 0, 10.0, 0, 0, 0))
    raw = flange_reading(arm, q, np.array([0.0, 0.0, -10.0]), T[:3, 3])  # the table pushes back 10 N
    out = controller.servo(terms, q, np.zeros(6), CartesianSample.at_rest(Pose.from_matrix(T)), wrench_raw=raw, compliance=press)
    J = arm.tool_jacobian(q)
    np.testing.assert_allclose(out.tau_unsaturated, arm.gravity(q) + J[:3].T @ [0.0, 0.0, -10.0], atol=1e-6)


def test_in_contact_the_force_command_is_not_decoupled(arm):
    """Pressing with the contact taking the force: no extra wrench on the position axes, whatever the history."""
    controller = OperationalSpaceController(arm, ControllerConfig(**FREE))
    q = GOOD[0]
    terms = controller.evaluate_parameters(q)
    T = arm.tool_pose(q)
    down = Pose(tuple(T[:3, 3]), (0.0, 1.0, 0.0, 0.0))
    press = Compliance(frame=down, force_axes=(False, False, True, False, False, False), wrench_N=(0, 0, 10.0, 0, 0, 0))
    raw = flange_reading(arm, q, np.array([0.0, 0.0, -10.0]), T[:3, 3])
    state = controller.new_state(press)
    state[K.S_FREE] = 1.0  # it was free until now
    out = controller.servo(terms, q, np.zeros(6), CartesianSample.at_rest(Pose.from_matrix(T)), wrench_raw=raw, compliance=press, state=state)
    J = arm.tool_jacobian(q)
    np.testing.assert_allclose(out.tau_unsaturated, arm.gravity(q) + J[:3].T @ [0.0, 0.0, -10.0], atol=1e-6)
    assert state[K.S_FREE] == 0.0  # 10 N sensed: in contact


def test_selection_changes_blend_over_the_switch_time(arm, controller):
    q = GOOD[0]
    terms = controller.evaluate_parameters(q)
    T = arm.tool_pose(q)
    hold = CartesianSample.at_rest(Pose.from_matrix(T))
    z_force = Compliance(force_axes=(False, False, True, False, False, False), switch_time_s=0.05)
    state = controller.new_state(Compliance.position())  # from position everywhere
    weights = [controller.servo(terms, q, np.zeros(6), hold, compliance=z_force, state=state).selection[2] for _ in range(60)]
    s = np.clip(np.arange(1, 61) * 0.001 / 0.05, 0, 1)
    expected = 1 - s * s * (3 - 2 * s)
    np.testing.assert_allclose(weights, expected, atol=1e-12)


def test_force_axes_run_no_faster_than_their_velocity_limit(arm):
    """Contact lost while pushing: beyond the limit a strong damping holds the speed."""
    controller = OperationalSpaceController(arm, ControllerConfig(**FREE))
    q = GOOD[0]
    terms = controller.evaluate_parameters(q)
    T = arm.tool_pose(q)
    z = Compliance(force_axes=(False, False, True, False, False, False), velocity_limit=(0.05,) * 3 + (0.5,) * 3, force_gains=ForceGains(kv_1_s=0.0))
    J = arm.tool_jacobian(q)
    qd = np.linalg.solve(J, [0, 0, 0.08, 0, 0, 0])  # 8 cm/s along z, 3 cm/s over the limit
    out = controller.servo(terms, q, qd, CartesianSample(T[:3, 3], T[:3, :3], J @ qd, np.zeros(6)), compliance=z)
    assert out.F_star[2] == pytest.approx(-VELOCITY_LIMIT_GAIN_1_S * 0.03, rel=1e-6)


def test_external_push_on_position_axes_acts_on_each_axis_alone(arm):
    """With decoupling, a push along x accelerates x only (by F / M_xx); without, z moves too."""
    q = GOOD[0]
    T = arm.tool_pose(q)
    push = np.array([5.0, 0.0, 0.0])
    raw = flange_reading(arm, q, -push, T[:3, 3])  # the environment pushes the tool: robot-on-env = -push
    free = Compliance(stiffness_1_s2=(0,) * 6, damping_1_s=(0,) * 6)  # no feedback: only the push acts
    accelerations = {}
    for decouple in (True, False):
        controller = OperationalSpaceController(arm, ControllerConfig(external_force_decoupling=decouple, **FREE))
        terms = controller.evaluate_parameters(q)
        out = controller.servo(terms, q, np.zeros(6), CartesianSample.at_rest(Pose.from_matrix(T)), wrench_raw=raw, compliance=free)
        model, data = arm.model, arm.model.createData()
        J = arm.tool_jacobian(q)
        qdd = pin.aba(model, data, q, np.zeros(6), out.tau_unsaturated + J[:3].T @ push)
        accelerations[decouple] = J @ qdd
    Lambda = np.linalg.inv(arm.tool_jacobian(q) @ np.linalg.solve(arm.mass_matrix(q), arm.tool_jacobian(q).T))
    np.testing.assert_allclose(accelerations[True], [5.0 / Lambda[0, 0], 0, 0, 0, 0, 0], atol=1e-8)
    coupled = accelerations[False]
    assert np.abs(coupled[1:]).max() > 0.05 * abs(coupled[0])  # the coupling that decoupling removes


def test_a_force_command_in_free_space_moves_its_axis_alone(arm):
    """Out of contact, the force axis's command accelerates that axis only, not the position axes.

    Independent statement: the extra wrench C on the position axes p solves
    (Lambda^-1)_pp C_p = -(Lambda^-1 n)_p, so the acceleration Lambda^-1 (n + C) is zero on p.
    """
    q = GOOD[0]
    T = arm.tool_pose(q)
    raw = flange_reading(arm, q, np.zeros(3), T[:3, 3])  # nothing touches the tool
    gains = ForceGains(kp=0.0, ki_1_s=0.0, kv_1_s=0.0)  # the command is the desired force alone
    z = Compliance(force_axes=(False, False, True, False, False, False), wrench_N=(0, 0, 10.0, 0, 0, 0),
                   stiffness_1_s2=(0,) * 6, damping_1_s=(0,) * 6, force_gains=gains)
    accelerations = {}
    for decouple in (True, False):
        controller = OperationalSpaceController(arm, ControllerConfig(external_force_decoupling=decouple, **FREE))
        terms = controller.evaluate_parameters(q)
        state = controller.new_state(z)
        state[K.S_FREE] = 1.0  # out of contact for a second already
        out = controller.servo(terms, q, np.zeros(6), CartesianSample.at_rest(Pose.from_matrix(T)), wrench_raw=raw, compliance=z, state=state)
        qdd = pin.aba(arm.model, arm.model.createData(), q, np.zeros(6), out.tau_unsaturated)
        accelerations[decouple] = arm.tool_jacobian(q) @ qdd
    J = arm.tool_jacobian(q)
    inverse_mass = J @ np.linalg.solve(arm.mass_matrix(q), J.T)
    n, p = np.array([0, 0, 10.0, 0, 0, 0]), [0, 1, 3, 4, 5]
    C = np.zeros(6)
    C[p] = -np.linalg.solve(inverse_mass[np.ix_(p, p)], (inverse_mass @ n)[p])
    np.testing.assert_allclose(accelerations[True], inverse_mass @ (n + C), atol=1e-8)
    np.testing.assert_allclose(accelerations[True][p], 0.0, atol=1e-8)
    coupled = accelerations[False]
    assert np.abs(np.delete(coupled, 2)).max() > 0.05 * abs(coupled[2])  # what the decoupling removes


def test_position_axes_clip_their_error_at_the_maximum_deviation(arm, controller):
    q = GOOD[0]
    terms = controller.evaluate_parameters(q)
    T = arm.tool_pose(q)
    far = CartesianSample(T[:3, 3] + [0.2, 0.0, 0.0], T[:3, :3], np.zeros(6), np.zeros(6))
    capped = Compliance(max_deviation=(0.01, 0.01, 0.01, 0.1, 0.1, 0.1))
    out = controller.servo(terms, q, np.zeros(6), far, compliance=capped)
    kp = controller.config.gains.kp_1_s2[0]
    assert out.F_star[0] == pytest.approx(kp * 0.01, rel=1e-9)  # as if 1 cm away, not 20 cm


def test_the_pi_correction_saturates(arm, controller):
    q = GOOD[0]
    terms = controller.evaluate_parameters(q)
    T = arm.tool_pose(q)
    gains = ForceGains(kp=10.0, ki_1_s=0.0, pi_limit_N=5.0)
    z = Compliance(force_axes=(False, False, True, False, False, False), wrench_N=(0, 0, 20.0, 0, 0, 0), force_gains=gains)
    hold = CartesianSample.at_rest(Pose.from_matrix(T))
    with_pi = controller.servo(terms, q, np.zeros(6), hold, compliance=z).tau_unsaturated  # nothing sensed: error 20 N
    no_pi = controller.servo(terms, q, np.zeros(6), hold, compliance=Compliance(force_axes=z.force_axes, wrench_N=z.wrench_N, force_gains=ForceGains(kp=0.0, ki_1_s=0.0))).tau_unsaturated
    J = arm.tool_jacobian(q)
    np.testing.assert_allclose(with_pi - no_pi, J[:3].T @ [0.0, 0.0, 5.0], atol=1e-9)  # the correction is capped at 5 N


def test_a_frame_attached_to_the_tool_turns_with_it(arm, controller):
    """Attached at the tool point with the tool's axes: the sensed force comes out in tool axes."""
    q = GOOD[2]
    terms = controller.evaluate_parameters(q)
    T = arm.tool_pose(q)
    F = np.array([1.0, 2.0, -6.0])
    raw = flange_reading(arm, q, F, T[:3, 3])
    on_tool = Compliance(frame=Pose(), attached_to_tool=True)
    out = controller.servo(terms, q, np.zeros(6), CartesianSample.at_rest(Pose.from_matrix(T)), wrench_raw=raw, compliance=on_tool)
    np.testing.assert_allclose(out.wrench[:3], T[:3, :3].T @ F, atol=1e-9)
    np.testing.assert_allclose(out.wrench[3:], 0.0, atol=1e-9)  # the force acts at the frame's origin
