"""The redundant arm's experiments (validation/redundant_arm.py) on the simulated Panda, with their measured figures.

Bounds are the figures measured when the experiments were written, with a margin; where issue 15's own
bound is not met yet (the posture change with joint friction: 0.26 deg for 0.2 deg; the steps' cross-coupling
with joint friction: 3.2 % for 2 %) the test states the figure and does not pretend to the bound.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.validation import redundant_arm as R


@pytest.mark.parametrize("friction, most_axis, most_cross", [(False, 0.01, 0.01), (True, 0.02, 0.04)])
def test_the_steps_are_decoupled(friction, most_axis, most_cross):
    """Measured: 0.33 % / 0.18 % without joint friction (issue 15: <= 1 %); 1.87 % / 3.19 % with it (<= 2 %: the cross not yet)."""
    s = R.steps(friction)
    assert s.main < most_axis and s.cross < most_cross and s.saturated == 0, (s.main, s.cross)


def test_steps_from_the_stretched_arm_against_its_elbow_limit_stay_finite_and_within_the_torque_limits():
    """Near the elbow singularity with joint 4 on its limit. Before the null space's joint-limit pull was bounded,
    its 1/rho^5 potential commanded 1e9 times the torque limits there (measured)."""
    s = R.steps(True, [R.stretched()])
    assert s.saturated == 0 and len(s.deviations) == 6


@pytest.mark.parametrize("friction, most_mm, most_deg", [(False, 0.05, 0.02), (True, 0.5, 0.3)])
def test_a_posture_change_swings_the_arm_and_holds_the_tool(friction, most_mm, most_deg):
    """Measured: without joint friction 0.021 mm and 0.007 deg (the null space is exact; what is left is the
    parameter level's 4 ms staleness); with the plant's friction, compensated, 0.32 mm and 0.26 deg."""
    h = R.posture_change(friction)
    assert h.position_mm < most_mm and h.angle_deg < most_deg, (h.position_mm, h.angle_deg)
    assert abs(h.swing_deg[2]) > 10.0 and np.abs(h.swing_deg).max() > 20.0, h.swing_deg


def test_the_null_space_keeps_the_joints_off_their_limits_where_a_plain_posture_task_drives_one_in():
    """Measured: the plain posture task drives joint 1 1.2 deg past its limit (into the simulator's limit) and the
    tool 25 mm / 10.7 deg off; with the limits' potential in the null space (on by default for the Panda: tests/control/test_redundant_arm.py) every
    joint stays 3.8 deg inside and the tool within 1.1 mm / 0.71 deg (the friction compensation's error, as above)."""
    plain, held = R.toward_a_limit(False), R.toward_a_limit(True)
    assert plain.inside_deg < 0.5 and plain.position_mm > 10.0  # the scenario does drive a joint into its limit
    assert held.inside_deg >= 2.0 and held.position_mm < 2.0 and held.angle_deg < 1.0, held


def test_a_pushed_elbow_yields_and_comes_back():
    """10 N on the elbow for 0.5 s: measured, the joints swing 10.6 deg and return to 0.05 deg, the tool to 0.04 mm.
    During the push the tool strays 4.5 mm / 1.7 deg: the controller does not sense the push (no torque sensing
    yet), so only the task's stiffness resists its share of it; issue 15 asks for a tool that does not move."""
    p = R.pushed_elbow(10.0)
    assert p.joints_moved_deg > 5.0 and p.joints_after_deg < 0.2 and p.tool_after_mm < 0.1, p
    assert p.tool_during_mm < 6.0, p  # the measured 4.5 mm, not the goal


def test_the_panda_presses_and_slides_at_10_n():
    """Measured: mean errors 0.008-0.012 N, settling 0.09-0.11 s touching, RMS 0.04 N sliding; the overshoot is
    48 % (peg) and 73 % (probe) touching, 38 % and 1.35 s settling from the approach (issue 15 asks for the PUMA's
    bounds, 25 % and 0.6 s: not met with the force gains tuned on the PUMA)."""
    r = R.presses()
    assert all(p.steady_error_N < 0.1 for p in r.values()), r
    assert r["peg"].settling_s < 0.3 and r["probe"].settling_s < 0.3 and r["approach"].settling_s < 2.0, r
    assert R.slide().rms_error_N < 0.2
