"""The servo level as one compiled function (numba): the part that runs every tick.

At 1 kHz the servo's arithmetic is small (a few 6x6 products) and the cost of
calling numpy 30 times per tick would dominate it. So the servo takes packed
float buffers (layouts below, built by `model_terms.py` and `osc.py`) and does
the arithmetic of `osc.py`'s docstring in compiled code.

Buffers (float64, flat):
- terms (TERMS_SIZE): J_tool (6x6), J^T Lambda padded to 6x6, Q (6x36),
  g (6), N^T A (6x6), A^-1 (6x6), diag A (6), tool-axis basis (2x3), and
  for the pose estimator: q, tool position (3) and rotation (3x3, row-major)
  where the terms were evaluated, and the position Hessian (3x6x6);
- params (PARAMS_SIZE): gains, null-space, friction model, limits, task mode;
- setpoint row (ROW_SIZE): x_d (3), R_d (3x3, row-major), [v_d; w_d] (6),
  [a_d; alpha_d] (6), kind (0 track, 1 goal attraction), v_max, w_max;
- out (OUT_SIZE): tau (6), tau before saturation (6), error (6), F* (6), and
  a copy of the inputs it used: q (6), qd (6), position (3), rotation (9),
  so that a row of `out` is a complete log line of the tick.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# terms layout
T_J, T_JTL, T_Q, T_G, T_NTA, T_AINV, T_ADIAG, T_BASIS = 0, 36, 72, 288, 294, 330, 366, 372
T_QC, T_PC, T_RC, T_H, TERMS_SIZE = 378, 384, 387, 396, 504
# params layout
P_KP, P_KV, P_KPKV, P_KVNULL, P_KPPOST, P_QPOST = 0, 6, 12, 18, 19, 20
P_B, P_TC, P_VS, P_H, P_TAULIM, P_QDLIM, P_QDDAMP, P_FRICTION, P_TASK, PARAMS_SIZE = 26, 32, 38, 39, 40, 46, 47, 48, 49, 50
# setpoint row layout
R_P, R_R, R_V, R_A, R_KIND, R_VMAX, R_WMAX, ROW_SIZE = 0, 3, 12, 18, 24, 25, 26, 27
O_TAU, O_RAW, O_ERR, O_F, O_Q, O_QD, O_POS, O_ROT, OUT_SIZE = 0, 6, 12, 18, 24, 30, 36, 39, 48
TASK_POSE, TASK_POSITION, TASK_POSITION_AXIS = 0, 1, 2
KIND_TRACK, KIND_ATTRACT = 0, 1


@njit(cache=True, fastmath=False)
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
def _attract(error, velocity, start, ratio, kv, v_max, out):
    """Khatib's velocity saturation on one 3-block: out = kv (clip((kp/kv) e, v_max) - x_dot)."""
    vx = ratio[start] * error[start]
    vy = ratio[start + 1] * error[start + 1]
    vz = ratio[start + 2] * error[start + 2]
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    if speed > v_max:
        k = v_max / speed
        vx, vy, vz = vx * k, vy * k, vz * k
    out[start] = kv[start] * (vx - velocity[start])
    out[start + 1] = kv[start + 1] * (vy - velocity[start + 1])
    out[start + 2] = kv[start + 2] * (vz - velocity[start + 2])


@njit(cache=True)
def _matvec(buf, offset, rows, cols, x, out, accumulate):
    """out (+)= M x, M stored row-major in buf[offset:offset + rows * cols] (no BLAS in numba without SciPy)."""
    for i in range(rows):
        acc = 0.0
        base = offset + i * cols
        for j in range(cols):
            acc += buf[base + j] * x[j]
        out[i] = out[i] + acc if accumulate else acc


