"""The redundant arm's experiments (validation/redundant_arm.py) on the simulated Panda, with their measured figures.

Bounds are issue 15's where it states one, else the figures measured when the experiments were written, with
a margin; where the issue's bound is not met yet (the presses' overshoot) the test states the figure and does
not pretend to the bound. The Panda's joint friction is Gaz et al.'s smooth (sigmoid) model, compensated at the
joints' own rates (sim/panda.toml, docs/robots.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.validation import redundant_arm as R


@pytest.mark.parametrize("friction, most_axis, most_cross", [(False, 0.02, 0.01), (True, 0.02, 0.01)])
def test_the_steps_are_decoupled(friction, most_axis, most_cross):
    """Issue 15: <= 2 % / <= 1 % without joint friction. Measured 0.33 % / 0.18 %, with the friction too (its
    compensation is the plant's own smooth model: before, as MuJoCo's dry friction loss, 1.87 % / 3.19 %)."""
    s = R.steps(friction)
    assert s.main < most_axis and s.cross < most_cross and s.saturated == 0, (s.main, s.cross)


def test_steps_from_the_stretched_arm_against_its_elbow_limit_stay_finite_and_within_the_torque_limits():
    """Near the elbow singularity with joint 4 on its limit. Before the null space's joint-limit pull was bounded,
    its 1/rho^5 potential commanded 1e9 times the torque limits there (measured)."""
    s = R.steps(True, [R.stretched()])
    assert s.saturated == 0 and len(s.deviations) == 6


@pytest.mark.parametrize("friction, most_mm, most_deg", [(False, 0.05, 0.02), (True, 0.5, 0.2)])
def test_a_posture_change_swings_the_arm_and_holds_the_tool(friction, most_mm, most_deg):
    """Issue 15: the tool within 0.5 mm / 0.2 deg while the elbow swings >= 20 deg. Measured 0.021 mm and
    0.007 deg with and without joint friction (the null space is exact; what is left is the parameter level's
    4 ms staleness; as dry friction the compensation's error was 0.32 mm / 0.26 deg)."""
    h = R.posture_change(friction)
    assert h.position_mm < most_mm and h.angle_deg < most_deg, (h.position_mm, h.angle_deg)
    assert abs(h.swing_deg[2]) > 10.0 and np.abs(h.swing_deg).max() > 20.0, h.swing_deg


def test_the_null_space_keeps_the_joints_off_their_limits_where_a_plain_posture_task_drives_one_in():
    """Measured: the plain posture task drives joint 1 1.2 deg past its limit (into the simulator's limit) and the
    tool 7.9 mm / 5.7 deg off; with the limits' potential in the null space (on by default for the Panda:
    tests/control/test_redundant_arm.py) every joint stays 3.8 deg inside (issue 15: >= 2 deg) and the tool
    within 0.05 mm / 0.01 deg."""
    plain, held = R.toward_a_limit(False), R.toward_a_limit(True)
    assert plain.inside_deg < 0.5 and plain.position_mm > 5.0  # the scenario does drive a joint into its limit
    assert held.inside_deg >= 2.0 and held.position_mm < 0.5 and held.angle_deg < 0.2, held


def test_a_pushed_elbow_yields_and_comes_back_without_moving_the_tool():
    """10 N on the elbow for 0.5 s, sensed by nothing: the disturbance observer (100 rad/s) estimates it and the
    controller cancels the share the task feels. Measured: the joints swing 12.0 deg and return to 0.02 deg; the
    tool strays 0.16 mm / 0.10 deg during the push (without the observer 0.41 mm / 0.89 deg: only the task's
    stiffness resists it)."""
    p = R.pushed_elbow(10.0)
    assert p.joints_moved_deg > 5.0 and p.joints_after_deg < 0.2 and p.tool_after_mm < 0.1, p
    assert p.tool_during_mm < 0.5 and p.tool_during_deg < 0.3, p
    unsensed = R.pushed_elbow(10.0, observer_rad_s=None)
    assert unsensed.tool_during_deg > 0.5  # the experiment does push the tool's share


def test_the_panda_presses_and_slides_at_10_n():
    """The PUMA's bounds (issue 15): 0.2 N, 0.5 s, 25 %. Measured with the Panda's own force loop (sim/panda.toml):
    mean errors below 0.001 N, settling 0.25 / 0.09 s touching (peg, probe), 0.13 s from the approach, overshoot
    13 / 11 / 14 %; RMS 0.06 N sliding (with the PUMA's force loop: 45 / 63 / 31 % overshoot)."""
    r = R.presses()
    assert all(p.steady_error_N < 0.2 and p.settling_s <= 0.5 and p.overshoot <= 0.25 for p in r.values()), r
    assert R.slide().rms_error_N < 0.2
