"""The operational-space controller (Khatib 1987): a pure object.

    (cached model terms, measured joint state, setpoint) -> joint torques

`evaluate_parameters` is the low-rate level, `servo` the high-rate one
(section 10, figure 2). Neither touches the plant: the runtime measures, calls
them at their rates and applies the torque.

Every tick the servo estimates the tool pose from the fresh joint angles and
the cached geometric model (the operational position estimator of figure 2,
second order in position), forms the command of the decoupled end effector,
a unit mass per axis (eq. 11),

    F* = x_dd_d + kv (x_d_d - x_d) + kp (x_d - x)

with the orientation error taken as the rotation vector of R_d R^T (exact up
to 180 degrees), and turns it into torque through the cached terms
(`model_terms.py`):

    Gamma = J^T Lambda F* + Q [qd qd] + g + N^T A qdd_0 + friction compensation,

then limits the joint rates and saturates at the actuator limits. The
arithmetic runs compiled (`servo_kernel.py`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from cosmos_lang.control import servo_kernel as K
from cosmos_lang.control.model_terms import ModelTerms, ParameterEvaluator
from cosmos_lang.robot.puma560 import Puma560
from cosmos_lang.setpoints.motion import CartesianSample, CartesianTable, GoalAttraction
from cosmos_lang.setpoints.task import ControllerConfig, TaskSpace

_TASK_CODES = {TaskSpace.POSE: K.TASK_POSE, TaskSpace.POSITION: K.TASK_POSITION, TaskSpace.POSITION_AXIS: K.TASK_POSITION_AXIS}


class ServoOutput(NamedTuple):
    """One servo tick: the torque and what it was computed from."""

    tau: np.ndarray  # (6,) commanded torque after saturation [N m]
    tau_unsaturated: np.ndarray  # (6,) before saturation [N m]
    saturated: bool  # some joint hit its actuator limit this tick
    position_m: np.ndarray  # (3,) tool point, measured
    rotation: np.ndarray  # (3, 3) tool orientation, measured
    error: np.ndarray  # (6,) [x_d - x; rotation vector of R_d R^T] (tool-axis error for position_axis)
    F_star: np.ndarray  # (6,) unit-mass command in task coordinates (first m entries used)


def setpoint_row(setpoint: CartesianSample | GoalAttraction) -> np.ndarray:
    """The servo kernel's row for one setpoint."""
    row = np.zeros(K.ROW_SIZE)
    if isinstance(setpoint, GoalAttraction):
        row[K.R_P : K.R_P + 3] = setpoint.goal.position
        row[K.R_R : K.R_R + 9] = setpoint.goal.rotation.ravel()
        row[K.R_KIND], row[K.R_VMAX], row[K.R_WMAX] = K.KIND_ATTRACT, setpoint.v_max_m_s, setpoint.w_max_rad_s
    else:
        row[K.R_P : K.R_P + 3] = setpoint.position_m
        row[K.R_R : K.R_R + 9] = np.asarray(setpoint.rotation).ravel()
        row[K.R_V : K.R_V + 6] = setpoint.velocity
        row[K.R_A : K.R_A + 6] = setpoint.acceleration
    return row


def table_rows(table: CartesianTable) -> np.ndarray:
    """(n, ROW_SIZE) kernel rows of a sampled trajectory, row k for `table.times_s[k]`."""
    n = len(table.times_s)
    rows = np.zeros((n, K.ROW_SIZE))
    rows[:, K.R_P : K.R_P + 3] = table.positions_m
    rows[:, K.R_R : K.R_R + 9] = table.rotations.reshape(n, 9)
    rows[:, K.R_V : K.R_V + 6] = table.velocities
    rows[:, K.R_A : K.R_A + 6] = table.accelerations
    return rows


class OperationalSpaceController:
    """Khatib's operational-space controller for one arm, tool point and configuration."""

    def __init__(self, arm: Puma560, config: ControllerConfig | None = None):
        self.arm = arm
        self.config = cfg = config if config is not None else ControllerConfig()
        self._evaluator = ParameterEvaluator(arm, cfg)
        gains, null = cfg.gains, cfg.null_space
        kp, kv = np.array(gains.kp_1_s2), np.array(gains.kv_1_s)
        links = arm.params.links
        p = np.zeros(K.PARAMS_SIZE)
        p[K.P_KP : K.P_KP + 6], p[K.P_KV : K.P_KV + 6] = kp, kv
        p[K.P_KPKV : K.P_KPKV + 6] = np.divide(kp, kv, out=np.zeros(6), where=kv > 0)
        p[K.P_KVNULL], p[K.P_KPPOST] = null.kv_1_s, null.kp_1_s2
        if null.q_posture_rad is not None:
            p[K.P_QPOST : K.P_QPOST + 6] = null.q_posture_rad
        p[K.P_B : K.P_B + 6] = [link.viscous_Nms for link in links]
        p[K.P_TC : K.P_TC + 6] = [link.coulomb_Nm for link in links]
        p[K.P_VS], p[K.P_H] = cfg.coulomb_smoothing_rad_s, cfg.coulomb_horizon_s
        p[K.P_TAULIM : K.P_TAULIM + 6] = arm.torque_limit
        p[K.P_QDLIM], p[K.P_QDDAMP] = cfg.joint_velocity_limit_rad_s, cfg.joint_velocity_damping_1_s
        p[K.P_FRICTION] = 1.0 if cfg.friction_compensation else 0.0
        p[K.P_TASK] = _TASK_CODES[cfg.task]
        self._params = p

    def evaluate_parameters(self, q_rad) -> ModelTerms:
        """The low-rate level: J, Lambda, the mu and p terms, N, at the measured configuration."""
        return self._evaluator.evaluate(q_rad)

    def servo(
        self, terms: ModelTerms, q_rad: np.ndarray, qd_rad_s: np.ndarray, setpoint: CartesianSample | GoalAttraction
    ) -> ServoOutput:
        """The high-rate level: torque from the cached `terms`, the fresh joint state and the setpoint."""
        out = np.empty(K.OUT_SIZE)
        saturated = self.servo_row(terms, q_rad, qd_rad_s, setpoint_row(setpoint), out)
        return ServoOutput(
            out[K.O_TAU : K.O_TAU + 6],
            out[K.O_RAW : K.O_RAW + 6],
            saturated,
            out[K.O_POS : K.O_POS + 3],
            out[K.O_ROT : K.O_ROT + 9].reshape(3, 3),
            out[K.O_ERR : K.O_ERR + 6],
            out[K.O_F : K.O_F + 6],
        )

    def servo_row(self, terms: ModelTerms, q_rad, qd_rad_s, row: np.ndarray, out: np.ndarray) -> bool:
        """`servo` for a kernel row, writing the whole tick into `out` (OUT_SIZE): the runtime's fast path.

        Returns the saturation flag.
        """
        return K.servo_kernel(q_rad, qd_rad_s, row, terms.packed, self._params, out)
