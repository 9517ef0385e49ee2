"""Active force control in a compliance frame (Khatib 1987, section 9), compiled.

Per axis i of the compliance frame (x y z rx ry rz), with w_i in [0, 1] the
selection weight (1 = position, 0 = force; it blends over the switch time
when the selection changes, so a switch is bumpless):

    F*_i  = w_i (motion command)_i + (1 - w_i) (-kvf v_i - k_lim (v_i - clip(v_i, +-v_lim)))
    Fa_i  = (1 - w_i) (F_d,i + sat(kp (F_d,i - F_s,i) + I_i))

F* is a unit-mass command (it goes through Lambda: "motion commands do not
leak into force-controlled directions"), Fa a force added to the operational
force. Applying the weights in the frame's own axes is Omega = R S R^T.

Sensing: the plant's sensor gives the wrench the flange exerts on the tool, in
the sensor frame. The robot's own estimate of the sensor's pose rotates it to
the world; the tool's weight is added back (what the robot applies to the
environment = flange-on-tool + m g, quasi-statically); the moment moves from
the sensor origin to the frame origin; the result is expressed in the frame.
A constant sensor bias, measured when the arm is static, is subtracted first.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from cosmos_lang.control.buffer_layout import Layout
from cosmos_lang.control.kernel_layout import (
    C_ATTACHED,
    C_FD,
    C_FKI,
    C_FKP,
    C_FKV,
    C_FLIM,
    C_KP,
    C_P,
    C_R,
    C_SEL,
    C_TSW,
    C_VLIM,
    P_DT,
    P_FREE_AFTER,
    P_GRAVITY,
    P_PTF,
    P_RTF,
    P_TOOLCOM,
    P_TOOLMASS,
    P_VLIMALPHA,
    P_VLIMGAIN,
    S_BIAS,
    S_FD,
    S_FREE,
    S_INT,
    S_SEL,
    S_CONTACT,
    S_VLIM,
    SPACE,
    T_J,
    T_LAM,
    TASK,
    TWIST,
)


INTEGRATION_BAND = 0.3  # integrate within 30 % of the desired force (+ 1 N)...
HELD_SHORT_S = 0.2  # [s] ...or at any error once in contact for this long (stiction may hold the force short)
FREE_BELOW_N = 1.0  # [N, N m] force axes sensing less than this are out of contact (fully so below it)
FREE_AFTER_S = 0.1  # [s] ...for this long (fully free after it): the default on an arm of up to 6 joints (ControllerConfig)

# The scratch of each function below (the servo nests them in its own, by size).
SENSE = Layout("sense_wrench scratch")
SN_RS = SENSE.add("R_sensor", SPACE, SPACE)  # the sensor frame in the world
SN_FORCE = SENSE.add("force", SPACE)
SN_MOMENT = SENSE.add("moment", SPACE)
SN_COM = SENSE.add("tool_com_world", SPACE)
SN_D = SENSE.add("lever", SPACE)
SN_WEIGHT = SENSE.add("weight", SPACE)
SENSE_SIZE = SENSE.size

EXTERNAL = Layout("external_force_decoupling scratch")
EX_G = EXTERNAL.add("F_ext_frame", TWIST)  # then _lambda_u_world's scratch
EX_H = EXTERNAL.add("h", TWIST)
EX_U = EXTERNAL.add("u", TWIST)
EX_BU = EXTERNAL.add("Lambda_R_u", TWIST)
EX_BH = EXTERNAL.add("R_h", TWIST)
EX_LF = EXTERNAL.add("Lambda_frame", TWIST, TWIST)
EXTERNAL_SIZE = EXTERNAL.size

FORCE_AXES = Layout("force_axes_decoupling scratch")
FA_NF = FORCE_AXES.add("n_frame", TWIST)
FA_NW = FORCE_AXES.add("n_world", TWIST)
FA_RF = FORCE_AXES.add("rhs", TWIST)
FA_CF = FORCE_AXES.add("c_frame", TWIST)
FA_CW = FORCE_AXES.add("c_world", TWIST)
FA_LIW = FORCE_AXES.add("Lambda_inv_world", TWIST, TWIST)
FA_M = FORCE_AXES.add("system", TWIST, TWIST)
FA_TMP = FORCE_AXES.add("A_inv_JT", 0, TWIST)  # n x 6: the last block, so its offset is the same for every n
FORCE_AXES_FIXED_SIZE = FORCE_AXES.size


def force_axes_scratch_size(n: int) -> int:
    """force_axes_decoupling's scratch for an n-joint arm: the fixed blocks, then A^-1 J^T (n x 6)."""
    return FORCE_AXES_FIXED_SIZE + n * TWIST


