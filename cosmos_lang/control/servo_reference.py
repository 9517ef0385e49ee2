"""One servo tick in plain numpy: the reference for `servo_kernel.py`.

The same control law as the compiled kernel, written as the paper's
equations on matrices (numpy, pinocchio's exp3/log3), sharing no code with
the kernels; tests/control/test_servo_reference.py checks that the two agree.
With the terms cached by the parameter level at q_c (section 10, figure 2):

    x = x_c + J_v dq + 1/2 dq^T H dq,   R = exp([J_w dq]) R_c            figure 2's estimator
    F*_m  = a_d + kv (v_d - x_dot) + kp (x_d - x)                         eq. (11)'s command, per frame axis
    F*, Fa: the selection of section 9 (compliance_reference.py)
    Gamma = J^T (Lambda F* + Fa) + Q [qd qd] + g + N^T A qdd_0 + Gamma_obst   eqs. (10), (11), (15); section 7

then friction compensation, the joint-rate limit and saturation. Inputs are
the kernel's buffers (kernel_layout.py), read by block name.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.compliance_reference import (
    ForceLoop,
    ToolWeight,
    blend_selection,
    external_force_decoupling,
    force_axes_decoupling,
    force_commands,
    frame_in_world,
    sensed_wrench,
    six,
)

TASK_DIM = {K.TASK_POSE: 6, K.TASK_POSITION: 3, K.TASK_POSITION_AXIS: 5}


@dataclass(frozen=True)
class ServoTerms:
    """The parameter level's terms, evaluated at q_c, as matrices (m task rows)."""

    J: np.ndarray  # (6, n) tool-point Jacobian, world axes, rows [v; w]
    JT_Lambda: np.ndarray  # (n, m)
    Q: np.ndarray  # (n, n^2): Q [qd qd] = J^T mu + N^T b (eq. 15's B~, C~)
    g: np.ndarray  # (n,) the torque that holds the arm
    NT_A: np.ndarray  # (n, n) N^T A = A - J^T Lambda J
    A_inv: np.ndarray  # (n, n)
    A_diag: np.ndarray  # (n,)
    basis: np.ndarray  # (2, 3) the rotations normal to the tool axis (position_axis task)
    q_c: np.ndarray
    p_c: np.ndarray
    R_c: np.ndarray
    H: np.ndarray  # (3, n, n) d2p / dq_j dq_k
    Lambda: np.ndarray  # (m, m)

    @classmethod
    def unpack(cls, packed: np.ndarray, m: int, n: int | None = None) -> ServoTerms:
        """The terms of an n-joint arm (default: the n whose layout has `packed`'s length)."""
        b = K.for_joints(K.joints_of_terms(len(packed)) if n is None else n).TERMS.unpack(packed)
        return cls(
            b["J_tool"], b["JT_Lambda"][:, :m], b["Q"], b["g"], b["NT_A"], b["A_inv"], b["A_diag"], b["axis_basis"],
            b["q_c"], b["p_c"], b["R_c"], b["position_hessian"], b["Lambda"][:m, :m],
        )  # fmt: skip


@dataclass(frozen=True)
class Tick:
    """What one tick computed, by the block names of kernel_layout.OUT and STATE."""

    out: dict[str, np.ndarray]
    state: dict[str, np.ndarray | float]
    saturated: bool


def estimate_pose(q, terms: ServoTerms) -> tuple[np.ndarray, np.ndarray]:
    """Figure 2's operational position estimator: second order in position, first in orientation."""
    dq = q - terms.q_c
    p = terms.p_c + terms.J[:3] @ dq + 0.5 * np.einsum("rjk,j,k->r", terms.H, dq, dq)
    return p, pin.exp3(terms.J[3:] @ dq) @ terms.R_c


def pose_error(p, R, x_d, R_d, task: int, basis) -> np.ndarray:
    """[x_d - x; rotation vector of R_d R^T]; for position_axis, the rotation taking z to z_d."""
    error = np.concatenate([x_d - p, pin.log3(R_d @ R.T)])
    if task == K.TASK_POSITION_AXIS:
        axis = np.cross(R[:, 2], R_d[:, 2])
        s = np.linalg.norm(axis)
        angle = np.arctan2(s, R[:, 2] @ R_d[:, 2])
        error[3:] = axis * (angle / s) if s > 1e-12 else basis[0] * angle  # opposite axes: any normal will do
    return error


