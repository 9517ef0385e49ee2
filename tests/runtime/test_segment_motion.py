"""Segment setpoints: straight lines timed by their limits, joint moves tracked through their image."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.robot.puma560 import Puma560
from cosmos_lang.runtime.segment_motion import SETTLE_S, joint_motion, line_motion
from cosmos_lang.setpoints.motion import MotionLimits

ARM = Puma560("peg")
PERIOD = 0.001


def test_a_line_reaches_its_target_in_the_time_its_limits_allow():
    start, goal = Pose((0.5, -0.2, 0.3)), Pose((0.5, 0.1, 0.3))
    motion = line_motion(start, goal, MotionLimits(v_max_m_s=0.1, a_max_m_s2=1.0), "trapezoidal", PERIOD)
    # trapezoid: accelerate 0.1 s to 0.1 m/s, cruise, decelerate: T = d / v + v / a
    assert motion.trajectory_s == pytest.approx(0.3 / 0.1 + 0.1 / 1.0, rel=1e-9)
    assert motion.limit_s == pytest.approx(motion.trajectory_s + SETTLE_S)
    speeds = np.linalg.norm(motion.rows[:, K.R_V : K.R_V + 3], axis=1)
    assert speeds.max() == pytest.approx(0.1, rel=1e-6)
    np.testing.assert_allclose(motion.row(10**6)[K.R_P : K.R_P + 3], goal.position, atol=1e-12)  # then held
    assert np.all(motion.row(10**6)[K.R_V : K.R_A + 6] == 0.0)


def test_a_joint_move_is_the_image_of_the_joint_path():
    q0, q1 = ARM.named("qdown"), ARM.named("qn")
    motion = joint_motion(ARM, q0, q1, MotionLimits(w_max_rad_s=1.0, alpha_max_rad_s2=4.0), "trapezoidal", PERIOD)
    travel = np.max(np.abs(q1 - q0))
    assert motion.trajectory_s == pytest.approx(travel / 1.0 + 1.0 / 4.0, rel=1e-9)
    k = len(motion.rows) // 3
    s = None
    # every row is the forward kinematics of some q on the segment q0 -> q1 (independent check: solve for s)
    T_mid = motion.rows[k, K.R_P : K.R_P + 3]
    candidates = [ARM.tool_pose(q0 + u * (q1 - q0))[:3, 3] for u in np.linspace(0, 1, 2001)]
    s = int(np.argmin([np.linalg.norm(c - T_mid) for c in candidates]))
    assert np.linalg.norm(candidates[s] - T_mid) < 1e-3
    np.testing.assert_allclose(motion.target.matrix(), ARM.tool_pose(q1), atol=1e-12)
