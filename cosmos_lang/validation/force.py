"""Force-control experiments (Khatib 1987, section 9) measured on the simulated arm.

The arm stands with the tool pointing straight down over a table. Forces are
measured by the simulator itself (the contact force on the table), not by the
controller's sensor, so the experiments check the physics, not the
controller's belief. The compliance frame's z points down into the table, so
pressing is a positive z force.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from cosmos_lang.control.osc import OperationalSpaceController
from cosmos_lang.geometry import Box, PlacedShape, Pose
from cosmos_lang.geometry.rotations import log_so3
from cosmos_lang.plant import Plant, Scene, SceneObject
from cosmos_lang.robot.arm import Arm
from cosmos_lang.robot.params import ArmParams
from cosmos_lang.runtime.two_rate import run_two_rate
from cosmos_lang.validation.decoupling import SETTLE_S
from cosmos_lang.setpoints import CartesianSample, MotionLimits, StraightLine
from cosmos_lang.setpoints.compliance import Compliance
from cosmos_lang.validation.plant_choice import controller_arm, controller_config, current, plant_of

Q_DOWN = np.radians([0, 45, -180, 0, -45, 0])  # tool axis pointing straight down
FORCE_N = 10.0
Z_FORCE = (False, False, True, False, False, False)
DOWN = (0.0, 1.0, 0.0, 0.0)  # Rx(pi): the frame's z points down
SMALL_TABLE_HALF_M = 0.12  # [m] another arm's table: clear of its base however near the tool is


def table_scene(tool: str, gap_m: float = 0.0, params: ArmParams | None = None) -> tuple[Arm, Plant, np.ndarray]:
    """The arm at Q_DOWN over a table whose top is `gap_m` below the tool point. `params`: another arm (its `qdown`
    configuration, the tool pointing down; the ideal plant, the model its own)."""
    arm = controller_arm(tool) if params is None else Arm(tool, params)
    q = Q_DOWN if params is None else params.configuration("qdown")
    tip = arm.tool_pose(q)[:3, 3]
    half_m = 0.3 if params is None else SMALL_TABLE_HALF_M  # the PUMA's tool is 0.8 m out; the Panda's 0.3 m
    table = SceneObject("table", (PlacedShape(Box((half_m, half_m, 0.05))),), Pose((tip[0], tip[1], tip[2] - gap_m - 0.05)))
    plant = plant_of(Scene(tool=tool, objects=(table,))) if params is None else Plant(Scene(params=params, tool=tool, objects=(table,)))
    plant.reset(q)
    return arm, plant, tip


def press_compliance(tip: np.ndarray, force_N: float = FORCE_N) -> Compliance:
    return Compliance(frame=Pose(tuple(tip), DOWN), force_axes=Z_FORCE, wrench_N=(0, 0, force_N, 0, 0, 0))


def hold_here(arm: Arm, plant: Plant) -> CartesianSample:
    return CartesianSample.at_rest(Pose.from_matrix(arm.tool_pose(plant.q)))


class ForceLog:
    """The simulator's contact force on the table (pressing = positive), one value per servo tick."""

    def __init__(self, plant: Plant):
        self.plant, self.values, self.touching = plant, [], []

    def __call__(self, k: int, t: float) -> None:
        force = self.plant.contact_force_on("table")
        self.values.append(-force[2])
        self.touching.append(bool(np.any(force != 0.0)))


@dataclass(frozen=True)
class PressResult:
    steady_error_N: float
    settling_s: float  # 2 % settling
    overshoot: float  # fraction of the target


TARE_GAP_M = 0.003  # [m] off the ideal plant the sensor is zeroed this far above the table, then the tool comes down
APPROACH_GAP_M = 0.005  # [m] a guarded approach starts this far above the table
APPROACH_SPEED_M_S = 0.02  # the force axis's velocity limit on the way down


