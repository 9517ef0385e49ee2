"""Experiments on a redundant arm (the Panda, 7 joints): decoupling, and what its null space does.

The groundwork of `cosmos validate --robot panda` (issue 15): the paper's step responses from four
configurations around the ready pose, a posture change with the tool held (self-motion, Khatib 1987
section 7), the elbow pushed and let go, and a posture task pulling a joint past its limit, with and
without the limits' potential in the null space. Figures from the simulator (MuJoCo), on the ideal plant.
`python -m cosmos_lang.validation.redundant_arm` prints them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosmos_lang.control.osc import OperationalSpaceController
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.rotations import log_so3
from cosmos_lang.plant import Plant, Scene
from cosmos_lang.robot.arm import Arm
from cosmos_lang.robot.params import built_in_params_path, load_arm_params
from cosmos_lang.runtime.two_rate import run_two_rate
from cosmos_lang.setpoints import CartesianSample, ControllerConfig, NullSpaceGains, TaskGains
from cosmos_lang.validation import force
from cosmos_lang.validation.decoupling import DURATION_S, KP_1_S2, KV_1_S, TOOL, WN_RAD_S, StepSet
from cosmos_lang.validation.step_response import step_deviation, step_target

# Offsets from the ready pose [deg]: four non-singular configurations in front of the base.
STEP_OFFSETS_DEG = ((0, 0, 0, 0, 0, 0, 0), (30, 15, -20, 20, 25, -20, 10), (-40, 25, 30, -15, -30, 15, -40),
                    (60, -10, 0, 30, 0, -30, 0))
POSTURE_KP_1_S2 = 25.0  # the posture task's stiffness in the experiments below
NULL_KV_1_S = 10.0


def panda() -> Arm:
    return Arm(TOOL, load_arm_params(built_in_params_path("panda")))


@dataclass(frozen=True)
class HeldTool:
    """A run with the tool's setpoint still: how far the tool strayed and the joints went."""

    position_mm: float  # the tool point's largest distance from where it was held
    angle_deg: float  # the tool's largest rotation from its held orientation
    swing_deg: np.ndarray  # (n,) each joint's final change [deg]
    inside_deg: float  # the smallest distance of any joint to a limit over the run [deg]


def steps(friction: bool, configurations_rad=None) -> StepSet:
    """The paper's 6 steps (5 cm, 10 deg) from each configuration (default: the ready pose's STEP_OFFSETS_DEG),
    friction compensation on iff the plant has friction."""
    arm = panda()
    plant = Plant(Scene(params=arm.params, tool=TOOL, friction=friction))
    config = ControllerConfig(gains=TaskGains((KP_1_S2,) * 6, (KV_1_S,) * 6), friction_compensation=friction)
    controller = OperationalSpaceController(arm, config)
    ready = arm.params.configuration("ready")
    if configurations_rad is None:
        configurations_rad = [ready + np.radians(offset) for offset in STEP_OFFSETS_DEG]
    results = []
    for q0 in configurations_rad:
        q0 = np.asarray(q0, dtype=float)
        T0 = arm.tool_pose(q0)
        for axis in range(6):
            plant.reset(q0)
            goal = CartesianSample.at_rest(Pose.from_matrix(step_target(T0, axis)))
            trace = run_two_rate(plant, controller, goal, DURATION_S)
            results.append(step_deviation(T0, axis, trace.time_s, trace.position_m, trace.rotation, WN_RAD_S,
                                          trace.saturated.any(), (0, 1, 2, 3, 4, 5)))
    return StepSet(tuple(results))


def stretched() -> np.ndarray:
    """The arm straight up, its elbow (joint 4) at its limit: near the elbow singularity, and against a limit."""
    q = panda().params.configuration("ready").copy()
    q[1], q[3] = 0.0, panda().q_max[3]
    return q


