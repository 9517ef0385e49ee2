"""Forward kinematics of a serial chain of revolute-z joints, compiled: pinocchio's tree in numba."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def chain_frames(q, placements, R_links, origins):
    """World rotation (n, 3, 3) and origin (n, 3) of each joint frame, turned by its q.

    placements[i] (4x4) is joint i's frame in its parent's; joint i turns about its own z.
    """
    n = q.shape[0]
    R00, R01, R02, R10, R11, R12, R20, R21, R22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    px, py, pz = 0.0, 0.0, 0.0
    for i in range(n):
        P = placements[i]
        px, py, pz = (
            px + R00 * P[0, 3] + R01 * P[1, 3] + R02 * P[2, 3],
            py + R10 * P[0, 3] + R11 * P[1, 3] + R12 * P[2, 3],
            pz + R20 * P[0, 3] + R21 * P[1, 3] + R22 * P[2, 3],
        )
        a00 = R00 * P[0, 0] + R01 * P[1, 0] + R02 * P[2, 0]
        a01 = R00 * P[0, 1] + R01 * P[1, 1] + R02 * P[2, 1]
        a02 = R00 * P[0, 2] + R01 * P[1, 2] + R02 * P[2, 2]
        a10 = R10 * P[0, 0] + R11 * P[1, 0] + R12 * P[2, 0]
        a11 = R10 * P[0, 1] + R11 * P[1, 1] + R12 * P[2, 1]
        a12 = R10 * P[0, 2] + R11 * P[1, 2] + R12 * P[2, 2]
        a20 = R20 * P[0, 0] + R21 * P[1, 0] + R22 * P[2, 0]
        a21 = R20 * P[0, 1] + R21 * P[1, 1] + R22 * P[2, 1]
        a22 = R20 * P[0, 2] + R21 * P[1, 2] + R22 * P[2, 2]
        c, s = math.cos(q[i]), math.sin(q[i])
        R00, R01, R02 = a00 * c + a01 * s, -a00 * s + a01 * c, a02
        R10, R11, R12 = a10 * c + a11 * s, -a10 * s + a11 * c, a12
        R20, R21, R22 = a20 * c + a21 * s, -a20 * s + a21 * c, a22
        R_links[i, 0, 0], R_links[i, 0, 1], R_links[i, 0, 2] = R00, R01, R02
        R_links[i, 1, 0], R_links[i, 1, 1], R_links[i, 1, 2] = R10, R11, R12
        R_links[i, 2, 0], R_links[i, 2, 1], R_links[i, 2, 2] = R20, R21, R22
        origins[i, 0], origins[i, 1], origins[i, 2] = px, py, pz
