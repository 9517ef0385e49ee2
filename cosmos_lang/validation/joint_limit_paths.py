"""Joint limits along straight-line paths (issue 12): does the compile-time check refuse exactly the
motions that would meet a joint limit?

Random reachable straight-line motions, seeded: a start configuration within the limits (outside the
controller's joint-limit zone, away from the singularities, the tool above the floor) and a goal
moved up to 300 mm and turned up to 180 deg about a random axis, reachable within the limits. For each:
- the check's verdict (`World.path_joint_limits`);
- an independent kinematic run: the operational-space tracking integrated as resolved rate,
  dq = J^-1 (v_d + K e) dt at 1 kHz along the `StraightLine` the runtime tabulates (its default
  limits and timing): does a joint pass its limit, or come within the check's margin of it?
- for a seeded subset, the real arm: the motion run by the runtime (a plan per motion, built past the
  check) on the simulated PUMA; its measured joint angles and its outcome.

`python -m cosmos_lang.validation.joint_limit_paths` prints the figures.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from cosmos_lang.errors import CosmosError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.rotations import exp_so3
from cosmos_lang.lang import plan as P
from cosmos_lang.lang.api import compile_source
from cosmos_lang.lang.joint_paths import PathLimits, PathProblem
from cosmos_lang.lang.physical import World
from cosmos_lang.robot.ik import closed_form_seeds
from cosmos_lang.robot.arm import Arm
from cosmos_lang.runtime import outcome as O
from cosmos_lang.setpoints.motion import StraightLine
from cosmos_lang.setpoints.task import ControllerConfig
from cosmos_lang.validation.plant_choice import current, plan_controller
from cosmos_lang.validation.report import Measure, Row

TOOL = "peg"
MAX_SHIFT_M, MAX_TURN_RAD = 0.3, np.pi
MIN_HEIGHT_M = 0.15  # the tool point and the wrist centre, at both ends (the floor is at 0)
PERIOD_S = 0.001
K_1_S = 100.0  # resolved rate's error feedback [1/s] (K dt = 0.1: it stays on the path, stably)
SINGULAR_RATE_RAD_S = 20.0  # resolved rate turning a joint faster than this: the path passes a singularity


@dataclass(frozen=True, eq=False)
class Motion:
    q_start_rad: np.ndarray
    start: Pose
    goal: Pose


@dataclass(frozen=True)
class Kinematic:
    """The resolved-rate run: its smallest distance to a limit and to the check's range (< 0: past)."""

    limit_gap_rad: float
    range_gap_rad: float
    singular: bool  # a joint rate beyond SINGULAR_RATE_RAD_S somewhere
    tracking_error_m: float  # the largest position error of the integration (it follows the path)
    crossing_s: float | None  # the path parameter of the first tick past a limit (None: none is)


@dataclass(frozen=True)
class Run:
    """The real arm: the motion's outcome and how near its measured joints came to a limit."""

    outcome: str
    at_limit: bool  # not reached, with a joint held at its limit (the runtime's note)
    limit_gap_rad: float
    range_gap_rad: float
    deviation_m: float  # the largest position error on the way: how far the arm left the straight line
    deviation_rad: float  # and the orientation's


@dataclass(frozen=True)
class Case:
    motion: Motion
    problem: PathProblem | None  # the check's verdict: None accepted
    fraction: float | None  # where on the path the check says it happens
    kinematic: Kinematic
    run: Run | None = None