@njit(cache=True)
def estimate_pose(q, terms, position, rotation):
    """The operational position estimator of figure 2: the tool pose at q from the cached terms.

    Position to second order, p = p_c + J_v dq + 1/2 dq^T H dq (H the position Hessian, exact
    slices of J's derivative); orientation to first order, R = exp([J_w dq]) R_c. Exact at the
    evaluation point; off by O(dq^3) in position and O(dq^2) in angle in between (micrometres
    at 250 Hz).
    """
    dq = np.empty(6)
    for i in range(6):
        dq[i] = q[i] - terms[T_QC + i]
    w = np.zeros(3)
    for r in range(3):
        acc, accw = 0.0, 0.0
        for j in range(6):
            acc += terms[T_J + 6 * r + j] * dq[j]
            accw += terms[T_J + 6 * (r + 3) + j] * dq[j]
            half = 0.0
            for k in range(6):
                half += terms[T_H + 36 * r + 6 * j + k] * dq[k]
            acc += 0.5 * half * dq[j]
        position[r] = terms[T_PC + r] + acc
        w[r] = accw
    theta = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    if theta < 1e-9:
        a, b = 1.0, 0.5
    else:
        a, b = math.sin(theta) / theta, (1.0 - math.cos(theta)) / (theta * theta)
    E = np.empty((3, 3))  # exp([w]) by Rodrigues
    E[0, 0] = 1.0 - b * (w[1] * w[1] + w[2] * w[2])
    E[1, 1] = 1.0 - b * (w[0] * w[0] + w[2] * w[2])
    E[2, 2] = 1.0 - b * (w[0] * w[0] + w[1] * w[1])
    E[0, 1], E[1, 0] = -a * w[2] + b * w[0] * w[1], a * w[2] + b * w[0] * w[1]
    E[0, 2], E[2, 0] = a * w[1] + b * w[0] * w[2], -a * w[1] + b * w[0] * w[2]
    E[1, 2], E[2, 1] = -a * w[0] + b * w[1] * w[2], a * w[0] + b * w[1] * w[2]
    for i in range(3):
        for j in range(3):
            rotation[i, j] = E[i, 0] * terms[T_RC + j] + E[i, 1] * terms[T_RC + 3 + j] + E[i, 2] * terms[T_RC + 6 + j]


