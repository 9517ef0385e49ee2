"""The servo level as one compiled function (numba): the part that runs every tick.

At 1 kHz the servo's arithmetic is small (a few n x n products) and the cost of
calling numpy 30 times per tick would dominate it, so the servo works on the
flat buffers of `kernel_layout.py` in compiled code, compiled for the arm's
joint count (`servo_kernel_for(n)`). No np.dot / @ here: numba would need
SciPy's BLAS for them.

One tick, with the cached terms and the fresh q, qd:
1. estimate the tool pose (figure 2's estimator) and x_dot = J qd;
2. the unit-mass motion command per axis of the compliance frame (eq. 11),
   with its stiffness, damping and maximum deviation;
3. the force axes' commands and the selection blend (section 9);
4. Gamma = J^T Lambda F* + J^T Fa + Q [qd qd] + g + N^T A qdd_0 + Gamma_obstacles,
   then friction compensation, the joint-rate limit and saturation.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import njit

from cosmos_lang.control.avoidance_kernel import firas_force
from cosmos_lang.control.buffer_layout import Layout
from cosmos_lang.control.compliance_kernel import (
    EXTERNAL_SIZE,
    SENSE_SIZE,
    external_force_decoupling,
    force_axes_decoupling,
    force_commands,
    frame_pose,
    sense_wrench,
    force_axes_scratch_size,
    update_selection,
)
from cosmos_lang.control.kernel_layout import (
    C_DECOUPLE,
    C_DEV,
    C_KP,
    C_KV,
    C_SEL,
    KIND_ATTRACT,
    O_ERR,
    O_F,
    O_POS,
    O_ROT,
    O_SEL,
    O_TAU,
    O_WRENCH,
    O_WRENCH_WORLD,
    P_DECOUPLE,
    P_FRICTION,
    P_H,
    P_KPKV,
    P_KPPOST,
    P_KV,
    P_KVNULL,
    P_NSL,
    P_NSL_ETA,
    P_NSL_MAX,
    P_NSL_RHO0,
    P_QDDAMP,
    P_QDLIM,
    P_QPOST,
    P_TASK,
    P_VS,
    R_A,
    R_KIND,
    R_P,
    R_R,
    R_V,
    R_VMAX,
    R_WMAX,
    S_OFF,
    S_SEL,
    S_TC,
    SPACE,
    T_BASIS,
    T_J,
    TASK,
    TASK_POSE,
    TASK_POSITION,
    TASK_POSITION_AXIS,
    TWIST,
    for_joints,
)
from cosmos_lang.control.so3_kernel import estimate_pose, estimate_scratch_size, log3

# The servo's scratch: each intermediate of a tick has a block of its own, the helpers' scratch is nested
# by size. "frame": axes of the compliance frame; "world": world axes. The blocks whose size does not
# depend on the joint count come first (module constants W_*), then the joint blocks.
def work_layout(n: int) -> Layout:
    """The servo's scratch for an n-joint arm."""
    work = Layout("servo work")
    for name, *shape in (
        ("position", SPACE), ("rotation", SPACE, SPACE),  # the estimated tool pose
        ("velocity", TWIST),  # [v; w] of the tool point
        ("R_d_RT", SPACE, SPACE), ("frame_origin", SPACE), ("frame_rotation", SPACE, SPACE),  # the compliance frame
        ("error_frame", TWIST), ("velocity_frame", TWIST), ("motion_command_frame", TWIST),
        ("error_clipped_world", TWIST), ("attraction_world", TWIST),  # goal attraction
        ("feedforward_frame", TWIST), ("twist_d_frame", TWIST),  # tracking
        ("force_command_frame", TWIST), ("motion_command_world", TWIST), ("force_command_world", TWIST),
        ("force_command_task", TASK), ("decoupling_world", TWIST), ("yielding_world", TWIST), ("force_task_world", TWIST),
        ("sense_wrench scratch", SENSE_SIZE), ("external_force_decoupling scratch", EXTERNAL_SIZE),
        ("qdd_0", n),  # the first joint block: the same offset for every n
        ("tau_motion", n), ("tau_applied", n), ("qd_qd", n * n), ("tau_expected", n), ("qdd_intended", n),
        ("estimate_pose scratch", estimate_scratch_size(n)), ("force_axes_decoupling scratch", force_axes_scratch_size(n)),
    ):  # fmt: skip
        work.add(name, *shape)
    return work