@dataclass(frozen=True)
class Figures:
    motions: int
    refused: int
    refused_past_limit: int  # the check: a joint past its limit
    refused_zone: int  # the check: within the margin only
    refused_out_of_reach: int
    refused_kinematic_past_limit: int  # of the refused: resolved rate takes a joint past its limit
    refused_kinematic_zone_only: int  # of the refused: resolved rate comes within the margin, not past the limit
    refused_kinematic_in_range: int  # of the refused: resolved rate keeps within the check's range (a false alarm)
    kind_disagreements: int  # past the limit for one, within the margin only for the other
    max_crossing_difference: float  # where the check and resolved rate see a joint pass its limit (path parameter)
    accepted_kinematic_past_limit: int  # of the accepted: resolved rate takes a joint past its limit (should be 0)
    accepted_kinematic_out_of_range: int  # of the accepted: resolved rate leaves the check's range (should be 0)
    kinematic_singular: int  # resolved rate passes a singularity (its joint rates beyond 20 rad/s)
    max_tracking_error_m: float  # of resolved rate off the singular paths: it really follows the line
    accepted_run: int
    accepted_run_at_limit: int  # not reached with a joint at its limit (should be 0)
    accepted_run_not_reached: int  # for any reason
    accepted_run_min_limit_gap_deg: float
    accepted_run_max_deviation_mm: float  # they follow the straight line
    accepted_run_max_deviation_deg: float
    refused_run: int
    refused_run_at_limit: int  # refused ones the real arm runs into a limit with
    refused_run_reached: int  # refused ones that got to the goal anyway...
    refused_run_reached_min_deviation_mm: float  # ... how far from the straight line the closest of them went
    refused_run_reached_min_deviation_deg: float


def random_motions(arm: Arm, n: int, seed: int) -> list[Motion]:
    rng = np.random.default_rng(seed)
    zone = ControllerConfig().joint_limit_zone_rad
    motions = []
    while len(motions) < n:
        q = rng.uniform(arm.q_min + zone, arm.q_max - zone)
        if not _regular(arm, q) or not _above_floor(arm, q):
            continue
        T = arm.tool_pose(q)
        axis = rng.normal(size=3)
        turn = exp_so3(axis / np.linalg.norm(axis) * rng.uniform(0.0, MAX_TURN_RAD))
        shift = rng.normal(size=3)
        goal = np.eye(4)
        goal[:3, :3] = turn @ T[:3, :3]
        goal[:3, 3] = T[:3, 3] + shift / np.linalg.norm(shift) * rng.uniform(0.0, MAX_SHIFT_M)
        reachable = closed_form_seeds(arm, goal, q)
        if not reachable or not _above_floor(arm, reachable[0]):
            continue
        motions.append(Motion(q, Pose.from_matrix(T), Pose.from_matrix(goal)))
    return motions


def _regular(arm: Arm, q: np.ndarray) -> bool:
    """A start away from the wrist, elbow and shoulder singularities (10 deg, 10 deg, 100 mm)."""
    wrist = arm.fkine(q)[:3, 3]
    return abs(np.sin(q[4])) > np.sin(np.radians(10)) and abs(np.degrees(q[2]) + 87.3) > 10 and np.hypot(*wrist[:2]) > 0.25


def _above_floor(arm: Arm, q: np.ndarray) -> bool:
    return arm.tool_pose(q)[2, 3] > MIN_HEIGHT_M and arm.fkine(q)[2, 3] > MIN_HEIGHT_M


def _gaps(arm: Arm, limits: PathLimits, q0: np.ndarray, q: np.ndarray) -> tuple[float, float]:
    """(smallest distance of the joints `q` (n, 6) to a limit, to the check's range from `q0`) [rad]."""
    low, high = limits.bounds(q0)
    limit_gap = np.minimum(q - arm.q_min, arm.q_max - q).min()
    range_gap = np.minimum(q - low, high - q).min()
    return float(limit_gap), float(range_gap)