@njit(cache=True)
def servo_kernel(q, qd, row, terms, params, out):
    """One servo tick. Writes `out`; returns True if a torque was clipped at its limit."""
    position, rotation = np.empty(3), np.empty((3, 3))
    estimate_pose(q, terms, position, rotation)
    tau, tau_raw, error, F = out[O_TAU : O_TAU + 6], out[O_RAW : O_RAW + 6], out[O_ERR : O_ERR + 6], out[O_F : O_F + 6]
    for i in range(6):
        out[O_Q + i], out[O_QD + i] = q[i], qd[i]
    for i in range(3):
        out[O_POS + i] = position[i]
        for j in range(3):
            out[O_ROT + 3 * i + j] = rotation[i, j]
    kp, kv, ratio = params[P_KP : P_KP + 6], params[P_KV : P_KV + 6], params[P_KPKV : P_KPKV + 6]

    velocity = np.empty(6)  # [v; w] of the tool point: fresh rates, cached Jacobian
    _matvec(terms, T_J, 6, 6, qd, velocity, False)
    for i in range(3):
        error[i] = row[R_P + i] - position[i]
    R_e = np.empty((3, 3))  # R_d R^T
    for i in range(3):
        for j in range(3):
            R_e[i, j] = row[R_R + 3 * i] * rotation[j, 0] + row[R_R + 3 * i + 1] * rotation[j, 1] + row[R_R + 3 * i + 2] * rotation[j, 2]
    log3(R_e, error[3:6])
    task = int(params[P_TASK])
    if task == TASK_POSITION_AXIS:
        # the rotation taking the tool axis z to the desired z_d, exact up to 180 degrees
        zx, zy, zz = rotation[0, 2], rotation[1, 2], rotation[2, 2]
        dx, dy, dz = row[R_R + 2], row[R_R + 5], row[R_R + 8]
        cx, cy, cz = zy * dz - zz * dy, zz * dx - zx * dz, zx * dy - zy * dx
        s = math.sqrt(cx * cx + cy * cy + cz * cz)
        angle = math.atan2(s, zx * dx + zy * dy + zz * dz)
        if s > 1e-12:
            k = angle / s
            error[3], error[4], error[5] = cx * k, cy * k, cz * k
        else:  # aligned (no error) or opposite (any normal axis will do)
            error[3], error[4], error[5] = terms[T_BASIS] * angle, terms[T_BASIS + 1] * angle, terms[T_BASIS + 2] * angle

    # Khatib 1987, eq. (11): the unit-mass command per axis, F* = x_dd_d + kv (x_d_d - x_d) + kp (x_d - x)
    F6 = np.empty(6)
    if row[R_KIND] == KIND_ATTRACT:
        _attract(error, velocity, 0, ratio, kv, row[R_VMAX], F6)
        _attract(error, velocity, 3, ratio, kv, row[R_WMAX], F6)
    else:
        for i in range(6):
            F6[i] = row[R_A + i] + kv[i] * (row[R_V + i] - velocity[i]) + kp[i] * error[i]
    for i in range(6):
        F[i] = 0.0
    for i in range(3):
        F[i] = F6[i]
    if task == TASK_POSE:
        for i in range(3, 6):
            F[i] = F6[i]
    elif task == TASK_POSITION_AXIS:
        for r in range(2):
            b = T_BASIS + 3 * r
            F[3 + r] = terms[b] * F6[3] + terms[b + 1] * F6[4] + terms[b + 2] * F6[5]

    # Section 7: the remaining freedom damps joint motion and pulls to the posture.
    qdd_0 = np.empty(6)
    for i in range(6):
        qdd_0[i] = -params[P_KVNULL] * qd[i] + params[P_KPPOST] * (params[P_QPOST + i] - q[i])
    tau_motion = np.empty(6)
    _matvec(terms, T_JTL, 6, 6, F, tau_motion, False)  # J^T Lambda F*   (eqs. 10, 11)
    _matvec(terms, T_NTA, 6, 6, qdd_0, tau_motion, True)  # + N^T Gamma_0 (section 7)
    products = np.empty(36)
    for j in range(6):
        for k in range(6):
            products[6 * j + k] = qd[j] * qd[k]
    _matvec(terms, T_Q, 6, 36, products, tau_raw, False)  # J^T mu + N^T b  (eqs. 7, 13, 15)
    for i in range(6):
        tau_raw[i] += tau_motion[i] + terms[T_G + i]  # + J^T p + N^T g

    if params[P_FRICTION] != 0.0:
        # Model-based friction compensation: viscous B G^2 qd plus Coulomb Tc tanh(u / v_s). Dry
        # friction opposes the motion about to happen: a joint at rest is held by stiction until
        # its torque exceeds Tc. So the Coulomb term acts along the rate predicted a short horizon
        # ahead under the commanded motion, u = qd + h qdd* with qdd* = A^-1 (motion torque): along
        # qd for a joint in steady motion, along qdd* for a joint being started, ~0 for a joint
        # meant to stay where it is (stiction then helps) and fading as a commanded stop nears
        # (no push past the stop).
        qdd_intended = np.empty(6)
        _matvec(terms, T_AINV, 6, 6, tau_motion, qdd_intended, False)
        vs = params[P_VS]
        for i in range(6):
            u = qd[i] + params[P_H] * qdd_intended[i]
            tau_raw[i] += params[P_B + i] * qd[i] + params[P_TC + i] * math.tanh(u / vs)
    limit, damping = params[P_QDLIM], params[P_QDDAMP]
    for i in range(6):
        excess = abs(qd[i]) - limit
        if excess > 0.0:
            tau_raw[i] -= damping * terms[T_ADIAG + i] * excess * (1.0 if qd[i] > 0.0 else -1.0)

    saturated = False
    for i in range(6):
        lim = params[P_TAULIM + i]
        value = tau_raw[i]
        if value > lim:
            value, saturated = lim, True
        elif value < -lim:
            value, saturated = -lim, True
        tau[i] = value
    return saturated