def hold_with_posture(q0_rad, posture_rad, *, friction: bool = True, null_space_limits: bool | None = None,
                      duration_s: float = 3.0) -> HeldTool:
    """The tool held where it is at `q0_rad` while a posture task pulls toward `posture_rad`."""
    arm = panda()
    q0 = np.asarray(q0_rad, dtype=float)
    plant = Plant(Scene(params=arm.params, tool=TOOL, friction=friction))
    plant.reset(q0)
    posture = NullSpaceGains(kv_1_s=NULL_KV_1_S, kp_1_s2=POSTURE_KP_1_S2, q_posture_rad=tuple(posture_rad))
    config = ControllerConfig(null_space=posture, friction_compensation=friction, null_space_joint_limits=null_space_limits,
                              joint_limit_avoidance=False)  # the full-space potential apart: the null space's alone
    T0 = arm.tool_pose(q0)
    trace = run_two_rate(plant, OperationalSpaceController(arm, config), CartesianSample.at_rest(Pose.from_matrix(T0)), duration_s)
    return HeldTool(
        position_mm=float(1e3 * np.linalg.norm(trace.position_m - T0[:3, 3], axis=1).max()),
        angle_deg=float(max(np.degrees(np.linalg.norm(log_so3(R @ T0[:3, :3].T))) for R in trace.rotation)),
        swing_deg=np.degrees(trace.q_rad[-1] - q0),
        inside_deg=float(np.degrees(np.minimum(trace.q_rad - arm.q_min, arm.q_max - trace.q_rad).min())),
    )


def posture_change(friction: bool = True) -> HeldTool:
    """From the ready pose, joint 3's posture 40 deg away: self-motion, the tool held."""
    ready = panda().params.configuration("ready")
    return hold_with_posture(ready, ready + np.radians([0, 0, 40, 0, 0, 0, 0]), friction=friction)


def toward_a_limit(null_space_limits: bool) -> HeldTool:
    """Joint 1 16 deg from its limit, the posture pulling it 60 deg past it (and joints 3 and 7 along)."""
    q0 = panda().params.configuration("ready") + np.radians([-150, 0, 0, 0, 0, 0, 0])
    return hold_with_posture(q0, q0 + np.radians([-60, 0, 60, 0, 0, 0, -60]), null_space_limits=null_space_limits, duration_s=4.0)


@dataclass(frozen=True)
class PushedElbow:
    """The tool held, the elbow pushed sideways for a while, then let go (the posture task holds the ready pose)."""

    force_N: float
    joints_moved_deg: float  # the largest joint excursion during the push
    tool_during_mm: float  # the tool's largest excursion [mm] and rotation [deg] over the run
    tool_during_deg: float
    joints_after_deg: float  # at the end (1.8 s after the release): the largest joint's distance from the start
    tool_after_mm: float


PUSH_S = (0.2, 0.7)  # [s] the push, from, to
ELBOW = "link4"  # the body joint 4 turns: the Panda's elbow


OBSERVER_RAD_S = 100.0  # the disturbance observer's bandwidth in the pushed-elbow experiment (docs/plant.md's start)


def pushed_elbow(force_N: float = 10.0, observer_rad_s: float | None = OBSERVER_RAD_S) -> PushedElbow:
    """At the ready pose, the elbow pushed along world y (out of the arm's plane) with `force_N` at joint 4's axis.

    The push is sensed by no sensor: with `observer_rad_s` the disturbance observer estimates it from the
    encoders and the controller cancels the share the task feels (`ControllerConfig.disturbance_task_only`,
    on for the Panda); None: only the task's stiffness resists it."""
    arm = panda()
    q0 = arm.params.configuration("ready")
    plant = Plant(Scene(params=arm.params, tool=TOOL))
    plant.reset(q0)
    posture = NullSpaceGains(kv_1_s=NULL_KV_1_S, kp_1_s2=POSTURE_KP_1_S2, q_posture_rad=tuple(q0))
    controller = OperationalSpaceController(arm, ControllerConfig(null_space=posture, disturbance_observer_rad_s=observer_rad_s))
    T0 = arm.tool_pose(q0)

    def push(k: int, t: float) -> None:
        if PUSH_S[0] <= t < PUSH_S[1]:
            plant.apply_force([0.0, force_N, 0.0], plant.site_pose("frame4")[:3, 3], body=ELBOW)
        else:
            plant.clear_applied_forces()

    trace = run_two_rate(plant, controller, CartesianSample.at_rest(Pose.from_matrix(T0)), PUSH_S[1] + 1.8, before_step=push)
    tool_mm = 1e3 * np.linalg.norm(trace.position_m - T0[:3, 3], axis=1)
    joints_deg = np.degrees(np.abs(trace.q_rad - q0)).max(axis=1)
    return PushedElbow(force_N, float(joints_deg.max()), float(tool_mm.max()),
                       float(max(np.degrees(np.linalg.norm(log_so3(R @ T0[:3, :3].T))) for R in trace.rotation)),
                       float(joints_deg[-1]), float(tool_mm[-1]))


