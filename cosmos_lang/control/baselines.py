"""Baselines for `cosmos validate`: the controllers operational-space control is measured against.

- `TransposeJacobianPD`: Gamma = J^T (Kp e + Kv e_dot) + g, the task-space PD
  without the end-effector dynamic model (no Lambda, mu). Its constant gains
  are the decoupled gains times the diagonal of Lambda at the start
  configuration, the best constant match there.
- `JointPD`: the paper's "conventional" approach: the Cartesian goal turned
  into joint angles by inverse kinematics, then independent joint PD with
  gravity compensation; gains kp, kv times the diagonal of A at the start.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from cosmos_lang.robot.ik import inverse_kinematics
from cosmos_lang.robot.arm import Arm


class TransposeJacobianPD:
    def __init__(self, arm: Arm, q_start_rad, T_goal: np.ndarray, kp_1_s2: float, kv_1_s: float):
        self.arm, self.T_goal = arm, np.asarray(T_goal)
        J = arm.tool_jacobian(q_start_rad)
        Lambda = np.linalg.inv(J @ np.linalg.solve(arm.mass_matrix(q_start_rad), J.T))
        mass = np.diag(Lambda)  # [kg, kg, kg, kg m^2, kg m^2, kg m^2]
        self.Kp, self.Kv = kp_1_s2 * mass, kv_1_s * mass

    def torque(self, q, qd) -> np.ndarray:
        T, J = self.arm.tool_pose(q), self.arm.tool_jacobian(q)
        error = np.concatenate([self.T_goal[:3, 3] - T[:3, 3], pin.log3(self.T_goal[:3, :3] @ T[:3, :3].T)])
        return J.T @ (self.Kp * error - self.Kv * (J @ qd)) + self.arm.gravity(q)


class JointPD:
    def __init__(self, arm: Arm, q_start_rad, T_goal: np.ndarray, kp_1_s2: float, kv_1_s: float):
        self.arm = arm
        self.q_goal = inverse_kinematics(arm, T_goal, q_start_rad)
        inertia = np.diag(arm.mass_matrix(q_start_rad))
        self.Kp, self.Kv = kp_1_s2 * inertia, kv_1_s * inertia

    def torque(self, q, qd) -> np.ndarray:
        return self.Kp * (self.q_goal - q) - self.Kv * qd + self.arm.gravity(q)
