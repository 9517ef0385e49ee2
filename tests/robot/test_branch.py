"""Following a path on one IK branch: the table of branches, the continuation, where a joint leaves its range.

The independent reference: a joint path q(s) = q_a + s (q_b - q_a) and its Cartesian image
FK(q(s)). Followed from q_a, that image must give back q(s) itself (the continuous branch),
and a joint leaves a bound where the straight joint path says, s = (bound - q_a) / (q_b - q_a).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from cosmos_lang.robot.analytic_ik import puma_branch_table, puma_branches
from cosmos_lang.robot.branch import MAX_STEP_RAD, PathFollower
from cosmos_lang.robot.puma560 import Puma560

ARM = Puma560("peg")
DEG = np.pi / 180.0


def joint_line(q_a, q_b):
    """The tool poses of the straight joint path from q_a to q_b, as a function of s."""
    q_a, q_b = np.asarray(q_a, dtype=float), np.asarray(q_b, dtype=float)
    return lambda s: np.array([ARM.tool_pose(q_a + t * (q_b - q_a)) for t in np.asarray(s)])


def regular(q) -> bool:
    """Away from the wrist and elbow singularities (and the shoulder's), where the branch is isolated."""
    T6 = ARM.fkine(q)
    return abs(np.sin(q[4])) > 0.2 and abs(q[2] + 87.3 * DEG) > 12 * DEG and np.hypot(*T6[:2, 3]) > 0.25


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6))
def test_the_table_holds_every_branch_in_its_slot_and_each_reproduces_the_pose(fractions):
    q = ARM.q_min + (np.asarray(fractions) + 1.0) / 2.0 * (ARM.q_max - ARM.q_min)
    T6 = ARM.fkine(q)
    table = puma_branch_table(ARM.params, T6[None])[0]
    found = [row for row in table if np.isfinite(row[0])]
    assert len(found) in (4, 8)  # the elbow's two solutions exist or not together with the shoulder's
    for row in found:
        np.testing.assert_allclose(ARM.fkine(row), T6, atol=1e-9)
        assert np.all(np.abs(row) <= np.pi + 1e-12)
    np.testing.assert_array_equal(np.array(found), np.array(puma_branches(ARM.params, T6)))


# joint paths that keep off the singularities by construction: q3 on one side of the elbow's (-87.3 deg), q5 on
# one side of the wrist's (0), within [low, high] deg at the start and moving by at most `step` deg
JOINT_BOX = ((-120, 120, 40), (10, 80, 20), (-195, -120, 20), (-90, 150, 40), (35, 80, 20), (-200, 200, 40))


@st.composite
def regular_joint_paths(draw):
    q_a = np.array([draw(st.floats(low, high)) for low, high, _ in JOINT_BOX])
    q_a[4] *= draw(st.sampled_from([1.0, -1.0]))
    q_b = q_a + np.array([draw(st.floats(-step, step)) for _, _, step in JOINT_BOX])
    return np.radians(q_a), np.radians(q_b)


@settings(max_examples=40, deadline=None)
@given(regular_joint_paths())
def test_the_image_of_a_joint_path_is_followed_back_onto_that_joint_path(ends):
    q_a, q_b = ends
    assume(all(regular(q_a + t * (q_b - q_a)) for t in np.linspace(0.0, 1.0, 21)))  # the shoulder's, rarely near
    follower = PathFollower(ARM, joint_line(q_a, q_b))
    path = follower.follow(q_a)
    assert path.complete and not path.singular_s
    expected = q_a + path.s[:, None] * (q_b - q_a)
    np.testing.assert_allclose(path.q_rad, expected, atol=1e-7)  # the same branch, whole turns and all
    assert np.max(np.abs(np.diff(path.q_rad, axis=0))) <= MAX_STEP_RAD


