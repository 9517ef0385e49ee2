"""Random servo ticks for the kernel-against-reference tests, and the kernel run inside guard bands.

A case is a set of discrete choices (which branch of the control law: task kind, setpoint kind,
frame, selection, blend, contact, friction, decoupling...) drawn by Hypothesis, so that a failure
shrinks to the branch that broke, and a seed for the continuous values (configuration, rates,
setpoint, gains, state), drawn with numpy as in test_parameter_kernel.py.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from hypothesis import strategies as st

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.osc import OperationalSpaceController, setpoint_row
from cosmos_lang.control.servo_kernel import servo_kernel, work_size
from cosmos_lang.geometry import Pose
from cosmos_lang.geometry.rotations import exp_so3
from cosmos_lang.robot import Arm, Puma560
from cosmos_lang.robot.params import built_in_params_path, load_arm_params
from cosmos_lang.setpoints import CartesianSample, ControllerConfig, GoalAttraction, NullSpaceGains, TaskSpace
from cosmos_lang.setpoints.compliance import Compliance, ForceGains

ARM = Puma560("peg")
# The arms the kernels are checked on: the PUMA (6 joints) and the Panda (7, a null space), by name.
ARMS = {"puma": ARM, "panda": Arm("peg", load_arm_params(built_in_params_path("panda")))}
POSTURE_DEG = {"puma": [10, 40, -150, 5, 30, 0], "panda": [5, -40, 10, -130, 5, 95, 40]}
MAX_ANGLE = np.pi - 0.01  # the rotation-vector error near 180 degrees picks one of two opposite axes: kept away


@dataclass(frozen=True)
class Choices:
    task: TaskSpace = TaskSpace.POSE
    attract: bool = False  # goal attraction (velocity saturation) instead of trajectory tracking
    saturate: bool = False  # attraction: a speed limit below the commanded speed
    attached: bool = False  # the compliance frame on the tool, else fixed in the world
    force_axes: tuple[bool, ...] = (False,) * 6
    compliant: tuple[bool, ...] = (False,) * 6  # position axes of zero stiffness
    mid_blend: bool = False  # the selection blend between its old and new value (a switch under way)
    contact: str = "free"  # "free" (nothing but noise sensed), "pushed" (a wrench of some 10 N)
    friction: bool = True
    slew: bool = False  # the Coulomb term slew-limited (ControllerConfig.coulomb_slew_1_s)
    decouple: bool = True  # the controller's external_force_decoupling
    decouple_here: bool = True  # the compliance's decouple_external
    fast: bool = False  # joint rates up to 4 rad/s, beyond the 3 rad/s limit
    obstacles: bool = False  # an obstacle torque
    limit_filter: bool = False  # the velocity limits watch a low-passed velocity (ControllerConfig.velocity_limit_filter_hz)
    arm: str = "puma"  # a key of ARMS


choices = st.builds(
    Choices,
    task=st.sampled_from(list(TaskSpace)),
    attract=st.booleans(),
    saturate=st.booleans(),
    attached=st.booleans(),
    force_axes=st.tuples(*[st.booleans()] * 6),
    compliant=st.tuples(*[st.booleans()] * 6),
    mid_blend=st.booleans(),
    contact=st.sampled_from(["free", "pushed"]),
    friction=st.booleans(),
    slew=st.booleans(),
    decouple=st.booleans(),
    decouple_here=st.booleans(),
    fast=st.booleans(),
    obstacles=st.booleans(),
    limit_filter=st.booleans(),
    arm=st.sampled_from(sorted(ARMS)),
)
seeds = st.integers(0, 2**32 - 1)


@functools.lru_cache(maxsize=None)
def controller(task: TaskSpace, friction: bool, decouple: bool, slew: bool = False,
               limit_filter: bool = False, arm: str = "puma") -> OperationalSpaceController:
    posture = NullSpaceGains(kv_1_s=10.0, kp_1_s2=20.0, q_posture_rad=tuple(np.radians(POSTURE_DEG[arm])))
    config = ControllerConfig(
        task=task, friction_compensation=friction, external_force_decoupling=decouple, null_space=posture,
        coulomb_slew_1_s=5.0 if slew else None, velocity_limit_filter_hz=10.0 if limit_filter else None,
    )  # fmt: skip
    return OperationalSpaceController(ARMS[arm], config)


@dataclass(frozen=True)
class TickInputs:
    """The servo kernel's arguments (but its output and scratch), for one tick."""

    q: np.ndarray
    qd: np.ndarray
    wrench_raw: np.ndarray
    row: np.ndarray
    compliance: np.ndarray
    state: np.ndarray
    obstacle_torque: np.ndarray
    terms: np.ndarray
    params: np.ndarray

    @property
    def n(self) -> int:
        return len(self.q)


def _rotation(rng, angle_max: float) -> np.ndarray:
    axis = rng.normal(size=3)
    return exp_so3(axis / np.linalg.norm(axis) * rng.uniform(0.0, angle_max))


