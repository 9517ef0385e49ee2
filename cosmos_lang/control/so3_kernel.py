"""SO(3) and pose arithmetic for the compiled kernels: the logarithm, and the servo's pose estimator."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cosmos_lang.control.buffer_layout import Layout
from cosmos_lang.control.kernel_layout import SPACE, T_J, T_PC, T_RC

ESTIMATE = Layout("estimate_pose scratch")
E_W = ESTIMATE.add("w", SPACE)  # J_w dq
E_EXP = ESTIMATE.add("exp_w", SPACE, SPACE)  # exp([w])
E_DQ = ESTIMATE.add("dq", 0)  # q - q_c (n): the last block, so its offset is the same for every n
ESTIMATE_FIXED_SIZE = ESTIMATE.size


def estimate_scratch_size(n: int) -> int:
    """estimate_pose's scratch for an n-joint arm."""
    return ESTIMATE_FIXED_SIZE + n


@njit(cache=True)
def log3(R, out):
    """Rotation vector of the 3x3 rotation R into out[0:3], exact up to pi."""
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    c = min(1.0, max(-1.0, c))
    ax = 0.5 * (R[2, 1] - R[1, 2])
    ay = 0.5 * (R[0, 2] - R[2, 0])
    az = 0.5 * (R[1, 0] - R[0, 1])
    s = math.sqrt(ax * ax + ay * ay + az * az)
    theta = math.atan2(s, c)
    if theta < 1e-8:
        out[0], out[1], out[2] = ax, ay, az
        return
    if theta < math.pi - 1e-4:
        k = theta / s
        out[0], out[1], out[2] = ax * k, ay * k, az * k
        return
    # near pi: the axis from the symmetric part (1 - cos) a a^T, its sign from the antisymmetric one
    best, col = -1.0, 0
    for i in range(3):
        d = R[i, i] - c
        if d > best:
            best, col = d, i
    bx = 0.5 * (R[0, col] + R[col, 0]) - (c if col == 0 else 0.0)
    by = 0.5 * (R[1, col] + R[col, 1]) - (c if col == 1 else 0.0)
    bz = 0.5 * (R[2, col] + R[col, 2]) - (c if col == 2 else 0.0)
    norm = math.sqrt(bx * bx + by * by + bz * bz)
    bx, by, bz = bx / norm, by / norm, bz / norm
    if bx * ax + by * ay + bz * az < 0.0:
        bx, by, bz = -bx, -by, -bz
    out[0], out[1], out[2] = bx * theta, by * theta, bz * theta


@njit(cache=True)
def estimate_pose(q, terms, position, rotation, scratch, n, T_QC, T_H):
    """The operational position estimator of figure 2: the tool pose at q from the cached terms.

    Position to second order, p = p_c + J_v dq + 1/2 dq^T H dq (H the position Hessian, exact
    slices of J's derivative); orientation to first order, R = exp([J_w dq]) R_c. Exact at the
    evaluation point; off by O(dq^3) in position and O(dq^2) in angle in between (micrometres
    at 250 Hz). `n` joints, T_QC and T_H the offsets of q_c and the Hessian in `terms` (the arm's
    `JointLayout`); `scratch` estimate_scratch_size(n) floats.
    """
    dq, w = scratch[E_DQ : E_DQ + n], scratch[E_W : E_W + SPACE]
    E = scratch[E_EXP : E_EXP + SPACE * SPACE].reshape((SPACE, SPACE))
    for i in range(n):
        dq[i] = q[i] - terms[T_QC + i]
    w[:] = 0.0
    for r in range(3):
        acc, accw = 0.0, 0.0
        for j in range(n):
            acc += terms[T_J + n * r + j] * dq[j]
            accw += terms[T_J + n * (r + SPACE) + j] * dq[j]
            half = 0.0
            for k in range(n):
                half += terms[T_H + n * n * r + n * j + k] * dq[k]
            acc += 0.5 * half * dq[j]
        position[r] = terms[T_PC + r] + acc
        w[r] = accw
    theta = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    if theta < 1e-9:
        a, b = 1.0, 0.5
    else:
        a, b = math.sin(theta) / theta, (1.0 - math.cos(theta)) / (theta * theta)
    # E = exp([w]) by Rodrigues
    E[0, 0] = 1.0 - b * (w[1] * w[1] + w[2] * w[2])
    E[1, 1] = 1.0 - b * (w[0] * w[0] + w[2] * w[2])
    E[2, 2] = 1.0 - b * (w[0] * w[0] + w[1] * w[1])
    E[0, 1], E[1, 0] = -a * w[2] + b * w[0] * w[1], a * w[2] + b * w[0] * w[1]
    E[0, 2], E[2, 0] = a * w[1] + b * w[0] * w[2], -a * w[1] + b * w[0] * w[2]
    E[1, 2], E[2, 1] = -a * w[0] + b * w[1] * w[2], a * w[0] + b * w[1] * w[2]
    for i in range(3):
        for j in range(3):
            rotation[i, j] = E[i, 0] * terms[T_RC + j] + E[i, 1] * terms[T_RC + 3 + j] + E[i, 2] * terms[T_RC + 6 + j]
