"""FIRAS obstacle avoidance and joint-limit potentials (Khatib 1987, section 10), compiled.

Parameter level (`firas_pairs`): from the measured q, every link capsule is
placed in the world and its exact distance rho to every obstacle primitive is
taken (`geometry.distance`); per (link, obstacle) the closest primitive and
points count. For each pair within the influence distance (plus a margin, so
that a pair can enter between evaluations) it keeps

    rho_c, g = J_p^T n (dependent on q through rho), and the obstacle's own drho/dt,

with p the closest point on the link, n the unit normal from the obstacle to
the link and J_p the Jacobian of p. Servo level (`firas_torque`): with the
fresh q, rho = rho_c + g (q - q_c) + (drho/dt) (t - t_c) (the estimator again),
and the torque of the potential's force -dV/drho n at p is g (-dV/drho).

Joint limits (`joint_limit_torque`): the same potential in joint space, rho the
distance of q_i from each limit.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cosmos_lang.control.buffer_layout import Layout
from cosmos_lang.control.chain_kernel import chain_frames
from cosmos_lang.control.kernel_layout import SPACE
from cosmos_lang.geometry.distance_kernel import capsule_distance

# The rows of the kernels' 2-D arrays (one row per capsule, primitive, obstacle, pair).
CAPSULE = Layout("capsule row")  # a link shape as a capsule, in the link's joint frame
CAP_LINK = CAPSULE.add("link")
CAP_A = CAPSULE.add("a", SPACE)
CAP_B = CAPSULE.add("b", SPACE)
CAP_R = CAPSULE.add("radius")
CAP_SIZE = CAPSULE.size

PRIMITIVE = Layout("primitive row")  # an obstacle's part, posed in the world
PR_OBST = PRIMITIVE.add("obstacle")
PR_KIND = PRIMITIVE.add("kind")
PR_DIMS = PRIMITIVE.add("dims", SPACE)
PR_R = PRIMITIVE.add("rotation", SPACE, SPACE)
PR_P = PRIMITIVE.add("position", SPACE)
PR_BOUND = PRIMITIVE.add("bounding_radius")
PR_SIZE = PRIMITIVE.size

OBSTACLE = Layout("obstacle row")
OB_ETA = OBSTACLE.add("eta")
OB_RHO0 = OBSTACLE.add("rho0")
OB_V = OBSTACLE.add("linear_velocity", SPACE)
OB_W = OBSTACLE.add("angular_velocity", SPACE)
OB_O = OBSTACLE.add("frame_origin", SPACE)
OB_SIZE = OBSTACLE.size

PAIR = Layout("pair row")  # output: a (link, obstacle) pair within reach
PA_RHO = PAIR.add("rho")
PA_ETA = PAIR.add("eta")
PA_RHO0 = PAIR.add("rho0")
PA_RATE = PAIR.add("drho_dt")
PA_LINK = PAIR.add("link")
PA_OBST = PAIR.add("obstacle")
PA_PA = PAIR.add("point_on_link", SPACE)
PA_PB = PAIR.add("point_on_obstacle", SPACE)
PA_G = PAIR.add("g", 0)  # J_p^T n, one per joint (n): the last block, so its offset is the same for every n
PAIR_FIXED_SIZE = PAIR.size


def pair_size(n: int) -> int:
    """A pair row's length for an n-joint arm."""
    return PAIR_FIXED_SIZE + n

RHO_FLOOR = 1e-3  # [m] the force is held at its value here: bounded even in (unwanted) contact


@njit(cache=True)
def firas_force(rho, rho0, eta):
    """-dV/drho for V = eta (1/rho^2 - 1/rho0^2)^2 (eq. 47), floored at RHO_FLOOR."""
    if rho >= rho0:
        return 0.0
    r = max(rho, RHO_FLOOR)
    return 4.0 * eta / (r * r * r) * (1.0 / (r * r) - 1.0 / (rho0 * rho0))


