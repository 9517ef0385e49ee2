"""The velocity-product coefficients and the servo's pose estimator against pinocchio."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.control import so3_kernel as K
from cosmos_lang.control.model_terms import ParameterEvaluator
from cosmos_lang.control.velocity_products import tree_arrays, velocity_product_tensor
from cosmos_lang.geometry.rotations import log_so3
from cosmos_lang.robot import Puma560
from cosmos_lang.setpoints import ControllerConfig


@pytest.mark.parametrize("tool", ["none", "peg", "probe"])
def test_tensor_gives_pinocchios_coriolis_and_centrifugal_torque(tool):
    arm = Puma560(tool)
    tree = tree_arrays(arm.model)
    T = np.empty((6, 6, 6))
    rng = np.random.default_rng(17)
    for _ in range(50):
        q, qd = rng.uniform(arm.q_min, arm.q_max), rng.normal(size=6) * 2.0
        velocity_product_tensor(q, *tree, T)
        b = np.einsum("ijk,j,k->i", T, qd, qd)
        np.testing.assert_allclose(b, arm.bias(q, qd) - arm.gravity(q), atol=1e-12)


def test_pose_estimator_is_second_order_in_position_and_first_in_orientation(arm):
    evaluator = ParameterEvaluator(arm, ControllerConfig())
    q_c = np.radians([10, 50, -150, 20, 40, -30])
    terms = evaluator.evaluate(q_c)
    rng = np.random.default_rng(1)
    direction = rng.normal(size=6)
    direction /= np.linalg.norm(direction)
    errors = []
    for step in (1e-2, 5e-3):  # [rad]: a joint rate of ~1-2 rad/s over one 4 ms parameter period
        q = q_c + step * direction
        position, rotation = np.empty(3), np.empty((3, 3))
        K.estimate_pose(q, terms.packed, position, rotation, np.empty(K.estimate_scratch_size(6)), 6, evaluator.layout.T_QC, evaluator.layout.T_H)
        T = arm.tool_pose(q)
        errors.append((np.linalg.norm(position - T[:3, 3]), np.linalg.norm(log_so3(rotation @ T[:3, :3].T))))
    (p1, r1), (p2, r2) = errors
    assert p1 < 1e-6 and r1 < 1e-4  # micrometres at 10 mrad
    assert p1 / p2 == pytest.approx(8.0, rel=0.25)  # halving the step divides a cubic error by 8
    assert r1 / r2 == pytest.approx(4.0, rel=0.25)  # and a quadratic one by 4
    position, rotation = np.empty(3), np.empty((3, 3))
    K.estimate_pose(q_c, terms.packed, position, rotation, np.empty(K.estimate_scratch_size(6)), 6, evaluator.layout.T_QC, evaluator.layout.T_H)  # exact where the terms were evaluated
    np.testing.assert_allclose(position, arm.tool_pose(q_c)[:3, 3], atol=1e-15)
    np.testing.assert_allclose(rotation, arm.tool_pose(q_c)[:3, :3], atol=1e-15)
