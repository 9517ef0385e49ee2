"""Step responses of the tool point and how far they are from the ideal one.

A decoupled end effector with kp = wn^2 and kv = 2 wn behaves, on every axis,
as a critically damped unit mass: after a step of size D at t = 0 the
coordinate follows x(t) = D (1 - (1 + wn t) e^(-wn t)) and the other axes do
not move. The deviation from that, as a fraction of the step, is the measure
of decoupling; translations are scaled by the translational step, rotations
by the rotational one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosmos_lang.geometry.rotations import exp_so3, log_so3

STEP_M = 0.05  # translational step [m]
STEP_RAD = np.radians(10.0)  # rotational step [rad]
AXIS_NAMES = ("x", "y", "z", "rx", "ry", "rz")


def step_target(T_start: np.ndarray, axis: int) -> np.ndarray:
    """(4, 4) the start pose moved by the step along world `axis` (0-2 translation, 3-5 rotation)."""
    T = T_start.copy()
    if axis < 3:
        T[axis, 3] += STEP_M
    else:
        w = np.zeros(3)
        w[axis - 3] = STEP_RAD
        T[:3, :3] = exp_so3(w) @ T[:3, :3]
    return T


def ideal_response(t_s: np.ndarray, wn_rad_s: float) -> np.ndarray:
    """Fraction of the step reached at `t_s` by a critically damped unit mass."""
    return 1.0 - (1.0 + wn_rad_s * t_s) * np.exp(-wn_rad_s * t_s)


@dataclass(frozen=True)
class StepDeviation:
    axis: int
    main: float  # max |deviation| on the commanded axis / step
    cross: float  # max |motion| on the other axes / their step
    saturated: bool
    final_position_error_m: float = float("nan")  # |x - x_target| at the end; a translation step only


def step_deviation(
    T_start: np.ndarray,
    axis: int,
    t_s: np.ndarray,
    positions_m: np.ndarray,
    rotations: np.ndarray,
    wn_rad_s: float,
    saturated: bool,
    controlled_axes: tuple[int, ...] = (0, 1, 2, 3, 4, 5),
) -> StepDeviation:
    """Compare a measured response (tool positions (n, 3), rotations (n, 3, 3)) with the ideal.

    Cross-coupling is measured on the `controlled_axes` (a position-only task leaves the
    orientation free).
    """
    motion = np.empty((len(t_s), 6))
    motion[:, :3] = positions_m - T_start[:3, 3]
    R0_T = T_start[:3, :3].T
    motion[:, 3:] = [log_so3(R @ R0_T) for R in rotations]
    scale = np.array([STEP_M] * 3 + [STEP_RAD] * 3)
    relative = motion / scale
    relative[:, axis] -= ideal_response(t_s, wn_rad_s)
    others = np.abs(relative[:, [a for a in controlled_axes if a != axis]])
    final = float("nan")
    if axis < 3:
        target = np.zeros(3)
        target[axis] = STEP_M
        final = float(np.linalg.norm(motion[-1, :3] - target))
    return StepDeviation(axis, float(np.abs(relative[:, axis]).max()), float(others.max()), bool(saturated), final)
