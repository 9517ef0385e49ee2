"""Homogeneous transforms (4x4, metres and radians) and rotation conversions."""

from __future__ import annotations

import numpy as np


def rotx(angle_rad: float) -> np.ndarray:
    """(4, 4) rotation about x."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    T = np.eye(4)
    T[1:3, 1:3] = [[c, -s], [s, c]]
    return T


def roty(angle_rad: float) -> np.ndarray:
    """(4, 4) rotation about y."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    T = np.eye(4)
    T[0, 0], T[0, 2], T[2, 0], T[2, 2] = c, s, -s, c
    return T


def rotz(angle_rad: float) -> np.ndarray:
    """(4, 4) rotation about z."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    T = np.eye(4)
    T[0:2, 0:2] = [[c, -s], [s, c]]
    return T


def trans(x_m: float = 0.0, y_m: float = 0.0, z_m: float = 0.0) -> np.ndarray:
    """(4, 4) pure translation."""
    T = np.eye(4)
    T[:3, 3] = (x_m, y_m, z_m)
    return T


def dh_fixed(d_m: float, a_m: float, alpha_rad: float) -> np.ndarray:
    """X_i = Tz(d_i) Tx(a_i) Rx(alpha_i): the joint-independent part of a standard DH link."""
    return trans(z_m=d_m) @ trans(x_m=a_m) @ rotx(alpha_rad)


def dh_transform(q_rad: float, d_m: float, a_m: float, alpha_rad: float) -> np.ndarray:
    """Standard DH A_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)."""
    return rotz(q_rad) @ dh_fixed(d_m, a_m, alpha_rad)


def modified_dh_fixed(d_m: float, a_m: float, alpha_rad: float) -> np.ndarray:
    """Rx(alpha_{i-1}) Tx(a_{i-1}) Tz(d_i): the joint-independent part of a modified (Craig) DH link.

    Rz(q_i) and Tz(d_i) commute, so A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(q_i) Tz(d_i) is this, then Rz(q_i).
    """
    return rotx(alpha_rad) @ trans(x_m=a_m) @ trans(z_m=d_m)


def modified_dh_transform(q_rad: float, d_m: float, a_m: float, alpha_rad: float) -> np.ndarray:
    """Modified (Craig) DH A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(q_i) Tz(d_i); a, alpha are the row's, of axis i-1."""
    return rotx(alpha_rad) @ trans(x_m=a_m) @ rotz(q_rad) @ trans(z_m=d_m)


def quat_from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) with w >= 0 from a rotation matrix (Shepperd's method)."""
    R = np.asarray(R, dtype=float)[:3, :3]
    trace = R[0, 0] + R[1, 1] + R[2, 2]
    # Pick the largest of 4w^2, 4x^2, 4y^2, 4z^2 to divide by: no loss of precision near 180 deg.
    diag = np.array([trace, R[0, 0], R[1, 1], R[2, 2]])
    k = int(np.argmax(diag))
    if k == 0:
        s = 2.0 * np.sqrt(max(1.0 + trace, 0.0))
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif k == 1:
        s = 2.0 * np.sqrt(max(1.0 + R[0, 0] - R[1, 1] - R[2, 2], 0.0))
        q = [(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif k == 2:
        s = 2.0 * np.sqrt(max(1.0 + R[1, 1] - R[0, 0] - R[2, 2], 0.0))
        q = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(max(1.0 + R[2, 2] - R[0, 0] - R[1, 1], 0.0))
        q = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    q /= np.linalg.norm(q)
    return -q if q[0] < 0 else q


def matrix_from_quat(quat_wxyz) -> np.ndarray:
    """(3, 3) rotation matrix from a quaternion (w, x, y, z); normalised first."""
    w, x, y, z = np.asarray(quat_wxyz, dtype=float) / np.linalg.norm(quat_wxyz)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def rotation_aligning_z(direction) -> np.ndarray:
    """(3, 3) rotation whose z axis is the unit vector along `direction`."""
    z = np.asarray(direction, dtype=float)
    z = z / np.linalg.norm(z)
    # Any x orthogonal to z will do; pick the world axis least aligned with z.
    helper = np.eye(3)[int(np.argmin(np.abs(z)))]
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def rpy_matrix(roll_rad: float, pitch_rad: float, yaw_rad: float) -> np.ndarray:
    """(3, 3) fixed-axis roll about x, then pitch about y, then yaw about z: Rz(yaw) Ry(pitch) Rx(roll)."""
    return rotz(yaw_rad)[:3, :3] @ roty(pitch_rad)[:3, :3] @ rotx(roll_rad)[:3, :3]


def rpy_from_matrix(R: np.ndarray) -> np.ndarray:
    """(3,) roll, pitch, yaw [rad] with `rpy_matrix(*rpy) == R`; pitch in [-pi/2, pi/2].

    At pitch = +-pi/2 (gimbal lock) roll and yaw turn about the same axis:
    all of the turn is given to yaw and roll is 0.
    """
    R = np.asarray(R, dtype=float)
    pitch = float(np.arcsin(-np.clip(R[2, 0], -1.0, 1.0)))
    if abs(R[2, 0]) > 1.0 - 1e-12:
        return np.array([0.0, pitch, np.arctan2(-R[0, 1], R[1, 1])])
    return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])
