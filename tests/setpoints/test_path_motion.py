"""Path motions sampled as the servo samples them (1 kHz): continuous, within their limits, stopping smoothly.

Every check is on finite differences of the samples, independent of the
planner's own formulas: for a setpoint with |jerk| <= J, sampled every h,
(x[k+1] - x[k]) / h differs from the mean of v[k], v[k+1] by at most J h^2 / 12
and consecutive accelerations differ by at most J h.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from cosmos_lang.geometry import Pose
from cosmos_lang.geometry.rotations import exp_so3
from cosmos_lang.geometry.transforms import quat_from_matrix
from cosmos_lang.setpoints.motion import MotionLimits
from cosmos_lang.setpoints.path import ArcTo, LineTo, build_path, path_through
from cosmos_lang.setpoints.path_motion import PathMotion
from cosmos_lang.setpoints.path_pieces import Blend

DT = 1e-3  # [s] the servo period
DOWN = (0.0, 1.0, 0.0, 0.0)
REL = 1e-9  # relative slack on a limit: rounding, not physics


def _pose(p, rotation=None) -> Pose:
    quat = DOWN if rotation is None else tuple(quat_from_matrix(rotation))
    return Pose(tuple(float(v) for v in p), quat)


def _square(blend_m=0.005):
    c = np.array([0.5, 0.0, 0.3])
    corners = [c + (0.1, 0, 0), c + (0.1, 0.1, 0), c + (0, 0.1, 0), c]
    return corners, path_through(_pose(c), [_pose(p) for p in corners], blend_m)


def _samples(motion: PathMotion, t0=0.0, t1=None):
    t1 = motion.duration_s if t1 is None else t1
    return motion.tabulate(np.arange(t0, t1 + DT / 2, DT))


def _assert_smooth_and_within(motion: PathMotion, table=None) -> None:
    """Position, velocity and acceleration continuous (finite differences) and every norm within the limits."""
    lim = motion.limits
    table = _samples(motion) if table is None else table
    x, v, a = table.positions_m, table.velocities, table.accelerations
    J = np.array([lim.j_max_m_s3] * 3 + [lim.j_max_rad_s3] * 3)
    v_fd = np.diff(x, axis=0) / DT
    assert np.abs(v_fd - 0.5 * (v[1:, :3] + v[:-1, :3])).max() <= lim.j_max_m_s3 * DT**2 / 12 * (1 + 1e-6) + 1e-12
    # velocity against acceleration: with the jerk switching inside a period the mean and the trapezoid differ
    # by at most (2 J) h / 8
    a_fd = np.diff(v, axis=0) / DT
    assert np.all(np.abs(a_fd - 0.5 * (a[1:] + a[:-1])).max(axis=0) <= J * DT / 4 * (1 + 1e-6) + 1e-12)
    step = np.diff(a, axis=0)
    assert np.linalg.norm(step[:, :3], axis=1).max() <= lim.j_max_m_s3 * DT * (1 + REL)  # no step in acceleration
    assert np.linalg.norm(step[:, 3:], axis=1).max() <= lim.j_max_rad_s3 * DT * (1 + REL)
    assert np.linalg.norm(v[:, :3], axis=1).max() <= lim.v_max_m_s * (1 + REL)
    assert np.linalg.norm(v[:, 3:], axis=1).max() <= lim.w_max_rad_s * (1 + REL)
    assert np.linalg.norm(a[:, :3], axis=1).max() <= lim.a_max_m_s2 * (1 + REL)
    assert np.linalg.norm(a[:, 3:], axis=1).max() <= lim.alpha_max_rad_s2 * (1 + REL)
    # the rotation moves with the angular velocity: R(t + h) R(t)^T = exp(w h) to second order
    R = table.rotations
    for k in range(0, len(R) - 1, 97):
        expected = exp_so3(0.5 * (v[k, 3:] + v[k + 1, 3:]) * DT)
        np.testing.assert_allclose(R[k + 1] @ R[k].T, expected, atol=lim.alpha_max_rad_s2 * DT**2)


def test_square_with_blends_keeps_moving_through_every_corner():
    corners, path = _square()
    motion = PathMotion.plan(path, MotionLimits(v_max_m_s=0.1))
    table = _samples(motion)
    _assert_smooth_and_within(motion, table)
    speed = np.linalg.norm(table.velocities[:, :3], axis=1)
    for corner in corners[:-1]:
        near = np.linalg.norm(table.positions_m - corner, axis=1)
        assert near.min() <= 0.005  # corner deviation <= R
        assert speed[near <= 0.005].min() >= 0.5 * 0.1  # no stop: 58 mm/s with the default limits
    # in the middle of the sides the tool runs at exactly V
    middles = [np.argmin(np.linalg.norm(table.positions_m - (p + q) / 2, axis=1)) for p, q in zip(corners, corners[1:])]
    np.testing.assert_allclose(speed[middles], 0.1, rtol=1e-12)
    end = motion.sample(motion.duration_s)
    np.testing.assert_allclose(end.position_m, corners[-1], atol=1e-12)
    np.testing.assert_allclose(np.concatenate([end.velocity, end.acceleration]), 0.0, atol=1e-12)


def test_a_full_circle_as_two_arcs_is_exact_and_at_constant_speed():
    centre, r, V = np.array([0.5, 0.0, 0.2]), 0.04, 0.02
    P = lambda a: centre + r * np.array([np.cos(a), np.sin(a), 0.0])  # noqa: E731
    path = build_path(_pose(P(0.0)), [ArcTo(tuple(P(np.pi / 2)), _pose(P(np.pi)), 0.005), ArcTo(tuple(P(1.5 * np.pi)), _pose(P(2 * np.pi)))])
    motion = PathMotion.plan(path, MotionLimits(v_max_m_s=V))
    table = _samples(motion)
    _assert_smooth_and_within(motion, table)
    radius = np.linalg.norm(table.positions_m - centre, axis=1)
    assert np.abs(radius - r).max() < 1e-6
    np.testing.assert_allclose(table.positions_m[:, 2], centre[2], atol=1e-12)
    speed = np.linalg.norm(table.velocities[:, :3], axis=1)
    ramp = 0.1  # [s] the ramps at the ends: V / a + a / j < 0.05 s
    middle = (table.times_s > ramp) & (table.times_s < motion.duration_s - ramp)
    np.testing.assert_allclose(speed[middle], V, rtol=1e-12)
    # at constant speed the acceleration is the centripetal V^2 / r, towards the centre
    a = table.accelerations[middle, :3]
    np.testing.assert_allclose(np.linalg.norm(a, axis=1), V**2 / r, rtol=1e-9)


def test_sample_is_the_row_of_tabulate():
    _, path = _square()
    motion = PathMotion.plan(path, MotionLimits(v_max_m_s=0.1))
    times = np.linspace(0.0, motion.duration_s + 0.5, 577)
    table = motion.tabulate(times)
    for k, t in enumerate(times):
        sample = motion.sample(t)
        np.testing.assert_allclose(sample.position_m, table.positions_m[k], atol=1e-12)
        np.testing.assert_allclose(sample.rotation, table.rotations[k], atol=1e-12)
        np.testing.assert_allclose(sample.velocity, table.velocities[k], atol=1e-12)
        np.testing.assert_allclose(sample.acceleration, table.accelerations[k], atol=1e-12)


@pytest.mark.parametrize("where", ["straight", "decelerating", "in the blend"])
def test_a_smooth_stop_keeps_the_limits_and_its_distance_is_the_integral(where):
    _, path = _square()
    motion = PathMotion.plan(path, MotionLimits(v_max_m_s=0.1))
    s_blend = path.starts_m[1] + 0.5 * path.pieces[1].length_m
    times = np.arange(0.0, motion.duration_s, DT)
    s = motion.timing.evaluate(times)[0]
    t_stop = {"straight": 0.5, "decelerating": float(times[np.argmax(s > path.starts_m[1] - 0.002)]), "in the blend": float(times[np.argmax(s > s_blend)])}[where]
    stop = motion.stop_at(t_stop)
    stopped = stop.motion
    assert stop.at_s == t_stop and stopped.duration_s == pytest.approx(t_stop + stop.duration_s)
    assert stop.distance_m > 0.0 and stop.duration_s < 1.0
    # the same motion up to the stop, then at rest on the path
    before = np.arange(0.0, t_stop, DT)
    np.testing.assert_allclose(stopped.tabulate(before).positions_m, motion.tabulate(before).positions_m, atol=1e-12)
    end = stopped.sample(stopped.duration_s + 1.0)
    np.testing.assert_allclose(np.concatenate([end.velocity, end.acceleration]), 0.0, atol=1e-9)
    assert path.nearest(end.position_m)[1] < 1e-9
    # the reported distance is the integral of the speed along the way
    fine = np.linspace(t_stop, stopped.duration_s, 200001)
    speed = np.linalg.norm(stopped.tabulate(fine).velocities[:, :3], axis=1)
    assert stop.distance_m == pytest.approx(np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(fine)), rel=1e-7)
    _assert_smooth_and_within(stopped, _samples(stopped, t_stop - 0.05))


@settings(max_examples=25, deadline=None)
@given(st.floats(0.0, 1.0))
def test_a_stop_anywhere_keeps_the_limits(fraction):
    _, path = _square()
    motion = PathMotion.plan(path, MotionLimits(v_max_m_s=0.1))
    stop = motion.stop_at(fraction * motion.duration_s)
    assert stop.motion.peaks(stop.at_s).within(motion.limits)
    assert stop.distance_m <= path.length_m - motion.progress(stop.at_s).position + 1e-12


def test_without_blends_the_motion_stops_at_each_corner():
    corners, path = _square(blend_m=0.0)
    motion = PathMotion.plan(path, MotionLimits(v_max_m_s=0.1))
    table = _samples(motion)
    _assert_smooth_and_within(motion, table)
    speed = np.linalg.norm(table.velocities[:, :3], axis=1)
    for corner in corners[:-1]:
        k = int(np.argmin(np.linalg.norm(table.positions_m - corner, axis=1)))
        assert np.linalg.norm(table.positions_m[k] - corner) < 1e-6 and speed[k] < 1e-3


def test_a_motion_starts_from_a_moving_state():
    _, path = _square()
    motion = PathMotion.plan(path, MotionLimits(v_max_m_s=0.1), start_speed_m_s=0.06, start_accel_m_s2=0.4)
    first = motion.sample(0.0)
    np.testing.assert_allclose(first.velocity[:3], (0.06, 0.0, 0.0), atol=1e-12)
    np.testing.assert_allclose(first.acceleration[:3], (0.4, 0.0, 0.0), atol=1e-12)
    _assert_smooth_and_within(motion)
    with pytest.raises(ValueError, match="starts too fast"):
        PathMotion.plan(path_through(_pose((0.5, 0, 0.3)), [_pose((0.501, 0, 0.3))]), MotionLimits(v_max_m_s=0.1), start_speed_m_s=0.1)


def test_a_reorienting_path_keeps_the_turn_limit():
    start = np.array([0.5, 0.0, 0.3])
    R0 = _pose(start).rotation
    targets = [_pose(start + (0.1, 0, 0), exp_so3([0, 0, 1.0]) @ R0), _pose(start + (0.1, 0.05, 0), exp_so3([0.4, 0, 1.0]) @ R0), _pose(start + (0.15, 0.05, 0), R0)]
    limits = MotionLimits(v_max_m_s=0.2, w_max_rad_s=0.5)
    motion = PathMotion.plan(path_through(_pose(start), targets, blend_m=0.01), limits)
    table = _samples(motion)
    _assert_smooth_and_within(motion, table)
    rates = np.linalg.norm(table.velocities[:, 3:], axis=1)
    assert rates.max() == pytest.approx(0.5, rel=0.05)  # the turn limit is what slows it down
    np.testing.assert_allclose(motion.sample(motion.duration_s).rotation, R0, atol=1e-12)


@settings(max_examples=12, deadline=None)
@given(
    st.lists(st.tuples(st.floats(-0.08, 0.08), st.floats(-0.08, 0.08), st.floats(-0.03, 0.03), st.floats(-0.6, 0.6)), min_size=2, max_size=4),
    st.floats(0.0, 0.02),
    st.floats(0.02, 0.25),
)
def test_any_blended_path_is_smooth_and_within_its_limits(steps, blend_m, speed):
    here, R0, targets = np.array([0.5, 0.0, 0.3]), _pose((0, 0, 0)).rotation, []
    for dx, dy, dz, turn in steps:
        if np.linalg.norm((dx, dy, dz)) < 0.01:
            continue
        here = here + (dx, dy, dz)
        targets.append(_pose(here, exp_so3([0.0, 0.0, turn]) @ R0))
    if not targets:
        return
    path = path_through(_pose((0.5, 0.0, 0.3)), targets, blend_m)
    motion = PathMotion.plan(path, MotionLimits(v_max_m_s=speed))
    _assert_smooth_and_within(motion)
    assert motion.peaks().within(motion.limits)


@settings(max_examples=10, deadline=None)
@given(
    st.lists(st.tuples(st.booleans(), st.floats(0.02, 0.08), st.floats(-2.5, 2.5), st.floats(-0.6, 0.6)), min_size=1, max_size=3),
    st.floats(0.0, 0.02),
    st.floats(0.01, 0.2),
)
def test_any_path_of_lines_and_arcs_is_smooth_and_within_its_limits(legs, blend_m, speed):
    """Each leg turns by `angle` from the last direction: a line of `length`, or an arc bending that way."""
    here, heading, R0, spec = np.array([0.5, 0.0, 0.3]), 0.0, _pose((0, 0, 0)).rotation, []
    for is_arc, length, angle, bend in legs:
        heading += angle
        direction = np.array([np.cos(heading), np.sin(heading), 0.0])
        end = here + length * direction
        target = _pose(end, exp_so3([0.0, 0.0, 0.3 * angle]) @ R0)
        if is_arc:  # the via point off the chord by a share of it: bend != 0
            if abs(bend) < 0.05:
                continue
            via = 0.5 * (here + end) + bend * 0.5 * length * np.array([-direction[1], direction[0], 0.0])
            spec.append(ArcTo(tuple(via), target, blend_m))
        else:
            spec.append(LineTo(target, blend_m))
        here = end
    if not spec:
        return
    motion = PathMotion.plan(build_path(_pose((0.5, 0.0, 0.3)), spec), MotionLimits(v_max_m_s=speed))
    _assert_smooth_and_within(motion)
    assert motion.peaks().within(motion.limits)


def _leg_of(motion: PathMotion, s_m: np.ndarray) -> np.ndarray:
    knots = motion.path.orientation.knots_m
    return np.clip(np.searchsorted(knots, s_m, side="right") - 1, 0, len(knots) - 2)


def _assert_leg_speeds_hold(motion: PathMotion, speeds) -> None:
    """Along each leg the speed stays within the leg's, and within the lower of two legs' on their rounded corner."""
    t = np.arange(0.0, motion.duration_s + DT / 2, DT)
    s, s_dot = motion.timing.evaluate(t)[:2]
    leg = _leg_of(motion, s)
    cap = np.array(speeds)[leg]
    path = motion.path
    for piece, start, end in zip(path.pieces, path.starts_m, path.starts_m[1:]):
        if isinstance(piece, Blend):  # a rounded corner, around the knot between two legs
            k = int(_leg_of(motion, np.array([start]))[0]) + 1  # the corner from leg k - 1 into leg k
            on = (s >= start - 1e-9) & (s <= end + 1e-9)
            cap = np.where(on, min(speeds[k - 1], speeds[k]), cap)
    assert np.all(s_dot <= cap * (1 + REL) + 1e-12), float((s_dot - cap).max())


def _mid_leg_speeds(motion: PathMotion) -> np.ndarray:
    t = np.arange(0.0, motion.duration_s + DT / 2, DT)
    s, s_dot = motion.timing.evaluate(t)[:2]
    knots = motion.path.orientation.knots_m
    return np.array([s_dot[np.argmin(np.abs(s - 0.5 * (a + b)))] for a, b in zip(knots, knots[1:])])


def test_each_motion_of_a_chain_keeps_its_own_speed():
    c = np.array([0.5, 0.0, 0.3])
    targets = [c + (0.1, 0, 0), c + (0.1, 0.1, 0), c + (0, 0.1, 0)]
    speeds = (0.1, 0.02, 0.1)
    path = path_through(_pose(c), [_pose(p) for p in targets], 0.005)
    motion = PathMotion.plan(path, MotionLimits(v_max_m_s=0.1), leg_speeds_m_s=speeds)
    _assert_smooth_and_within(motion)
    _assert_leg_speeds_hold(motion, speeds)
    t = np.arange(0.0, motion.duration_s, DT)
    s, s_dot = motion.timing.evaluate(t)[:2]
    np.testing.assert_allclose(_mid_leg_speeds(motion), speeds, rtol=1e-9)  # each leg cruises at its own speed
    # slower overall than at 100 mm/s throughout, faster than at 20 mm/s throughout
    assert PathMotion.plan(path, MotionLimits(v_max_m_s=0.1)).duration_s < motion.duration_s < PathMotion.plan(path, MotionLimits(v_max_m_s=0.02)).duration_s
    # a faster motion after a slower one does not slow the slower one down (each zone keeps to one leg speed)
    two = path_through(_pose(c), [_pose(p) for p in targets[:2]], 0.005)
    slow_then_fast = PathMotion.plan(two, MotionLimits(v_max_m_s=0.1), leg_speeds_m_s=(0.08, 0.1))
    np.testing.assert_allclose(_mid_leg_speeds(slow_then_fast), (0.08, 0.1), rtol=1e-9)
    assert slow_then_fast.duration_s < PathMotion.plan(two, MotionLimits(v_max_m_s=0.08)).duration_s
    with pytest.raises(ValueError, match="2 leg speeds for a path of 3 legs"):
        PathMotion.plan(path, MotionLimits(v_max_m_s=0.1), leg_speeds_m_s=(0.1, 0.02))


@example(speeds=[0.01, 0.2, 0.2], blend_m=0.0012)  # a corner whose middle rounds below its knot
@example(speeds=[0.125, 0.125, 0.0625], blend_m=0.0078125)
@example(speeds=[0.08, 0.2, 0.02], blend_m=0.005)
@settings(max_examples=10, deadline=None)
@given(st.lists(st.floats(0.01, 0.2), min_size=3, max_size=3), st.floats(0.0, 0.01))
def test_any_leg_speeds_keep_the_limits_and_each_leg_its_speed(speeds, blend_m):
    c = np.array([0.5, 0.0, 0.3])
    targets = [c + (0.08, 0.01, 0), c + (0.09, 0.09, 0.02), c + (0, 0.1, 0)]
    path = path_through(_pose(c), [_pose(p) for p in targets], blend_m)
    motion = PathMotion.plan(path, MotionLimits(v_max_m_s=max(speeds)), leg_speeds_m_s=speeds)
    _assert_smooth_and_within(motion)
    assert motion.peaks().within(motion.limits)
    _assert_leg_speeds_hold(motion, speeds)
    # each leg (80-90 mm long) reaches its own speed in its middle: 40 mm is enough to get there from any corner
    assert np.all(_mid_leg_speeds(motion) >= np.array(speeds) * (1 - 1e-6))
