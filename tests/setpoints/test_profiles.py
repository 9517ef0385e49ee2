"""Time scalings and straight-line moves: limits respected, derivatives consistent."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmos_lang.geometry import Pose
from cosmos_lang.geometry.rotations import exp_so3, log_so3
from cosmos_lang.setpoints import MotionLimits, StraightLine, TimeScaling

limits = st.floats(0.05, 20.0)


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(["trapezoidal", "minimum_jerk"]), limits, limits)
def test_scaling_goes_from_0_to_1_within_its_limits(kind, sd_max, sdd_max):
    timing = TimeScaling.fit(kind, sd_max, sdd_max)
    t = np.linspace(0, timing.duration_s, 4001)
    s, sd, sdd = timing.evaluate(t)
    assert s[0] == pytest.approx(0.0, abs=1e-12) and s[-1] == pytest.approx(1.0, abs=1e-12)
    assert np.all(np.diff(s) >= -1e-12)
    assert sd.max() <= sd_max * (1 + 1e-9) and np.abs(sdd).max() <= sdd_max * (1 + 1e-9)
    # One of the two limits is reached: the scaling is the fastest one.
    assert sd.max() >= 0.999 * sd_max or np.abs(sdd).max() >= 0.99 * sdd_max


@pytest.mark.parametrize("kind", ["trapezoidal", "minimum_jerk"])
def test_velocity_and_acceleration_are_the_derivatives(kind):
    timing = TimeScaling.fit(kind, 0.8, 2.0)
    t = np.linspace(0.01, timing.duration_s - 0.01, 500)
    h = 1e-6
    s_plus, sd_plus, _ = timing.evaluate(t + h)
    s_minus, sd_minus, _ = timing.evaluate(t - h)
    _, sd, sdd = timing.evaluate(t)
    np.testing.assert_allclose((s_plus - s_minus) / (2 * h), sd, atol=1e-6)
    smooth = np.abs(np.diff(sdd, prepend=sdd[0])) < 1e-9  # away from the trapezoid's acceleration steps
    np.testing.assert_allclose(((sd_plus - sd_minus) / (2 * h))[smooth], sdd[smooth], atol=1e-5)


def test_outside_the_move_nothing_moves():
    timing = TimeScaling.fit("trapezoidal", 1.0, 1.0)
    s, sd, sdd = timing.evaluate(np.array([-1.0, timing.duration_s + 1.0]))
    np.testing.assert_allclose(s, [0.0, 1.0])
    np.testing.assert_allclose(sd, 0.0)
    np.testing.assert_allclose(sdd, 0.0)


def test_straight_line_follows_a_line_and_a_fixed_rotation_axis():
    start = Pose((0.5, -0.1, 0.6))
    axis = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    goal = Pose.from_matrix(np.block([[exp_so3(axis * 2.5), np.array([[0.7], [0.2], [0.4]])], [np.zeros((1, 3)), np.ones((1, 1))]]))
    move = StraightLine(start, goal, MotionLimits(0.2, 1.0, 0.8, 3.0), "minimum_jerk")
    t = np.linspace(0, move.duration_s, 801)
    table = move.tabulate(t)
    np.testing.assert_allclose(table.positions_m[0], start.position, atol=1e-12)
    np.testing.assert_allclose(table.positions_m[-1], goal.position, atol=1e-12)
    np.testing.assert_allclose(table.rotations[-1], goal.rotation, atol=1e-12)
    direction = goal.position - start.position
    offsets = table.positions_m - start.position
    np.testing.assert_allclose(np.cross(offsets, direction), 0.0, atol=1e-12)  # on the line
    for R in table.rotations[::80]:  # on one axis
        w = log_so3(R @ start.rotation.T)
        if np.linalg.norm(w) > 1e-9:
            np.testing.assert_allclose(w / np.linalg.norm(w), axis, atol=1e-9)
    speeds = np.linalg.norm(table.velocities[:, :3], axis=1)
    rates = np.linalg.norm(table.velocities[:, 3:], axis=1)
    assert speeds.max() <= 0.2 + 1e-9 and rates.max() <= 0.8 + 1e-9
    # angular velocity is the derivative of the orientation: R(t + h) = exp(w h) R(t)
    k, dt = 400, t[1] - t[0]
    w_fd = log_so3(table.rotations[k + 1] @ table.rotations[k - 1].T) / (2 * dt)
    np.testing.assert_allclose(w_fd, table.velocities[k, 3:], atol=1e-4)


def test_zero_length_move_is_immediately_done():
    move = StraightLine(Pose((1, 2, 3)), Pose((1, 2, 3)))
    assert move.duration_s == 0.0
    table = move.tabulate(np.array([0.0, 0.5]))
    np.testing.assert_allclose(table.velocities, 0.0)


def test_limits_must_be_positive():
    with pytest.raises(ValueError, match="v_max"):
        MotionLimits(v_max_m_s=0.0)
