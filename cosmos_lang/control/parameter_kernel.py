"""The arithmetic of the parameter-evaluation level, compiled (numba).

pinocchio supplies the model quantities (Jacobian, A, A^-1, g; the velocity-
product coefficients come from its tree, `velocity_products.py`); this assembles what the servo needs
(`model_terms.py`'s docstring has the maths): the task rows, J_dot slices,
Phi = J A^-1 J^T and its blended inverse Lambda (section 8), J^T Lambda,
the velocity-product matrix Q and N^T A, written in the servo kernel's layout.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cosmos_lang.control.kernel_layout import (
    I_T_ADIAG,
    I_T_AINV,
    I_T_G,
    I_T_H,
    I_T_JTL,
    I_T_NTA,
    I_T_Q,
    I_T_QC,
    T_BASIS,
    T_J,
    T_LAM,
    T_PC,
    T_RC,
    TASK,
    TASK_POSE,
    TASK_POSITION,
)


@njit(cache=True)
def _ascending_order(a, m):
    """The indices of a's diagonal in ascending order: np.argsort's for m < 16 (numba sorts so few by this same
    insertion sort, NaN last), without compiling numba's quicksort (about 1 s on a cold start)."""
    order = np.arange(m)
    for i in range(1, m):
        k, v = order[i], a[order[i], order[i]]
        j = i
        while j > 0 and (v < a[order[j - 1], order[j - 1]] or (math.isnan(a[order[j - 1], order[j - 1]]) and not math.isnan(v))):
            order[j] = order[j - 1]
            j -= 1
        order[j] = k
    return order


@njit(cache=True)
def symmetric_eigen(S, values, vectors):
    """Eigenvalues (ascending) and eigenvectors (columns) of a small symmetric matrix (cyclic Jacobi).

    Jacobi rotations converge quadratically and are accurate for small eigenvalues too, which is
    what the singularity treatment needs.
    """
    m = S.shape[0]
    a = S.copy()
    v = np.eye(m)
    for _sweep in range(50):
        off = 0.0
        for i in range(m):
            for j in range(i + 1, m):
                off += a[i, j] * a[i, j]
        scale = 0.0
        for i in range(m):
            scale += a[i, i] * a[i, i]
        if off <= 1e-26 * scale or off == 0.0:  # off-diagonal below 1e-13 of the diagonal
            break
        for p in range(m):
            for r in range(p + 1, m):
                if a[p, r] == 0.0:
                    continue
                theta = (a[r, r] - a[p, p]) / (2.0 * a[p, r])
                t = (1.0 if theta >= 0.0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1.0))
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(m):  # a <- a G (columns p, r)
                    akp, akr = a[k, p], a[k, r]
                    a[k, p], a[k, r] = c * akp - s * akr, s * akp + c * akr
                for k in range(m):  # a <- G^T a (rows p, r)
                    apk, ark = a[p, k], a[r, k]
                    a[p, k], a[r, k] = c * apk - s * ark, s * apk + c * ark
                for k in range(m):
                    vkp, vkr = v[k, p], v[k, r]
                    v[k, p], v[k, r] = c * vkp - s * vkr, s * vkp + c * vkr
    order = _ascending_order(a, m)
    for i in range(m):
        values[i] = a[order[i], order[i]]
        for k in range(m):
            vectors[k, i] = v[k, order[i]]


@njit(cache=True)
def _inverse_if_well_conditioned(S, floor, out):
    """out = S^-1 via Cholesky if every eigenvalue of the symmetric S is >= floor; else False.

    The common case, away from singularities: S - floor I has a Cholesky factor exactly when
    its smallest eigenvalue is >= 0, and then no eigen-decomposition is needed.
    """
    m = S.shape[0]
    L = np.zeros((m, m))
    for shift in (floor, 0.0):  # first the test, then the factor of S itself
        for i in range(m):
            for j in range(i + 1):
                acc = S[i, j] - (shift if i == j else 0.0)
                for k in range(j):
                    acc -= L[i, k] * L[j, k]
                if i == j:
                    if acc <= 0.0:
                        return False
                    L[i, i] = math.sqrt(acc)
                else:
                    L[i, j] = acc / L[j, j]
    inv_L = np.zeros((m, m))  # L^-1, lower triangular
    for i in range(m):
        inv_L[i, i] = 1.0 / L[i, i]
        for j in range(i):
            acc = 0.0
            for k in range(j, i):
                acc -= L[i, k] * inv_L[k, j]
            inv_L[i, j] = acc / L[i, i]
    for i in range(m):  # S^-1 = L^-T L^-1
        for j in range(m):
            acc = 0.0
            for k in range(max(i, j), m):
                acc += inv_L[k, i] * inv_L[k, j]
            out[i, j] = acc
    return True