@njit(cache=True)
def frame_pose(position, rotation, compliance, origin, Rc):
    """The compliance frame in the world: fixed, or attached to the tool (pose relative to the tool point)."""
    if compliance[C_ATTACHED] != 0.0:
        for i in range(3):
            origin[i] = position[i]
            for j in range(3):
                origin[i] += rotation[i, j] * compliance[C_P + j]
                acc = 0.0
                for k in range(3):
                    acc += rotation[i, k] * compliance[C_R + 3 * k + j]
                Rc[i, j] = acc
    else:
        for i in range(3):
            origin[i] = compliance[C_P + i]
            for j in range(3):
                Rc[i, j] = compliance[C_R + 3 * i + j]


@njit(cache=True)
def sense_wrench(wrench_raw, position, rotation, origin, Rc, state, params, frame_out, world_out, scratch):
    """The wrench the robot applies to the environment.

    frame_out: in the compliance frame's axes, moment about its origin; world_out: world axes,
    moment about the tool point.
    """
    # the sensor (flange) frame in the world from the estimated tool pose: R_s = R R_tf, p_s = p + R p_tf
    Rs = scratch[SN_RS : SN_RS + SPACE * SPACE].reshape((SPACE, SPACE))  # scratch: SENSE_SIZE floats
    for i in range(3):
        for j in range(3):
            Rs[i, j] = rotation[i, 0] * params[P_RTF + j] + rotation[i, 1] * params[P_RTF + 3 + j] + rotation[i, 2] * params[P_RTF + 6 + j]
    m = params[P_TOOLMASS]
    force, moment = scratch[SN_FORCE : SN_FORCE + SPACE], scratch[SN_MOMENT : SN_MOMENT + SPACE]
    c_world, d, weight = scratch[SN_COM : SN_COM + SPACE], scratch[SN_D : SN_D + SPACE], scratch[SN_WEIGHT : SN_WEIGHT + SPACE]
    for i in range(3):
        f_acc, t_acc, c_acc, p_acc = 0.0, 0.0, 0.0, 0.0
        for j in range(3):
            f_acc += Rs[i, j] * (wrench_raw[j] - state[S_BIAS + j])
            t_acc += Rs[i, j] * (wrench_raw[3 + j] - state[S_BIAS + 3 + j])
            c_acc += Rs[i, j] * params[P_TOOLCOM + j]
            p_acc += rotation[i, j] * params[P_PTF + j]
        weight[i] = m * params[P_GRAVITY + i]
        force[i] = f_acc + weight[i]  # robot on environment = flange on tool + the tool's weight
        moment[i] = t_acc
        c_world[i] = c_acc
        d[i] = p_acc  # from the tool point to the sensor origin
    # + the weight's moment about the sensor origin, then move to the tool point: tau_p = tau_s + d x F
    moment[0] += c_world[1] * weight[2] - c_world[2] * weight[1] + d[1] * force[2] - d[2] * force[1]
    moment[1] += c_world[2] * weight[0] - c_world[0] * weight[2] + d[2] * force[0] - d[0] * force[2]
    moment[2] += c_world[0] * weight[1] - c_world[1] * weight[0] + d[0] * force[1] - d[1] * force[0]
    for i in range(3):
        world_out[i], world_out[3 + i] = force[i], moment[i]
        d[i] = position[i] - origin[i]  # and from the frame origin to the tool point
    moment[0] += d[1] * force[2] - d[2] * force[1]
    moment[1] += d[2] * force[0] - d[0] * force[2]
    moment[2] += d[0] * force[1] - d[1] * force[0]
    for i in range(3):
        frame_out[i] = Rc[0, i] * force[0] + Rc[1, i] * force[1] + Rc[2, i] * force[2]
        frame_out[3 + i] = Rc[0, i] * moment[0] + Rc[1, i] * moment[1] + Rc[2, i] * moment[2]


@njit(cache=True)
def _lambda_u_world(Rc, u, h, terms, n_axes, Ru, Lu_world, h_world):
    """Frame-axis vectors u, h to the world (per 3-block rotation Rc); Lu_world = Lambda (R u) on the task rows.

    `Ru` is scratch (6 floats): the tick allocates nothing."""
    for b in range(0, 6, 3):
        for i in range(3):
            Ru[b + i] = Rc[i, 0] * u[b] + Rc[i, 1] * u[b + 1] + Rc[i, 2] * u[b + 2]
            h_world[b + i] = Rc[i, 0] * h[b] + Rc[i, 1] * h[b + 1] + Rc[i, 2] * h[b + 2]
    for r in range(6):
        acc = 0.0
        if r < n_axes:
            for c in range(n_axes):
                acc += terms[T_LAM + TASK * r + c] * Ru[c]
        Lu_world[r] = acc


