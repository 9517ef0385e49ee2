"""Jerk-limited 1-D profiles (ruckig): targets reached, limits kept, derivatives consistent, stops as computed."""

from __future__ import annotations

import numpy as np
import pytest
import ruckig
from hypothesis import example, given, settings
from hypothesis import strategies as st

from cosmos_lang.geometry import Pose
from cosmos_lang.setpoints import MotionLimits, StraightLine, TimeScaling
from cosmos_lang.setpoints.jerk_limited import AxisState, JerkProfile, rest_to_rest, speed_change_distance, state_to_state, stop_from

V, A, J = st.floats(0.02, 2.0), st.floats(0.1, 10.0), st.floats(1.0, 200.0)


def _dense(profile: JerkProfile, n: int = 20001):
    t = np.linspace(0.0, profile.duration_s, n)
    return (t, *profile.evaluate(t))


def _assert_within(profile: JerkProfile, v_max: float, a_max: float, j_max: float) -> None:
    _, s, sd, sdd, sddd = _dense(profile)
    assert np.abs(sd).max() <= v_max * (1 + 1e-9) + 1e-12
    assert np.abs(sdd).max() <= a_max * (1 + 1e-9) + 1e-12
    assert np.abs(sddd).max() <= j_max * (1 + 1e-9)


def _assert_continuous(profile: JerkProfile) -> None:
    """At every phase boundary the state from the left (integrated) equals the state from the right (stored).

    To rounding: 1e-9 of the profile's extent (an extreme start can make it a long way, 86 m over 4300 s).
    """
    ends = profile.t0_s[1:]
    extent = max(1.0, *map(abs, profile.s0), max(map(abs, profile.v0)) * profile.duration_s)
    for k, t in enumerate(ends):
        dt = t - profile.t0_s[k]
        v, a, j = profile.v0[k], profile.a0[k], profile.jerk[k]
        left = (profile.s0[k] + v * dt + a * dt**2 / 2 + j * dt**3 / 6, v + a * dt + j * dt**2 / 2, a + j * dt)
        right = (profile.s0[k + 1], profile.v0[k + 1], profile.a0[k + 1])
        np.testing.assert_allclose(left, right, rtol=0.0, atol=1e-9 * extent)


@settings(max_examples=150, deadline=None)
@given(st.floats(-0.5, 0.5), st.floats(0.0, 1.0), st.floats(-1.0, 1.0), st.floats(-0.5, 0.5), st.floats(0.0, 1.0), V, A, J)
def test_state_to_state_reaches_its_target_within_the_limits(s0, v0_frac, a0_frac, ds, v1_frac, v_max, a_max, j_max):
    start = AxisState(s0, v0_frac * v_max, a0_frac * a_max)
    target = AxisState(s0 + ds, v1_frac * v_max, 0.0)
    profile = state_to_state(start, target, v_max, a_max, j_max)
    f = profile.final
    np.testing.assert_allclose((f.position, f.velocity, f.acceleration), (target.position, target.velocity, 0.0), atol=1e-8)
    np.testing.assert_allclose(profile.at(0.0)[:3], (start.position, start.velocity, start.acceleration), atol=1e-12)
    # a start accelerating at a_max cannot help gaining a0^2 / 2j of speed before its acceleration is gone
    _assert_within(profile, max(v_max, abs(start.velocity) + start.acceleration**2 / (2.0 * j_max)), a_max, j_max)
    _assert_continuous(profile)


def test_the_table_is_ruckig_s_own_trajectory():
    inp = ruckig.InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [0.3], [0.5]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [1.0], [0.05], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [0.2], [1.0], [10.0]
    reference = ruckig.Trajectory(1)
    ruckig.Ruckig(1).calculate(inp, reference)
    profile = state_to_state(AxisState(0.0, 0.3, 0.5), AxisState(1.0, 0.05), 0.2, 1.0, 10.0)
    assert profile.duration_s == pytest.approx(reference.duration, abs=1e-12)
    t = np.linspace(0.0, profile.duration_s, 3001)
    s, sd, sdd, _ = profile.evaluate(t)
    expected = np.array([[x[0] for x in reference.at_time(float(tk))] for tk in t])
    np.testing.assert_allclose(np.column_stack([s, sd, sdd]), expected, atol=1e-12)
    assert profile.at(1.3)[:3] == pytest.approx(tuple(x[0] for x in reference.at_time(1.3)), abs=1e-12)


@settings(max_examples=100, deadline=None)
@given(st.floats(0.05, 2.0), A, J)
def test_rest_to_rest_takes_the_time_optimal_duration(v_max, a_max, j_max):
    # A long move reaches both limits: T = d / v + v / a + a / j (jerk ramps, constant acceleration, cruise).
    v_reach = a_max * a_max / j_max  # the speed gained while the acceleration ramps up and down
    distance = 10.0 * v_max * (v_max / a_max + a_max / j_max) + 1.0
    if v_max < v_reach:  # the acceleration limit is not reached: T = d / v + 2 sqrt(v / j)
        expected = distance / v_max + 2.0 * np.sqrt(v_max / j_max)
    else:
        expected = distance / v_max + v_max / a_max + a_max / j_max
    profile = rest_to_rest(distance, v_max, a_max, j_max)
    assert profile.duration_s == pytest.approx(expected, rel=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.floats(0.0, 1.0), st.floats(-1.0, 1.0), V, A, J)
