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
B~ [qd qd] + C~ [qd^2] as one (6, 36) matrix acting on qd (x) qd. The
coefficients are exact: those of b from the Newton-Euler projection over
pinocchio's tree (`velocity_products.py`), those of J_dot from J itself
(`parameter_kernel.jacobian_rate_slices`).

N^T A = A - J^T Lambda J maps a joint acceleration qdd_0 into torque that
does not disturb the task (Gamma_0 = A qdd_0, section 7).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.parameter_kernel import assemble_terms
from cosmos_lang.control.velocity_products import tree_arrays, velocity_product_tensor
from cosmos_lang.robot.arm import Arm
from cosmos_lang.setpoints.task import ControllerConfig, TaskSpace

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
TASK_CODES = {TaskSpace.POSE: K.TASK_POSE, TaskSpace.POSITION: K.TASK_POSITION, TaskSpace.POSITION_AXIS: K.TASK_POSITION_AXIS}


class ModelTerms(NamedTuple):
    """Configuration-dependent terms evaluated at `q_rad`, in the servo kernel's layout (`packed`).

    Immutable (a named tuple: it is made 250 times a second); its arrays are not to be modified.
    """

    q_rad: np.ndarray  # (n,) where they were evaluated
    task_dim: int  # m
    packed: np.ndarray  # (for_joints(n).TERMS_SIZE,)
    Lambda: np.ndarray  # (m, m) end-effector kinetic energy matrix [kg, kg m^2], singular directions removed
    Phi_scaled: np.ndarray  # (m, m) J A^-1 J^T with the rotational rows scaled by the length scale
    singular_low_1_kg: float
    singular_high_1_kg: float

    @property
    def sigma(self) -> np.ndarray:
        """(m,) eigenvalues of the scaled J A^-1 J^T [1/kg], ascending: inverse effective masses."""
        return np.linalg.eigvalsh(self.Phi_scaled)

    @property
    def singular_weights(self) -> np.ndarray:
        """(m,) per eigen-direction: 1 = controlled, 0 = released to the null space (section 8)."""
        x = np.clip((self.sigma - self.singular_low_1_kg) / (self.singular_high_1_kg - self.singular_low_1_kg), 0.0, 1.0)
        return x * x * (3.0 - 2.0 * x)

    def _block(self, name: str) -> np.ndarray:
        return K.for_joints(len(self.q_rad)).TERMS[name].view(self.packed)

    @property
    def J_tool(self) -> np.ndarray:
        """(6, n) geometric Jacobian of the tool point, world axes, rows [v; w]."""
        return self._block("J_tool")

    @property
    def JT_Lambda(self) -> np.ndarray:
        """(n, m) J^T Lambda: maps the unit-mass command F* to torque."""
        return self._block("JT_Lambda")[:, : self.task_dim]

    @property
    def velocity_products(self) -> np.ndarray:
        """(n, n^2) Q: Q @ kron(qd, qd) = b - J^T Lambda J_dot qd [N m]."""
        return self._block("Q")

    @property
    def gravity(self) -> np.ndarray:
        """(n,) g(q): the torque that holds the arm [N m]."""
        return self._block("g")

    @property
    def NT_A(self) -> np.ndarray:
        """(n, n) N^T A = A - J^T Lambda J."""
        return self._block("NT_A")

    @property
    def A_inv(self) -> np.ndarray:
        return self._block("A_inv")

    @property
    def axis_basis(self) -> np.ndarray:
        """(2, 3) world directions normal to the tool axis (the position_axis task's rotation rows)."""
        return self._block("axis_basis")


class ParameterEvaluator:
    """Computes `ModelTerms` for one arm and controller configuration."""

    def __init__(self, arm: Arm, config: ControllerConfig):
        self.model, self.data = arm.model, arm.model.createData()
        self.frame = arm.frame_ids.tool_point
        self._frame_placements = self.data.oMf  # (a reference into `data`, updated in place: looked up once, not per call)
        self.dof = arm.dof
        self.task = TASK_CODES[config.task]
        self.task_dim = config.task.dim
        L = config.length_scale_m
        self.scale = np.array([1.0, 1.0, 1.0, L, L, L])[: self.task_dim].copy()
        self.low, self.high = config.singular_low_1_kg, config.singular_high_1_kg
        self._tree = tree_arrays(self.model)
        self._products = np.empty((self.dof, self.dof, self.dof))  # scratch, consumed by assemble_terms
        self.layout = K.for_joints(self.dof)
        self._offsets = self.layout.offsets

    def evaluate(self, q_rad: np.ndarray) -> ModelTerms:
        model, data, m = self.model, self.data, self.task_dim
        q = np.array(q_rad, dtype=float)
        J_tool = pin.computeFrameJacobian(model, data, q, self.frame, _LWA)  # runs the kinematics too
        tool = self._frame_placements[self.frame]  # the geometric model (eq. 1), for the servo's pose estimator
        A = pin.crba(model, data, q)
        A_inv = pin.computeMinverse(model, data, q)
        gravity = pin.computeGeneralizedGravity(model, data, q)
        products = self._products
        velocity_product_tensor(q, *self._tree, products)
        # three allocations: cheaper than slicing and reshaping one buffer (this runs at the parameter rate)
        packed, Phi, Lambda = np.empty(self.layout.TERMS_SIZE), np.empty((m, m)), np.empty((m, m))
        assemble_terms(
            q, J_tool, tool.translation, tool.rotation, A, A_inv, gravity, products,
            self.task, self.scale, self.low, self.high, packed, Phi, Lambda, self._offsets,
        )  # fmt: skip
        return ModelTerms(q, m, packed, Lambda, Phi, self.low, self.high)