@njit(cache=True)
def external_force_decoupling(tool_wrench_world, weights, Rc, compliance, terms, task_dim, enabled, out, expected, scratch):
    """Make external forces on position axes act as on independent masses (no cross-coupling).

    An external wrench F_ext at the tool point accelerates the end effector by Lambda^-1 F_ext:
    a lateral push also moves the stiff axes. Adding C = (Lambda M^-1 - I) W F_ext to the
    operational force, with W the position axes' weights and M = diag(Lambda) in the
    compliance frame, makes it M^-1 W F_ext: each position axis yields to its own component
    only, with the inertia it had. F_ext = -(the sensed wrench) (the environment on the robot).
    Writes C (world axes, task rows of Lambda) into out.
    """
    m = task_dim
    g, h, u = scratch[EX_G : EX_G + TWIST], scratch[EX_H : EX_H + TWIST], scratch[EX_U : EX_U + TWIST]  # EXTERNAL_SIZE
    Bu, Bh = scratch[EX_BU : EX_BU + TWIST], scratch[EX_BH : EX_BH + TWIST]
    Lf = scratch[EX_LF : EX_LF + TWIST * TWIST].reshape((TWIST, TWIST))  # Lambda in frame axes (per 3-block rotation), for its diagonal
    u[:] = 0.0
    Lf[:, :] = 0.0
    for b in range(0, 6, 3):  # into the frame: g = -R^T F
        for i in range(3):
            g[b + i] = -(Rc[0, i] * tool_wrench_world[b] + Rc[1, i] * tool_wrench_world[b + 1] + Rc[2, i] * tool_wrench_world[b + 2])
    n_axes = 6 if m == 6 else 3  # rotations only in the full pose task
    for a in range(n_axes):
        ba = 3 * (a // 3)
        ia = a - ba
        for c in range(n_axes):
            bc = 3 * (c // 3)
            ic = c - bc
            acc = 0.0
            for r in range(3):
                for s in range(3):
                    acc += Rc[r, ia] * terms[T_LAM + TASK * (ba + r) + bc + s] * Rc[s, ic]
            Lf[a, c] = acc
    for a in range(6):
        h[a] = weights[a] * g[a] if a < n_axes else 0.0
        if a < n_axes:
            u[a] = h[a] / max(Lf[a, a], 1e-6)
    _lambda_u_world(Rc, u, h, terms, n_axes, g, Bu, Bh)  # back to the world: Lambda R u and R h (g is free now)
    for r in range(6):
        out[r] = Bu[r] - Bh[r] if (r < n_axes and enabled) else 0.0
    for a in range(6):  # only the zero-stiffness axes
        if compliance[C_KP + a] > 0.0:
            u[a], h[a] = 0.0, 0.0
    _lambda_u_world(Rc, u, h, terms, n_axes, g, Bu, Bh)
    for r in range(6):
        expected[r] = Bu[r] if (r < n_axes and enabled) else (Bh[r] if r < n_axes else 0.0)


@njit(cache=True)
def force_axes_decoupling(tool_wrench_world, F_force_frame, weights, Rc, state, params, terms, task_dim, enabled, out, expected,
                          scratch, n_joints, T_AINV):
    """Keep what moves the force axes off the position axes (adds to `out` and `expected`).

    The force axes' commands and the contact's reaction on them leave a net wrench n (all of
    the command in free space, ~0 pressing on a surface). It accelerates the end effector by
    Lambda^-1 n, whose components on the position axes would swing them: a force axis that
    loses its contact would drag the stiff axes along. A wrench C on the position axes alone
    (frame axes; W their weights) with W Lambda^-1 (n + C) = 0 cancels that: C = W c, with
    (W Lambda^-1 W + I - W) c = -W Lambda^-1 n. C has nothing along the force axes, so what
    the arm presses on a surface is what the force loop commands. Pose task only (6 axes).

    Lambda^-1 n is how the arm moves when nothing holds it: it holds only out of contact. In
    contact the surface takes n, and C would push the position axes against it. So C is
    weighted by how free the force axes are: free when they have sensed less than FREE_BELOW_N
    (none from twice that on) for params[P_FREE_AFTER] (a tool resting on a surface senses nothing
    yet either; within that time its contact force has built up). Friction compensation is
    told the same motion (n + C), once the axes are wholly free: a joint the force axis drags
    is unstuck in free space, while no Coulomb push kicks a contact.
    Adds C (world) into `out` and the free motion's wrench into `expected`; `n_joints` is the arm's n,
    `T_AINV` the offset of A^-1 in `terms`, `scratch` force_axes_scratch_size(n) floats.
    """
    if task_dim != 6 or not enabled:
        return
    n_f, n_w, r_f = scratch[FA_NF : FA_NF + TWIST], scratch[FA_NW : FA_NW + TWIST], scratch[FA_RF : FA_RF + TWIST]
    c_f, c_w = scratch[FA_CF : FA_CF + TWIST], scratch[FA_CW : FA_CW + TWIST]
    Li_w = scratch[FA_LIW : FA_LIW + TWIST * TWIST].reshape((TWIST, TWIST))  # Lambda^-1 = J A^-1 J^T, world
    M = scratch[FA_M : FA_M + TWIST * TWIST].reshape((TWIST, TWIST))  # Lambda^-1 in the frame, then the system for c
    tmp = scratch[FA_TMP : FA_TMP + n_joints * TWIST].reshape((n_joints, TWIST))
    sensed_sq, force_axes = 0.0, False
    for b in range(0, 6, 3):  # n in the frame: (1 - w) (-sensed) + the force command
        for i in range(3):
            a = b + i
            g = -(Rc[0, i] * tool_wrench_world[b] + Rc[1, i] * tool_wrench_world[b + 1] + Rc[2, i] * tool_wrench_world[b + 2])
            n_f[a] = (1.0 - weights[a]) * g + F_force_frame[a]
            sensed_sq += ((1.0 - weights[a]) * g) ** 2
            force_axes = force_axes or weights[a] < 1.0
    sensed = np.sqrt(sensed_sq)
    free_for_s = state[S_FREE]  # how long the axes had been free before this tick
    state[S_FREE] = free_for_s + params[P_DT] if (force_axes and sensed < FREE_BELOW_N) else 0.0
    free_after_s = params[P_FREE_AFTER]
    free = min(1.0, max(0.0, 2.0 - sensed / FREE_BELOW_N), free_for_s / free_after_s)
    if free <= 0.0:
        return
    for b in range(0, 6, 3):
        for i in range(3):
            n_w[b + i] = Rc[i, 0] * n_f[b] + Rc[i, 1] * n_f[b + 1] + Rc[i, 2] * n_f[b + 2]
    for j in range(n_joints):  # tmp = A^-1 J^T
        for c in range(6):
            acc = 0.0
            for k in range(n_joints):
                acc += terms[T_AINV + n_joints * j + k] * terms[T_J + n_joints * c + k]
            tmp[j, c] = acc
    for r in range(6):
        for c in range(6):
            acc = 0.0
            for j in range(n_joints):
                acc += terms[T_J + n_joints * r + j] * tmp[j, c]
            Li_w[r, c] = acc
    for a in range(6):  # into the frame, block by block
        ba, ia = 3 * (a // 3), a % 3
        for c in range(6):
            bc, ic = 3 * (c // 3), c % 3
            acc = 0.0
            for r in range(3):
                for s in range(3):
                    acc += Rc[r, ia] * Li_w[ba + r, bc + s] * Rc[s, ic]
            M[a, c] = acc
    for a in range(6):  # r = W Lambda^-1 n, then M = W Lambda^-1 W + I - W
        acc = 0.0
        for c in range(6):
            acc += M[a, c] * n_f[c]
        r_f[a] = -weights[a] * acc
    for a in range(6):
        for c in range(6):
            M[a, c] *= weights[a] * weights[c]
        M[a, a] += 1.0 - weights[a]
    for k in range(6):  # Gaussian elimination with partial pivoting: M c = r
        p = k
        for i in range(k + 1, 6):
            if abs(M[i, k]) > abs(M[p, k]):
                p = i
        if abs(M[p, k]) < 1e-12:
            return  # singular (an axis without inertia): leave the coupling
        if p != k:
            for c in range(6):
                M[k, c], M[p, c] = M[p, c], M[k, c]
            r_f[k], r_f[p] = r_f[p], r_f[k]
        for i in range(k + 1, 6):
            f = M[i, k] / M[k, k]
            for c in range(k, 6):
                M[i, c] -= f * M[k, c]
            r_f[i] -= f * r_f[k]
    for k in range(5, -1, -1):
        acc = r_f[k]
        for c in range(k + 1, 6):
            acc -= M[k, c] * c_f[c]
        c_f[k] = acc / M[k, k]
    for a in range(6):
        c_f[a] *= free * weights[a]
    for b in range(0, 6, 3):
        for i in range(3):
            c_w[b + i] = Rc[i, 0] * c_f[b] + Rc[i, 1] * c_f[b + 1] + Rc[i, 2] * c_f[b + 2]
    # Coulomb compensation takes any push as a direction: it is told n only once the axes are wholly
    # free, fading in over a further free_after_s (a step would be a torque step)
    whole = min(1.0, max(0.0, free_for_s / free_after_s - 1.0))
    for r in range(6):
        out[r] += c_w[r]
        expected[r] += whole * (n_w[r] + c_w[r])


@njit(cache=True)
def update_selection(compliance, state, params, weights):
    """Move each axis's blend toward its target selection (at 1 / switch time per second); C1 weights."""
    rate = params[P_DT] / compliance[C_TSW]
    for i in range(6):
        s = state[S_SEL + i]
        target = compliance[C_SEL + i]
        s = min(target, s + rate) if target > s else max(target, s - rate)
        state[S_SEL + i] = s
        weights[i] = s * s * (3.0 - 2.0 * s)


@njit(cache=True)
def force_commands(velocity_frame, sensed, weights, compliance, state, params, F_star_frame, F_force_frame):
    """Blend the motion command (in F_star_frame on entry) with the force axes' commands, in frame axes."""
    kp, ki, kvf, limit = compliance[C_FKP], compliance[C_FKI], compliance[C_FKV], compliance[C_FLIM]
    k_lim, dt, alpha = params[P_VLIMGAIN], params[P_DT], params[P_VLIMALPHA]
    for i in range(6):
        w = weights[i]
        v = velocity_frame[i]
        v_lim = compliance[C_VLIM + i]
        # the limit watches the velocity through a low-pass (none at alpha = 1): rates estimated from
        # encoder counts step by a count per tick, which is not motion (docs/controller.md)
        v_seen = state[S_VLIM + i] + alpha * (v - state[S_VLIM + i])
        state[S_VLIM + i] = v_seen
        if compliance[C_SEL + i] <= 0.0:  # a force axis: its desired wrench is in effect
            state[S_FD + i] = compliance[C_FD + i]
        desired = state[S_FD + i]
        touching = sensed[i] * desired > 0.0 and abs(sensed[i]) >= FREE_BELOW_N
        # in contact this long, net of the ticks out of it (a chattering contact still counts up)
        contact_s = state[S_CONTACT + i] + dt if touching else max(0.0, state[S_CONTACT + i] - dt)
        # pushed back by a contact past its impact, the axis cannot run away: its velocity limit
        # rests, so that estimated-rate noise (encoder counts while the tool stands on a surface) is
        # not damped at k_lim (measured: 50-130 N m steps at the shoulder and 47 N spikes, program
        # 07, realistic); it acts again the tick the contact is lost, and through an impact
        excess = 0.0
        if v_lim > 0.0 and not (touching and contact_s >= HELD_SHORT_S):
            if v_seen > v_lim:
                excess = v_seen - v_lim
            elif v_seen < -v_lim:
                excess = v_seen + v_lim
        damping = -kvf * v - k_lim * excess  # unit mass: through Lambda, like the motion command
        F_star_frame[i] = w * F_star_frame[i] + (1.0 - w) * damping
        if w >= 1.0:
            F_force_frame[i] = 0.0
            state[S_INT + i] = 0.0
            state[S_CONTACT + i] = 0.0
            continue
        # a force axis, or one blending back to position: the last desired wrench fades with (1 - w)
        error = desired - sensed[i]
        integral = state[S_INT + i]
        # anti-windup: no integration while the axis runs away (contact lost) or while the force is
        # still far from the goal (the approach, where the feed-forward does the work; the rise of a
        # press); but after HELD_SHORT_S in contact a force short of its goal is integrated up however
        # far: joints standing still in contact are held by their stiction, which takes up what the
        # loop adds
        near = abs(error) <= INTEGRATION_BAND * abs(desired) + 1.0
        state[S_CONTACT + i] = contact_s
        if excess == 0.0 and (near or contact_s >= HELD_SHORT_S):
            integral = min(limit, max(-limit, integral + ki * error * dt))
        state[S_INT + i] = integral
        correction = min(limit, max(-limit, kp * error + integral))
        F_force_frame[i] = (1.0 - w) * (desired + correction)