_WORK_ONE = work_layout(1)
(W_POS, W_ROT, W_VEL, W_RE, W_ORIGIN, W_RC, W_EF, W_VF, W_FM, W_ECLIP, W_FW, W_FF, W_VD, W_FFORCE, W_FSTAR_W, W_FFORCE_W,
 W_FFORCE_T, W_DECOUPLING, W_YIELDING, W_FORCE_WORLD, W_SENSE, W_EXTERNAL, W_QDD0) = (
    block.offset for block in _WORK_ONE.blocks[:23])
# The joint blocks after the first, by name: servo_kernel_for binds their offsets.
WORK_JOINT_BLOCKS = ("tau_motion", "tau_applied", "qd_qd", "tau_expected", "qdd_intended", "estimate_pose scratch",
                     "force_axes_decoupling scratch")


def work_size(n: int) -> int:
    return work_layout(n).size


@njit(cache=True)
def _matvec(buf, offset, rows, cols, x, out, accumulate):
    """out (+)= M x, M stored row-major in buf[offset:offset + rows * cols]."""
    for i in range(rows):
        acc = 0.0
        base = offset + i * cols
        for j in range(cols):
            acc += buf[base + j] * x[j]
        out[i] = out[i] + acc if accumulate else acc


@njit(cache=True)
def _to_frame(Rc, world, frame):
    """Both 3-blocks of a 6-vector from world axes to frame axes (R^T v)."""
    for b in range(0, 6, 3):
        for i in range(3):
            frame[b + i] = Rc[0, i] * world[b] + Rc[1, i] * world[b + 1] + Rc[2, i] * world[b + 2]


@njit(cache=True)
def _to_world(Rc, frame, world):
    for b in range(0, 6, 3):
        for i in range(3):
            world[b + i] = Rc[i, 0] * frame[b] + Rc[i, 1] * frame[b + 1] + Rc[i, 2] * frame[b + 2]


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
def _axis_error(rotation, row, terms, error):
    """error[3:6] = the rotation taking the tool axis z to the desired z_d (exact up to 180 degrees)."""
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


@njit(cache=True)
def _task_rows(task, terms, world6, out):
    """The task coordinates of a world 6-vector: all, the position, or position and the 2 axis rotations."""
    for i in range(6):
        out[i] = 0.0
    for i in range(3):
        out[i] = world6[i]
    if task == TASK_POSE:
        for i in range(3, 6):
            out[i] = world6[i]
    elif task == TASK_POSITION_AXIS:
        for r in range(2):
            b = T_BASIS + 3 * r
            out[3 + r] = terms[b] * world6[3] + terms[b + 1] * world6[4] + terms[b + 2] * world6[5]