def zeroed_over_table(tool: str, gap_m: float | None = None, touch: bool = True, params: ArmParams | None = None):
    """(arm, plant, controller, surface point, servo state): the tool over the table, the sensor zeroed.

    On the ideal plant the tool starts on the table (`gap_m` None) as in the paper's experiments. Off
    it, the sensor is zeroed clear of the table first (as a program's start does; its bias and an
    unmodelled payload would otherwise be read as contact): `gap_m` (default TARE_GAP_M) above it,
    then, with `touch`, a straight move down onto the table under position control, then at rest.
    """
    ideal = current()[0].is_ideal
    if gap_m is None:
        gap_m = 0.0 if ideal else TARE_GAP_M
    arm, plant, tip = table_scene(tool, gap_m, params)
    surface = tip - np.array([0.0, 0.0, gap_m])
    controller = OperationalSpaceController(arm, controller_config())
    state = None
    if not ideal:  # hold, zero the sensor; with the table below, not touching it
        state = run_two_rate(plant, controller, hold_here(arm, plant), 0.05, settle_s=SETTLE_S).state
    if gap_m > 0 and touch:
        start = Pose.from_matrix(arm.tool_pose(plant.q))
        goal = Pose(tuple(surface), start.quat_wxyz)
        down = StraightLine(start, goal, MotionLimits(0.01, 0.5))
        table = down.tabulate(np.arange(0.0, down.duration_s, plant.timestep_s))
        state = run_two_rate(plant, controller, table, down.duration_s + 0.3, state=state).state
    return arm, plant, controller, surface, state


def press(tool: str = "peg", duration_s: float = 1.5, approach: bool = False, params: ArmParams | None = None) -> PressResult:
    """Command 10 N along the table's normal: touching it at rest, or (`approach`) from 5 mm above it, the force
    axis bringing the tool down at 20 mm/s (a guarded approach). Off the ideal plant the wrist sensor is zeroed
    first, clear of the table (as a program's start does; its bias and an unmodelled payload would otherwise
    be read as contact): 3 mm above it, then a straight move down onto the table (touching), or from 5 mm
    (approach). Figures from the simulator's contact force; for the approach the settling is counted from the
    first contact. `params`: another arm than the PUMA (`table_scene`)."""
    gap_m = APPROACH_GAP_M if approach else None
    arm, plant, controller, surface, state = zeroed_over_table(tool, gap_m, touch=not approach, params=params)
    compliance = press_compliance(surface)
    if approach:
        compliance = replace(compliance, velocity_limit=(0.05, 0.05, APPROACH_SPEED_M_S, 0.5, 0.5, 0.5))
    state = controller.new_state(compliance, state)
    log = ForceLog(plant)
    run_two_rate(plant, controller, hold_here(arm, plant), duration_s, compliance=compliance, state=state, before_step=log)
    force = np.array(log.values[1:])  # value k is the force after tick k - 1
    t = np.arange(len(force)) * plant.timestep_s
    since = t  # settling counted from the command, or from the first contact
    if approach:
        touched = np.nonzero(log.touching[1:])[0]
        since = t - (t[touched[0]] if len(touched) else np.inf)
    outside = np.nonzero((np.abs(force - FORCE_N) > 0.02 * FORCE_N) & (since >= 0))[0]
    return PressResult(
        steady_error_N=float(abs(force[t > duration_s - 0.3].mean() - FORCE_N)),
        settling_s=float(since[outside[-1]] if len(outside) else (0.0 if np.isfinite(since[0]) else np.inf)),
        overshoot=float(max(0.0, force.max() - FORCE_N) / FORCE_N),
    )


@dataclass(frozen=True)
class SlideResult:
    rms_error_N: float
    ticks_without_contact: int
    lateral_error_m: float
    distance_m: float


def slide(tool: str = "probe", distance_m: float = 0.10, speed_m_s: float = 0.05, params: ArmParams | None = None) -> SlideResult:
    """Press 10 N, then slide along world x at 5 cm/s while pressing (off the ideal plant, the sensor
    zeroed clear of the table first, as for `press`). `params`: another arm than the PUMA (`table_scene`)."""
    arm, plant, controller, surface, state = zeroed_over_table(tool, params=params)
    compliance = press_compliance(surface)
    state = controller.new_state(compliance, state)
    settle = run_two_rate(plant, controller, hold_here(arm, plant), 0.8, compliance=compliance, state=state)
    start = Pose.from_matrix(arm.tool_pose(plant.q))
    goal = Pose((start.position_m[0] + distance_m, start.position_m[1], start.position_m[2]), start.quat_wxyz)
    move = StraightLine(start, goal, MotionLimits(speed_m_s, 0.5))
    log, lateral = ForceLog(plant), []

    def record(k: int, t: float) -> None:
        log(k, t)
        lateral.append(plant.tool_pose()[1, 3] - start.position_m[1])

    table = move.tabulate(np.arange(0.0, move.duration_s, plant.timestep_s))
    state = controller.new_state(compliance, settle.state)
    run_two_rate(plant, controller, table, move.duration_s, compliance=compliance, state=state, before_step=record)
    force = np.array(log.values[1:])
    return SlideResult(
        rms_error_N=float(np.sqrt(np.mean((force - FORCE_N) ** 2))),
        ticks_without_contact=int(len(log.touching) - 1 - sum(log.touching[1:])),
        lateral_error_m=float(np.abs(lateral).max()),
        distance_m=float(plant.tool_pose()[0, 3] - start.position_m[0]),
    )