@njit(cache=True)
def firas_pairs(q, placements, capsules, primitives, obstacles, margin, pairs, clearance):
    """Fill `pairs` with the (link, obstacle) pairs within rho0 + margin; return their number.

    `clearance[k]` gets obstacle k's smallest distance to any link (inf beyond the broad phase).
    """
    n = q.shape[0]
    R_links, origins = np.empty((n, 3, 3)), np.empty((n, 3))
    chain_frames(q, placements, R_links, origins)
    n_obst = obstacles.shape[0]
    for k in range(n_obst):
        clearance[k] = np.inf
    best = np.full((n, n_obst), np.inf)
    best_pa, best_pb, best_n = np.zeros((n, n_obst, 3)), np.zeros((n, n_obst, 3)), np.zeros((n, n_obst, 3))
    a, b, dims, R, p = np.empty(3), np.empty(3), np.empty(3), np.empty((3, 3)), np.empty(3)
    for c in range(capsules.shape[0]):
        link = int(capsules[c, CAP_LINK])
        Rl, ol = R_links[link], origins[link]
        for i in range(3):
            a[i] = ol[i] + Rl[i, 0] * capsules[c, CAP_A] + Rl[i, 1] * capsules[c, CAP_A + 1] + Rl[i, 2] * capsules[c, CAP_A + 2]
            b[i] = ol[i] + Rl[i, 0] * capsules[c, CAP_B] + Rl[i, 1] * capsules[c, CAP_B + 1] + Rl[i, 2] * capsules[c, CAP_B + 2]
        radius = capsules[c, CAP_R]
        cx, cy, cz = 0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])
        half = 0.5 * math.sqrt((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2 + (b[2] - a[2]) ** 2) + radius
        for s in range(primitives.shape[0]):
            k = int(primitives[s, PR_OBST])
            reach = obstacles[k, OB_RHO0] + margin
            # broad phase: bounding spheres farther apart than the reach cannot interact
            dx = cx - primitives[s, PR_P]
            dy = cy - primitives[s, PR_P + 1]
            dz = cz - primitives[s, PR_P + 2]
            if math.sqrt(dx * dx + dy * dy + dz * dz) - half - primitives[s, PR_BOUND] > reach:
                continue
            for i in range(3):
                dims[i] = primitives[s, PR_DIMS + i]
                p[i] = primitives[s, PR_P + i]
                for j in range(3):
                    R[i, j] = primitives[s, PR_R + 3 * i + j]
            rho, pax, pay, paz, pbx, pby, pbz, nx, ny, nz = capsule_distance(a, b, radius, int(primitives[s, PR_KIND]), dims, R, p)
            if rho < clearance[k]:
                clearance[k] = rho
            if rho < best[link, k]:
                best[link, k] = rho
                best_pa[link, k, 0], best_pa[link, k, 1], best_pa[link, k, 2] = pax, pay, paz
                best_pb[link, k, 0], best_pb[link, k, 1], best_pb[link, k, 2] = pbx, pby, pbz
                best_n[link, k, 0], best_n[link, k, 1], best_n[link, k, 2] = nx, ny, nz
    count = 0
    for link in range(n):
        for k in range(n_obst):
            rho = best[link, k]
            if rho >= obstacles[k, OB_RHO0] + margin or count >= pairs.shape[0]:
                continue
            row = pairs[count]
            row[PA_RHO] = rho
            pa, pb, nv = best_pa[link, k], best_pb[link, k], best_n[link, k]
            for j in range(n):  # g_j = n . (z_j x (p - o_j)) for the joints that move this link
                if j <= link:
                    z = R_links[j]
                    rx, ry, rz = pa[0] - origins[j, 0], pa[1] - origins[j, 1], pa[2] - origins[j, 2]
                    zx, zy, zz = z[0, 2], z[1, 2], z[2, 2]
                    row[PA_G + j] = nv[0] * (zy * rz - zz * ry) + nv[1] * (zz * rx - zx * rz) + nv[2] * (zx * ry - zy * rx)
                else:
                    row[PA_G + j] = 0.0
            # the obstacle's own motion: its point pb moves at v + w x (pb - o); rho shrinks along -n
            w0, w1, w2 = obstacles[k, OB_W], obstacles[k, OB_W + 1], obstacles[k, OB_W + 2]
            ex, ey, ez = pb[0] - obstacles[k, OB_O], pb[1] - obstacles[k, OB_O + 1], pb[2] - obstacles[k, OB_O + 2]
            vx = obstacles[k, OB_V] + w1 * ez - w2 * ey
            vy = obstacles[k, OB_V + 1] + w2 * ex - w0 * ez
            vz = obstacles[k, OB_V + 2] + w0 * ey - w1 * ex
            row[PA_RATE] = -(nv[0] * vx + nv[1] * vy + nv[2] * vz)
            row[PA_ETA], row[PA_RHO0] = obstacles[k, OB_ETA], obstacles[k, OB_RHO0]
            row[PA_LINK], row[PA_OBST] = link, k
            for i in range(3):
                row[PA_PA + i], row[PA_PB + i] = pa[i], pb[i]
            count += 1
    return count


@njit(cache=True)
def firas_torque(q, q_c, dt, pairs, count, out):
    """out += the FIRAS torques of the `count` pairs at the fresh q, dt after their evaluation."""
    n = q.shape[0]
    for c in range(count):
        row = pairs[c]
        rho = row[PA_RHO] + row[PA_RATE] * dt
        for j in range(n):
            rho += row[PA_G + j] * (q[j] - q_c[j])
        force = firas_force(rho, row[PA_RHO0], row[PA_ETA])
        if force != 0.0:
            for j in range(n):
                out[j] += row[PA_G + j] * force


@njit(cache=True)
def joint_limit_torque(q, q_min, q_max, rho0, eta, out):
    """out += the joint-limit potential's torque: eq. (47) with rho the distance to each limit [rad]."""
    for i in range(q.shape[0]):
        out[i] += firas_force(q[i] - q_min[i], rho0, eta[i]) - firas_force(q_max[i] - q[i], rho0, eta[i])
