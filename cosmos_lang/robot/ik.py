"""Inverse kinematics of the tool point by damped least squares (pinocchio)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from cosmos_lang.errors import CosmosError
from cosmos_lang.robot.puma560 import Puma560


def inverse_kinematics(
    arm: Puma560, T_world_tool: np.ndarray, q_seed_rad, *, tolerance: float = 1e-10, max_iterations: int = 200
) -> np.ndarray:
    """Joint angles [rad] near `q_seed_rad` that put the tool point at `T_world_tool` (4, 4).

    Newton steps on the pose error (position [m], rotation vector [rad]) with a
    small damping, staying within the joint limits. Raises if it does not converge.
    """
    model, data, frame = arm.model, arm.model.createData(), arm.frame_ids.tool_point
    target = pin.SE3(np.asarray(T_world_tool))
    q = np.array(q_seed_rad, dtype=float)
    damping = 1e-6
    for _ in range(max_iterations):
        pin.forwardKinematics(model, data, q)
        current = pin.updateFramePlacement(model, data, frame)
        error = np.concatenate([target.translation - current.translation, pin.log3(target.rotation @ current.rotation.T)])
        if np.linalg.norm(error) < tolerance:
            return q
        J = pin.computeFrameJacobian(model, data, q, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        step = J.T @ np.linalg.solve(J @ J.T + damping * np.eye(6), error)
        q = np.clip(q + step, arm.q_min, arm.q_max)
    raise CosmosError(f"inverse kinematics did not converge (pose error {np.linalg.norm(error):.2e})")
