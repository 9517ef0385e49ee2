"""Layouts of the flat float64 buffers the compiled kernels exchange.

Every buffer is a 1-D C-contiguous float64 array; matrices are row-major.
The blocks are placed by `buffer_layout.Layout` from the named sizes below.
The arm's joint count n is one of them: `for_joints(n)` gives the layouts of
an n-joint arm (`JointLayout`). In each buffer the blocks whose size does
not depend on n come first, so their offsets are the same for every arm
and are module constants here (T_BASIS, P_KP, S_SEL, O_ERR, ...); the first
n-sized block starts at a fixed offset too (T_J, P_QPOST, S_TC, O_TAU). The
offsets of the later n-sized blocks are the `JointLayout`'s attributes: the
servo is compiled per n with them as constants (servo_kernel.servo_kernel_for),
the parameter kernel reads them from the layout's `offsets` array (int64) at
the indices I_* below. Python code builds the buffers with the offsets and
the kernels read them.

- terms, from the parameter level: tool-axis basis (2x3); for the pose
  estimator the tool position (3) and rotation (3x3) where they were
  evaluated; Lambda (task rows, padded to 6x6; for the position task in world
  translation axes); then J_tool (6 x n), J^T Lambda (n x m, padded to n x 6),
  Q (n x n^2), g (n), N^T A (n x n), A^-1 (n x n), diag A (n), q where they
  were evaluated (n), the position Hessian (3 x n x n).
- params, constant for a controller: gains, null space, the Coulomb term's
  smoothing and horizon, limits, task mode, servo period, the tool's inertial
  data for weight compensation, the force axes' velocity-limit gain and the
  coefficient of the low-pass their limits watch the velocity through; then
  per joint the posture, viscous and Coulomb friction, the Coulomb term's slew
  per tick, the torque limit and the joint's limits (for the null space's
  joint-limit potential, switched and shaped by three scalars before them).
- row (ROW_SIZE), the motion setpoint of one tick: x_d (3), R_d (3x3),
  [v_d; w_d] (6), [a_d; alpha_d] (6), kind (track or attract), v_max, w_max.
- compliance (COMPLIANCE_SIZE), constant within a segment: the compliance
  frame (position, rotation, attached-to-tool flag), per axis the target
  selection (1 position, 0 force), stiffness, damping, maximum deviation,
  desired wrench and velocity limit; the force-loop gains; the switch time;
  whether sensed external forces are decoupled on the position axes.
- state, owned by the runtime, updated by the servo: per axis the selection
  blend, the force integrator, the setpoint offset and the desired wrench in
  effect (it fades with the blend when an axis returns to position control);
  the sensor bias (sensor frame); how long the force axes have sensed no
  contact [s]; per axis how long a force axis has been pushing against
  something (sensing at least 1 N in the sense of its desired wrench), net of
  the ticks it has not [s]; per axis the low-passed velocity the force axes'
  limits watch (frame axes); then per joint the Coulomb compensation in effect
  and the last tick's torque before friction compensation (the Coulomb term's
  change per tick is limited by both) [N m].
- out, one complete log line of a tick: error, F* (task coordinates), tool
  position and rotation, sensed wrench (compliance frame), selection weights,
  sensed wrench (world axes, moment about the tool point); then tau, tau
  before saturation, q, qd, obstacle torque.

The runtime relies on two orders (tests/control/test_kernel_layout.py): the
fixed-size blocks of out before its joint blocks, a_d right after v_d.
"""

from dataclasses import dataclass, fields
from functools import lru_cache

import numpy as np

from cosmos_lang.control.buffer_layout import Layout

SPACE = 3  # a point or a direction in the world
TWIST = 2 * SPACE  # [linear; angular]: a twist, a wrench, a pose error; the axes of a compliance frame
TASK = TWIST  # m of the largest task, the pose; the position (3) and position_axis (5) tasks use the first m
AXIS_ROWS = 2  # position_axis: the two rotations normal to the tool axis


def _terms(n: int) -> Layout:
    terms = Layout("terms")
    terms.add("axis_basis", AXIS_ROWS, SPACE)
    terms.add("p_c", SPACE)
    terms.add("R_c", SPACE, SPACE)
    terms.add("Lambda", TASK, TASK)
    terms.add("J_tool", TWIST, n)  # the first joint block: its offset is the same for every n
    terms.add("JT_Lambda", n, TASK)
    terms.add("Q", n, n * n)
    terms.add("g", n)
    terms.add("NT_A", n, n)
    terms.add("A_inv", n, n)
    terms.add("A_diag", n)
    terms.add("q_c", n)
    terms.add("position_hessian", SPACE, n, n)
    return terms