@dataclass(frozen=True)
class ComplianceResult:
    yield_m: float  # displacement along the push after 1 s
    other_axes_m: float  # largest z deviation
    orientation_rad: float  # largest orientation deviation


def compliance_under_push(push_N: float = 5.0, damping_1_s: float = 3.0) -> ComplianceResult:
    """Zero stiffness on x and y: a 5 N push along x for 1 s moves the tool; z and orientation hold."""
    arm = controller_arm("peg")
    plant = plant_of(Scene(tool="peg"))
    plant.reset(Q_DOWN)
    controller = OperationalSpaceController(arm, controller_config())
    T0 = arm.tool_pose(Q_DOWN)
    gains = controller.config.gains
    compliance = Compliance(
        stiffness_1_s2=(0.0, 0.0) + tuple(gains.kp_1_s2[2:]),
        damping_1_s=(damping_1_s, damping_1_s) + tuple(gains.kv_1_s[2:]),
    )
    poses = []

    def push(k: int, t: float) -> None:
        T = plant.tool_pose()
        poses.append(T)
        if 0.1 <= t < 1.1:
            plant.apply_force([push_N, 0.0, 0.0], T[:3, 3])
        else:
            plant.clear_applied_forces()

    run_two_rate(plant, controller, CartesianSample.at_rest(Pose.from_matrix(T0)), 1.1, compliance=compliance, before_step=push)
    plant.clear_applied_forces()
    poses = np.array(poses)
    return ComplianceResult(
        yield_m=float(poses[-1, 0, 3] - T0[0, 3]),
        other_axes_m=float(np.abs(poses[:, 2, 3] - T0[2, 3]).max()),
        orientation_rad=float(max(np.linalg.norm(log_so3(T[:3, :3] @ T0[:3, :3].T)) for T in poses)),
    )


@dataclass(frozen=True)
class SwitchResult:
    torque_steps: tuple[float, ...]  # per selection change: max_i |dGamma_i| / limit_i over the blend
    snap_back_m: float  # how far z moves after force control is switched back to position
    pressed_N: float  # the force while pressing


def switching(gap_m: float = 0.005) -> SwitchResult:
    """Free motion, then z force control into contact, then free motion again."""
    arm, plant, tip = table_scene("peg", gap_m)
    controller = OperationalSpaceController(arm, controller_config())
    contact = press_compliance(tip)
    free = Compliance(frame=contact.frame)  # the same frame, every axis position: how a compliance block ends
    traces, state = [], None
    log = ForceLog(plant)
    for compliance, duration_s in ((free, 0.3), (contact, 1.2), (free, 0.6)):
        state = controller.new_state(compliance, state)  # a new segment: the blend goes on from here
        trace = run_two_rate(plant, controller, hold_here(arm, plant), duration_s, compliance=compliance, state=state, before_step=log)
        traces.append(trace)
        state = trace.state
    limit = arm.torque_limit
    tau = np.concatenate([tr.tau_unsaturated_Nm for tr in traces])
    window = int(round((contact.switch_time_s + 0.05) / plant.timestep_s))
    steps = []
    for switch in (len(traces[0].time_s), len(traces[0].time_s) + len(traces[1].time_s)):
        segment = tau[switch - 1 : switch + window]
        steps.append(float((np.abs(np.diff(segment, axis=0)) / limit).max()))
    z_switch, z_end = traces[2].position_m[0, 2], traces[2].position_m[-1, 2]
    return SwitchResult(tuple(steps), float(abs(z_end - z_switch)), float(np.mean(log.values[-700:-600])))
