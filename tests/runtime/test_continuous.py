"""Continuous motion on the arm: smooth stops, blended chains, paths (runtime/segment_runner.py, segment_motion.py).

Every figure is measured from the recording of a real run (MuJoCo plant, the controller in the loop).
"""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.lang.api import compile_source
from cosmos_lang.runtime.api import run_plan
from cosmos_lang.setpoints.motion import MotionLimits

HEAD = "tool probe\nstart at qdown\nframe c = trans(550 mm, 0 mm, 250 mm) * rotx(180 deg)\nmove to c\n"
LIMITS = MotionLimits()


def run(text: str, tmp_path):
    return run_plan(compile_source(text, "t.cos"))


def _rates(rec, x):
    """Velocity, acceleration and jerk of a sampled position, by finite differences at the servo period."""
    dt = float(np.diff(rec.time_s[:2])[0])
    v = np.diff(x, axis=0) / dt
    a = np.diff(v, axis=0) / dt
    return v, a, np.diff(a, axis=0) / dt


def _setpoint_speed(rec, mask) -> tuple[np.ndarray, float]:
    """The setpoint's speed over the ticks of `mask` [m/s], and the servo period [s]."""
    return np.linalg.norm(_rates(rec, rec.desired_position_m[mask])[0], axis=1), float(np.diff(rec.time_s[:2])[0])


def test_an_until_brakes_the_setpoint_within_the_limits_and_reports_how_far(tmp_path):
    result, rec = run(HEAD + "move by trans(0 mm, 100 mm, 0 mm) speed 100 mm/s until position y in c < -40 mm as far\n", tmp_path)
    assert result.ok, result.message
    stopped = result.segments[-1]
    assert stopped.outcome == "stopped" and stopped.stop_distance_mm is not None
    mine = rec.instruction == 1
    x_d = rec.desired_position_m[mine]
    fired = next(e["time_s"] for e in rec.events if e["kind"] == "brake")
    k = int(np.searchsorted(rec.time_s[mine], fired))
    travelled_mm = np.linalg.norm(x_d[-1] - x_d[k]) * 1e3
    assert travelled_mm == pytest.approx(stopped.stop_distance_mm, abs=0.15)  # the setpoint's own travel, one tick's worth
    v, a, jerk = _rates(rec, x_d)
    assert np.linalg.norm(a, axis=1).max() <= LIMITS.a_max_m_s2 * 1.01  # 1 %: finite differences of a sampled setpoint
    assert np.linalg.norm(jerk, axis=1).max() <= LIMITS.j_max_m_s3 * 1.05


def test_a_blended_square_is_one_motion_with_a_result_per_statement(tmp_path):
    text = HEAD + ("defaults speed 100 mm/s blend 5 mm\n"
                   "move to c * trans(100 mm, 0 mm, 0 mm)\nmove to c * trans(100 mm, 100 mm, 0 mm)\n"
                   "move to c * trans(0 mm, 100 mm, 0 mm)\nmove to c blend 0 mm\n")
    result, rec = run(text, tmp_path)
    assert result.ok, result.message
    sides = result.segments[1:]
    assert [s.line for s in sides] == [6, 7, 8, 9] and all(s.outcome == "reached" for s in sides)
    setpoint_speed, dt = _setpoint_speed(rec, np.isin(rec.instruction, [1, 2, 3, 4]))
    travelled = np.concatenate([[0.0], np.cumsum(setpoint_speed * dt)])
    middle = (travelled[1:] > 0.010) & (travelled[1:] < travelled[-1] - 0.010)
    assert setpoint_speed[middle].min() > 0.5 * 0.100  # no stop at a corner: the setpoint keeps over half of V
    # (the arm's own speed through the corners, >= 50 % of V by the issue, is `cosmos validate`'s corners row)
    assert sum(s.path_length_mm for s in sides) == pytest.approx(400.0 - 4 * (10.0 - 7.0), abs=8.0)  # rounded corners cut it
    corners = [np.array([0.55, 0.0, 0.25]) + d for d in (np.array([0.1, 0.0, 0]), np.array([0.1, -0.1, 0]), np.array([0.0, -0.1, 0]))]
    for corner in corners:
        assert np.linalg.norm(rec.position_m - corner, axis=1).min() <= 5e-3  # within the blend radius of each corner