def _params(n: int) -> Layout:
    params = Layout("params")
    for name, *shape in (
        ("kp", TASK), ("kv", TASK), ("kp_over_kv", TASK), ("kv_null",), ("kp_posture",), ("coulomb_smoothing",),
        ("coulomb_horizon",), ("joint_rate_limit",), ("joint_rate_damping",), ("friction_compensation",), ("task",),
        ("dt",), ("tool_mass",), ("tool_com_flange", SPACE), ("R_tool_flange", SPACE, SPACE), ("p_tool_flange", SPACE),
        ("gravity", SPACE), ("velocity_limit_gain",), ("external_force_decoupling",),
        ("velocity_limit_alpha",),  # the low-pass the velocity limits watch through (1: none)
        ("null_space_limits",), ("null_space_limit_rho0",), ("null_space_limit_eta",),  # the null space's joint limits
        ("null_space_limit_max",),  # [rad/s^2] ... and the most they pull with (at a limit the potential is unbounded)
        ("force_free_after",),  # [s] force axes sensing nothing this long are out of contact (ControllerConfig)
        ("q_posture", n), ("viscous", n), ("coulomb", n),
        ("coulomb_slew", n),  # [N m per tick]
        ("torque_limit", n), ("q_min", n), ("q_max", n),
        ("coulomb_smoothing_joint", n),  # [rad/s] a joint's own v_s (a smooth friction model's), 0: the global one
    ):  # fmt: skip
        params.add(name, *shape)
    return params


def _state(n: int) -> Layout:
    state = Layout("state")
    for name, *shape in (
        ("selection_blend", TWIST), ("force_integral", TWIST), ("setpoint_offset", TWIST), ("sensor_bias", TWIST),
        ("wrench_d_in_effect", TWIST), ("free_for_s",),
        ("in_contact_for_s", TWIST),  # [s] per axis: a force axis pushing against something, net time
        ("limit_velocity", TWIST),  # [m/s, rad/s] frame axes: the velocity the limits watch (low-passed)
        ("coulomb_in_effect", n),  # [N m]
        ("tau_before_friction", n),  # [N m], the last tick's
    ):  # fmt: skip
        state.add(name, *shape)
    return state


def _out(n: int) -> Layout:
    out = Layout("out")
    for name, *shape in (
        ("error", TWIST), ("F_star", TASK), ("position", SPACE), ("rotation", SPACE, SPACE), ("wrench_frame", TWIST),
        ("selection", TWIST), ("wrench_world", TWIST),
        ("tau", n), ("tau_unsaturated", n), ("q", n), ("qd", n), ("obstacle_torque", n),
    ):  # fmt: skip
        out.add(name, *shape)
    return out


# The offsets that are the same for every n (the layouts of a 1-joint arm give them; the tests check n = 1..9).
_ONE = {"T": _terms(1), "P": _params(1), "S": _state(1), "O": _out(1)}
T_BASIS, T_PC, T_RC, T_LAM, T_J = (_ONE["T"][b].offset for b in ("axis_basis", "p_c", "R_c", "Lambda", "J_tool"))
(P_KP, P_KV, P_KPKV, P_KVNULL, P_KPPOST, P_VS, P_H, P_QDLIM, P_QDDAMP, P_FRICTION, P_TASK, P_DT, P_TOOLMASS, P_TOOLCOM,
 P_RTF, P_PTF, P_GRAVITY, P_VLIMGAIN, P_DECOUPLE, P_VLIMALPHA, P_QPOST) = (
    _ONE["P"][b].offset for b in ("kp", "kv", "kp_over_kv", "kv_null", "kp_posture", "coulomb_smoothing", "coulomb_horizon",
                                  "joint_rate_limit", "joint_rate_damping", "friction_compensation", "task", "dt",
                                  "tool_mass", "tool_com_flange", "R_tool_flange", "p_tool_flange", "gravity",
                                  "velocity_limit_gain", "external_force_decoupling", "velocity_limit_alpha", "q_posture"))
P_NSL, P_NSL_RHO0, P_NSL_ETA, P_NSL_MAX, P_FREE_AFTER = (
    _ONE["P"][b].offset for b in ("null_space_limits", "null_space_limit_rho0", "null_space_limit_eta", "null_space_limit_max",
                                  "force_free_after"))
S_SEL, S_INT, S_OFF, S_BIAS, S_FD, S_FREE, S_CONTACT, S_VLIM, S_TC = (
    _ONE["S"][b].offset for b in ("selection_blend", "force_integral", "setpoint_offset", "sensor_bias", "wrench_d_in_effect",
                                  "free_for_s", "in_contact_for_s", "limit_velocity", "coulomb_in_effect"))
O_ERR, O_F, O_POS, O_ROT, O_WRENCH, O_SEL, O_WRENCH_WORLD, O_TAU = (
    _ONE["O"][b].offset for b in ("error", "F_star", "position", "rotation", "wrench_frame", "selection", "wrench_world", "tau"))

ROW = Layout("row")
R_P = ROW.add("x_d", SPACE)
R_R = ROW.add("R_d", SPACE, SPACE)
R_V = ROW.add("twist_d", TWIST)
R_A = ROW.add("accel_d", TWIST)
R_KIND = ROW.add("kind")
R_VMAX = ROW.add("v_max")
R_WMAX = ROW.add("w_max")
ROW_SIZE = ROW.size
KIND_TRACK, KIND_ATTRACT = 0, 1

