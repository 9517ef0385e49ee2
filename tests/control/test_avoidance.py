"""FIRAS (eq. 47) on every link and the joint-limit potential, against independent computations."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from cosmos_lang.control import avoidance_kernel as A
from cosmos_lang.control.avoidance import Avoidance
from cosmos_lang.geometry import Box, PlacedShape, Pose, Sphere
from cosmos_lang.setpoints import ControllerConfig
from cosmos_lang.setpoints.obstacles import ConstantVelocity, Obstacle, Waypoints, eta_for, firas_force

from .conftest import GOOD


def test_force_is_minus_the_derivative_of_the_potential():
    eta, rho0 = 3e-8, 0.1
    V = lambda r: eta * (1 / r**2 - 1 / rho0**2) ** 2  # noqa: E731 - eq. (47)
    for rho in (0.01, 0.03, 0.07, 0.099):
        h = 1e-7
        assert firas_force(rho, rho0, eta) == pytest.approx(-(V(rho + h) - V(rho - h)) / (2 * h), rel=1e-6)
        assert A.firas_force(rho, rho0, eta) == pytest.approx(firas_force(rho, rho0, eta), rel=1e-12)
    assert firas_force(0.1, rho0, eta) == 0.0 and firas_force(0.2, rho0, eta) == 0.0
    assert A.firas_force(-0.01, rho0, eta) == A.firas_force(A.RHO_FLOOR, rho0, eta)  # bounded in contact
    assert firas_force(0.02, 0.1, eta_for(50.0, 0.02, 0.1)) == pytest.approx(50.0)


def sphere_near_the_tool(arm, q, gap_m):
    T = arm.tool_pose(q)
    centre = T[:3, 3] + T[:3, 2] * (gap_m + 0.05)  # beyond the tip, along the tool axis
    return Obstacle("ball", (PlacedShape(Sphere(0.05)),), Pose(tuple(centre)), rho0_m=0.1, eta=1e-8)


def test_pairs_give_the_distance_and_the_jacobian_of_the_closest_point(arm):
    q = GOOD[0]
    ball = sphere_near_the_tool(arm, q, 0.03)
    avoidance = Avoidance(arm, [ball], ControllerConfig())
    terms = avoidance.evaluate(q, 0.0)
    rows = terms.pairs[: terms.count]
    tool_row = rows[rows[:, A.PA_LINK] == 5][0]
    # the tip is 3 cm from the ball; the peg counts as the capsule around it (1 cm radius): 2 cm
    assert tool_row[A.PA_RHO] == pytest.approx(0.03 - 0.01, abs=1e-9)
    pa = tool_row[A.PA_PA : A.PA_PA + 3]
    n = (pa - tool_row[A.PA_PB : A.PA_PB + 3]) / tool_row[A.PA_RHO]
    # independent: the Jacobian of that point from pinocchio, a frame put there on joint 6
    model = arm.model.copy()
    data = model.createData()
    pin.forwardKinematics(arm.model, arm.data, q)
    placement = arm.data.oMi[6].inverse() * pin.SE3(np.eye(3), pa)
    frame = model.addFrame(pin.Frame("p", 6, 0, placement, pin.FrameType.OP_FRAME))
    data = model.createData()
    J = pin.computeFrameJacobian(model, data, q, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    np.testing.assert_allclose(tool_row[A.PA_G : A.PA_G + 6], J[:3].T @ n, atol=1e-9)
    assert terms.clearance_m[0] == pytest.approx(tool_row[A.PA_RHO])


def test_the_estimated_distance_follows_the_joints_to_first_order(arm):
    q = GOOD[0]
    avoidance = Avoidance(arm, [sphere_near_the_tool(arm, q, 0.03)], ControllerConfig())
    terms = avoidance.evaluate(q, 0.0)
    row = terms.pairs[: terms.count][terms.pairs[: terms.count, A.PA_LINK] == 5][0]
    dq = np.random.default_rng(2).normal(size=6) * 1e-4
    later = avoidance.evaluate(q + dq, 0.0)
    row_later = later.pairs[: later.count][later.pairs[: later.count, A.PA_LINK] == 5][0]
    predicted = row[A.PA_RHO] + row[A.PA_G : A.PA_G + 6] @ dq
    assert abs(predicted - row_later[A.PA_RHO]) < 1e-7  # second order in a 1e-4 rad step


def test_repulsion_torque_pushes_the_link_away(arm):
    q = GOOD[0]
    avoidance = Avoidance(arm, [sphere_near_the_tool(arm, q, 0.03)], ControllerConfig(joint_limit_avoidance=False))
    terms = avoidance.evaluate(q, 0.0)
    tau = np.zeros(6)
    avoidance.torque(q, 0.0, terms, tau)
    rows = terms.pairs[: terms.count]
    expected = sum(r[A.PA_G : A.PA_G + 6] * firas_force(r[A.PA_RHO], r[A.PA_RHO0], r[A.PA_ETA]) for r in rows)
    np.testing.assert_allclose(tau, expected, rtol=1e-12)
    # the torque's work on a small motion along it increases the distance
    J = arm.tool_jacobian(q)
    T = arm.tool_pose(q)
    assert np.linalg.norm(tau) > 0
    dq = 1e-4 * tau / np.linalg.norm(tau)
    assert avoidance.evaluate(q + dq, 0.0).clearance_m[0] > terms.clearance_m[0]


def test_far_obstacles_are_culled_and_none_within_reach_is_missed(arm):
    q = GOOD[0]
    T = arm.tool_pose(q)
    far = Obstacle("far", (PlacedShape(Box((0.05, 0.05, 0.05))),), Pose(tuple(T[:3, 3] + [0, 0, 1.5])))
    near = sphere_near_the_tool(arm, q, 0.05)
    terms = Avoidance(arm, [far, near], ControllerConfig()).evaluate(q, 0.0)
    assert np.isinf(terms.clearance_m[0])
    assert set(terms.pairs[: terms.count, A.PA_OBST].astype(int)) == {1}
    # with a margin that reaches everything, the far one is measured, and nothing near changes
    wide = Avoidance(arm, [far, near], ControllerConfig(), margin_m=5.0).evaluate(q, 0.0)
    assert np.isfinite(wide.clearance_m[0]) and wide.clearance_m[0] > 1.0
    assert wide.clearance_m[1] == pytest.approx(terms.clearance_m[1], abs=1e-12)


def test_a_moving_obstacle_reports_how_fast_it_closes_in(arm):
    q = GOOD[0]
    ball = sphere_near_the_tool(arm, q, 0.05)
    T = arm.tool_pose(q)
    toward = -T[:3, 2] * 0.2  # 20 cm/s toward the tip, along the tool axis
    moving = Obstacle(ball.name, ball.parts, ball.pose, ball.rho0_m, ball.eta, ConstantVelocity(tuple(toward)))
    terms = Avoidance(arm, [moving], ControllerConfig()).evaluate(q, 0.0)
    row = terms.pairs[: terms.count][terms.pairs[: terms.count, A.PA_LINK] == 5][0]
    assert row[A.PA_RATE] == pytest.approx(-0.2, abs=1e-9)
    later = Avoidance(arm, [moving], ControllerConfig()).evaluate(q, 0.05)
    assert later.clearance_m[0] == pytest.approx(terms.clearance_m[0] - 0.2 * 0.05, abs=1e-9)


def test_waypoints_interpolate_and_hold():
    a, b = Pose((0, 0, 0)), Pose((1, 0, 0), (np.cos(0.5), 0, 0, np.sin(0.5)))
    path = Waypoints((1.0, 3.0), (a, b))
    pose, twist = path.pose(a, 2.0)
    np.testing.assert_allclose(pose.position, [0.5, 0, 0], atol=1e-12)
    np.testing.assert_allclose(twist, [0.5, 0, 0, 0, 0, 0.5], atol=1e-12)
    assert path.pose(a, 10.0)[0] == b and not np.any(path.pose(a, 10.0)[1])


def test_joint_limits_repel_within_their_zone(arm):
    config = ControllerConfig()
    avoidance = Avoidance(arm, [], config)
    q = GOOD[0].copy()
    tau = np.zeros(6)
    avoidance.torque(q, 0.0, None, tau)
    np.testing.assert_allclose(tau, 0.0)  # GOOD[0] is far from every limit
    q[0] = arm.q_max[0] - config.joint_limit_zone_rad / 5
    avoidance.torque(q, 0.0, None, tau)
    assert tau[0] == pytest.approx(-config.joint_limit_torque_fraction * arm.torque_limit[0], rel=1e-9)
    assert np.allclose(tau[1:], 0.0)
    q[0] = arm.q_min[0] + 0.01
    avoidance.torque(q, 0.0, None, tau)
    assert tau[0] > 0
