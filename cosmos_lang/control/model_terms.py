"""The parameter-evaluation level (Khatib 1987, section 10, figure 2).

At a low rate, from the measured joint angles, compute everything that
depends only on the configuration: the task Jacobian J, the end effector's
kinetic energy matrix Lambda (eqs. 7, 13, with the singular treatment of
section 8), the null-space term, gravity, and the coefficients of the
velocity-product terms. The servo level combines them with fresh joint
measurements every tick:

    Gamma = J^T Lambda F* + Q [qd qd] + g(q) + N^T A qdd_0                 (eq. 15)

J^T Lambda F* + J^T (mu + p) is the task force of eqs. (10)-(11), with
mu = J_bar^T b - Lambda J_dot qd, p = J_bar^T g and J_bar = A^-1 J^T Lambda
(eqs. 7, 13, 14). The parts of b and g that J_bar^T leaves out (N^T b, N^T g,
N = I - J_bar J) are compensated too, so that null-space motion does not fall
under gravity. Together,

    Q [qd qd] = b(q, qd) - J^T Lambda J_dot(q, qd) qd,

quadratic in qd with configuration-dependent coefficients: eq. (15)'s
B~ [qd qd] + C~ [qd^2] as one (6, 36) matrix acting on qd (x) qd. Because b
and J_dot are linear in the rate that multiplies them, the coefficients come
exactly from one evaluation per unit joint rate.

N^T A = A - J^T Lambda J maps a joint acceleration qdd_0 into torque that
does not disturb the task (Gamma_0 = A qdd_0, section 7).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from cosmos_lang.control import servo_kernel as K
from cosmos_lang.control.parameter_kernel import assemble_terms
from cosmos_lang.robot.puma560 import Puma560
from cosmos_lang.setpoints.task import ControllerConfig, TaskSpace

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
TASK_CODES = {TaskSpace.POSE: K.TASK_POSE, TaskSpace.POSITION: K.TASK_POSITION, TaskSpace.POSITION_AXIS: K.TASK_POSITION_AXIS}


class ModelTerms(NamedTuple):
    """Configuration-dependent terms evaluated at `q_rad`, in the servo kernel's layout (`packed`).

    Immutable (a named tuple: it is made 250 times a second); its arrays are not to be modified.
    """

    q_rad: np.ndarray  # (6,) where they were evaluated
    task_dim: int  # m
    packed: np.ndarray  # (TERMS_SIZE,)
    Lambda: np.ndarray  # (m, m) end-effector kinetic energy matrix [kg, kg m^2], singular directions removed
    sigma: np.ndarray  # (m,) eigenvalues of the scaled J A^-1 J^T [1/kg], ascending
    singular_weights: np.ndarray  # (m,) 1 = direction controlled, 0 = released (section 8)

    def _block(self, offset: int, shape: tuple[int, ...]) -> np.ndarray:
        return self.packed[offset : offset + int(np.prod(shape))].reshape(shape)

    @property
    def J_tool(self) -> np.ndarray:
        """(6, 6) geometric Jacobian of the tool point, world axes, rows [v; w]."""
        return self._block(K.T_J, (6, 6))

    @property
    def JT_Lambda(self) -> np.ndarray:
        """(6, m) J^T Lambda: maps the unit-mass command F* to torque."""
        return self._block(K.T_JTL, (6, 6))[:, : self.task_dim]

    @property
    def velocity_products(self) -> np.ndarray:
        """(6, 36) Q: Q @ kron(qd, qd) = b - J^T Lambda J_dot qd [N m]."""
        return self._block(K.T_Q, (6, 36))

    @property
    def gravity(self) -> np.ndarray:
        """(6,) g(q): the torque that holds the arm [N m]."""
        return self._block(K.T_G, (6,))

    @property
    def NT_A(self) -> np.ndarray:
        """(6, 6) N^T A = A - J^T Lambda J."""
        return self._block(K.T_NTA, (6, 6))

    @property
    def A_inv(self) -> np.ndarray:
        return self._block(K.T_AINV, (6, 6))

    @property
    def axis_basis(self) -> np.ndarray:
        """(2, 3) world directions normal to the tool axis (the position_axis task's rotation rows)."""
        return self._block(K.T_BASIS, (2, 3))


class ParameterEvaluator:
    """Computes `ModelTerms` for one arm and controller configuration."""

    def __init__(self, arm: Puma560, config: ControllerConfig):
        self.model, self.data = arm.model, arm.model.createData()
        self.frame = arm.frame_ids.tool_point
        self.dof = arm.dof
        self.task = TASK_CODES[config.task]
        self.task_dim = config.task.dim
        L = config.length_scale_m
        self.scale = np.array([1.0, 1.0, 1.0, L, L, L])[: self.task_dim].copy()
        self.low, self.high = config.singular_low_1_kg, config.singular_high_1_kg
        self._unit = [np.eye(self.dof)[k].copy() for k in range(self.dof)]
        self._coriolis = np.empty((self.dof, self.dof, self.dof))  # scratch, consumed by assemble_terms
        self._no_axis = np.zeros(3)

    def evaluate(self, q_rad: np.ndarray) -> ModelTerms:
        model, data, m = self.model, self.data, self.task_dim
        q = np.array(q_rad, dtype=float)
        J_tool = pin.computeFrameJacobian(model, data, q, self.frame, _LWA)  # runs the kinematics too
        z_tool = data.oMf[self.frame].rotation[:, 2].copy() if self.task == K.TASK_POSITION_AXIS else self._no_axis
        A = pin.crba(model, data, q)
        A_inv = pin.computeMinverse(model, data, q)
        gravity = pin.computeGeneralizedGravity(model, data, q)
        coriolis = self._coriolis
        for k, e_k in enumerate(self._unit):  # C(q, e_k): b is linear in each rate, so these are exact
            coriolis[k] = pin.computeCoriolisMatrix(model, data, q, e_k)
        buffer = np.empty(K.TERMS_SIZE + 2 * m + m * m)
        packed, sigma = buffer[: K.TERMS_SIZE], buffer[K.TERMS_SIZE : K.TERMS_SIZE + m]
        weights = buffer[K.TERMS_SIZE + m : K.TERMS_SIZE + 2 * m]
        Lambda = buffer[K.TERMS_SIZE + 2 * m :].reshape(m, m)
        assemble_terms(
            J_tool, A, A_inv, gravity, coriolis, z_tool, self.task, self.scale, self.low, self.high, packed, sigma, weights, Lambda
        )
        return ModelTerms(q, m, packed, Lambda, sigma, weights)
