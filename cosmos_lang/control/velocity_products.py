"""Coefficients of the centrifugal and Coriolis torques, b(q, qd) = sum_jk T[:, j, k] qd_j qd_k.

Eq. (15) evaluates these terms at the servo rate from configuration-dependent
coefficients computed at the parameter rate. pinocchio gives b for one rate
vector at a time (six calls to get the coefficients, the dominant cost of a
parameter evaluation), so they are assembled here, compiled, from pinocchio's
own kinematic tree (joint placements, body inertias; `tree_arrays`) by
projecting each body's inertial forces (Newton-Euler at its centre of mass):

    b = sum_l  m_l Jv_l^T (Jv_l_dot qd) + Jw_l^T (I_l (Jw_l_dot qd) + (Jw_l qd) x I_l (Jw_l qd))

with Jv_l, Jw_l the Jacobian of body l's centre of mass and I_l its inertia in
world axes. The tests check T against pinocchio's computeCoriolisMatrix.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numba import njit

from cosmos_lang.control.chain_kernel import chain_frames


def tree_arrays(model: pin.Model) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(placements (n, 4, 4), masses (n,), levers (n, 3), inertias (n, 3, 3)) of a chain of RZ joints."""
    n = model.nv
    for i in range(1, n + 1):
        if model.parents[i] != i - 1 or model.joints[i].shortname() != "JointModelRZ":
            raise ValueError("velocity-product coefficients are assembled for a serial chain of revolute-z joints")
    placements = np.array([model.jointPlacements[i].homogeneous for i in range(1, n + 1)])
    masses = np.array([model.inertias[i].mass for i in range(1, n + 1)])
    levers = np.array([model.inertias[i].lever for i in range(1, n + 1)])
    inertias = np.array([model.inertias[i].inertia for i in range(1, n + 1)])  # about the COM, body axes
    return placements, masses, levers, inertias


@njit(cache=True)
def velocity_product_tensor(q, placements, masses, levers, inertias, T):
    """Fill T (n, n, n): b_i = sum_jk T[i, j, k] qd_j qd_k, b the centrifugal and Coriolis torque."""
    n = q.shape[0]
    R_links, origins = np.empty((n, 3, 3)), np.empty((n, 3))
    chain_frames(q, placements, R_links, origins)
    axes, coms = np.empty((n, 3)), np.empty((n, 3))
    for i in range(n):
        for r in range(3):
            axes[i, r] = R_links[i, r, 2]
            coms[i, r] = origins[i, r] + R_links[i, r, 0] * levers[i, 0] + R_links[i, r, 1] * levers[i, 1] + R_links[i, r, 2] * levers[i, 2]

    T[:, :, :] = 0.0
    Jv, Jw = np.zeros((3, n)), np.zeros((3, n))
    dJv, dJw = np.zeros((3, n, n)), np.zeros((3, n, n))
    IJw, Iw = np.empty((3, n)), np.empty((3, n, n))
    for l in range(n):
        c = coms[l]
        for j in range(n):
            for r in range(3):
                Jv[r, j], Jw[r, j] = 0.0, 0.0
            if j <= l:
                zx, zy, zz = axes[j, 0], axes[j, 1], axes[j, 2]
                dx, dy, dz = c[0] - origins[j, 0], c[1] - origins[j, 1], c[2] - origins[j, 2]
                Jv[0, j], Jv[1, j], Jv[2, j] = zy * dz - zz * dy, zz * dx - zx * dz, zx * dy - zy * dx
                Jw[0, j], Jw[1, j], Jw[2, j] = zx, zy, zz
        # dJ[:, j, k] = dJ[:, j]/dq_k: z_k x J_j (k < j), z_j x J_k (k >= j) for the linear rows,
        # z_k x z_j (k < j) for the angular ones (see parameter_kernel.jacobian_rate_slices).
        for j in range(n):
            for k in range(n):
                if k < j:
                    a, b = k, j
                else:
                    a, b = j, k
                ax, ay, az = Jw[0, a], Jw[1, a], Jw[2, a]
                vx, vy, vz = Jv[0, b], Jv[1, b], Jv[2, b]
                dJv[0, j, k] = ay * vz - az * vy
                dJv[1, j, k] = az * vx - ax * vz
                dJv[2, j, k] = ax * vy - ay * vx
                if k < j:
                    wx, wy, wz = Jw[0, j], Jw[1, j], Jw[2, j]
                    dJw[0, j, k] = ay * wz - az * wy
                    dJw[1, j, k] = az * wx - ax * wz
                    dJw[2, j, k] = ax * wy - ay * wx
                else:
                    dJw[0, j, k], dJw[1, j, k], dJw[2, j, k] = 0.0, 0.0, 0.0
        # I_l in world axes
        Rl = R_links[l]
        Ib = inertias[l]
        Iw_l = np.empty((3, 3))
        for r in range(3):
            for s in range(3):
                acc = 0.0
                for u in range(3):
                    for v in range(3):
                        acc += Rl[r, u] * Ib[u, v] * Rl[s, v]
                Iw_l[r, s] = acc
        for k in range(n):
            for r in range(3):
                IJw[r, k] = Iw_l[r, 0] * Jw[0, k] + Iw_l[r, 1] * Jw[1, k] + Iw_l[r, 2] * Jw[2, k]
        m = masses[l]
        for j in range(l + 1):
            for k in range(n):
                # angular: I dJw[:, j, k] + Jw_j x (I Jw_k)
                gx = Iw_l[0, 0] * dJw[0, j, k] + Iw_l[0, 1] * dJw[1, j, k] + Iw_l[0, 2] * dJw[2, j, k]
                gy = Iw_l[1, 0] * dJw[0, j, k] + Iw_l[1, 1] * dJw[1, j, k] + Iw_l[1, 2] * dJw[2, j, k]
                gz = Iw_l[2, 0] * dJw[0, j, k] + Iw_l[2, 1] * dJw[1, j, k] + Iw_l[2, 2] * dJw[2, j, k]
                gx += Jw[1, j] * IJw[2, k] - Jw[2, j] * IJw[1, k]
                gy += Jw[2, j] * IJw[0, k] - Jw[0, j] * IJw[2, k]
                gz += Jw[0, j] * IJw[1, k] - Jw[1, j] * IJw[0, k]
                fx, fy, fz = m * dJv[0, j, k], m * dJv[1, j, k], m * dJv[2, j, k]
                for i in range(l + 1):
                    T[i, j, k] += Jv[0, i] * fx + Jv[1, i] * fy + Jv[2, i] * fz + Jw[0, i] * gx + Jw[1, i] * gy + Jw[2, i] * gz
        # columns j > l of this body's Jacobian are zero, but dJ[:, j, k] with j > l is zero too