@njit(cache=True)
def _cross(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True)
def jacobian_rate_slices(J, out):
    """out[:, i, k] = dJ[:, i] / dq_k for a chain of revolute joints, from J alone.

    J (6 x n, world axes, rows [v; w]) has columns J_i = [z_i x (p - o_i); z_i]. Joint i's axis
    moves only with the joints before it, dz_i/dq_k = z_k x z_i (k < i), and with the Jacobi
    identity the linear rows follow: dJv_i/dq_k = z_k x Jv_i for k < i, z_i x Jv_k for k >= i.
    """
    n = J.shape[1]
    for i in range(n):
        for k in range(n):
            if k < i:
                a, b, zk = k, i, True  # z_k x Jv_i and z_k x z_i
            else:
                a, b, zk = i, k, False  # z_i x Jv_k, and z_i does not move with q_k
            ax, ay, az = J[3, a], J[4, a], J[5, a]
            vx, vy, vz = J[0, b], J[1, b], J[2, b]
            out[0, i, k] = ay * vz - az * vy
            out[1, i, k] = az * vx - ax * vz
            out[2, i, k] = ax * vy - ay * vx
            if zk:
                wx, wy, wz = J[3, i], J[4, i], J[5, i]
                out[3, i, k] = ay * wz - az * wy
                out[4, i, k] = az * wx - ax * wz
                out[5, i, k] = ax * wy - ay * wx
            else:
                out[3, i, k] = 0.0
                out[4, i, k] = 0.0
                out[5, i, k] = 0.0


