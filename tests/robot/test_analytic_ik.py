"""Closed-form PUMA IK: every candidate reproduces the pose, and the configuration that made the pose is among them."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmos_lang.robot.analytic_ik import puma_solutions
from cosmos_lang.robot.puma560 import Puma560

ARM = Puma560()
MARGIN = 1e-9  # [rad] so that a configuration on a joint limit keeps its solution

# fractions of each joint's range, with the limits and the middle drawn often (the hard cases)
FRACTION = st.one_of(st.sampled_from([-1.0, 0.0, 1.0]), st.floats(-1.0, 1.0))


@settings(max_examples=300, deadline=None)
@given(st.lists(FRACTION, min_size=6, max_size=6))
def test_the_configuration_that_made_a_pose_is_among_its_solutions(fractions):
    q_true = ARM.q_min + (np.asarray(fractions) + 1.0) / 2.0 * (ARM.q_max - ARM.q_min)
    T_world_6 = ARM.fkine(q_true)
    solutions = puma_solutions(ARM.params, T_world_6, ARM.q_min - MARGIN, ARM.q_max + MARGIN)
    assert solutions
    for q in solutions:  # each is exact (forward kinematics, to 1e-9 m and 1e-9 in the rotation)
        np.testing.assert_allclose(ARM.fkine(q), T_world_6, atol=1e-9)
        assert np.all(q >= ARM.q_min - MARGIN) and np.all(q <= ARM.q_max + MARGIN)
    if abs(np.sin(q_true[4])) > 1e-6:  # off the wrist singularity the solution is isolated: q_true itself is found
        distance = min(np.abs(q - q_true).max() for q in solutions)
        assert distance < 1e-6, distance


def test_a_pose_beyond_reach_has_no_solution():
    T = np.eye(4)
    T[:3, 3] = [1.5, 0.0, 0.67]
    assert puma_solutions(ARM.params, T, ARM.q_min, ARM.q_max) == []


def test_qn_has_the_eight_classic_configurations_less_those_the_limits_forbid():
    T = ARM.fkine(ARM.named("qn"))
    everywhere = puma_solutions(ARM.params, T, np.full(6, -np.pi), np.full(6, np.pi - 1e-12))
    assert len(everywhere) == 8  # 2 shoulders x 2 elbows x 2 wrists, one turn each
