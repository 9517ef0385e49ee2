"""`Arm`: the arm model the controller uses (pinocchio), built from a parameter file.

Any serial arm of n revolute joints a parameter file describes (the PUMA 560 of
sim/puma560.toml by default, the Panda of sim/panda.toml). Every method takes
joint angles q (n,) [rad] (and rates qd [rad/s]) and returns a fresh array;
lengths are in metres and Jacobian rows are [vx vy vz wx wy wz] in world axes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from cosmos_lang.errors import CosmosError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.robot.params import ArmParams, Tool, load_arm_params
from cosmos_lang.robot.pinocchio_model import build_pinocchio_model


class Arm:
    """An arm with a tool, as a pinocchio model.

    `tool` names a tool of the parameter file ("none", "peg", "probe", ...) or is a
    `Tool` (see `robot.tools.sized_tool`); its mass
    is part of the model and its tool point is the operational point, unless
    `T_6_tool_point` (a pose in the last DH frame, {6} on the PUMA) names another.
    `params` is a path to a parameter file or already loaded `ArmParams` (default: the PUMA 560).
    """

    def __init__(
        self,
        tool: str | Tool | None = None,
        params: ArmParams | str | Path | None = None,
        T_6_tool_point: Pose | None = None,
    ):
        self.params = params if isinstance(params, ArmParams) else load_arm_params(params)
        self.tool: Tool = self.params.tool(tool)
        self.model, self.frame_ids = build_pinocchio_model(self.params, self.tool, T_6_tool_point)
        self.data = self.model.createData()

    @property
    def dof(self) -> int:
        return self.model.nv

    @property
    def name(self) -> str:
        return self.params.name

    def named(self, name: str) -> np.ndarray:
        """(n,) a named configuration (the PUMA's: qz, qr, qs, qn, qdown) [rad]."""
        return self.params.configuration(name)

    def _q(self, q) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.dof,):
            raise CosmosError(f"expected {self.dof} joint values, got an array of shape {q.shape}")
        return q

    def _frame_pose(self, q, frame_id: int) -> np.ndarray:
        pin.forwardKinematics(self.model, self.data, self._q(q))
        return pin.updateFramePlacement(self.model, self.data, frame_id).homogeneous.copy()

    def fkine(self, q) -> np.ndarray:
        """(4, 4) T_world_6: pose of the last DH frame ({6}, the PUMA's wrist centre)."""
        return self._frame_pose(q, self.frame_ids.frame6)

    def flange_pose(self, q) -> np.ndarray:
        """(4, 4) T_world_flange: the mounting face, where the force/torque sensor sits."""
        return self._frame_pose(q, self.frame_ids.flange)

    def tool_pose(self, q) -> np.ndarray:
        """(4, 4) T_world_tool: the operational point (the tool point unless chosen otherwise)."""
        return self._frame_pose(q, self.frame_ids.tool_point)

    def joint_origins(self, q) -> np.ndarray:
        """(n, 3) each joint frame's origin, world frame [m]."""
        pin.forwardKinematics(self.model, self.data, self._q(q))
        return np.array([self.data.oMi[j].translation for j in range(1, self.model.njoints)])

    def _frame_jacobian(self, q, frame_id: int) -> np.ndarray:
        return pin.computeFrameJacobian(
            self.model, self.data, self._q(q), frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        ).copy()

    def jacobian(self, q) -> np.ndarray:
        """(6, n) geometric Jacobian of the last DH frame's origin, world axes."""
        return self._frame_jacobian(q, self.frame_ids.frame6)

    def tool_jacobian(self, q) -> np.ndarray:
        """(6, n) geometric Jacobian of the tool point, world axes."""
        return self._frame_jacobian(q, self.frame_ids.tool_point)

    def mass_matrix(self, q) -> np.ndarray:
        """(n, n) joint-space kinetic energy matrix A(q), rotor inertia included [kg m^2]."""
        M = pin.crba(self.model, self.data, self._q(q))
        return np.triu(M) + np.triu(M, 1).T  # pinocchio fills the upper triangle only

    def gravity(self, q) -> np.ndarray:
        """(n,) torque that holds the arm against gravity [N m] (the paper's -g(q) moved across)."""
        return pin.computeGeneralizedGravity(self.model, self.data, self._q(q)).copy()

    def bias(self, q, qd) -> np.ndarray:
        """(n,) Coriolis + centrifugal + gravity torque [N m]: A qdd + bias = Gamma."""
        return pin.nonLinearEffects(self.model, self.data, self._q(q), self._q(qd)).copy()

    @property
    def q_min(self) -> np.ndarray:
        return self.model.lowerPositionLimit.copy()

    @property
    def q_max(self) -> np.ndarray:
        return self.model.upperPositionLimit.copy()

    @property
    def torque_limit(self) -> np.ndarray:
        """(n,) actuator limits [N m]."""
        return np.array([link.torque_limit_Nm for link in self.params.links])
