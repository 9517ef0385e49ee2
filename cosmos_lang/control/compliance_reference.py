"""Active force control in a compliance frame (Khatib 1987, section 9), in plain numpy.

The reference for `compliance_kernel.py`: the same control law written as
matrix algebra, slow and readable, to check the compiled loops against
(tests/control/test_compliance_reference.py, test_servo_reference.py). It
shares no code with the kernels; np.linalg.solve replaces their hand-written
elimination. Notation, per axis of the compliance frame (x y z rx ry rz):

    R6 = diag(Rc, Rc)     frame axes -> world axes, for a twist or a wrench
    W  = diag(w)          selection weights, 1 position, 0 force (Omega = R6 W R6^T)
    F* = W F*_motion + (I - W) F*_damping              unit-mass command (through Lambda)
    Fa = (I - W) (F_d + sat(kp (F_d - F_s) + I))       force added to the operational force
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosmos_lang.control.compliance_kernel import FREE_BELOW_N, HELD_SHORT_S, INTEGRATION_BAND


def six(Rc: np.ndarray) -> np.ndarray:
    """R6 = diag(Rc, Rc): both halves of a twist or a wrench from frame axes to world axes."""
    R6 = np.zeros((6, 6))
    R6[:3, :3] = R6[3:, 3:] = Rc
    return R6


def frame_in_world(p, R, frame_p, frame_R, attached: bool) -> tuple[np.ndarray, np.ndarray]:
    """(origin, Rc) of the compliance frame: fixed in the world, or given relative to the tool point."""
    if attached:
        return p + R @ frame_p, R @ frame_R
    return np.array(frame_p, dtype=float), np.array(frame_R, dtype=float)


@dataclass(frozen=True)
class ToolWeight:
    """What the wrist sensor carries: the tool's mass and centre of mass, and the sensor's place on the tool."""

    mass: float  # [kg]
    com_sensor: np.ndarray  # (3,) centre of mass, sensor frame [m]
    R_tool_sensor: np.ndarray  # (3, 3) the sensor (flange) frame in tool axes
    p_tool_sensor: np.ndarray  # (3,) the sensor origin from the tool point, tool axes [m]
    gravity: np.ndarray  # (3,) [m/s^2]


def sensed_wrench(raw, bias, p, R, origin, Rc, tool: ToolWeight) -> tuple[np.ndarray, np.ndarray]:
    """The wrench the robot applies to the environment: (frame axes about the frame origin, world axes about p).

    The sensor reads the flange's wrench on the tool; in static balance the environment takes
    that plus the tool's weight (flange + weight + environment on tool = 0).
    """
    R_s = R @ tool.R_tool_sensor  # the sensor in the world, from the estimated tool pose
    p_s = p + R @ tool.p_tool_sensor
    weight = tool.mass * tool.gravity
    force = R_s @ (raw[:3] - bias[:3]) + weight
    moment_s = R_s @ (raw[3:] - bias[3:]) + np.cross(R_s @ tool.com_sensor, weight)  # about p_s
    moment_p = moment_s + np.cross(p_s - p, force)  # about the tool point
    world = np.concatenate([force, moment_p])
    moment_o = moment_p + np.cross(p - origin, force)  # about the frame origin
    return six(Rc).T @ np.concatenate([force, moment_o]), world


def blend_selection(blend, target, dt: float, switch_time: float) -> tuple[np.ndarray, np.ndarray]:
    """(new blend, weights): the blend moves to the target at 1 / switch_time per second; w = C1 smooth step."""
    rate = dt / switch_time
    blend = np.where(target > blend, np.minimum(target, blend + rate), np.maximum(target, blend - rate))
    return blend, blend**2 * (3.0 - 2.0 * blend)


@dataclass(frozen=True)
class ForceLoop:
    kp: float
    ki: float  # [1/s]
    kv: float  # [1/s]
    pi_limit: float
    velocity_limit_gain: float  # [1/s]
    dt: float  # [s]
    velocity_limit_alpha: float = 1.0  # the limits watch the velocity through v_seen += alpha (v - v_seen)


def force_commands(v_frame, sensed, w, F_motion, target, wrench_d, wrench_in_effect, integral, velocity_limit, loop: ForceLoop,
                   in_contact_s=np.zeros(6), limit_velocity=None):
    """(F*, Fa, desired wrench in effect, integral, time held short [s], the velocity the limits watch), frame axes.

    A force axis keeps damping ("maintaining the damping in both position and force control"),
    stronger beyond its velocity limit (no run-away when contact is lost) unless it is touching after
    HELD_SHORT_S in contact; its PI loop integrates only near the target, or at any error once in
    contact for HELD_SHORT_S (stiction may hold it short), and not while running away (anti-windup).
    """
    wrench_in_effect = np.where(target <= 0.0, wrench_d, wrench_in_effect)  # fades with (1 - w) on the way back
    touching = (sensed * wrench_in_effect > 0.0) & (np.abs(sensed) >= FREE_BELOW_N)
    contact_s = np.where(touching, in_contact_s + loop.dt, np.maximum(0.0, in_contact_s - loop.dt))  # net time in contact
    held = touching & (contact_s >= HELD_SHORT_S)  # pushed back by a contact past its impact: no run-away
    limited = (velocity_limit > 0.0) & ~held
    seen = v_frame if limit_velocity is None else limit_velocity + loop.velocity_limit_alpha * (v_frame - limit_velocity)
    excess = np.where(limited, seen - np.clip(seen, -velocity_limit, velocity_limit), 0.0)
    F_damping = -loop.kv * v_frame - loop.velocity_limit_gain * excess
    F_star = w * F_motion + (1.0 - w) * F_damping
    error = wrench_in_effect - sensed
    near_target = np.abs(error) <= INTEGRATION_BAND * np.abs(wrench_in_effect) + 1.0
    near = (excess == 0.0) & (near_target | (contact_s >= HELD_SHORT_S))
    integral = np.where(near, np.clip(integral + loop.ki * error * loop.dt, -loop.pi_limit, loop.pi_limit), integral)
    correction = np.clip(loop.kp * error + integral, -loop.pi_limit, loop.pi_limit)
    position = w >= 1.0
    Fa = np.where(position, 0.0, (1.0 - w) * (wrench_in_effect + correction))
    return F_star, Fa, wrench_in_effect, np.where(position, 0.0, integral), np.where(position, 0.0, contact_s), seen


def external_force_decoupling(wrench_world, w, Rc, stiffness, Lambda, enabled: bool) -> tuple[np.ndarray, np.ndarray]:
    """(C, the motion to expect), world axes, on the task rows of Lambda (6 for the pose, else 3).

    F_ext = -(sensed wrench) accelerates the end effector by Lambda^-1 F_ext, coupled across axes.
    C = (Lambda R6 M^-1 R6^T - I) W F_ext, M = diag(R6^T Lambda R6): each position axis yields to
    its own component only, with its own inertia. The expected motion (for friction compensation)
    is that of the zero-stiffness axes.
    """
    k = 6 if Lambda.shape[0] == 6 else 3  # rotations only in the pose task
    R = six(Rc)[:k, :k]
    L = Lambda[:k, :k]
    F_ext = -R.T @ wrench_world[:k]  # frame axes
    M = np.maximum(np.diag(R.T @ L @ R), 1e-6)
    h = w[:k] * F_ext
    C = np.zeros(6)
    if enabled:
        C[:k] = L @ R @ (h / M) - R @ h
    h_soft = np.where(stiffness[:k] > 0.0, 0.0, h)
    expected = np.zeros(6)
    expected[:k] = L @ R @ (h_soft / M) if enabled else R @ h_soft
    return C, expected


def force_axes_decoupling(wrench_world, Fa, w, Rc, free_for_s: float, dt: float, J, A_inv, task_dim: int, enabled: bool,
                          free_after_s: float):
    """(C, the motion to expect, new time free [s]), world axes: keep the force axes' net wrench off the position axes.

    n = (I - W) F_ext + Fa moves the end effector by Lambda^-1 n. C = W c on the position axes,
    with W Lambda^-1 (n + C) = 0 (frame axes): (W Lambda^-1 W + I - W) c = -W Lambda^-1 n.
    Only out of contact (sensed < FREE_BELOW_N for `free_after_s`), and the pose task only.
    """
    zero = np.zeros(6)
    if task_dim != 6 or not enabled:
        return zero, zero, free_for_s
    R = six(Rc)
    reaction = (1.0 - w) * (-R.T @ wrench_world)
    n = reaction + Fa
    sensed = np.linalg.norm(reaction)
    force_axes = bool(np.any(w < 1.0))
    free_after = free_for_s + dt if (force_axes and sensed < FREE_BELOW_N) else 0.0
    free = min(1.0, max(0.0, 2.0 - sensed / FREE_BELOW_N), free_for_s / free_after_s)
    if free <= 0.0:
        return zero, zero, free_after
    Lambda_inv = R.T @ (J @ A_inv @ J.T) @ R  # frame axes
    W = np.diag(w)
    try:
        c = np.linalg.solve(W @ Lambda_inv @ W + np.eye(6) - W, -W @ Lambda_inv @ n)
    except np.linalg.LinAlgError:  # an axis without inertia (J singular): leave the coupling, as the kernel does
        return zero, zero, free_after
    C = R @ (free * w * c)
    whole = min(1.0, max(0.0, free_for_s / free_after_s - 1.0))  # friction compensation is told n + C once wholly free
    return C, whole * (R @ n + C), free_after