def make_tick(c: Choices, seed: int) -> TickInputs:
    """One tick's inputs; q_c anywhere within the joint limits (singular blends included)."""
    rng = np.random.default_rng(seed)
    ctl = controller(c.task, c.friction, c.decouple, c.slew, c.limit_filter, c.arm)
    arm = ctl.arm
    n = arm.dof
    q_c = rng.uniform(arm.q_min, arm.q_max)
    terms = ctl.evaluate_parameters(q_c)
    q = q_c + rng.uniform(-0.03, 0.03, n)  # the estimator between two parameter evaluations
    qd = rng.uniform(-4.0, 4.0, n) if c.fast else rng.uniform(-1.0, 1.0, n)
    T = arm.tool_pose(q_c)
    R_d = _rotation(rng, MAX_ANGLE) @ T[:3, :3]
    x_d = T[:3, 3] + rng.uniform(-0.05, 0.05, 3)
    if c.attract:
        v_max, w_max = (0.002, 0.005) if c.saturate else (5.0, 20.0)
        setpoint = GoalAttraction(Pose.from_matrix(np.block([[R_d, x_d[:, None]], [np.zeros((1, 3)), 1.0]])), v_max, w_max)
    else:
        setpoint = CartesianSample(x_d, R_d, rng.normal(size=6) * 0.2, rng.normal(size=6))
    frame_T = np.eye(4)
    frame_T[:3, :3], frame_T[:3, 3] = _rotation(rng, np.pi), rng.uniform(-0.3, 0.3, 3) + (0.0 if c.attached else T[:3, 3])
    stiffness = np.where(c.compliant, 0.0, rng.uniform(10.0, 400.0, 6))
    compliance = Compliance(
        frame=Pose.from_matrix(frame_T),
        attached_to_tool=c.attached,
        force_axes=c.force_axes,
        wrench_N=tuple(rng.uniform(-20.0, 20.0, 6)),
        stiffness_1_s2=tuple(stiffness),
        damping_1_s=tuple(rng.uniform(0.0, 40.0, 6)),
        max_deviation=tuple(np.where(rng.random(6) < 0.3, rng.uniform(0.001, 0.02, 6), np.inf)),
        velocity_limit=tuple(rng.uniform(0.01, 0.5, 6)),
        force_gains=ForceGains(kp=rng.uniform(0, 2), ki_1_s=rng.uniform(0, 50), kv_1_s=rng.uniform(0, 30), pi_limit_N=rng.uniform(1, 50)),
        switch_time_s=rng.uniform(0.01, 0.2),
        decouple_external=c.decouple_here,
    )
    crow = ctl.compliance_row(compliance)
    state = ctl.new_state(compliance)
    if c.mid_blend:  # from the other selection toward this one, part of the way
        state[K.S_SEL : K.S_SEL + 6] = np.where(rng.random(6) < 0.5, rng.uniform(0.0, 1.0, 6), 1.0 - state[K.S_SEL : K.S_SEL + 6])
    state[K.S_INT : K.S_INT + 6] = rng.uniform(-5.0, 5.0, 6)
    state[K.S_OFF : K.S_OFF + 6] = rng.uniform(-0.01, 0.01, 6)
    state[K.S_BIAS : K.S_BIAS + 6] = rng.uniform(-0.5, 0.5, 6)
    state[K.S_FD : K.S_FD + 6] = rng.uniform(-10.0, 10.0, 6)
    state[K.S_FREE] = rng.uniform(0.0, 0.3)  # across both of the free-space ramps (0.1 s each)
    state[K.S_VLIM : K.S_VLIM + 6] = rng.uniform(-0.6, 0.6, 6)
    coulomb_Nm = np.array([link.coulomb_Nm for link in ctl.arm.params.links])
    state[K.S_TC : K.S_TC + n] = rng.uniform(-1.2, 1.2, n) * coulomb_Nm  # settled, on its way, or beyond a new target
    S_TAUPREV = ctl.layout.S_TAUPREV
    state[S_TAUPREV : S_TAUPREV + n] = rng.uniform(-30.0, 30.0, n)  # the command moved a little or a lot since
    noise = np.concatenate([rng.uniform(-0.2, 0.2, 3), rng.uniform(-0.02, 0.02, 3)])
    if c.contact == "pushed":
        noise = np.concatenate([rng.uniform(-20.0, 20.0, 3), rng.uniform(-2.0, 2.0, 3)])
    wrench_raw = ctl.static_wrench(terms) + state[K.S_BIAS : K.S_BIAS + 6] + noise
    obstacle = rng.normal(size=n) * 5.0 if c.obstacles else np.zeros(n)
    return TickInputs(q, qd, wrench_raw, setpoint_row(setpoint), crow, state, obstacle, terms.packed, ctl.kernel_params)


GUARD = 16  # floats of sentinel on either side of each buffer the kernel writes
SENTINEL = -7.77e77


def run_kernel(t: TickInputs, scratch_fill: float = np.nan) -> tuple[np.ndarray, np.ndarray, bool]:
    """(out, new state, saturated) from the compiled servo, every buffer it writes inside guard bands.

    The scratch starts as `scratch_fill` (NaN: a block read before it is written shows in the
    result) and the out line as NaN (a block left unwritten shows). Raises AssertionError if a
    guard band changed: a write past the end of a buffer.
    """

    def guarded(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        big = np.full(len(values) + 2 * GUARD, SENTINEL)
        big[GUARD:-GUARD] = values
        return big, big[GUARD:-GUARD]

    out_big, out = guarded(np.full(K.for_joints(t.n).OUT_SIZE, np.nan))
    state_big, state = guarded(t.state)
    work_big, work = guarded(np.full(work_size(t.n), scratch_fill))
    saturated = servo_kernel(t.q, t.qd, t.wrench_raw, t.row, t.compliance, state, t.obstacle_torque, t.terms, t.params, out, work)
    for name, big in (("out", out_big), ("state", state_big), ("work", work_big)):
        guards = np.concatenate([big[:GUARD], big[-GUARD:]])
        assert np.all(guards == SENTINEL), f"the servo kernel wrote past the ends of its {name} buffer"
    return out.copy(), state.copy(), bool(saturated)