def to_task(task: int, basis, world6) -> np.ndarray:
    """Task coordinates of a world 6-vector (padded to 6): all, the position, or position and B w."""
    out = np.zeros(6)
    out[:3] = world6[:3]
    if task == K.TASK_POSE:
        out[3:] = world6[3:]
    elif task == K.TASK_POSITION_AXIS:
        out[3:5] = basis @ world6[3:]
    return out


def task_JT(task: int, J, basis, F_task) -> np.ndarray:
    """J_task^T F for task coordinates F (eq. 10)."""
    tau = J[:3].T @ F_task[:3]
    if task == K.TASK_POSE:
        tau += J[3:].T @ F_task[3:]
    elif task == K.TASK_POSITION_AXIS:
        tau += J[3:].T @ (basis.T @ F_task[3:5])
    return tau


def attraction(e_world, x_dot, ratio, kv, v_max: float, w_max: float) -> np.ndarray:
    """Khatib's velocity saturation: x_dot_d = (kp / kv) e, clipped per half at v_max, w_max; F* = kv (x_dot_d - x_dot)."""
    x_dot_d = ratio * e_world
    for half, limit in ((slice(0, 3), v_max), (slice(3, 6), w_max)):
        speed = np.linalg.norm(x_dot_d[half])
        if speed > limit:
            x_dot_d[half] *= limit / speed
    return kv * (x_dot_d - x_dot)


def repulsion(rho, rho0: float, eta: float, floor: float = 1e-3) -> np.ndarray:
    """Khatib's FIRAS magnitude per joint, 4 eta / r^3 (1/r^2 - 1/rho0^2) with r = max(rho, floor), 0 beyond rho0."""
    r = np.maximum(np.asarray(rho, dtype=float), floor)
    return np.where(np.asarray(rho) < rho0, 4.0 * eta / r**3 * (1.0 / r**2 - 1.0 / rho0**2), 0.0)