@lru_cache(maxsize=None)
def servo_kernel_for(n_joints: int):
    """The servo tick compiled for an arm of `n_joints` joints: its buffers' offsets are constants in it.

    numba compiles (and caches, one entry per n) the closure below with the layout's offsets and the
    joint count as literals, so its loops and the pose estimator it calls run as if written for that
    arm (a joint count read at run time costs the PUMA's tick a fifth more, measured). The helpers it
    calls are module functions taking the sizes as arguments: a closure that calls a closure is not
    cached by numba.
    """
    L, work_blocks = for_joints(n_joints), work_layout(n_joints)
    n = n_joints
    O_RAW, O_Q, O_QD, O_OBST = L.O_RAW, L.O_Q, L.O_QD, L.O_OBST
    T_JTL, T_Q, T_G, T_NTA, T_AINV, T_ADIAG, T_QC, T_H = L.T_JTL, L.T_Q, L.T_G, L.T_NTA, L.T_AINV, L.T_ADIAG, L.T_QC, L.T_H
    P_B, P_TC, P_SLEW, P_TAULIM, P_QMIN, P_QMAX, S_TAUPREV = L.P_B, L.P_TC, L.P_SLEW, L.P_TAULIM, L.P_QMIN, L.P_QMAX, L.S_TAUPREV
    P_VSJ = L.P_VSJ
    W_TAU_MOTION, W_TAU_APPLIED, W_PRODUCTS, W_EXPECTED, W_QDD_INTENDED, W_ESTIMATE, W_FORCE_AXES = (
        work_blocks[name].offset for name in WORK_JOINT_BLOCKS)
    W_END = work_blocks.size

    @njit(cache=True)
    def servo_kernel(q, qd, wrench_raw, row, compliance, state, obstacle_torque, terms, params, out, work):
        """One servo tick. Updates `state`, writes `out`; returns True if a torque was clipped at its limit.

        The buffers are laid out for the arm's n joints (`kernel_layout.for_joints(n)`); `work`
        (work_size(n) floats) is scratch space: the tick allocates nothing.
        """
        tau, tau_raw = out[O_TAU : O_TAU + n], out[O_RAW : O_RAW + n]
        error, F = out[O_ERR : O_ERR + TWIST], out[O_F : O_F + TASK]
        kp, kv, ratio = compliance[C_KP : C_KP + TWIST], compliance[C_KV : C_KV + TWIST], params[P_KPKV : P_KPKV + TASK]
        task = int(params[P_TASK])
        position, rotation = work[W_POS : W_POS + SPACE], work[W_ROT : W_ROT + SPACE * SPACE].reshape((SPACE, SPACE))
        estimate_pose(q, terms, position, rotation, work[W_ESTIMATE:W_FORCE_AXES], n, T_QC, T_H)
        for i in range(n):
            out[O_Q + i], out[O_QD + i] = q[i], qd[i]
        for i in range(3):
            out[O_POS + i] = position[i]
            for j in range(3):
                out[O_ROT + 3 * i + j] = rotation[i, j]
        velocity = work[W_VEL : W_VEL + TWIST]  # [v; w] of the tool point: fresh rates, cached Jacobian
        _matvec(terms, T_J, TWIST, n, qd, velocity, False)

        # 1. pose error (world), R_d R^T's rotation vector exact up to 180 degrees
        for i in range(3):
            error[i] = row[R_P + i] - position[i]
        R_e = work[W_RE : W_RE + SPACE * SPACE].reshape((SPACE, SPACE))
        for i in range(3):
            for j in range(3):
                R_e[i, j] = row[R_R + 3 * i] * rotation[j, 0] + row[R_R + 3 * i + 1] * rotation[j, 1] + row[R_R + 3 * i + 2] * rotation[j, 2]
        log3(R_e, error[SPACE:TWIST])
        if task == TASK_POSITION_AXIS:
            _axis_error(rotation, row, terms, error)

        # 2. the unit-mass motion command in the compliance frame's axes (eq. 11, per-axis gains there)
        origin, Rc = work[W_ORIGIN : W_ORIGIN + SPACE], work[W_RC : W_RC + SPACE * SPACE].reshape((SPACE, SPACE))
        frame_pose(position, rotation, compliance, origin, Rc)
        e_f, v_f, F_m = work[W_EF : W_EF + TWIST], work[W_VF : W_VF + TWIST], work[W_FM : W_FM + TWIST]
        _to_frame(Rc, error, e_f)
        _to_frame(Rc, velocity, v_f)
        for i in range(6):
            e_f[i] += state[S_OFF + i]  # a setpoint re-synchronised when the axis left force control
            if state[S_SEL + i] <= 0.0 and compliance[C_SEL + i] <= 0.0:
                state[S_OFF + i] -= e_f[i]  # fully force-controlled: the position setpoint follows the pose
                e_f[i] = 0.0
            limit = compliance[C_DEV + i]
            e_f[i] = min(limit, max(-limit, e_f[i]))
        if row[R_KIND] == KIND_ATTRACT:
            e_clip, F_w = work[W_ECLIP : W_ECLIP + TWIST], work[W_FW : W_FW + TWIST]
            _to_world(Rc, e_f, e_clip)
            _attract(e_clip, velocity, 0, ratio, params[P_KV : P_KV + TASK], row[R_VMAX], F_w)
            _attract(e_clip, velocity, 3, ratio, params[P_KV : P_KV + TASK], row[R_WMAX], F_w)
            _to_frame(Rc, F_w, F_m)
        else:
            feedforward, v_d = work[W_FF : W_FF + TWIST], work[W_VD : W_VD + TWIST]
            _to_frame(Rc, row[R_A : R_A + TWIST], feedforward)
            _to_frame(Rc, row[R_V : R_V + TWIST], v_d)
            for i in range(6):
                F_m[i] = feedforward[i] + kv[i] * (v_d[i] - v_f[i]) + kp[i] * e_f[i]

        # 3. force axes and the selection blend (section 9)
        sensed, weights, F_force = out[O_WRENCH : O_WRENCH + TWIST], out[O_SEL : O_SEL + TWIST], work[W_FFORCE : W_FFORCE + TWIST]
        tool_wrench = out[O_WRENCH_WORLD : O_WRENCH_WORLD + TWIST]  # robot on environment, world axes, about the tool point
        sense_wrench(wrench_raw, position, rotation, origin, Rc, state, params, sensed, tool_wrench, work[W_SENSE : W_SENSE + SENSE_SIZE])
        update_selection(compliance, state, params, weights)
        force_commands(v_f, sensed, weights, compliance, state, params, F_m, F_force)
        F_star_w, F_force_w = work[W_FSTAR_W : W_FSTAR_W + TWIST], work[W_FFORCE_W : W_FFORCE_W + TWIST]
        F_force_task = work[W_FFORCE_T : W_FFORCE_T + TASK]
        _to_world(Rc, F_m, F_star_w)
        _to_world(Rc, F_force, F_force_w)
        # external forces on position axes act on each axis alone (and are what position axes yield to)
        decoupling, yielding = work[W_DECOUPLING : W_DECOUPLING + TWIST], work[W_YIELDING : W_YIELDING + TWIST]
        task_dim = 6 if task == TASK_POSE else (3 if task == TASK_POSITION else 5)
        enabled = params[P_DECOUPLE] != 0.0 and compliance[C_DECOUPLE] != 0.0
        scratch = work[W_EXTERNAL : W_EXTERNAL + EXTERNAL_SIZE]
        external_force_decoupling(tool_wrench, weights, Rc, compliance, terms, task_dim, enabled, decoupling, yielding, scratch)
        scratch = work[W_FORCE_AXES:W_END]
        force_axes_decoupling(tool_wrench, F_force, weights, Rc, state, params, terms, task_dim, enabled, decoupling, yielding, scratch,
                              n, T_AINV)
        _task_rows(task, terms, F_star_w, F)
        for i in range(6):
            F_force_w[i] += decoupling[i]
        _task_rows(task, terms, F_force_w, F_force_task)

        # 4. torques. Section 7: the remaining freedom damps joint motion and pulls to the posture.
        qdd_0 = work[W_QDD0 : W_QDD0 + n]
        limits, rho0, eta, most = params[P_NSL] != 0.0, params[P_NSL_RHO0], params[P_NSL_ETA], params[P_NSL_MAX]
        for i in range(n):
            qdd_0[i] = -params[P_KVNULL] * qd[i] + params[P_KPPOST] * (params[P_QPOST + i] - q[i])
            if limits:  # eq. (47)'s potential in joint space, as an acceleration in the null space, bounded
                push = firas_force(q[i] - params[P_QMIN + i], rho0, eta) - firas_force(params[P_QMAX + i] - q[i], rho0, eta)
                qdd_0[i] += min(most, max(-most, push))
        tau_motion = work[W_TAU_MOTION : W_TAU_MOTION + n]
        _matvec(terms, T_JTL, n, TASK, F, tau_motion, False)  # J^T Lambda F*            (eqs. 10, 11)
        _matvec(terms, T_NTA, n, n, qdd_0, tau_motion, True)  # + N^T Gamma_0          (section 7)
        # + J^T Fa: J_task^T F = J_tool^T [F_lin; B^T F_B] for the axis task, J_tool rows otherwise
        force_world = work[W_FORCE_WORLD : W_FORCE_WORLD + TWIST]
        force_world[:] = 0.0
        for i in range(3):
            force_world[i] = F_force_task[i]
        if task == TASK_POSE:
            for i in range(3, 6):
                force_world[i] = F_force_task[i]
        elif task == TASK_POSITION_AXIS:
            for c in range(3):
                force_world[3 + c] = terms[T_BASIS + c] * F_force_task[3] + terms[T_BASIS + 3 + c] * F_force_task[4]
        tau_applied = work[W_TAU_APPLIED : W_TAU_APPLIED + n]  # torques that need not move the arm: contact forces, repulsion
        for j in range(n):
            acc = 0.0
            for r in range(6):
                acc += terms[T_J + n * r + j] * force_world[r]
            tau_applied[j] = acc + obstacle_torque[j]
            out[O_OBST + j] = obstacle_torque[j]
        products = work[W_PRODUCTS : W_PRODUCTS + n * n]
        for j in range(n):
            for k in range(n):
                products[n * j + k] = qd[j] * qd[k]
        _matvec(terms, T_Q, n, n * n, products, tau_raw, False)  # J^T mu + N^T b  (eqs. 7, 13, 15)
        for i in range(n):
            tau_raw[i] += tau_motion[i] + tau_applied[i] + terms[T_G + i]  # + J^T p + N^T g

        if params[P_FRICTION] != 0.0:
            # Model-based friction compensation: viscous B G^2 qd plus Coulomb Tc tanh(u / v_s). Dry
            # friction opposes the motion about to happen: a joint at rest is held by stiction until
            # its torque exceeds Tc. So the Coulomb term acts along the rate predicted a short horizon
            # ahead, u = qd + h qdd*, with qdd* = A^-1 (the motion torque, the repulsion, and the sensed
            # external wrench on the position axes, which they are to yield to): along qd for a joint
            # in steady motion, along qdd* for one being started (by the task or by a push), ~0 for a
            # joint meant to stay (stiction then helps). Force axes are left out: pressing on a table
            # moves nothing, and a Coulomb term along the force command would add a +-Tc push to it.
            expected = work[W_EXPECTED : W_EXPECTED + n]
            for j in range(n):
                acc = 0.0
                for r in range(6):
                    acc += terms[T_J + n * r + j] * yielding[r]
                expected[j] = tau_motion[j] + obstacle_torque[j] + acc
            qdd_intended = work[W_QDD_INTENDED : W_QDD_INTENDED + n]
            _matvec(terms, T_AINV, n, n, expected, qdd_intended, False)
            vs = params[P_VS]
            for i in range(n):
                # a smooth friction (a joint with its own v_s) depends on the rate the joint has: no stiction to
                # break away from, so no look-ahead
                u = qd[i] + (0.0 if params[P_VSJ + i] > 0.0 else params[P_H]) * qdd_intended[i]
                # The term moves towards Tc tanh(u / v_s) by at most the slew per tick, or by as much as
                # the rest of the command moved in this tick: a smooth command stays smooth, and a
                # command that steps anyway (a setpoint step) is not held back by stiction.
                # a joint's own smoothing (a smooth friction model's width) if it has one, else the global v_s
                target = params[P_TC + i] * math.tanh(u / max(vs, params[P_VSJ + i]))
                change = target - state[S_TC + i]
                slew = max(params[P_SLEW + i], abs(tau_raw[i] - state[S_TAUPREV + i]))
                state[S_TAUPREV + i] = tau_raw[i]
                if abs(change) > slew:
                    state[S_TC + i] += slew if change > 0.0 else -slew
                else:  # within reach (always, unslewed); also what a state that is not finite comes back to
                    state[S_TC + i] = target
                tau_raw[i] += params[P_B + i] * qd[i] + state[S_TC + i]
        limit, damping = params[P_QDLIM], params[P_QDDAMP]
        for i in range(n):
            excess = abs(qd[i]) - limit
            if excess > 0.0:
                tau_raw[i] -= damping * terms[T_ADIAG + i] * excess * (1.0 if qd[i] > 0.0 else -1.0)

        saturated = False
        for i in range(n):
            lim = params[P_TAULIM + i]
            value = tau_raw[i]
            if value > lim:
                value, saturated = lim, True
            elif value < -lim:
                value, saturated = -lim, True
            tau[i] = value
        return saturated

    return servo_kernel


def servo_kernel(q, qd, wrench_raw, row, compliance, state, obstacle_torque, terms, params, out, work) -> bool:
    """`servo_kernel_for(len(q))` on these buffers: for tests and tools (the runtime binds the compiled tick once)."""
    return servo_kernel_for(len(q))(q, qd, wrench_raw, row, compliance, state, obstacle_torque, terms, params, out, work)
