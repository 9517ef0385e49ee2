"""Closed-form inverse kinematics of the PUMA 560 (a spherical wrist): every solution of a pose.

Standard DH with d = (d1, 0, d3, d4, 0, 0), a = (0, a2, a3, 0, 0, 0) and
alpha = (90, 0, -90, 90, -90, 0) deg (Corke's `Puma560`; Paul and Zhang 1986).
The wrist centre (origin of frame {6}) fixes q1, q2, q3: two shoulder and two
elbow solutions; the wrist orientation then fixes q4, q5, q6: two wrist
solutions, each also shifted by whole turns where the joint limits allow.
The solutions are candidates: `robot.ik` checks each by forward kinematics
and polishes it numerically.

`puma_branch_table` solves many poses at once (a path's samples): the eight
branches keep their slot, (shoulder, elbow, wrist) = (+-, +-, +-), from pose to
pose, which is what following a path on one branch needs (`robot.branch`).
"""

from __future__ import annotations

import functools
import itertools

import numpy as np

from cosmos_lang.robot.params import ArmParams

TWO_PI = 2.0 * np.pi
N_BRANCHES = 8  # 2 shoulders x 2 elbows x 2 wrists
WRIST_SINGULAR = 1e-9  # |sin q5| below this: q4 and q6 turn about one axis, only their sum is fixed