def resolved_rate(arm: Arm, limits: PathLimits, motion: Motion) -> Kinematic:
    """The straight line tracked kinematically: q += J^-1 (v_d + K e) dt each servo period."""
    line = StraightLine(motion.start, motion.goal)
    table = line.tabulate(np.arange(0.0, line.duration_s + PERIOD_S, PERIOD_S))
    model, data, frame = arm.model, arm.model.createData(), arm.frame_ids.tool_point
    s, _, _ = line.timing.evaluate(table.times_s)
    q, path, singular, worst = motion.q_start_rad.copy(), [], False, 0.0
    for k in range(len(table.times_s)):
        pin.forwardKinematics(model, data, q)
        current = pin.updateFramePlacement(model, data, frame)
        e_p = table.positions_m[k] - current.translation
        e = np.concatenate([e_p, pin.log3(table.rotations[k] @ current.rotation.T)])
        J = pin.computeFrameJacobian(model, data, q, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        try:
            qd = np.linalg.solve(J, table.velocities[k] + K_1_S * e)
        except np.linalg.LinAlgError:  # exactly singular: the least-squares rate
            qd = np.linalg.lstsq(J, table.velocities[k] + K_1_S * e, rcond=None)[0]
        singular |= bool(np.max(np.abs(qd)) > SINGULAR_RATE_RAD_S)
        worst = max(worst, float(np.linalg.norm(e_p)))
        q = q + qd * PERIOD_S
        path.append(q)
    path = np.array(path)
    past = np.any((path < arm.q_min) | (path > arm.q_max), axis=1)
    crossing = float(s[int(np.argmax(past))]) if past.any() else None
    return Kinematic(*_gaps(arm, limits, motion.q_start_rad, path), singular, worst, crossing)


def unchecked_line_plan(q_start_rad, goal: Pose) -> P.Plan:
    """A plan of one `move to` from `q_start_rad` to `goal` with the peg, built past the compile-time
    checks (a passing program's segment and start replaced), so that refused motions can run too."""
    passing = compile_source(f"tool {TOOL}\nstart at qdown\nmove by trans(0 mm, 0 mm, 1 mm)\n", "motion.cos")
    [segment] = passing.instructions
    segment = dataclasses.replace(segment, target=P.PoseTarget(goal))
    return dataclasses.replace(passing, start_q_rad=tuple(float(v) for v in q_start_rad), instructions=(segment,))


def run_on_the_arm(arm: Arm, limits: PathLimits, motion: Motion) -> Run:
    from cosmos_lang.runtime.api import run_plan  # the runtime: only for the subset that runs

    spec, seed = current()
    plan = unchecked_line_plan(motion.q_start_rad, motion.goal)
    plan = dataclasses.replace(plan, controller=plan_controller(plan.controller))
    result, recording = run_plan(plan, plant_spec=spec, seed=seed)
    [segment] = result.segments
    q = recording.channels["q_rad"][recording.channels["instruction"] == 0]
    at_limit = segment.outcome == O.SegmentOutcome.NOT_REACHED and "at its limit" in segment.detail
    error = recording.channels["error"][recording.channels["instruction"] == 0]
    return Run(segment.outcome, at_limit, *_gaps(arm, limits, motion.q_start_rad, q),
               float(np.max(np.linalg.norm(error[:, :3], axis=1))), float(np.max(np.linalg.norm(error[:, 3:], axis=1))))


def experiment(n: int = 1000, seed: int = 12, sim_accepted: int = 100, sim_refused: int = 100, progress=None) -> tuple[Figures, list[Case]]:
    """The figures of `n` motions, `sim_accepted` + `sim_refused` of them also run on the arm (the first of each)."""
    arm = Arm(TOOL)
    limits = PathLimits(arm)
    cases = []
    for i, motion in enumerate(random_motions(arm, n, seed)):
        hit = World(arm, motion.q_start_rad).path_joint_limits(motion.start, motion.goal)
        cases.append(Case(motion, hit and hit.problem, hit and hit.fraction, resolved_rate(arm, limits, motion)))
        if progress and (i + 1) % 100 == 0:
            progress(f"{i + 1} motions checked")
    budget = {True: sim_refused, False: sim_accepted}
    for i, case in enumerate(cases):
        refused = case.problem is not None
        if budget[refused] > 0:
            budget[refused] -= 1
            cases[i] = dataclasses.replace(case, run=run_on_the_arm(arm, limits, case.motion))
            if progress:
                progress(f"motion {i}: {'refused' if refused else 'accepted'}, {cases[i].run.outcome}")
    return figures(cases), cases


def figures(cases: list[Case]) -> Figures:
    refused = [c for c in cases if c.problem is not None]
    accepted = [c for c in cases if c.problem is None]
    ran_a = [c.run for c in accepted if c.run is not None]
    ran_r = [c.run for c in refused if c.run is not None]
    return Figures(
        motions=len(cases),
        refused=len(refused),
        refused_past_limit=sum(c.problem is PathProblem.JOINT_LIMIT for c in refused),
        refused_zone=sum(c.problem is PathProblem.LIMIT_ZONE for c in refused),
        refused_out_of_reach=sum(c.problem is PathProblem.OUT_OF_REACH for c in refused),
        refused_kinematic_past_limit=sum(c.kinematic.limit_gap_rad < 0.0 for c in refused),
        refused_kinematic_zone_only=sum(c.kinematic.range_gap_rad < 0.0 <= c.kinematic.limit_gap_rad for c in refused),
        refused_kinematic_in_range=sum(c.kinematic.range_gap_rad >= 0.0 for c in refused),
        max_crossing_difference=max((abs(c.fraction - c.kinematic.crossing_s) for c in refused if c.problem is
                                     PathProblem.JOINT_LIMIT and c.kinematic.crossing_s is not None and not c.kinematic.singular),
                                    default=0.0),
        kind_disagreements=sum((c.problem is PathProblem.JOINT_LIMIT) != (c.kinematic.limit_gap_rad < 0.0) for c in refused
                               if c.problem is not PathProblem.OUT_OF_REACH),
        accepted_kinematic_past_limit=sum(c.kinematic.limit_gap_rad < 0.0 for c in accepted),
        accepted_kinematic_out_of_range=sum(c.kinematic.range_gap_rad < 0.0 for c in accepted),
        kinematic_singular=sum(c.kinematic.singular for c in cases),
        max_tracking_error_m=max((c.kinematic.tracking_error_m for c in cases if not c.kinematic.singular), default=0.0),
        accepted_run=len(ran_a),
        accepted_run_at_limit=sum(r.at_limit for r in ran_a),
        accepted_run_not_reached=sum(r.outcome != O.SegmentOutcome.REACHED for r in ran_a),
        accepted_run_min_limit_gap_deg=float(np.degrees(min((r.limit_gap_rad for r in ran_a), default=np.inf))),
        accepted_run_max_deviation_mm=1e3 * max((r.deviation_m for r in ran_a), default=0.0),
        accepted_run_max_deviation_deg=float(np.degrees(max((r.deviation_rad for r in ran_a), default=0.0))),
        refused_run=len(ran_r),
        refused_run_at_limit=sum(r.at_limit for r in ran_r),
        refused_run_reached=sum(r.outcome == O.SegmentOutcome.REACHED for r in ran_r),
        refused_run_reached_min_deviation_mm=1e3 * min((r.deviation_m for r in ran_r if r.outcome == O.SegmentOutcome.REACHED), default=np.nan),
        refused_run_reached_min_deviation_deg=float(np.degrees(min((r.deviation_rad for r in ran_r if r.outcome == O.SegmentOutcome.REACHED), default=np.nan))),
    )


def rows(quick: bool, motions: int | None = None, sims: int | None = None) -> list[Row]:
    """`cosmos validate`'s rows: 1000 motions, 10 + 10 of them on the arm (quick: 50, 2 + 2).

    A motion on the arm costs some 4 s; `python -m cosmos_lang.validation.joint_limit_paths` runs
    100 + 100 (about 10 minutes).
    """
    n = motions if motions is not None else (50 if quick else 1000)
    sims = sims if sims is not None else (2 if quick else 10)
    f, _ = experiment(n, sim_accepted=sims, sim_refused=sims)
    return [
        turn_row(),
        Row(
            "joint limits",
            f"{f.motions} random straight-line motions: the check against resolved-rate tracking of the same path",
            (
                Measure("refused", f.refused, ""),
                Measure("refused, past a limit kinematically", f.refused_kinematic_past_limit, ""),
                Measure("refused, within the margin only", f.refused_kinematic_zone_only, ""),
                Measure("refused, kinematically within range", f.refused_kinematic_in_range, ""),
                Measure("where a limit is passed: largest difference", f.max_crossing_difference, "of the path"),
                Measure("accepted, past a limit kinematically", f.accepted_kinematic_past_limit, "", 0),
                Measure("accepted, within the margin kinematically", f.accepted_kinematic_out_of_range, "", 0),
            ),
            f"the check: {f.refused_past_limit} past a limit, {f.refused_zone} within its margin, {f.refused_out_of_reach} "
            f"out of reach; {f.kinematic_singular} paths pass a singularity; resolved rate off the path by at most "
            f"{f.max_tracking_error_m * 1e3:.3f} mm elsewhere",
        ),
        Row(
            "joint limits",
            f"the same motions on the arm: the first {f.accepted_run} accepted and {f.refused_run} refused",
            (
                Measure("accepted, stalled at a limit", f.accepted_run_at_limit, "", 0),
                Measure("accepted, not reached", f.accepted_run_not_reached, ""),
                Measure("accepted, closest to a limit", f.accepted_run_min_limit_gap_deg, "deg"),
                Measure("refused, stalled at a limit", f.refused_run_at_limit, ""),
                Measure("refused, reached", f.refused_run_reached, ""),
            ),
            "plans built past the check; 'stalled': not reached with a joint held at its limit (the runtime's note); "
            f"accepted ones left the line by up to {f.accepted_run_max_deviation_mm:.0f} mm",
        ),
    ]


TURN_PROGRAM = "tool peg\nstart at qdown\nmove by rotz({angle} deg) in tool speed 100 mm/s\n"


def turn_verdict(angle_deg: float) -> str:
    """`cosmos check`'s word on the issue's case, `move by rotz(angle) in tool` from qdown: "" when accepted."""
    try:
        compile_source(TURN_PROGRAM.format(angle=angle_deg), "turn.cos")
    except CosmosError as error:
        return str(error).splitlines()[0]
    return ""


def turn_row() -> Row:
    refused, accepted = turn_verdict(179.0), turn_verdict(-179.0)
    return Row(
        "joint limits",
        "`move by rotz(179 deg) in tool` from qdown (joint 6 would need 359 deg, its limit is 266 deg)",
        (
            Measure("refused naming joint 6", int("joint 6" in refused), "", at_least=1),
            Measure("rotz(-179 deg) refused", int(bool(accepted)), "", 0),
        ),
        "cosmos check: " + (refused.split("error: ", 1)[-1].split(";")[0] or "accepted"),
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m cosmos_lang.validation.joint_limit_paths", description=__doc__.split("\n\n")[0])
    parser.add_argument("--motions", type=int, default=1000, help="random motions checked (default 1000)")
    parser.add_argument("--seed", type=int, default=12)
    parser.add_argument("--sim-accepted", type=int, default=100, help="accepted motions also run on the arm (default 100)")
    parser.add_argument("--sim-refused", type=int, default=100, help="refused motions also run on the arm (default 100)")
    parser.add_argument("--json", metavar="FILE", help="also write the figures and every case's verdicts as JSON")
    args = parser.parse_args(argv)
    result, cases = experiment(args.motions, args.seed, args.sim_accepted, args.sim_refused, progress=print)
    for name, value in dataclasses.asdict(result).items():
        print(f"{name:34s} {value:.4g}" if isinstance(value, float) else f"{name:34s} {value}")
    if args.json:
        rows = [{"problem": c.problem and str(c.problem), "fraction": c.fraction, "kinematic": dataclasses.asdict(c.kinematic),
                 "run": c.run and dataclasses.asdict(c.run)} for c in cases]
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump({"figures": dataclasses.asdict(result), "cases": rows}, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
