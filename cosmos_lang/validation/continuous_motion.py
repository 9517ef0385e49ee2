"""Continuous motion (issue 12) measured from the recordings of real runs of `.cos` programs.

Each experiment is a program text compiled and run like `cosmos run` would
(`Executor`), its figures read from the recording's channels (docs/recording.md).
The contact force is the simulator's own account of the force on the table
(`Plant.contact_force_on`), logged beside the recording one value per servo tick
by an observer, because the recording holds only the wrist sensor's wrench.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from cosmos_lang.control.osc import OperationalSpaceController
from cosmos_lang.lang.api import compile_source
from cosmos_lang.plant.plant import Plant
from cosmos_lang.robot.arm import Arm
from cosmos_lang.runtime.build import build
from cosmos_lang.runtime.executor import Executor
from cosmos_lang.validation.plant_choice import current, plan_controller

TABLE = """tool probe
start at qdown
fixture table box size(500 mm, 700 mm, 40 mm) at trans(550 mm, -150 mm, 230 mm)
frame down = rotx(180 deg)
frame centre = trans(500 mm, -250 mm, 250 mm) * down
frame start_point = centre * trans(40 mm, 0 mm, 0 mm)
move to start_point * trans(0 mm, 0 mm, -30 mm) speed 200 mm/s
move to start_point * trans(0 mm, 0 mm, 20 mm) speed 20 mm/s until force z in tool > 3 N
"""
CENTRE_M = np.array([0.500, -0.250, 0.250])
RADIUS_M, CONTOUR_SPEED_M_S, PRESS_N = 0.040, 0.020, 8.0


def circle_program(pieces: int) -> str:
    """The circle as two blended arcs (`pieces` = 2) or as `pieces` straight moves that each stop."""
    if pieces == 2:
        body = (
            "    move arc via centre * trans(0 mm, 40 mm, 0 mm) to centre * trans(-40 mm, 0 mm, 0 mm) speed 20 mm/s blend 5 mm\n"
            "    move arc via centre * trans(0 mm, -40 mm, 0 mm) to start_point speed 20 mm/s\n"
        )
    else:
        body = ""
        for k in range(1, pieces + 1):
            a = 2 * np.pi * k / pieces
            body += f"    move to centre * trans({40 * np.cos(a):.6f} mm, {40 * np.sin(a):.6f} mm, 0 mm) speed 20 mm/s\n"
    return TABLE + "comply in centre with z force 8 N limit 20 mm/s {\n    wait 1 s\n" + body + "}\n"


class ContactLog:
    """Observer: the simulator's contact force on one fixture (world, [N]) after every servo tick."""

    def __init__(self, name: str):
        self.name, self.plant, self.values = name, None, []

    def tick(self, t_s: float, recorder) -> None:
        self.values.append(self.plant.contact_force_on(self.name) if self.plant is not None else np.zeros(3))


@dataclass(frozen=True)
class Run:
    result: object  # RunResult
    rec: object  # Recording
    contact_N: np.ndarray | None  # (n, 3) simulator contact force on the fixture, aligned with the channels


def without_joint_friction(plan) -> object:
    """The plan's world with the joints' friction off in the simulator and in the controller's compensation."""
    spec, seed = current()
    setup = build(plan, plant_spec=spec, seed=seed)
    scene = replace(setup.scene, friction=False)  # realised already: the chosen plant, without its joints' friction
    plant = Plant(scene)
    plant.reset(q=np.array(plan.start_q_rad))
    controller = OperationalSpaceController(setup.arm, replace(plan.controller, friction_compensation=False))
    return replace(setup, scene=scene, plant=plant, controller=controller)


def run_program(text: str, fixture: str | None = None, joint_friction: bool = True, coulomb_slew_1_s: float | None = None) -> Run:
    """Compile and run `text` as `cosmos run` does.

    `joint_friction=False`: frictionless joints and no compensation; `coulomb_slew_1_s`: the
    controller's Coulomb term slew-limited (`ControllerConfig.coulomb_slew_1_s`, off by default).
    """
    plan = compile_source(text, "validation.cos")
    if coulomb_slew_1_s is not None:
        plan = replace(plan, controller=replace(plan.controller, coulomb_slew_1_s=coulomb_slew_1_s))
    plan = replace(plan, controller=plan_controller(plan.controller))
    log = ContactLog(fixture) if fixture else None
    setup = None if joint_friction else without_joint_friction(plan)
    spec, seed = current()
    executor = Executor(plan, observers=(log,) if log else (), setup=setup, plant_spec=spec, seed=seed)
    if log:
        log.plant = executor.setup.plant
    result, rec = executor.run()
    return Run(result, rec, np.array(log.values) if log else None)


