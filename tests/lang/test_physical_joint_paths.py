"""`World.path_joint_limits`: a straight-line motion's joints on the arm's branch, against their limits.

The issue's case (issue 12): from the pointing-down pose `qdown` with the peg, `move by
rotz(179 deg) in tool` turns joint 6 from 180 deg towards 359 deg, past its limit of 266 deg
at (266 - 180) / 179 of the way; `rotz(-179 deg)` turns it to 1 deg.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang.joint_paths import OtherBranch, PathProblem, straight_path
from cosmos_lang.lang.physical import World
from cosmos_lang.robot.puma560 import Puma560
from cosmos_lang.setpoints.motion import StraightLine
from cosmos_lang.setpoints.task import ControllerConfig

ARM = Puma560("peg")
QDOWN = ARM.named("qdown")
DOWN = Pose.from_matrix(ARM.tool_pose(QDOWN))


def rotz(deg: float) -> Pose:
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return Pose.from_matrix(T)


def test_the_path_is_the_one_the_runtime_interpolates():
    goal = Pose((0.45, 0.1, 0.3), (0.3, 0.5, -0.6, 0.2))
    line = StraightLine(DOWN, goal)
    times = np.linspace(0.0, line.duration_s, 37)
    table = line.tabulate(times)
    s, _, _ = line.timing.evaluate(times)
    T = straight_path(DOWN, goal)(s)
    np.testing.assert_allclose(T[:, :3, 3], table.positions_m, atol=1e-12)
    np.testing.assert_allclose(T[:, :3, :3], table.rotations, atol=1e-12)


def test_rotz_179_in_tool_from_qdown_is_refused_with_joint_6_and_minus_179_is_not():
    world = World(ARM, QDOWN)
    hit = world.path_joint_limits(DOWN, DOWN @ rotz(179.0))
    assert hit is not None and hit.problem is PathProblem.JOINT_LIMIT
    assert hit.joint == 6 and np.degrees(hit.limit_rad) == pytest.approx(266.0)
    assert hit.fraction == pytest.approx((266.0 - 180.0) / 179.0, abs=1e-9)
    assert np.degrees(hit.turned_rad) == pytest.approx(86.0, abs=1e-6) and hit.along_m == 0.0
    assert np.degrees(hit.angle_rad) == pytest.approx(359.0, abs=1e-6)  # where the path would take it
    np.testing.assert_allclose(hit.point_m, DOWN.position, atol=1e-12)
    assert hit.other_branch is OtherBranch.WHOLE_TURN  # q6 = -94 deg holds that pose, but the path cannot get there
    assert hit.message() == (
        "the path turns joint 6 past its limit of 266 deg at 48 % of the way (86 deg into the turn, at (596, -150, 501) mm); "
        "it would need 359 deg (the arm could hold that pose with joint 6 a whole turn round, but cannot get there along this path)"
    )
    assert hit.hint == (
        "turn the other way instead of rotz(179 deg) in tool: rotz(-179 deg) in tool (2 deg from this goal), "
        "or rotz(-90.5 deg) in tool twice, for this very orientation"
    )
    np.testing.assert_allclose(world.seed, QDOWN)  # a refused motion leaves the configuration where it was
    assert world.path_joint_limits(DOWN, DOWN @ rotz(-179.0)) is None
    np.testing.assert_allclose(np.degrees(world.seed), [0, 45, -180, 0, -45, 1], atol=1e-6)  # on the branch, 1 deg


def test_the_configuration_carries_over_from_motion_to_motion():
    # four turns of -100 deg wind joint 6 from 180 to -220 deg; a fifth would take it to -320 deg
    world, pose = World(ARM, QDOWN), DOWN
    for _ in range(4):
        assert world.path_joint_limits(pose, pose @ rotz(-100.0)) is None
        pose = pose @ rotz(-100.0)
    assert np.degrees(world.seed[5]) == pytest.approx(-220.0, abs=1e-6)
    hit = world.path_joint_limits(pose, pose @ rotz(-100.0))
    assert hit is not None and hit.joint == 6 and hit.fraction == pytest.approx(46.0 / 100.0, abs=1e-9)
    # a world that had not followed the arm would take the pose's solution nearest qdown (140 deg) and pass it
    assert World(ARM, QDOWN).path_joint_limits(pose, pose @ rotz(-100.0)) is None


def test_a_start_given_as_joints_alone_is_the_pose_of_those_joints():
    q = QDOWN.copy()
    q[5] = -np.pi  # the same pose, joint 6 a whole turn back: now +179 deg is the way that works
    world = World(ARM, QDOWN)
    assert world.path_joint_limits(None, DOWN @ rotz(179.0), q) is None
    assert np.degrees(world.seed[5]) == pytest.approx(-1.0, abs=1e-6)
    hit = World(ARM, QDOWN).path_joint_limits(None, DOWN @ rotz(-179.0), q)
    assert hit is not None and hit.joint == 6 and np.degrees(hit.limit_rad) == pytest.approx(-266.0)


def test_a_target_within_the_controllers_limit_margin_is_refused_and_one_outside_it_is_not():
    world = World(ARM, QDOWN)
    hit = world.path_joint_limits(DOWN, DOWN @ rotz(84.0))  # joint 6 to 264 deg: 2 deg from the limit
    assert hit is not None and hit.problem is PathProblem.LIMIT_ZONE and hit.joint == 6
    assert np.degrees(hit.angle_rad) == pytest.approx(264.0, abs=1e-6)
    margin_deg = np.degrees(0.5 * ControllerConfig().joint_limit_zone_rad)
    assert hit.fraction == pytest.approx((266.0 - margin_deg - 180.0) / 84.0, abs=1e-9)
    assert "2 deg from its limit of 266 deg" in hit.message()
    # the same pose with joint 6 a whole turn back is a joint move away, and from there the turn is fine
    assert hit.hint == ("start it from another configuration of the same pose (joint 6 a whole turn round): "
                        "move joints to joints(0 deg, 45 deg, -180 deg, 0 deg, -45 deg, -180 deg) first")
    assert World(ARM, QDOWN).path_joint_limits(DOWN, DOWN @ rotz(81.0)) is None  # to 261 deg: 5 deg from it
    # without the controller's joint-limit potential there is no margin to keep
    assert World(ARM, QDOWN, ControllerConfig(joint_limit_avoidance=False)).path_joint_limits(DOWN, DOWN @ rotz(84.0)) is None


def test_a_joint_that_starts_within_the_margin_may_stay_but_not_turn_closer():
    q = QDOWN.copy()
    q[5] = np.radians(264.0)
    start = Pose.from_matrix(ARM.tool_pose(q))
    assert World(ARM, q).path_joint_limits(start, start @ rotz(-10.0)) is None  # away from the limit
    hit = World(ARM, q).path_joint_limits(start, start @ rotz(1.0))
    assert hit is not None and hit.joint == 6 and hit.fraction == pytest.approx(0.0, abs=1e-9)


def test_moving_from_qn_to_a_pointing_down_pose_needs_a_wrist_flip():
    # the docs' examples: the default start qn (q5 = +45 deg) to rotx(180 deg): on qn's wrist branch joint 4
    # would have to reach 180 deg (its limit is 170); the pose is qdown's wrist (q5 < 0), across the singularity
    qn = ARM.named("qn")
    goal = Pose((0.6, 0.0, 0.3), (0.0, 1.0, 0.0, 0.0))
    hit = World(ARM, qn).path_joint_limits(Pose.from_matrix(ARM.tool_pose(qn)), goal)
    assert hit is not None and hit.problem is PathProblem.JOINT_LIMIT and hit.joint == 4
    assert hit.other_branch is OtherBranch.WRIST_FLIP and np.degrees(hit.angle_rad) == pytest.approx(180.0, abs=1e-6)
    assert hit.hint.startswith("reach the goal with a joint move instead (its path is not straight): move joints to joints(")
    assert World(ARM, QDOWN).path_joint_limits(DOWN, goal) is None  # from qdown's wrist it is a short move


def test_a_path_through_the_shoulder_offsets_cylinder_leaves_the_reach():
    # pointing down, 600 mm high, across the base: the wrist centre would pass within 150 mm (the shoulder's
    # offset) of the base's vertical axis, where no configuration puts it
    a, b = Pose((0.3, -0.2, 0.6), DOWN.quat_wxyz), Pose((-0.2, 0.3, 0.6), DOWN.quat_wxyz)
    world = World(ARM, QDOWN)
    assert world.reach(a) is not None and world.reach(b) is not None
    hit = World(ARM, world.reach(a)).path_joint_limits(a, b)
    assert hit is not None and hit.problem is PathProblem.OUT_OF_REACH
    assert hit.message().startswith("the straight path leaves the arm's reach at 31 % of the way (221 mm from the start")
    # where it leaves: the wrist centre (156 mm above the tool point) 150 mm from the base's axis
    wrist = hit.point_m + [0.0, 0.0, 0.1 + ARM.params.T_6_flange.position[2]]
    assert np.hypot(*wrist[:2]) == pytest.approx(ARM.params.links[2].d_m, abs=1e-6)


def test_an_unreachable_goal_is_left_to_the_reach_check():
    assert World(ARM, QDOWN).path_joint_limits(DOWN, Pose((2.0, 0.0, 0.3), DOWN.quat_wxyz)) is None
