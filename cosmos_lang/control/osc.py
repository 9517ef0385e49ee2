"""The operational-space controller (Khatib 1987): a pure object.

    (cached model terms, measured joint state and wrench, setpoint, explicit state) -> joint torques

`evaluate_parameters` is the low-rate level, `servo` the high-rate one
(section 10, figure 2). Neither touches the plant: the runtime measures, calls
them at their rates and applies the torque. What the servo remembers between
ticks (the force integrators, the selection blend, re-synchronised setpoint
offsets, the sensor bias) is a `ServoState` buffer the caller owns and passes
in; the controller object holds no state of its own.

Every tick the servo estimates the tool pose from the fresh joint angles and
the cached geometric model (figure 2's operational position estimator), forms
the unit-mass command of the decoupled end effector per axis of the
compliance frame (eq. 11; world axes by default),

    F* = x_dd_d + kv (x_d_d - x_dot) + kp (x_d - x)

with the orientation error taken as the rotation vector of R_d R^T (exact up
to 180 degrees), blends it with the force axes' commands (section 9) and turns
it into torque (`servo_kernel.py`):

    Gamma = J^T Lambda F* + J^T Fa + Q [qd qd] + g + N^T A qdd_0 + Gamma_obstacles (+ friction)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.compliance_kernel import FREE_AFTER_S
from cosmos_lang.control.model_terms import TASK_CODES, ModelTerms, ParameterEvaluator
from cosmos_lang.control.servo_kernel import servo_kernel_for, work_size
from cosmos_lang.robot.arm import Arm
from cosmos_lang.setpoints.obstacles import eta_for
from cosmos_lang.setpoints.compliance import Compliance, ForceGains
from cosmos_lang.setpoints.motion import CartesianSample, CartesianTable, GoalAttraction
from cosmos_lang.setpoints.task import ControllerConfig

VELOCITY_LIMIT_GAIN_1_S = 400.0  # damping per unit mass beyond a force axis's velocity limit [1/s]
STATIC_RATE_RAD_S = 1e-3  # the arm counts as still below this joint rate
# A tare takes the sensor's reading at rest for its bias: an arm still creeping (a plant that is not its
# model, against its joints' stiction) is accepted up to this rate, where the tool's inertial force is nil.
CREEP_RATE_RAD_S = 1e-2


class ServoOutput(NamedTuple):
    """One servo tick: the torque and what it was computed from."""

    tau: np.ndarray  # (6,) commanded torque after saturation [N m]
    tau_unsaturated: np.ndarray  # (6,) before saturation [N m]
    saturated: bool  # some joint hit its actuator limit this tick
    position_m: np.ndarray  # (3,) tool point, estimated
    rotation: np.ndarray  # (3, 3) tool orientation, estimated
    error: np.ndarray  # (6,) [x_d - x; rotation vector of R_d R^T] (tool-axis error for position_axis)
    F_star: np.ndarray  # (6,) unit-mass command in task coordinates (first m entries used)
    wrench: np.ndarray  # (6,) sensed wrench, robot on environment, compliance frame [N, N m]
    selection: np.ndarray  # (6,) per compliance axis: 1 position, 0 force (blending in between)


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


TASK_DIM_FULL = 6  # the pose task's rows
# The null space's joint-limit pull is bounded at this many times its value at a fifth of its zone: the
# potential grows as 1/rho^5 and, at a limit (an arm started there, or pushed onto it), would command
# joint accelerations of 1e11 rad/s^2 (measured on the Panda started at joint 4's limit).
NULL_SPACE_LIMIT_CAP = 5.0
FORCE_FREE_AFTER_S = {False: FREE_AFTER_S, True: 0.02}  # [s] by whether the arm has joints to spare (ControllerConfig)


def force_free_after_s(cfg: ControllerConfig, n_joints: int) -> float:
    """How long force axes must sense nothing to count as out of contact (`ControllerConfig.force_free_after_s`)."""
    if cfg.force_free_after_s is not None:
        return float(cfg.force_free_after_s)
    return FORCE_FREE_AFTER_S[n_joints > TASK_DIM_FULL]


class OperationalSpaceController:
    """Khatib's operational-space controller for one arm, tool point and configuration."""

    def __init__(self, arm: Arm, config: ControllerConfig | None = None):
        self.arm = arm
        self.layout = K.for_joints(arm.dof)  # the kernels' buffers for this arm's n joints
        self.config = cfg = config if config is not None else ControllerConfig()
        self._evaluator = ParameterEvaluator(arm, cfg)
        self._params = self._pack_params()
        self._servo = servo_kernel_for(arm.dof)  # the tick compiled for this arm's joint count
        self._work = np.empty(work_size(arm.dof))  # scratch for the compiled servo (not thread-safe: one controller per thread)
        loop = arm.params.force_loop  # the arm's own force-loop defaults, if its file gives them
        self._default_force_gains = ForceGains() if loop is None else ForceGains(kp=loop[0], ki_1_s=loop[1], kv_1_s=loop[2])
        self._position_row = self.compliance_row(Compliance.position())

    def _pack_params(self) -> np.ndarray:
        cfg, arm = self.config, self.arm
        gains, null = cfg.gains, cfg.null_space
        kp, kv = np.array(gains.kp_1_s2), np.array(gains.kv_1_s)
        links, L, n = arm.params.links, self.layout, arm.dof
        p = np.zeros(L.PARAMS_SIZE)
        p[K.P_KP : K.P_KP + 6], p[K.P_KV : K.P_KV + 6] = kp, kv
        p[K.P_KPKV : K.P_KPKV + 6] = np.divide(kp, kv, out=np.zeros(6), where=kv > 0)
        p[K.P_KVNULL], p[K.P_KPPOST] = null.kv_1_s, null.kp_1_s2
        if null.q_posture_rad is not None:
            p[K.P_QPOST : K.P_QPOST + n] = null.q_posture_rad
        p[L.P_B : L.P_B + n] = [link.viscous_Nms for link in links]
        p[L.P_TC : L.P_TC + n] = [link.coulomb_Nm for link in links]
        p[L.P_VSJ : L.P_VSJ + n] = [link.coulomb_smoothing_rad_s or 0.0 for link in links]
        p[K.P_VS], p[K.P_H] = cfg.coulomb_smoothing_rad_s, cfg.coulomb_horizon_s
        slew_1_s = np.inf if cfg.coulomb_slew_1_s is None else cfg.coulomb_slew_1_s
        p[L.P_SLEW : L.P_SLEW + n] = slew_1_s * np.asarray(arm.torque_limit) / cfg.servo_rate_hz
        p[L.P_TAULIM : L.P_TAULIM + n] = arm.torque_limit
        p[L.P_QMIN : L.P_QMIN + n], p[L.P_QMAX : L.P_QMAX + n] = arm.q_min, arm.q_max
        spare_joints = n > TASK_DIM_FULL  # joints to spare for any task: more than the pose's six
        limits = spare_joints if cfg.null_space_joint_limits is None else cfg.null_space_joint_limits
        zone = cfg.null_space_limit_zone_rad
        p[K.P_NSL], p[K.P_NSL_RHO0] = (1.0 if limits else 0.0), zone
        p[K.P_NSL_ETA] = eta_for(cfg.null_space_limit_accel_rad_s2, zone / 5.0, zone)  # [rad/s^2] at a fifth of the zone
        p[K.P_NSL_MAX] = NULL_SPACE_LIMIT_CAP * cfg.null_space_limit_accel_rad_s2
        p[K.P_QDLIM], p[K.P_QDDAMP] = cfg.joint_velocity_limit_rad_s, cfg.joint_velocity_damping_1_s
        p[K.P_FRICTION] = 1.0 if cfg.friction_compensation else 0.0
        p[K.P_TASK] = TASK_CODES[cfg.task]
        p[K.P_DT] = 1.0 / cfg.servo_rate_hz
        p[K.P_FREE_AFTER] = force_free_after_s(cfg, n)
        # the tool, for weight compensation of the wrist sensor (which sits at the flange)
        mass, com_flange, _ = arm.tool.mass_properties()
        T_tool_flange = np.linalg.inv(np.linalg.inv(arm.flange_pose(np.zeros(n))) @ arm.tool_pose(np.zeros(n)))
        p[K.P_TOOLMASS], p[K.P_TOOLCOM : K.P_TOOLCOM + 3] = mass, com_flange
        p[K.P_RTF : K.P_RTF + 9] = T_tool_flange[:3, :3].ravel()
        p[K.P_PTF : K.P_PTF + 3] = T_tool_flange[:3, 3]
        p[K.P_GRAVITY : K.P_GRAVITY + 3] = arm.params.gravity_m_s2
        p[K.P_VLIMGAIN] = VELOCITY_LIMIT_GAIN_1_S
        f_lim = cfg.velocity_limit_filter_hz
        p[K.P_VLIMALPHA] = 1.0 if f_lim is None else 1.0 - np.exp(-2.0 * np.pi * f_lim / cfg.servo_rate_hz)
        p[K.P_DECOUPLE] = 1.0 if cfg.external_force_decoupling else 0.0
        return p

    @property
    def kernel_params(self) -> np.ndarray:
        """The servo kernel's params buffer (kernel_layout.PARAMS), constant for this controller: not to be modified."""
        return self._params

    @property
    def kernel_work(self) -> np.ndarray:
        """The servo kernel's scratch buffer (work_size(n) floats), for a compiled loop calling the tick itself."""
        return self._work

    # -- the two levels --------------------------------------------------------

    def evaluate_parameters(self, q_rad) -> ModelTerms:
        """The low-rate level: J, Lambda, the mu and p terms, N, at the measured configuration."""
        return self._evaluator.evaluate(q_rad)

    def servo(
        self,
        terms: ModelTerms,
        q_rad: np.ndarray,
        qd_rad_s: np.ndarray,
        setpoint: CartesianSample | GoalAttraction,
        *,
        wrench_raw: np.ndarray | None = None,
        compliance: Compliance | None = None,
        state: np.ndarray | None = None,
        obstacle_torque: np.ndarray | None = None,
    ) -> ServoOutput:
        """The high-rate level: torque from the cached `terms`, the fresh joint state and the setpoint.

        `wrench_raw` is the wrist sensor's reading (`Plant.wrench_on_tool`; None: what it reads
        at rest out of contact); `state` (from `new_state`) is updated in place;
        `obstacle_torque` is added as it is.
        """
        L, n = self.layout, self.arm.dof
        out = np.empty(L.OUT_SIZE)
        row = self.compliance_row(compliance) if compliance is not None else self._position_row
        saturated = self.servo_row(
            terms,
            q_rad,
            qd_rad_s,
            self.static_wrench(terms) if wrench_raw is None else np.asarray(wrench_raw, dtype=float),
            setpoint_row(setpoint),
            row,
            self.new_state(compliance) if state is None else state,
            np.zeros(n) if obstacle_torque is None else obstacle_torque,
            out,
        )
        return ServoOutput(
            out[K.O_TAU : K.O_TAU + n],
            out[L.O_RAW : L.O_RAW + n],
            saturated,
            out[K.O_POS : K.O_POS + 3],
            out[K.O_ROT : K.O_ROT + 9].reshape(3, 3),
            out[K.O_ERR : K.O_ERR + 6],
            out[K.O_F : K.O_F + 6],
            out[K.O_WRENCH : K.O_WRENCH + 6],
            out[K.O_SEL : K.O_SEL + 6],
        )

    def servo_row(self, terms, q_rad, qd_rad_s, wrench_raw, row, compliance_row, state, obstacle_torque, out) -> bool:
        """`servo` on kernel buffers, writing the whole tick into `out` (layout.OUT_SIZE): the runtime's fast path."""
        return self._servo(
            q_rad, qd_rad_s, wrench_raw, row, compliance_row, state, obstacle_torque, terms.packed, self._params, out, self._work
        )

    # -- compliance and state buffers ---------------------------------------------

    def compliance_row(self, compliance: Compliance) -> np.ndarray:
        """The kernel's compliance buffer; position axes without their own gains use the task gains."""
        c = np.zeros(K.COMPLIANCE_SIZE)
        c[K.C_P : K.C_P + 3] = compliance.frame.position
        c[K.C_R : K.C_R + 9] = compliance.frame.rotation.ravel()
        c[K.C_ATTACHED] = 1.0 if compliance.attached_to_tool else 0.0
        c[K.C_SEL : K.C_SEL + 6] = [0.0 if force else 1.0 for force in compliance.force_axes]
        gains = self.config.gains
        c[K.C_KP : K.C_KP + 6] = gains.kp_1_s2 if compliance.stiffness_1_s2 is None else compliance.stiffness_1_s2
        c[K.C_KV : K.C_KV + 6] = gains.kv_1_s if compliance.damping_1_s is None else compliance.damping_1_s
        c[K.C_DEV : K.C_DEV + 6] = np.minimum(compliance.max_deviation, 1e30)
        c[K.C_FD : K.C_FD + 6] = compliance.wrench_N
        c[K.C_VLIM : K.C_VLIM + 6] = compliance.velocity_limit
        fg = compliance.force_gains if compliance.force_gains is not None else self._default_force_gains
        c[K.C_FKP], c[K.C_FKI], c[K.C_FKV], c[K.C_FLIM] = fg.kp, fg.ki_1_s, fg.kv_1_s, fg.pi_limit_N
        c[K.C_TSW] = compliance.switch_time_s
        c[K.C_DECOUPLE] = 1.0 if compliance.decouple_external else 0.0
        return c

    def new_state(self, compliance: Compliance | None = None, previous: np.ndarray | None = None) -> np.ndarray:
        """A servo state for a segment run under `compliance`.

        From `previous` (the last segment's state) the selection blends on from where it was, a
        force axis returning to position fades its last desired wrench, and the sensor bias is
        kept; setpoint offsets restart at zero (the new segment's setpoints start from the
        actual pose); the Coulomb compensation in effect (slew-limited) carries on too. The
        blend is per axis of the compliance frame: a selection change keeps the frame (end a
        compliance block with all axes position in the same frame).
        """
        L, n = self.layout, self.arm.dof
        state = np.zeros(L.STATE_SIZE)
        if previous is not None:
            for start in (K.S_SEL, K.S_INT, K.S_BIAS, K.S_FD, K.S_CONTACT, K.S_VLIM):
                state[start : start + 6] = previous[start : start + 6]
            state[K.S_FREE] = previous[K.S_FREE]
            for start in (K.S_TC, L.S_TAUPREV):
                state[start : start + n] = previous[start : start + n]
        else:
            axes = (False,) * 6 if compliance is None else compliance.force_axes
            state[K.S_SEL : K.S_SEL + 6] = [0.0 if force else 1.0 for force in axes]
        return state

    def tare(self, terms: ModelTerms, q_rad, qd_rad_s, wrench_raw, state: np.ndarray) -> None:
        """Zero the wrist sensor: its bias is what it reads beyond the tool's weight, measured at rest.

        Only when the arm is at rest (every joint rate below CREEP_RATE_RAD_S) and out of contact;
        otherwise the arm's own motion would be taken for a bias. Updates `state` in place.
        """
        if np.max(np.abs(qd_rad_s)) > CREEP_RATE_RAD_S:
            raise ValueError("the sensor is zeroed only when the arm is static")
        out = np.empty(self.layout.OUT_SIZE)
        zero_state = state.copy()
        zero_state[K.S_BIAS : K.S_BIAS + 6] = 0.0
        sensor_frame = Compliance(frame=_tool_flange_pose(self._params), attached_to_tool=True)
        self.servo_row(terms, q_rad, qd_rad_s, wrench_raw, self._hold_row(terms), self.compliance_row(sensor_frame), zero_state, np.zeros(self.arm.dof), out)
        # with zero bias the sensed wrench (robot on environment, at the sensor, sensor axes) is the bias
        state[K.S_BIAS : K.S_BIAS + 6] = out[K.O_WRENCH : K.O_WRENCH + 6]

    def static_wrench(self, terms: ModelTerms) -> np.ndarray:
        """(6,) what the wrist sensor reads at rest, out of contact, at the terms' configuration."""
        p = self._params
        R_tool = terms.packed[K.T_RC : K.T_RC + 9].reshape(3, 3)
        R_sensor = R_tool @ p[K.P_RTF : K.P_RTF + 9].reshape(3, 3)
        weight_sensor = R_sensor.T @ (p[K.P_TOOLMASS] * p[K.P_GRAVITY : K.P_GRAVITY + 3])
        com = p[K.P_TOOLCOM : K.P_TOOLCOM + 3]
        return np.concatenate([-weight_sensor, -np.cross(com, weight_sensor)])  # the flange holds the tool

    @staticmethod
    def _hold_row(terms: ModelTerms) -> np.ndarray:
        row = np.zeros(K.ROW_SIZE)
        row[K.R_P : K.R_P + 3] = terms.packed[K.T_PC : K.T_PC + 3]
        row[K.R_R : K.R_R + 9] = terms.packed[K.T_RC : K.T_RC + 9]
        return row


def _tool_flange_pose(params: np.ndarray):
    from cosmos_lang.geometry.pose import Pose

    T = np.eye(4)
    T[:3, :3] = params[K.P_RTF : K.P_RTF + 9].reshape(3, 3)
    T[:3, 3] = params[K.P_PTF : K.P_PTF + 3]
    return Pose.from_matrix(T)
