"""Shared fixtures for the controller tests."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from cosmos_lang.robot import Puma560

# Well-conditioned configurations (smallest scaled eigenvalue of J A^-1 J^T > 0.01 / kg).
GOOD = [np.radians(q) for q in ([0, 45, -160, 0, 45, 0], [30, 60, -150, 20, -40, 10], [-40, 30, -170, -30, 60, 0])]


@pytest.fixture(scope="session")
def arm():
    return Puma560("peg")


def forward_dynamics_task_acceleration(arm: Puma560, q, qd, tau) -> np.ndarray:
    """x_dd of the tool point [a; alpha] that `tau` produces on the (friction-free) model: the oracle."""
    model, data = arm.model, arm.model.createData()
    qdd = pin.aba(model, data, q, qd, tau)
    J = pin.computeFrameJacobian(model, data, q, arm.frame_ids.tool_point, pin.LOCAL_WORLD_ALIGNED)
    pin.computeJointJacobiansTimeVariation(model, data, q, qd)
    Jdot = pin.getFrameJacobianTimeVariation(model, data, arm.frame_ids.tool_point, pin.LOCAL_WORLD_ALIGNED)
    return J @ qdd + Jdot @ qd
