"""SO(3) exponential and logarithm (rotation vectors in radians), exact up to 180 degrees."""

from __future__ import annotations

import numpy as np


def skew(w) -> np.ndarray:
    """(3, 3) [w]x, so that skew(w) @ v = w x v."""
    x, y, z = w
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def exp_so3(rotvec) -> np.ndarray:
    """(3, 3) rotation by |rotvec| radians about rotvec (Rodrigues)."""
    w = np.asarray(rotvec, dtype=float)
    theta = float(np.linalg.norm(w))
    K = skew(w)
    if theta < 1e-8:  # second-order series: exact to machine precision here
        return np.eye(3) + K + 0.5 * K @ K
    return np.eye(3) + (np.sin(theta) / theta) * K + ((1.0 - np.cos(theta)) / theta**2) * K @ K


def exp_so3_many(rotvecs: np.ndarray) -> np.ndarray:
    """(n, 3, 3) exp of each row of an (n, 3) array."""
    w = np.asarray(rotvecs, dtype=float)
    theta = np.linalg.norm(w, axis=1)
    K = np.zeros((len(w), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -w[:, 2], w[:, 1], -w[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = w[:, 2], -w[:, 1], w[:, 0]
    small = theta < 1e-8
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 1.0, np.sin(safe) / safe)
    b = np.where(small, 0.5, (1.0 - np.cos(safe)) / safe**2)
    return np.eye(3) + a[:, None, None] * K + b[:, None, None] * (K @ K)


def log_so3(R) -> np.ndarray:
    """(3,) rotation vector of R, angle in [0, pi]; at exactly pi one of the two opposite axes."""
    R = np.asarray(R, dtype=float)
    cos_theta = np.clip(0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0), -1.0, 1.0)
    axis_sin = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])  # sin(theta) * axis
    sin_theta = float(np.linalg.norm(axis_sin))
    theta = float(np.arctan2(sin_theta, cos_theta))
    if theta < 1e-8:
        return axis_sin  # theta ~ sin(theta)
    if theta < np.pi - 1e-4:
        return axis_sin * (theta / sin_theta)
    # Near pi the antisymmetric part vanishes: take the axis from the symmetric part, R + I = 2 a a^T (+ O(pi - theta)),
    # and its sign from the (small) antisymmetric part.
    B = 0.5 * (R + R.T) - cos_theta * np.eye(3)  # = (1 - cos) a a^T
    k = int(np.argmax(np.diag(B)))
    axis = B[:, k] / np.linalg.norm(B[:, k])
    if axis @ axis_sin < 0.0:
        axis = -axis
    return axis * theta