def _segments(run: Run, first_line: int, last_line: int) -> np.ndarray:
    return (run.rec.line >= first_line) & (run.rec.line <= last_line) & (run.rec.instruction >= 0)


def torque_step_ratio(rec, mask: np.ndarray, tool: str) -> tuple[float, int]:
    """Largest |tau_k+1 - tau_k| / limit over the ticks of `mask` (unsaturated command), and its joint (1-based)."""
    tau = rec.tau_unsaturated_Nm[mask]
    steps = np.abs(np.diff(tau, axis=0)) / Arm(tool).torque_limit
    joint = int(np.argmax(steps.max(axis=0)))
    return float(steps.max()), joint + 1


def speeds(position_m: np.ndarray, dt_s: float) -> np.ndarray:
    """Central-difference speed of a sampled path [m/s] (one-sided at the ends)."""
    return np.linalg.norm(np.gradient(position_m, dt_s, axis=0), axis=1)


@dataclass(frozen=True)
class ContourFigures:
    force_min_N: float
    force_max_N: float
    radius_error_mm: float  # largest |r - 40 mm| of the measured tool point, in the table's plane
    min_speed_ratio: float  # lowest measured speed / V away from the ends
    duration_s: float
    torque_step_ratio: float
    status: str


def contour(pieces: int, joint_friction: bool = True, coulomb_slew_1_s: float | None = None) -> ContourFigures:
    """The 40 mm circle pressed at 8 N: two blended arcs, or `pieces` stopping moves."""
    text = circle_program(pieces)
    run = run_program(text, "table", joint_friction, coulomb_slew_1_s)
    rec = run.rec
    first = text.count("\n", 0, text.index("    move", text.index("comply"))) + 1
    last = text.count("\n") - 1
    mask = _segments(run, first, last)
    if not mask.any():  # the run failed before the circle (a guard on the way down): no figures, its outcome
        nan = float("nan")
        return ContourFigures(nan, nan, nan, nan, 0.0, nan, f"{run.result.status} before the circle: {run.result.message}")
    t = rec.time_s[mask]
    window = t >= t[0] + 0.2
    dt = float(rec.time_s[1] - rec.time_s[0])
    p = rec.position_m[mask]
    pressing = -run.contact_N[mask, 2]  # world z is up: the table is pushed down
    radius = np.linalg.norm(p[:, :2] - CENTRE_M[:2], axis=1)
    travelled = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p[:, :2], axis=0), axis=1))])
    inner = (travelled > 0.010) & (travelled < travelled[-1] - 0.010)
    v = speeds(p[:, :2], dt)
    step, _ = torque_step_ratio(rec, mask, "probe")
    return ContourFigures(
        force_min_N=float(pressing[window].min()),
        force_max_N=float(pressing[window].max()),
        radius_error_mm=1e3 * float(np.abs(radius[window] - RADIUS_M).max()),
        min_speed_ratio=float(v[inner].min() / CONTOUR_SPEED_M_S),
        duration_s=float(t[-1] - t[0]),
        torque_step_ratio=step,
        status=str(run.result.status),
    )


FREE = """tool probe
start at qdown
frame p = trans(550 mm, -150 mm, 300 mm) * rotx(180 deg)
"""
SQUARE_SPEED_M_S, BLEND_M = 0.100, 0.005
# A 100 mm square in the plane z = 300 mm, started in the middle of a side so that all four corners are passed.
SQUARE_CORNERS_MM = ((-50, -50), (50, -50), (50, 50), (-50, 50))


def square_program(blend_mm: float) -> str:
    frames = ", ".join(f"p * trans({x} mm, {y} mm, 0 mm)" for x, y in SQUARE_CORNERS_MM)
    return FREE + f"move to p * trans(-50 mm, 0 mm, 0 mm) speed 100 mm/s\nmove through ({frames}, p * trans(-50 mm, 0 mm, 0 mm)) speed 100 mm/s blend {blend_mm} mm\n"


@dataclass(frozen=True)
class SquareFigures:
    min_corner_speed_ratio: float  # lowest measured speed / V within 2 R of a corner
    corner_deviation_mm: float  # largest over the corners: the measured path's nearest approach to the corner point
    torque_step_ratio: float
    torque_step_joint: int
    status: str