def test_a_stop_comes_to_rest_and_its_distance_is_the_integral_of_its_speed(v_frac, a_frac, v_max, a_max, j_max):
    start = AxisState(0.25, v_frac * v_max, a_frac * a_max)
    stop = stop_from(start, a_max, j_max)
    assert stop.final.velocity == pytest.approx(0.0, abs=1e-9) and stop.final.acceleration == 0.0
    _assert_within(stop, max(v_max, start.velocity + start.acceleration**2 / (2.0 * j_max)), a_max, j_max)
    t, s, sd, _, _ = _dense(stop, 200001)
    travelled = np.sum(0.5 * (sd[1:] + sd[:-1]) * np.diff(t))  # trapezoid rule: relative error ~ (dt / T)^2
    assert stop.final.position - start.position == pytest.approx(travelled, rel=1e-9, abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.floats(0.0, 1.0), st.floats(0.0, 1.0), A, J)
def test_speed_change_distance_is_ruckig_s(v0, v1, a_max, j_max):
    # the change of speed alone: ruckig's velocity interface to v1, from and to zero acceleration
    inp = ruckig.InputParameter(1)
    inp.control_interface = ruckig.ControlInterface.Velocity
    inp.current_velocity, inp.target_velocity = [v0], [v1]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [max(v0, v1, 1e-9)], [a_max], [j_max]
    trajectory = ruckig.Trajectory(1)
    ruckig.Ruckig(1).calculate(inp, trajectory)
    distance = trajectory.at_time(trajectory.duration)[0][0]
    assert speed_change_distance(v0, v1, a_max, j_max) == pytest.approx(distance, rel=1e-9, abs=1e-12)


def test_chaining_and_cutting_keep_the_state():
    first = rest_to_rest(0.3, 0.1, 1.0, 40.0)
    cut = first.until(1.0)
    assert cut.duration_s == 1.0 and cut.final == first.state(1.0)
    stop = stop_from(cut.final, 1.0, 40.0)
    both = cut.then(stop)
    assert both.duration_s == pytest.approx(1.0 + stop.duration_s)
    for t in (0.5, 1.0, 1.0 + 0.5 * stop.duration_s, both.duration_s + 1.0):
        expected = first.at(t) if t <= 1.0 else stop.at(t - 1.0)
        assert both.at(t)[:3] == pytest.approx(expected[:3], abs=1e-12)  # the jerk may switch at 1.0
    _assert_continuous(both)
    # after its end a profile goes on at its final velocity, without acceleration
    moving = state_to_state(AxisState(), AxisState(0.1, 0.05), 0.1, 1.0, 40.0)
    s, v, a, j = moving.at(moving.duration_s + 2.0)
    assert (s, v, a, j) == pytest.approx((0.1 + 0.1, 0.05, 0.0, 0.0), abs=1e-12)


def test_bad_limits_are_refused_with_their_name():
    with pytest.raises(ValueError, match="j_max"):
        rest_to_rest(1.0, 0.1, 1.0, 0.0)
    with pytest.raises(ValueError, match="no jerk-limited trajectory"):
        state_to_state(AxisState(), AxisState(1.0, 0.5), 0.1, 1.0, 10.0)  # target speed beyond v_max


@settings(max_examples=60, deadline=None)
@given(st.floats(0.05, 20.0), st.floats(0.05, 20.0), st.floats(0.5, 500.0))
@example(1.0, 0.5000000000000001, 0.5000000000000001)  # ruckig's boundary case (jerk_limited._solve)
def test_jerk_limited_scaling_goes_from_0_to_1_within_its_limits(sd_max, sdd_max, sddd_max):
    timing = TimeScaling.fit("jerk_limited", sd_max, sdd_max, sddd_max)
    t = np.linspace(0.0, timing.duration_s, 4001)
    s, sd, sdd = timing.evaluate(t)
    assert s[0] == 0.0 and s[-1] == 1.0 and np.all(np.diff(s) >= -1e-12)
    assert sd.max() <= sd_max * (1 + 1e-9) and np.abs(sdd).max() <= sdd_max * (1 + 1e-9)
    assert np.abs(np.diff(sdd)).max() <= sddd_max * (t[1] - t[0]) * (1 + 1e-9) + 1e-12  # the acceleration never steps
    s_out, sd_out, sdd_out = timing.evaluate(np.array([-1.0, timing.duration_s + 1.0]))
    np.testing.assert_allclose(s_out, [0.0, 1.0]) and np.testing.assert_allclose([*sd_out, *sdd_out], 0.0)
    with pytest.raises(ValueError, match="jerk limit"):
        TimeScaling.fit("jerk_limited", sd_max, sdd_max)


def test_a_jerk_limited_straight_line_keeps_the_cartesian_jerk_limit():
    limits = MotionLimits(v_max_m_s=0.2, a_max_m_s2=1.0, j_max_m_s3=40.0)
    move = StraightLine(Pose((0.5, 0.0, 0.5)), Pose((0.6, 0.05, 0.45)), limits, "jerk_limited")
    dt = 1e-3
    table = move.tabulate(np.arange(0.0, move.duration_s + dt, dt))
    np.testing.assert_allclose(table.positions_m[-1], (0.6, 0.05, 0.45), atol=1e-12)
    accel = table.accelerations[:, :3]
    assert np.linalg.norm(accel, axis=1).max() <= 1.0 + 1e-9
    assert np.linalg.norm(np.diff(accel, axis=0), axis=1).max() <= 40.0 * dt * (1 + 1e-9)
    # and it is time-optimal where the trapezoid is not jerk-limited: never faster than the trapezoid
    assert move.duration_s >= StraightLine(move.start, move.goal, limits, "trapezoidal").duration_s


def test_motion_limits_defaults_and_jerk_validation():
    limits = MotionLimits()
    assert (limits.j_max_m_s3, limits.j_max_rad_s3) == (40.0, 80.0)
    with pytest.raises(ValueError, match="j_max_rad_s3"):
        MotionLimits(j_max_rad_s3=-1.0)