def test_a_joint_runs_past_180_deg_on_its_branch_and_its_exit_is_found_where_the_joint_path_says():
    q_a = np.radians([10.0, 40.0, -170.0, 20.0, -50.0, 150.0])
    q_b = np.radians([20.0, 50.0, -160.0, 30.0, -40.0, 300.0])  # joint 6 through 180 to 300 deg
    follower = PathFollower(ARM, joint_line(q_a, q_b))
    path = follower.follow(q_a)
    assert np.degrees(path.q_rad[-1, 5]) == pytest.approx(300.0, abs=1e-6)
    exit = follower.first_exit(path, ARM.q_min, ARM.q_max)
    assert exit.joint == 5 and np.degrees(exit.bound_rad) == pytest.approx(266.0)
    assert exit.s == pytest.approx((266.0 - 150.0) / 150.0, abs=1e-9)
    assert follower.first_exit(path, ARM.q_min, np.radians([160, 225, 45, 170, 100, 300.5])) is None


def test_the_start_is_the_given_configuration_or_the_start_poses_solution_nearest_it():
    q = ARM.named("qdown")
    follower = PathFollower(ARM, joint_line(q, q))
    np.testing.assert_allclose(follower.start(q), q, atol=1e-9)  # q6 = 180 deg stays 180, not -180
    q_turned = q.copy()
    q_turned[5] -= 2 * np.pi
    np.testing.assert_allclose(follower.start(q_turned), q_turned, atol=1e-9)
    np.testing.assert_allclose(follower.start(q + 0.01), q, atol=1e-9)  # a seed off the pose: its nearest solution
    # a seed off the pose takes the nearest solution within the limits, not one a whole turn beyond them:
    # qdown's pose turned 179 deg about the tool axis has joint 6 at -1 deg (359 deg is past 266 deg)
    turned = ARM.tool_pose(q)
    c, s = np.cos(np.radians(179.0)), np.sin(np.radians(179.0))
    turned[:3, :3] = ARM.tool_pose(q)[:3, :3] @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    q_turned = PathFollower(ARM, lambda s_: np.repeat(turned[None], len(s_), axis=0)).start(q)
    assert np.degrees(q_turned[5]) == pytest.approx(-1.0, abs=1e-6)


def test_a_path_through_the_wrist_singularity_is_marked_where_it_passes():
    q_a = np.radians([0.0, 45.0, -170.0, 30.0, 20.0, 10.0])
    q_b = np.radians([0.0, 45.0, -170.0, 30.0, -20.0, 10.0])  # q5 through 0: joints 4 and 6 aligned at s = 0.5
    path = PathFollower(ARM, joint_line(q_a, q_b)).follow(q_a)
    assert path.complete and path.singular_s
    assert all(abs(s - 0.5) < 1e-5 for s in path.singular_s)


def test_a_path_that_leaves_the_reach_ends_where_it_does():
    q = np.radians([0.0, 90.0, -80.0, 0.0, 30.0, 0.0])  # the arm almost straight up
    T0 = ARM.tool_pose(q)

    def pose_at(s):  # straight up, 100 mm, the orientation kept: the wrist centre rises as the tool does
        T = np.repeat(T0[None], len(s), axis=0)
        T[:, 2, 3] += 0.1 * np.asarray(s)
        return T

    path = PathFollower(ARM, pose_at).follow(q)
    # the edge: the wrist centre at the stretched arm's length a2 + |(a3, d4)| from the shoulder, in the arm's plane
    links = ARM.params.links
    wrist = ARM.fkine(q)[:3, 3]
    X = np.sqrt(wrist[0] ** 2 + wrist[1] ** 2 - links[2].d_m ** 2)
    reach_m = links[1].a_m + np.hypot(links[2].a_m, links[3].d_m)
    s_edge = (np.sqrt(reach_m**2 - X**2) - (wrist[2] - links[0].d_m)) / 0.1
    assert 0.0 < s_edge < 1.0
    assert not path.complete and path.end_s == pytest.approx(s_edge, abs=1e-6)