# (name, start [deg], end [deg]) from the ready pose's neighbourhood: the Panda's wrist is singular at q6 = 0
# (joints 5 and 7 aligned), 1 deg inside its limit; its elbow stretched at q4 = 0, 4 deg past its limit.
SINGULAR_CASES = (
    ("wrist: stop near (q6 -> 0.5 deg, joints 5 and 7 aligned)", (0, -30, 0, -120, 0, 60, 45), (10, -25, 5, -115, 5, 0.5, 40)),
    ("wrist: start near", (10, -25, 5, -115, 5, 0.5, 40), (0, -30, 0, -120, 0, 60, 45)),
    ("elbow: stop near (stretched, q4 -> -5 deg)", (0, 0, 0, -90, 0, 90, 45), (0, 0, 0, -5, 0, 30, 45)),
)


def singular_case(name: str, start_deg, end_deg, friction: bool = True):
    """`validation.singularities.run_case` on the Panda: a minimum-jerk joint path tracked in the full pose task."""
    from cosmos_lang.validation import singularities as S

    arm = panda()
    controller = OperationalSpaceController(arm, ControllerConfig(friction_compensation=friction))
    plant = Plant(Scene(params=arm.params, tool=TOOL, friction=friction))
    q_start, q_end = np.radians(start_deg), np.radians(end_deg)
    times = np.arange(0.0, S.MOVE_S + S.HOLD_S, plant.timestep_s)
    reference, q_ref = S.joint_path_reference(arm, q_start, q_end, times)
    plant.reset(q_start)
    trace = run_two_rate(plant, controller, reference, S.MOVE_S + S.HOLD_S)
    ticks = np.searchsorted(times, trace.time_s)
    tau, limit = trace.tau_unsaturated_Nm, arm.torque_limit
    finite = np.isfinite(tau).all(axis=1)
    return S.SingularityResult(
        name=name,
        peak_torque_ratio=float(np.nanmax(np.abs(tau) / limit)),
        max_torque_step_ratio=float(np.nanmax(np.abs(np.diff(tau, axis=0)) / limit)),
        nan_count=int((~finite).sum() + (~np.isfinite(trace.q_rad)).any(axis=1).sum()),
        tracking_error_m=float(S.controllable_error(arm, q_ref[ticks], trace.error[:, :3]).max()),
        min_sigma_1_kg=float(min(controller.evaluate_parameters(q).sigma[0] for q in q_ref[::50])),
    )


@dataclass(frozen=True)
class ElbowPost:
    """Program 12's motion: the tool straight along y at x 450, z 300 mm, a post beside the elbow's way."""

    null_space_links: bool
    contact_ticks: int  # servo ticks with the arm touching the post (the simulator's contacts)
    min_clearance_mm: float  # the controller's smallest link-post distance over the run
    off_line_mm: float  # the tool point's largest distance from the straight line
    turn_deg: float  # its largest rotation from the commanded orientation
    goal_error_mm: float  # at the end


POST_START_DEG = (55.0, -23.0, -79.2, -126.5, -26.1, 119.2, -9.8)  # programs/12's start: the tool at POST_START_M
POST_START_M, POST_END_M = (0.45, -0.25, 0.30), (0.45, 0.25, 0.30)


