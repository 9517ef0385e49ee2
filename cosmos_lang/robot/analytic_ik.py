"""Closed-form inverse kinematics of the PUMA 560 (a spherical wrist): every solution of a pose.

Standard DH with d = (d1, 0, d3, d4, 0, 0), a = (0, a2, a3, 0, 0, 0) and
alpha = (90, 0, -90, 90, -90, 0) deg (Corke's `Puma560`; Paul and Zhang 1986).
The wrist centre (origin of frame {6}) fixes q1, q2, q3: two shoulder and two
elbow solutions; the wrist orientation then fixes q4, q5, q6: two wrist
solutions, each also shifted by whole turns where the joint limits allow.
The solutions are candidates: `robot.ik` checks each by forward kinematics
and polishes it numerically.
"""

from __future__ import annotations

import itertools

import numpy as np

from cosmos_lang.robot.params import ArmParams

TWO_PI = 2.0 * np.pi


def _rz(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rx(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _R_0_3(params: ArmParams, q1: float, q2: float, q3: float) -> np.ndarray:
    R = np.eye(3)
    for link, q in zip(params.links[:3], (q1, q2, q3)):
        R = R @ _rz(q) @ _rx(link.alpha_rad)
    return R


def _arm_solutions(params: ArmParams, p_0_wrist: np.ndarray) -> list[tuple[float, float, float]]:
    """(q1, q2, q3) [rad] putting the wrist centre at `p_0_wrist` [m] (world = base frame)."""
    d1, a2 = params.links[0].d_m, params.links[1].a_m
    d3, a3, d4 = params.links[2].d_m, params.links[2].a_m, params.links[3].d_m
    px, py, pz = p_0_wrist
    r2 = px * px + py * py - d3 * d3  # squared reach in the arm's plane
    if r2 < 0.0:
        return []  # inside the shoulder offset's cylinder
    L, phi = np.hypot(a3, d4), np.arctan2(d4, a3)  # the forearm as one link, and its angle to x3
    solutions = []
    for X in (np.sqrt(r2), -np.sqrt(r2)):  # in frame {1}: (px, py) = Rz(q1) (X, -d3)
        q1 = np.arctan2(py, px) - np.arctan2(-d3, X)
        Y = pz - d1
        cos_beta = (X * X + Y * Y - a2 * a2 - L * L) / (2.0 * a2 * L)
        if abs(cos_beta) > 1.0 + 1e-12:
            continue  # beyond the arm's reach
        for beta in (np.arccos(np.clip(cos_beta, -1.0, 1.0)), -np.arccos(np.clip(cos_beta, -1.0, 1.0))):
            q2 = np.arctan2(Y, X) - np.arctan2(L * np.sin(beta), a2 + L * np.cos(beta))
            solutions.append((q1, q2, beta - phi))
    return solutions


def _wrist_solutions(R_3_6: np.ndarray) -> list[tuple[float, float, float]]:
    """(q4, q5, q6) [rad] with Rz(q4) Rx(90) Rz(q5) Rx(-90) Rz(q6) = Rz(q4) Ry(-q5) Rz(q6) = `R_3_6`."""
    r = R_3_6
    sin_theta = np.hypot(r[0, 2], r[1, 2])
    solutions = []
    for sign in (1.0, -1.0):
        theta = np.arctan2(sign * sin_theta, r[2, 2])
        if sin_theta > 1e-9:
            q4, q6 = np.arctan2(sign * r[1, 2], sign * r[0, 2]), np.arctan2(sign * r[2, 1], -sign * r[2, 0])
        else:  # q4 and q6 turn about the same axis: split their sum
            q4, q6 = 0.0, np.arctan2(r[1, 0], r[1, 1])  # Rz(q6) or Ry(pi) Rz(q6): the same two entries
        solutions.append((q4, -theta, q6))
    return solutions


def _turns(angle: float, low: float, high: float) -> list[float]:
    """`angle` shifted by whole turns into [low, high]."""
    first = angle + TWO_PI * np.ceil((low - angle) / TWO_PI)
    return [float(a) for a in np.arange(first, high + 1e-12, TWO_PI)]


def puma_solutions(params: ArmParams, T_world_6: np.ndarray, q_min: np.ndarray, q_max: np.ndarray) -> list[np.ndarray]:
    """Every joint vector [rad] within the limits that puts frame {6} at `T_world_6` (up to 8, and whole-turn variants)."""
    T_world_6 = np.asarray(T_world_6, dtype=float)
    R_3_6_at_zero = _rz(0.0) @ _rx(params.links[3].alpha_rad) @ _rx(params.links[4].alpha_rad) @ _rx(params.links[5].alpha_rad)
    if not np.allclose(R_3_6_at_zero, np.eye(3), atol=1e-9):
        raise ValueError("analytic IK needs the PUMA's wrist (alpha4 = -alpha5, alpha6 = 0)")
    found = []
    for q1, q2, q3 in _arm_solutions(params, T_world_6[:3, 3]):
        R_3_6 = _R_0_3(params, q1, q2, q3).T @ T_world_6[:3, :3]
        for q4, q5, q6 in _wrist_solutions(R_3_6):
            options = [_turns(q, lo, hi) for q, lo, hi in zip((q1, q2, q3, q4, q5, q6), q_min, q_max)]
            found.extend(np.array(q) for q in itertools.product(*options))
    return found