def servo_tick(q, qd, wrench_raw, row, compliance, state, obstacle_torque, terms, params) -> Tick:
    """One tick: the same inputs as `servo_kernel`, inputs untouched; the outputs as a `Tick`."""
    layout = K.for_joints(len(q))
    P, X, C, S = layout.PARAMS.unpack(params), K.ROW.unpack(row), K.COMPLIANCE.unpack(compliance), layout.STATE.unpack(state)
    task = int(P["task"])
    m = TASK_DIM[task]
    T = ServoTerms.unpack(terms, m, len(q))
    p, R = estimate_pose(q, T)
    x_dot = T.J @ qd
    error = pose_error(p, R, X["x_d"], X["R_d"], task, T.basis)

    # eq. (11)'s unit-mass command per axis of the compliance frame
    origin, Rc = frame_in_world(p, R, C["frame_position"], C["frame_rotation"], C["attached_to_tool"] != 0.0)
    R6 = six(Rc)
    e = R6.T @ error + S["setpoint_offset"]
    held = (S["selection_blend"] <= 0.0) & (C["selection"] <= 0.0)  # wholly force: the setpoint follows the pose
    offset = np.where(held, S["setpoint_offset"] - e, S["setpoint_offset"])
    e = np.clip(np.where(held, 0.0, e), -C["max_deviation"], C["max_deviation"])
    v = R6.T @ x_dot
    if X["kind"] == K.KIND_ATTRACT:
        ratio = np.divide(P["kp"], P["kv"], out=np.zeros(6), where=P["kv"] > 0)
        F_motion = R6.T @ attraction(R6 @ e, x_dot, ratio, P["kv"], X["v_max"], X["w_max"])
    else:
        F_motion = R6.T @ X["accel_d"] + C["kv"] * (R6.T @ X["twist_d"] - v) + C["kp"] * e

    # section 9: sensing, the selection blend, the force axes, the decouplings
    tool = ToolWeight(P["tool_mass"], P["tool_com_flange"], P["R_tool_flange"], P["p_tool_flange"], P["gravity"])
    wrench_frame, wrench_world = sensed_wrench(wrench_raw, S["sensor_bias"], p, R, origin, Rc, tool)
    blend, w = blend_selection(S["selection_blend"], C["selection"], P["dt"], C["switch_time"])
    loop = ForceLoop(C["force_kp"], C["force_ki"], C["force_kv"], C["pi_limit"], P["velocity_limit_gain"], P["dt"],
                     P["velocity_limit_alpha"])
    F_star, Fa, wrench_d, integral, in_contact, limit_velocity = force_commands(
        v, wrench_frame, w, F_motion, C["selection"], C["wrench_d"], S["wrench_d_in_effect"], S["force_integral"],
        C["velocity_limit"], loop, S["in_contact_for_s"], S["limit_velocity"],
    )  # fmt: skip
    enabled = P["external_force_decoupling"] != 0.0 and C["decouple_external"] != 0.0
    C_ext, expected = external_force_decoupling(wrench_world, w, Rc, C["kp"], T.Lambda, enabled)
    C_axes, expected_axes, free_for_s = force_axes_decoupling(
        wrench_world, Fa, w, Rc, S["free_for_s"], P["dt"], T.J, T.A_inv, m, enabled, P["force_free_after"]
    )
    expected = expected + expected_axes
    F_task = to_task(task, T.basis, R6 @ F_star)
    Fa_task = to_task(task, T.basis, R6 @ Fa + C_ext + C_axes)

    # eqs. (10), (11), (15) and section 7: the remaining freedom damps joint motion, pulls to the posture
    qdd_0 = -P["kv_null"] * qd + P["kp_posture"] * (P["q_posture"] - q)
    if P["null_space_limits"] != 0.0:  # eq. (47) in joint space, -dV/drho for V = eta (1/rho^2 - 1/rho0^2)^2, bounded
        rho0, eta, most = P["null_space_limit_rho0"], P["null_space_limit_eta"], P["null_space_limit_max"]
        qdd_0 = qdd_0 + np.clip(repulsion(q - P["q_min"], rho0, eta) - repulsion(P["q_max"] - q, rho0, eta), -most, most)
    tau_motion = T.JT_Lambda @ F_task[:m] + T.NT_A @ qdd_0
    tau = T.Q @ np.kron(qd, qd) + tau_motion + task_JT(task, T.J, T.basis, Fa_task) + obstacle_torque + T.g
    if P["friction_compensation"] != 0.0:  # viscous + Coulomb along the motion expected a horizon ahead
        qdd_expected = T.A_inv @ (tau_motion + obstacle_torque + T.J.T @ expected)
        smooth = P["coulomb_smoothing_joint"] > 0.0  # a smooth friction: at the rate the joint has, no look-ahead
        u = qd + np.where(smooth, 0.0, P["coulomb_horizon"]) * qdd_expected
        # slew-limited, or as fast as the rest of the command moves (kernel's comment)
        target = P["coulomb"] * np.tanh(u / np.maximum(P["coulomb_smoothing"], P["coulomb_smoothing_joint"]))
        change = target - S["coulomb_in_effect"]
        slew = np.maximum(P["coulomb_slew"], np.abs(tau - S["tau_before_friction"]))
        coulomb = np.where(np.abs(change) > slew, S["coulomb_in_effect"] + np.sign(change) * slew, target)
        tau_before_friction = tau
        tau = tau + P["viscous"] * qd + coulomb
    else:
        coulomb, tau_before_friction = S["coulomb_in_effect"], S["tau_before_friction"]
    excess = np.abs(qd) - P["joint_rate_limit"]
    tau = tau - np.where(excess > 0.0, P["joint_rate_damping"] * T.A_diag * excess * np.sign(qd), 0.0)
    limit = P["torque_limit"]

    out = {
        "tau": np.clip(tau, -limit, limit), "tau_unsaturated": tau, "error": error, "F_star": F_task,
        "q": np.array(q, dtype=float), "qd": np.array(qd, dtype=float), "position": p, "rotation": R,
        "wrench_frame": wrench_frame, "selection": w, "obstacle_torque": np.array(obstacle_torque, dtype=float),
        "wrench_world": wrench_world,
    }  # fmt: skip
    new_state = {
        "selection_blend": blend, "force_integral": integral, "setpoint_offset": offset,
        "sensor_bias": S["sensor_bias"], "wrench_d_in_effect": wrench_d, "free_for_s": free_for_s,
        "coulomb_in_effect": coulomb, "tau_before_friction": tau_before_friction, "in_contact_for_s": in_contact,
        "limit_velocity": limit_velocity,
    }  # fmt: skip
    return Tick(out, new_state, bool(np.any(np.abs(tau) > limit)))