COMPLIANCE = Layout("compliance")
C_P = COMPLIANCE.add("frame_position", SPACE)
C_R = COMPLIANCE.add("frame_rotation", SPACE, SPACE)
C_ATTACHED = COMPLIANCE.add("attached_to_tool")
C_SEL = COMPLIANCE.add("selection", TWIST)
C_KP = COMPLIANCE.add("kp", TWIST)
C_KV = COMPLIANCE.add("kv", TWIST)
C_DEV = COMPLIANCE.add("max_deviation", TWIST)
C_FD = COMPLIANCE.add("wrench_d", TWIST)
C_VLIM = COMPLIANCE.add("velocity_limit", TWIST)
C_FKP = COMPLIANCE.add("force_kp")
C_FKI = COMPLIANCE.add("force_ki")
C_FKV = COMPLIANCE.add("force_kv")
C_FLIM = COMPLIANCE.add("pi_limit")
C_TSW = COMPLIANCE.add("switch_time")
C_DECOUPLE = COMPLIANCE.add("decouple_external")
COMPLIANCE_SIZE = COMPLIANCE.size

TASK_POSE, TASK_POSITION, TASK_POSITION_AXIS = 0, 1, 2


@dataclass(frozen=True)
class JointLayout:
    """The buffers of an n-joint arm: the layouts, their sizes, and the offsets that depend on n."""

    n: int
    TERMS: Layout
    PARAMS: Layout
    STATE: Layout
    OUT: Layout
    T_JTL: int
    T_Q: int
    T_G: int
    T_NTA: int
    T_AINV: int
    T_ADIAG: int
    T_QC: int
    T_H: int
    P_B: int
    P_TC: int
    P_SLEW: int
    P_TAULIM: int
    P_QMIN: int
    P_QMAX: int
    P_VSJ: int
    S_TAUPREV: int
    O_RAW: int
    O_Q: int
    O_QD: int
    O_OBST: int
    TERMS_SIZE: int = 0  # the buffers' lengths (filled in from the layouts)
    PARAMS_SIZE: int = 0
    STATE_SIZE: int = 0
    OUT_SIZE: int = 0

    def __post_init__(self) -> None:
        for name, layout in (("TERMS_SIZE", self.TERMS), ("PARAMS_SIZE", self.PARAMS), ("STATE_SIZE", self.STATE), ("OUT_SIZE", self.OUT)):
            object.__setattr__(self, name, layout.size)

    @property
    def offsets(self) -> np.ndarray:
        """(len(KERNEL_OFFSETS),) int64: n and the n-dependent offsets at the indices I_*, what the parameter kernel
        reads (a new array; the servo is compiled with them as constants, servo_kernel.servo_kernel_for)."""
        return np.array([getattr(self, name) for name in KERNEL_OFFSETS], dtype=np.int64)


# What the kernels' `offsets` array holds, in order; the index constants I_<name> below are generated from it.
KERNEL_OFFSETS = tuple(f.name for f in fields(JointLayout) if f.name == "n" or (f.name[:2] in ("T_", "P_", "S_", "O_") and not f.name.endswith("SIZE")))
I_N, I_T_JTL, I_T_Q, I_T_G, I_T_NTA, I_T_AINV, I_T_ADIAG, I_T_QC, I_T_H, I_P_B, I_P_TC, I_P_SLEW, I_P_TAULIM, I_P_QMIN, \
    I_P_QMAX, I_P_VSJ, I_S_TAUPREV, I_O_RAW, I_O_Q, I_O_QD, I_O_OBST = range(len(KERNEL_OFFSETS))


@lru_cache(maxsize=None)
def for_joints(n: int) -> JointLayout:
    """The layouts of an arm of `n` joints (n >= 1)."""
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"an arm has at least one joint, got {n!r}")
    terms, params, state, out = _terms(n), _params(n), _state(n), _out(n)
    return JointLayout(
        n, terms, params, state, out,
        *(terms[b].offset for b in ("JT_Lambda", "Q", "g", "NT_A", "A_inv", "A_diag", "q_c", "position_hessian")),
        *(params[b].offset for b in ("viscous", "coulomb", "coulomb_slew", "torque_limit", "q_min", "q_max",
                                     "coulomb_smoothing_joint")),
        state["tau_before_friction"].offset,
        *(out[b].offset for b in ("tau_unsaturated", "q", "qd", "obstacle_torque")),
    )  # fmt: skip


MAX_JOINTS_SEARCHED = 64


def joints_of_terms(size: int) -> int:
    """The n whose terms buffer has `size` floats (the size grows with n, so there is at most one)."""
    for n in range(1, MAX_JOINTS_SEARCHED + 1):
        if for_joints(n).TERMS_SIZE == size:
            return n
    raise ValueError(f"no arm of up to {MAX_JOINTS_SEARCHED} joints has a terms buffer of {size} floats")