def _rz(angle: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotations about z by each angle."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros(np.shape(angle) + (3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1], R[..., 2, 2] = c, -s, s, c, 1.0
    return R


def _ry(angle: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotations about y by each angle."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros(np.shape(angle) + (3, 3))
    R[..., 0, 0], R[..., 0, 2], R[..., 2, 0], R[..., 2, 2], R[..., 1, 1] = c, s, -s, c, 1.0
    return R


def _rx(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _R_0_3(params: ArmParams, q1: np.ndarray, q2: np.ndarray, q3: np.ndarray) -> np.ndarray:
    R = np.eye(3)
    for link, q in zip(params.links[:3], (q1, q2, q3)):
        R = R @ _rz(q) @ _rx(link.alpha_rad)
    return R


def _arm_table(params: ArmParams, p_0_wrist: np.ndarray) -> np.ndarray:
    """(n, 4, 3) (q1, q2, q3) [rad] putting the wrist centre at each row of `p_0_wrist` (n, 3) [m]
    (world = base frame), slots (shoulder +, elbow +), (+, -), (-, +), (-, -); NaN where out of reach."""
    d1, a2 = params.links[0].d_m, params.links[1].a_m
    d3, a3, d4 = params.links[2].d_m, params.links[2].a_m, params.links[3].d_m
    px, py, pz = p_0_wrist[:, 0], p_0_wrist[:, 1], p_0_wrist[:, 2]
    r2 = px * px + py * py - d3 * d3  # squared reach in the arm's plane; < 0: inside the shoulder offset's cylinder
    L, phi = np.hypot(a3, d4), np.arctan2(d4, a3)  # the forearm as one link, and its angle to x3
    table = np.full((len(p_0_wrist), 4, 3), np.nan)
    root = np.sqrt(np.where(r2 >= 0.0, r2, np.nan))
    for i, X in enumerate((root, -root)):  # in frame {1}: (px, py) = Rz(q1) (X, -d3)
        q1 = np.arctan2(py, px) - np.arctan2(-d3, X)
        Y = pz - d1
        cos_beta = (X * X + Y * Y - a2 * a2 - L * L) / (2.0 * a2 * L)
        cos_beta = np.where(np.abs(cos_beta) > 1.0 + 1e-12, np.nan, np.clip(cos_beta, -1.0, 1.0))  # NaN: beyond reach
        for j, beta in enumerate((np.arccos(cos_beta), -np.arccos(cos_beta))):
            q2 = np.arctan2(Y, X) - np.arctan2(L * np.sin(beta), a2 + L * np.cos(beta))
            table[:, 2 * i + j] = np.stack([q1, q2, beta - phi], axis=-1)
    return table


def _wrist_table(R_3_6: np.ndarray) -> np.ndarray:
    """(..., 2, 3) (q4, q5, q6) [rad] with Rz(q4) Rx(90) Rz(q5) Rx(-90) Rz(q6) = Rz(q4) Ry(-q5) Rz(q6) = `R_3_6` (..., 3, 3)."""
    r = R_3_6
    sin_theta = np.hypot(r[..., 0, 2], r[..., 1, 2])
    regular = sin_theta > WRIST_SINGULAR
    solutions = []
    for sign in (1.0, -1.0):
        theta = np.arctan2(sign * sin_theta, r[..., 2, 2])
        # singular: q4 and q6 turn about the same axis, only their sum is fixed: q4 = 0
        q4 = np.where(regular, np.arctan2(sign * r[..., 1, 2], sign * r[..., 0, 2]), 0.0)
        # q6 from what is left, Rz(q6) = Ry(-theta) Rz(-q4) R_3_6: consistent with q4 even where sin(theta) is so
        # small that q4 is known only roughly (taking q6 from the third row instead loses the pose, 7e-9 at 1e-8)
        rest = _ry(-theta) @ _rz(-q4) @ r
        q6 = np.arctan2(rest[..., 1, 0], rest[..., 0, 0])
        solutions.append(np.stack([q4, -theta, q6], axis=-1))
    return np.stack(solutions, axis=-2)


@functools.lru_cache(maxsize=8)
def spherical_wrist(alphas_rad: tuple[float, float, float]) -> bool:
    """Whether the last three twists (alpha4, alpha5, alpha6) make the PUMA's wrist: R_3_6 = I at zero angles."""
    R_3_6_at_zero = _rx(alphas_rad[0]) @ _rx(alphas_rad[1]) @ _rx(alphas_rad[2])
    return bool(np.allclose(R_3_6_at_zero, np.eye(3), atol=1e-9))


def puma_branch_table(params: ArmParams, T_world_6: np.ndarray) -> np.ndarray:
    """(n, 8, 6) the closed-form solution [rad] of each branch for each pose of `T_world_6` (n, 4, 4), every
    angle in (-pi, pi], whatever the joint limits; a branch the pose does not have (out of reach) is NaN.

    Slot 2 k + w is arm solution k (`_arm_table`'s order) with wrist solution w (0: the first, 1: flipped).
    """
    T = np.asarray(T_world_6, dtype=float)
    if not spherical_wrist(tuple(link.alpha_rad for link in params.links[3:6])):
        raise ValueError("analytic IK needs the PUMA's wrist (alpha4 = -alpha5, alpha6 = 0)")
    n = len(T)
    arm = _arm_table(params, T[:, :3, 3])  # (n, 4, 3)
    reachable = np.all(np.isfinite(arm), axis=-1)
    safe = np.where(reachable[..., None], arm, 0.0)
    R_3_6 = np.swapaxes(_R_0_3(params, safe[..., 0], safe[..., 1], safe[..., 2]), -1, -2) @ T[:, None, :3, :3]
    wrist = _wrist_table(R_3_6)  # (n, 4, 2, 3)
    table = np.concatenate([np.broadcast_to(arm[:, :, None, :], (n, 4, 2, 3)), wrist], axis=-1).reshape(n, N_BRANCHES, 6)
    table[~np.repeat(reachable, 2, axis=1)] = np.nan
    return np.angle(np.exp(1j * table))  # into (-pi, pi] (NaN stays NaN)


def puma_branches(params: ArmParams, T_world_6: np.ndarray) -> list[np.ndarray]:
    """The closed-form solutions [rad] putting frame {6} at `T_world_6`, one per branch the pose has (up to 8),
    every angle in (-pi, pi], whatever the joint limits; [] beyond reach."""
    return [q for q in puma_branch_table(params, np.asarray(T_world_6, dtype=float)[None])[0] if np.isfinite(q[0])]


def _turns(angle: float, low: float, high: float) -> list[float]:
    """`angle` shifted by whole turns into [low, high]."""
    first = angle + TWO_PI * np.ceil((low - angle) / TWO_PI)
    return [float(a) for a in np.arange(first, high + 1e-12, TWO_PI)]


def puma_solutions(params: ArmParams, T_world_6: np.ndarray, q_min: np.ndarray, q_max: np.ndarray) -> list[np.ndarray]:
    """Every joint vector [rad] within the limits that puts frame {6} at `T_world_6` (up to 8, and whole-turn variants)."""
    found = []
    for q in puma_branches(params, T_world_6):
        options = [_turns(angle, lo, hi) for angle, lo, hi in zip(q, q_min, q_max)]
        found.extend(np.array(variant) for variant in itertools.product(*options))
    return found