@njit(cache=True)
def assemble_terms(
    q, J_tool, tool_position, tool_rotation, A, A_inv, gravity, products, task, scale, low, high, packed, Phi_out, Lambda,
    offsets,
):
    """Fill `packed` (servo layout), `Phi_out` (the scaled J A^-1 J^T) and `Lambda` (m x m) from the model.

    A and A_inv arrive with their upper triangles filled (pinocchio's convention); products[i, j, k]
    is the coefficient of qd_j qd_k in b_i (`velocity_products.py`); task is TASK_POSE,
    TASK_POSITION or TASK_POSITION_AXIS; `offsets` is the arm's `JointLayout.offsets`.
    """
    n = q.shape[0]
    T_JTL, T_Q, T_G, T_NTA = int(offsets[I_T_JTL]), int(offsets[I_T_Q]), int(offsets[I_T_G]), int(offsets[I_T_NTA])
    T_AINV, T_ADIAG, T_QC, T_H = int(offsets[I_T_AINV]), int(offsets[I_T_ADIAG]), int(offsets[I_T_QC]), int(offsets[I_T_H])
    A_full, Ai = np.empty((n, n)), np.empty((n, n))
    for i in range(n):
        for j in range(n):
            A_full[i, j] = A[i, j] if j >= i else A[j, i]
            Ai[i, j] = A_inv[i, j] if j >= i else A_inv[j, i]
    Jdot = np.empty((6, n, n))
    jacobian_rate_slices(J_tool, Jdot)

    # Task rows: all six, the position, or the position and the two rotations normal to the tool axis.
    m = 6 if task == TASK_POSE else (3 if task == TASK_POSITION else 5)
    basis = np.zeros((2, 3))
    z_tool = tool_rotation[:, 2]
    if m == 5:
        best, pick = 2.0, 0
        for c in range(3):
            if abs(z_tool[c]) < best:
                best, pick = abs(z_tool[c]), c
        helper = np.zeros(3)
        helper[pick] = 1.0
        u = np.empty(3)
        _cross(z_tool, helper, u)
        norm = math.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
        for c in range(3):
            basis[0, c] = u[c] / norm
        _cross(z_tool, basis[0], basis[1])  # in place: an array assigned to a slice costs numba seconds to compile
    Jt = np.zeros((m, n))
    Jdot_t = np.zeros((m, n * n))  # the task rows of J_dot slices, flattened [i, k] -> n * i + k
    for i in range(n):
        for k in range(n):
            for row in range(3):
                Jdot_t[row, n * i + k] = Jdot[row, i, k]
            if m == 6:
                for row in range(3, 6):
                    Jdot_t[row, n * i + k] = Jdot[row, i, k]
            elif m == 5:
                for b in range(2):
                    Jdot_t[3 + b, n * i + k] = basis[b, 0] * Jdot[3, i, k] + basis[b, 1] * Jdot[4, i, k] + basis[b, 2] * Jdot[5, i, k]
        for row in range(3):
            Jt[row, i] = J_tool[row, i]
        if m == 6:
            for row in range(3, 6):
                Jt[row, i] = J_tool[row, i]
        elif m == 5:
            for b in range(2):
                Jt[3 + b, i] = basis[b, 0] * J_tool[3, i] + basis[b, 1] * J_tool[4, i] + basis[b, 2] * J_tool[5, i]

    # Section 8: Phi = J A^-1 J^T, rows scaled, inverted only along well-conditioned directions.
    JAi = np.zeros((m, n))
    for r in range(m):
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += Jt[r, k] * Ai[k, j]
            JAi[r, j] = acc
    Phi_s = np.empty((m, m))
    for r in range(m):
        for c in range(m):
            acc = 0.0
            for k in range(n):
                acc += JAi[r, k] * Jt[c, k]
            Phi_s[r, c] = acc * scale[r] * scale[c]
    for r in range(m):
        for c in range(r + 1, m):
            avg = 0.5 * (Phi_s[r, c] + Phi_s[c, r])
            Phi_s[r, c] = avg
            Phi_s[c, r] = avg
    for r in range(m):
        for c in range(m):
            Phi_out[r, c] = Phi_s[r, c]
    Lam = np.empty((m, m))
    if not _inverse_if_well_conditioned(Phi_s, high, Lam):
        # some eigenvalue is below `high`: the blended inverse U diag(w(sigma) / sigma) U^T
        sigma, U = np.empty(m), np.empty((m, m))
        symmetric_eigen(Phi_s, sigma, U)
        gain = np.empty(m)
        for i in range(m):
            x = min(1.0, max(0.0, (sigma[i] - low) / (high - low)))
            gain[i] = x * x * (3.0 - 2.0 * x) / max(sigma[i], low)  # C1 smooth step weight / sigma
        for r in range(m):
            for c in range(m):
                acc = 0.0
                for i in range(m):
                    acc += U[r, i] * gain[i] * U[c, i]
                Lam[r, c] = acc
    for r in range(m):
        for c in range(m):
            Lam[r, c] *= scale[r] * scale[c]
            Lambda[r, c] = Lam[r, c]

    # J^T Lambda, Q = C - J^T Lambda J_dot, N^T A = A - J^T Lambda J.
    JTL = np.zeros((n, m))
    for i in range(n):
        for c in range(m):
            acc = 0.0
            for r in range(m):
                acc += Jt[r, i] * Lam[r, c]
            JTL[i, c] = acc
    packed[:] = 0.0
    for r in range(m):
        for c in range(m):
            packed[T_LAM + TASK * r + c] = Lam[r, c]
    for r in range(6):
        for j in range(n):
            packed[T_J + n * r + j] = J_tool[r, j]
    for i in range(n):
        for j in range(n):
            packed[T_AINV + n * i + j] = Ai[i, j]
            acc = 0.0
            for c in range(m):
                acc += JTL[i, c] * Jt[c, j]
            packed[T_NTA + n * i + j] = A_full[i, j] - acc
        for c in range(m):
            packed[T_JTL + TASK * i + c] = JTL[i, c]
        for jk in range(n * n):
            acc = 0.0
            for c in range(m):
                acc += JTL[i, c] * Jdot_t[c, jk]
            packed[T_Q + n * n * i + jk] = products[i, jk // n, jk % n] - acc  # qd_j qd_k at n * j + k
        packed[T_G + i] = gravity[i]
        packed[T_ADIAG + i] = A_full[i, i]
    for i in range(n):  # N^T A is symmetric in exact arithmetic; keep it so
        for j in range(i + 1, n):
            avg = 0.5 * (packed[T_NTA + n * i + j] + packed[T_NTA + n * j + i])
            packed[T_NTA + n * i + j] = avg
            packed[T_NTA + n * j + i] = avg
    for b in range(2):
        for c in range(3):
            packed[T_BASIS + 3 * b + c] = basis[b, c]
    # for the servo's pose estimator: where we are, and the position Hessian d2p/dq_j dq_k
    for i in range(n):
        packed[T_QC + i] = q[i]
    for r in range(3):
        packed[T_PC + r] = tool_position[r]
        for c in range(3):
            packed[T_RC + 3 * r + c] = tool_rotation[r, c]
        for j in range(n):
            for k in range(n):
                packed[T_H + n * n * r + n * j + k] = Jdot[r, j, k]
