"""Inverse kinematics: converged solutions reproduce the pose (checked by forward kinematics)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmos_lang.errors import CosmosError
from cosmos_lang.robot.ik import configuration_seeds, inverse_kinematics, reach
from cosmos_lang.robot.puma560 import Puma560

ARM = Puma560("peg")


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6))
def test_reach_finds_a_configuration_for_poses_the_arm_can_take(fractions):
    """Poses made by forward kinematics are reachable, and the solution reproduces them to 1e-9."""
    q_true = ARM.q_min + (np.asarray(fractions) + 1.0) / 2.0 * (ARM.q_max - ARM.q_min)
    T = ARM.tool_pose(q_true)
    q = reach(ARM, T, ARM.named("qn"))
    assert q is not None
    assert np.all(q >= ARM.q_min - 1e-12) and np.all(q <= ARM.q_max + 1e-12)
    T_found = ARM.tool_pose(q)
    np.testing.assert_allclose(T_found[:3, 3], T[:3, 3], atol=1e-9)
    np.testing.assert_allclose(T_found[:3, :3], T[:3, :3], atol=1e-9)


def test_a_pose_beyond_the_arm_is_unreachable():
    T = np.eye(4)
    T[:3, 3] = [1.5, 0.0, 0.3]
    assert reach(ARM, T, ARM.named("qn")) is None
    with pytest.raises(CosmosError, match="did not converge"):
        inverse_kinematics(ARM, T, ARM.named("qn"), max_iterations=30)


def test_the_seeds_cover_the_eight_arm_configurations():
    seeds = configuration_seeds(ARM)
    signs = {(np.sign(np.cos(q[0])), q[2] < -1.5, np.sign(q[4])) for q in seeds[4:]}
    assert len(signs) == 8
