"""The parameter level: each assembled term against a direct numpy/pinocchio computation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmos_lang.control.model_terms import ParameterEvaluator
from cosmos_lang.control.parameter_kernel import jacobian_rate_slices, symmetric_eigen
from cosmos_lang.setpoints import ControllerConfig, TaskSpace

from .conftest import GOOD

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 6), st.integers(0, 2**32 - 1), st.floats(-12, 0))
def test_jacobi_eigen_matches_lapack_including_tiny_eigenvalues(m, seed, log_small):
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(m, m)))
    values = np.sort(np.concatenate([[10.0**log_small], rng.uniform(0.01, 2.0, size=m - 1)]))
    S = Q @ np.diag(values) @ Q.T
    got_values, got_vectors = np.empty(m), np.empty((m, m))
    symmetric_eigen(S, got_values, got_vectors)
    np.testing.assert_allclose(got_values, np.linalg.eigvalsh(S), atol=1e-13)
    np.testing.assert_allclose(got_vectors @ np.diag(got_values) @ got_vectors.T, S, atol=1e-13)
    np.testing.assert_allclose(got_vectors.T @ got_vectors, np.eye(m), atol=1e-13)


def test_jacobian_rate_slices_match_pinocchio(arm):
    rng = np.random.default_rng(7)
    model, data = arm.model, arm.model.createData()
    for _ in range(20):
        q, qd = rng.uniform(arm.q_min, arm.q_max), rng.normal(size=6)
        J = pin.computeFrameJacobian(model, data, q, arm.frame_ids.tool_point, LWA)
        slices = np.empty((6, 6, 6))
        jacobian_rate_slices(J, slices)
        pin.computeJointJacobiansTimeVariation(model, data, q, qd)
        Jdot = pin.getFrameJacobianTimeVariation(model, data, arm.frame_ids.tool_point, LWA)
        np.testing.assert_allclose(slices @ qd, Jdot, atol=1e-12)


def reference_terms(arm, q, rows):
    """Lambda, J^T Lambda, N^T A and the velocity-product map, computed directly (no blending)."""
    model, data = arm.model, arm.model.createData()
    J = pin.computeFrameJacobian(model, data, q, arm.frame_ids.tool_point, LWA)[rows]
    A = arm.mass_matrix(q)
    Lambda = np.linalg.inv(J @ np.linalg.solve(A, J.T))
    return J, A, Lambda


@pytest.mark.parametrize("task, rows", [(TaskSpace.POSE, slice(0, 6)), (TaskSpace.POSITION, slice(0, 3))])
@pytest.mark.parametrize("q", GOOD)
def test_terms_equal_the_direct_formulas_away_from_singularities(arm, task, rows, q):
    terms = ParameterEvaluator(arm, ControllerConfig(task=task)).evaluate(q)
    J, A, Lambda = reference_terms(arm, q, rows)
    assert np.all(terms.singular_weights == 1.0)
    np.testing.assert_allclose(terms.Lambda, Lambda, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(terms.JT_Lambda, J.T @ Lambda, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(terms.NT_A, A - J.T @ Lambda @ J, atol=1e-9)
    np.testing.assert_allclose(terms.gravity, arm.gravity(q), atol=1e-12)
    np.testing.assert_allclose(terms.A_inv, np.linalg.inv(A), atol=1e-9)
    # Q [qd qd] = b - J^T Lambda J_dot qd, for any rates (it is exactly quadratic).
    model, data = arm.model, arm.model.createData()
    for qd in np.random.default_rng(3).normal(size=(5, 6)):
        pin.computeJointJacobiansTimeVariation(model, data, q, qd)
        Jdot = pin.getFrameJacobianTimeVariation(model, data, arm.frame_ids.tool_point, LWA)[rows]
        expected = arm.bias(q, qd) - arm.gravity(q) - J.T @ Lambda @ Jdot @ qd
        np.testing.assert_allclose(terms.velocity_products @ np.kron(qd, qd), expected, atol=1e-9)


def test_position_axis_rows_are_the_rotations_normal_to_the_tool_axis(arm):
    q = GOOD[1]
    terms = ParameterEvaluator(arm, ControllerConfig(task=TaskSpace.POSITION_AXIS)).evaluate(q)
    z = arm.tool_pose(q)[:3, 2]
    B = terms.axis_basis
    np.testing.assert_allclose(B @ B.T, np.eye(2), atol=1e-12)
    np.testing.assert_allclose(B @ z, 0.0, atol=1e-12)
    J = arm.tool_jacobian(q)
    J5 = np.vstack([J[:3], B @ J[3:]])
    Lambda = np.linalg.inv(J5 @ np.linalg.solve(arm.mass_matrix(q), J5.T))
    np.testing.assert_allclose(terms.Lambda, Lambda, rtol=1e-9, atol=1e-9)


def test_lambda_is_continuous_through_the_wrist_singularity(arm):
    """Section 8: the blended inverse has no jump when an eigenvalue crosses the thresholds."""
    evaluator = ParameterEvaluator(arm, ControllerConfig())
    q5 = np.radians(np.linspace(-12, 12, 2401))  # 0.01 deg apart, through q5 = 0
    lambdas = []
    for angle in q5:
        q = np.radians([0, 45, -160, 0, 0, 0])
        q[4] = angle
        lambdas.append(evaluator.evaluate(q).JT_Lambda)
    steps = np.array([np.abs(b - a).max() for a, b in zip(lambdas, lambdas[1:])])
    assert np.all(np.isfinite(steps))
    # A jump would show as one step far above its neighbours; smooth change keeps them alike.
    assert steps.max() < 20 * np.median(steps) + 1e-9
    at_zero = evaluator.evaluate(np.radians([0, 45, -160, 0, 0, 0]))
    assert at_zero.singular_weights[0] == 0.0 and at_zero.sigma[0] < 1e-12