def elbow_post(null_space_links: bool = True) -> ElbowPost:
    """Program 12's motion: from POST_START_DEG the tool straight to POST_END_M (pointing down, 100 mm/s) past the
    post where the elbow goes, the links' repulsion through the null space (the default on the Panda) or through
    the task (the paper's composition); the posture task holds the start configuration, as a program's does."""
    from cosmos_lang.control.avoidance import Avoidance
    from cosmos_lang.geometry.shapes import Cylinder, PlacedShape
    from cosmos_lang.plant.scene import SceneObject
    from cosmos_lang.setpoints.motion import MotionLimits, StraightLine
    from cosmos_lang.setpoints.obstacles import Obstacle, eta_for

    arm = panda()
    post = Obstacle("post", (PlacedShape(Cylinder(0.03, 0.2)),), Pose((0.18, -0.10, 0.8)), rho0_m=0.04,
                    eta=eta_for(50.0, 0.008, 0.04))  # the language's default: 50 N at a fifth of the influence distance
    plant = Plant(Scene(params=arm.params, tool=TOOL, objects=(SceneObject("post", post.parts, post.pose),)))
    q0 = np.radians(POST_START_DEG)
    plant.reset(q0)
    posture = NullSpaceGains(kp_1_s2=POSTURE_KP_1_S2, q_posture_rad=tuple(q0))
    config = ControllerConfig(null_space=posture, null_space_link_avoidance=null_space_links)
    controller, avoidance = OperationalSpaceController(arm, config), Avoidance(arm, [post], config)
    touching = []

    def watch(k: int, t: float) -> None:
        touching.append(any("post" in a or "post" in b for a, b, _ in plant.contacts()))

    down = np.diag([1.0, -1.0, -1.0])
    T0, T1 = np.eye(4), np.eye(4)
    T0[:3, :3] = T1[:3, :3] = down
    T0[:3, 3], T1[:3, 3] = arm.tool_pose(q0)[:3, 3], POST_END_M
    line = StraightLine(Pose.from_matrix(T0), Pose.from_matrix(T1), MotionLimits(0.1, 0.5))
    table = line.tabulate(np.arange(0.0, line.duration_s, plant.timestep_s))
    trace = run_two_rate(plant, controller, table, line.duration_s + 0.5, avoidance=avoidance, before_step=watch)
    start, u = T0[:3, 3], T1[:3, 3] - T0[:3, 3]
    u = u / np.linalg.norm(u)
    d = trace.position_m - start
    off = d - np.outer(d @ u, u)
    return ElbowPost(null_space_links, int(sum(touching)), float(1e3 * trace.clearance_m.min()), float(1e3 * np.linalg.norm(off, axis=1).max()),
                     float(np.degrees(max(np.linalg.norm(log_so3(R @ down.T)) for R in trace.rotation))),
                     float(1e3 * np.linalg.norm(trace.position_m[-1] - np.array(POST_END_M))))


def presses() -> dict[str, force.PressResult]:
    """The PUMA's 10 N presses (validation/force.py) on the Panda at its qdown pose: touching with the peg and the
    probe, and from a guarded approach."""
    params = panda().params
    return {"peg": force.press("peg", params=params), "probe": force.press("probe", params=params),
            "approach": force.press("peg", approach=True, params=params)}


def slide() -> force.SlideResult:
    return force.slide("probe", params=panda().params)


def main() -> None:
    for friction in (False, True):
        s = steps(friction)
        print(f"steps, joint friction {'on' if friction else 'off'}: commanded axis {100 * s.main:.2f} %, cross {100 * s.cross:.2f} %, "
              f"saturated {s.saturated} of {len(s.deviations)}")
    s = steps(True, [stretched()])
    print(f"steps from the stretched arm, its elbow at its limit: saturated {s.saturated} of {len(s.deviations)}")
    for friction in (False, True):
        h = posture_change(friction)
        print(f"posture change, joint friction {'on' if friction else 'off'}: tool {h.position_mm:.3f} mm, {h.angle_deg:.3f} deg; "
              f"joints swing up to {np.abs(h.swing_deg).max():.1f} deg")
    p = pushed_elbow()
    print(f"elbow pushed with {p.force_N:g} N for {PUSH_S[1] - PUSH_S[0]:g} s: joints up to {p.joints_moved_deg:.1f} deg, tool up to "
          f"{p.tool_during_mm:.2f} mm, {p.tool_during_deg:.2f} deg; after: joints {p.joints_after_deg:.2f} deg, tool {p.tool_after_mm:.3f} mm")
    for name, r in presses().items():
        print(f"10 N press ({name}): mean error {r.steady_error_N:.3f} N, 2 % settling {r.settling_s:.3f} s, overshoot {100 * r.overshoot:.0f} %")
    r = slide()
    print(f"slide at 10 N: RMS force error {r.rms_error_N:.3f} N, {r.ticks_without_contact} ticks without contact")
    for limits in (False, True):
        h = toward_a_limit(limits)
        print(f"posture past joint 1's limit, null-space limits {'on' if limits else 'off'}: closest to a limit {h.inside_deg:.1f} deg, "
              f"tool {h.position_mm:.2f} mm, {h.angle_deg:.2f} deg")


if __name__ == "__main__":
    main()