def test_two_arcs_of_one_circle_run_at_constant_speed_on_the_circle(tmp_path):
    text = HEAD + ("frame a = c * trans(40 mm, 0 mm, 0 mm)\nmove to a\n"
                   "move arc via c * trans(0 mm, 40 mm, 0 mm) to c * trans(-40 mm, 0 mm, 0 mm) speed 20 mm/s blend 5 mm\n"
                   "move arc via c * trans(0 mm, -40 mm, 0 mm) to a speed 20 mm/s\n")
    result, rec = run(text, tmp_path)
    assert result.ok, result.message
    halves = result.segments[-2:]
    circle = np.isin(rec.instruction, [2, 3])
    desired_mm = np.linalg.norm(rec.desired_position_m[circle][:, :2] - [0.55, 0.0], axis=1) * 1e3
    assert np.abs(desired_mm - 40.0).max() < 1e-6  # the setpoint is on the circle (it starts at the last target, exactly)
    # the arm starts up to 1 mm off (where `move to a` settled: within 1 mm) and closes in within the first 0.2 s
    t = rec.time_s[circle]
    radius_mm = np.linalg.norm(rec.position_m[circle][:, :2] - [0.55, 0.0], axis=1) * 1e3
    assert np.abs(radius_mm[t >= t[0] + 0.2] - 40.0).max() < 0.5
    assert halves[1].max_deviation_mm < 0.5
    assert halves[0].min_speed_mm_s > 19.0 and halves[1].min_speed_mm_s > 19.0  # 20 mm/s, no stop between the halves


def test_each_motion_of_a_blended_chain_runs_at_its_own_speed(tmp_path):
    text = HEAD + ("move to c * trans(100 mm, 0 mm, 0 mm) speed 100 mm/s blend 5 mm\n"
                   "move to c * trans(100 mm, 100 mm, 0 mm) speed 20 mm/s blend 5 mm\n"
                   "move to c * trans(0 mm, 100 mm, 0 mm) speed 100 mm/s\n")
    result, rec = run(text, tmp_path)
    assert result.ok, result.message
    for instruction, speed in ((1, 0.100), (2, 0.020), (3, 0.100)):
        setpoint_speed, dt = _setpoint_speed(rec, rec.instruction == instruction)
        assert setpoint_speed.max() <= speed * (1 + 1e-6)  # each within its own speed, the corners at the lower one's
        assert np.sum(np.abs(setpoint_speed - speed) < 1e-6) * dt > 0.3  # and cruising at it
    assert all(s.outcome == "reached" for s in result.segments[-3:])
    # The arm itself dips where the first motion brakes to 20 mm/s (friction compensation, docs/controller.md,
    # "Limits and friction"); past that it follows: no stop in the slow motion or the fast one after it.
    assert [s.min_speed_mm_s > 15.0 for s in result.segments[-2:]] == [True, True]


def test_a_motion_that_goes_nowhere_in_a_chain_is_passed_over(tmp_path):
    """`move to` where the chain already is: the path has no leg for it; the motions after it keep their own speed."""
    text = HEAD + ("move to c * trans(50 mm, 0 mm, 0 mm) speed 100 mm/s blend 5 mm\n"
                   "move to c * trans(50 mm, 0 mm, 0 mm) speed 50 mm/s blend 5 mm\n"
                   "move to c * trans(50 mm, 50 mm, 0 mm) speed 20 mm/s\n")
    result, rec = run(text, tmp_path)
    assert result.ok, result.message
    assert [s.outcome for s in result.segments[-3:]] == ["reached"] * 3
    setpoint_speed, dt = _setpoint_speed(rec, rec.instruction == 3)
    assert setpoint_speed.max() <= 0.020 * (1 + 1e-6) and np.sum(np.abs(setpoint_speed - 0.020) < 1e-6) * dt > 1.0
