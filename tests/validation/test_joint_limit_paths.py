"""The joint-limit experiment, small: the check agrees with resolved-rate tracking, and with the arm.

The full run (1000 motions, 100 + 100 on the arm) is `python -m cosmos_lang.validation.joint_limit_paths`.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang.joint_paths import PathLimits
from cosmos_lang.robot.puma560 import Puma560
from cosmos_lang.validation import joint_limit_paths as JL


def test_the_random_motions_are_seeded_reachable_and_within_the_stated_sizes():
    arm = Puma560(JL.TOOL)
    a, b = JL.random_motions(arm, 5, seed=3), JL.random_motions(arm, 5, seed=3)
    for m, m2 in zip(a, b):
        np.testing.assert_array_equal(m.q_start_rad, m2.q_start_rad)
        np.testing.assert_allclose(arm.tool_pose(m.q_start_rad), m.start.matrix(), atol=1e-12)
        assert np.linalg.norm(m.goal.position - m.start.position) <= JL.MAX_SHIFT_M
        assert np.all(m.q_start_rad >= arm.q_min) and np.all(m.q_start_rad <= arm.q_max)


def test_resolved_rate_follows_the_line_and_sees_the_issues_joint_6_crossing():
    arm = Puma560(JL.TOOL)
    q = arm.named("qdown")
    start = Pose.from_matrix(arm.tool_pose(q))
    turn = np.eye(4)
    c, s = np.cos(np.radians(179.0)), np.sin(np.radians(179.0))
    turn[:2, :2] = [[c, -s], [s, c]]
    k = JL.resolved_rate(arm, PathLimits(arm), JL.Motion(q, start, Pose.from_matrix(start.matrix() @ turn)))
    assert not k.singular and k.tracking_error_m < 1e-5
    assert np.degrees(k.limit_gap_rad) == pytest.approx(266.0 - 359.0, abs=0.01)  # joint 6 would reach 359 deg


def test_on_a_small_sample_the_check_agrees_with_resolved_rate_and_with_the_arm():
    f, cases = JL.experiment(n=40, seed=12, sim_accepted=2, sim_refused=2)
    assert f.motions == 40 and 0 < f.refused < 40
    assert f.accepted_kinematic_past_limit == 0 and f.accepted_kinematic_out_of_range == 0
    assert f.refused_kinematic_in_range == 0 and f.kind_disagreements == 0
    # and where: resolved rate sees the crossing at its first 1 ms tick past it; these turns are large, so the
    # path parameter moves less than 0.002 a tick there
    assert f.max_crossing_difference < 0.005
    assert f.max_tracking_error_m < 1e-4  # resolved rate really tracks the line it checks
    assert (f.accepted_run, f.refused_run) == (2, 2)
    assert f.accepted_run_at_limit == 0 and f.accepted_run_not_reached == 0
    assert f.refused_run_at_limit == 2  # these two really stall at a limit on the arm


def test_the_rows_for_cosmos_validate_hold_their_requirements():
    turn_row, figures_row, arm_row = JL.rows(quick=True, motions=20, sims=1)
    assert turn_row.section == figures_row.section == arm_row.section == "joint limits"
    assert turn_row.passed and figures_row.passed and arm_row.passed


def test_the_issues_turn_is_refused_naming_joint_6_and_the_other_way_round_is_not():
    assert "joint 6" in JL.turn_verdict(179.0) and "past its limit of 266 deg" in JL.turn_verdict(179.0)
    assert JL.turn_verdict(-179.0) == ""