def square(blend_mm: float, joint_friction: bool = True, coulomb_slew_1_s: float | None = None) -> SquareFigures:
    run = run_program(square_program(blend_mm), joint_friction=joint_friction, coulomb_slew_1_s=coulomb_slew_1_s)
    rec = run.rec
    mask = rec.line == 5
    if not mask.any():  # the run failed on the way to the square's start: no figures, its outcome
        nan = float("nan")
        return SquareFigures(nan, nan, nan, 0, f"{run.result.status} before the square: {run.result.message}")
    dt = float(rec.time_s[1] - rec.time_s[0])
    p, R_world = rec.position_m[mask], rec.desired_rotation[mask][0]
    v = speeds(p, dt)
    centre = np.array([0.550, -0.150, 0.300])
    lowest, deviation = np.inf, 0.0
    for x, y in SQUARE_CORNERS_MM:
        corner = centre + R_world @ np.array([x, y, 0.0]) * 1e-3
        d = np.linalg.norm(p - corner, axis=1)
        near = d < 2 * BLEND_M
        lowest = min(lowest, float(v[near].min()) if near.any() else 0.0)
        deviation = max(deviation, float(d.min()))
    step, joint = torque_step_ratio(rec, mask, "probe")
    return SquareFigures(lowest / SQUARE_SPEED_M_S, 1e3 * deviation, step, joint, str(run.result.status))


ACCEL_M_S2, JERK_M_S3 = 1.0, 40.0  # the language's defaults (docs/motion.md, "Limits")


def stop_program(kind: str) -> str:
    goal = "move to p * trans(200 mm, 0 mm, 0 mm) speed 100 mm/s"
    if kind == "until":
        return FREE + "move to p speed 100 mm/s\n" + goal + " until distance to p > 100 mm\n"
    return FREE + "move to p speed 100 mm/s\nguard distance to p < 100 mm\n" + goal + "\n"


@dataclass(frozen=True)
class StopFigures:
    peak_accel_m_s2: float  # setpoint, second differences of desired_position_m
    peak_jerk_m_s3: float  # setpoint, third differences
    reported_stop_mm: float  # SegmentResult.stop_distance_mm
    setpoint_after_stop_mm: float  # how far the desired position went after the brake began
    torque_step_ratio: float
    outcome: str


def smooth_stop(kind: str, joint_friction: bool = True, coulomb_slew_1_s: float | None = None) -> StopFigures:
    """A 200 mm line at 100 mm/s stopped half-way by an `until` ("until") or a guard trip ("guard")."""
    text = stop_program(kind)
    run = run_program(text, joint_friction=joint_friction, coulomb_slew_1_s=coulomb_slew_1_s)
    rec = run.rec
    line = text.count("\n")  # the stopped motion is the last line
    mask = rec.line == line
    if not any(e["kind"] == "brake" and e["line"] == line for e in rec.events):  # failed before the stop
        nan = float("nan")
        return StopFigures(nan, nan, nan, nan, nan, f"{run.result.status} before the stop: {run.result.message}")
    dt = float(rec.time_s[1] - rec.time_s[0])
    xd = rec.desired_position_m[mask]
    accel = np.linalg.norm(np.diff(xd, n=2, axis=0), axis=1) / dt**2
    jerk = np.linalg.norm(np.diff(xd, n=3, axis=0), axis=1) / dt**3
    segment = next(s for s in run.result.segments if s.line == line)
    brake = next(e for e in rec.events if e["kind"] == "brake" and e["line"] == line)
    # up to the end of the brake: after a guard trip the arm is then held where it is (a new setpoint, not the brake)
    held = [e["time_s"] for e in rec.events if e["kind"] == "safe stop" and e["line"] == line]
    t = rec.time_s[mask]
    braking = (t >= brake["time_s"] - 1e-9) & (t < (held[0] if held else np.inf) - 1e-9)
    after = xd[braking]
    if held:
        mask = mask & (rec.time_s < held[0] - 1e-9)
        xd = rec.desired_position_m[mask]
        accel = np.linalg.norm(np.diff(xd, n=2, axis=0), axis=1) / dt**2
        jerk = np.linalg.norm(np.diff(xd, n=3, axis=0), axis=1) / dt**3
    step, _ = torque_step_ratio(rec, mask, "probe")
    return StopFigures(
        peak_accel_m_s2=float(accel.max()),
        peak_jerk_m_s3=float(jerk.max()),
        reported_stop_mm=float(getattr(segment, "stop_distance_mm", float("nan"))),
        setpoint_after_stop_mm=1e3 * float(np.linalg.norm(after[-1] - after[0])),
        torque_step_ratio=step,
        outcome=str(segment.outcome),
    )
