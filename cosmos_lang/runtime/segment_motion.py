"""A plan segment as what the servo tracks: kernel rows per tick, and when the motion is done.

- line: a straight line from where the tool is to the target (`StraightLine`),
  tabulated at the servo period; then held at the target, at rest.
- goal: the target is an attractive pole (`GoalAttraction`, Khatib 1987,
  section 10): no trajectory, the servo's velocity saturation sets the pace.
- joints: a joint-space move under one time scaling for all joints, tracked
  in operational space through its image (forward kinematics of q(t)).
- dwell: hold a pose, at rest.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields

import numpy as np

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.osc import setpoint_row, table_rows
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang import plan
from cosmos_lang.lang.plan import SegmentKind
from cosmos_lang.robot.arm import Arm
from cosmos_lang.runtime.targets import resolve_pose
from cosmos_lang.errors import SimulationError
from cosmos_lang.setpoints.jerk_limited import AxisState, stop_from
from cosmos_lang.setpoints.motion import CartesianSample, CartesianTable, GoalAttraction, MotionLimits, StraightLine
from cosmos_lang.setpoints.path import ArcTo, LineTo, build_path
from cosmos_lang.setpoints.path_motion import PathMotion
from cosmos_lang.setpoints.profiles import Profile, TimeScaling

SETTLE_S = 3.0  # [s] after its trajectory, the time a motion has to settle at its target
GOAL_MARGIN_S = 10.0  # [s] beyond its straight-line time at full speed, the time `go to` has to arrive


@dataclass(frozen=True, eq=False)
class Brake:
    """A smooth stop of a trajectory: its rows from the moment it begins, at rest at the end."""

    rows: np.ndarray  # (n, ROW_SIZE)
    distance_m: float  # [m] along the path, from where the setpoint was when the stop began to rest
    duration_s: float  # [s] from the beginning of the stop to rest


@dataclass(frozen=True, eq=False)
class SegmentMotion:
    """Kernel rows for the ticks of a segment; the last one holds after the trajectory ends."""

    kind: SegmentKind
    rows: np.ndarray  # (n, ROW_SIZE): row k for tick k; ticks beyond n use rows[-1]
    trajectory_s: float  # [s] the trajectory's length (0 for goal and dwell)
    target: Pose | None  # where the motion ends (None: a dwell holds where it started)
    limit_s: float  # [s] by when it must be done, at the latest (timeouts aside)
    brake: Callable[[float], Brake | None] | None = None  # the stop from time t into the trajectory (None: stop at once)
    path: PathMotion | None = None  # a path's motion (its length, the nearest point for the deviation)
    leg_ends_s: tuple[float, ...] = ()  # a chain of blended segments: when each one's part ends [s]

    def row(self, k: int) -> np.ndarray:
        return self.rows[k] if k < len(self.rows) else self.rows[-1]

    def stop_from(self, t_s: float) -> Brake | None:
        """How the setpoint comes to rest if the motion must stop `t_s` into it (None: it is at rest, or cannot brake)."""
        if self.brake is None or t_s >= self.trajectory_s:
            return None
        return self.brake(t_s)


def _held(table_row: np.ndarray) -> np.ndarray:
    """A row at rest at the given row's pose."""
    row = table_row.copy()
    row[K.R_V : K.R_A + 6] = 0.0
    return row


def _tabulated(table: CartesianTable) -> np.ndarray:
    rows = table_rows(table)
    return np.vstack([rows, _held(rows[-1])])


def line_motion(start: Pose, target: Pose, limits, profile: Profile, period_s: float) -> SegmentMotion:
    line = StraightLine(start, target, limits, profile)
    times = np.arange(0.0, line.duration_s + period_s, period_s)

    length_m = float(np.linalg.norm(target.position - start.position))

    def brake(t_s: float) -> Brake | None:
        # The quickest stop of s within the line's own limits (ruckig's velocity interface): its bound on the 2nd
        # derivative of s and, for a jerk-limited line, on the 3rd; a trapezoid has none: it reaches the 2nd in one tick.
        s, sd, sdd = (float(v) for v in line.timing.evaluate(t_s))
        if sd <= 0.0:
            return None
        a_max = max(line.timing.sdd_max, abs(sdd))
        jerk = line.timing.sddd_max if np.isfinite(line.timing.sddd_max) else a_max / period_s
        stop = stop_from(AxisState(s, sd, sdd), a_max, jerk)
        if stop.final.position >= 1.0:  # it cannot stop before the end: the planned deceleration is the stop
            ticks = np.arange(t_s, line.duration_s + period_s, period_s)
            return Brake(_tabulated(line.tabulate(ticks)), (1.0 - s) * length_m, line.duration_s - t_s)
        ticks = np.arange(0.0, stop.duration_s + period_s, period_s)
        ss, ssd, ssdd, _ = stop.evaluate(ticks)
        return Brake(_tabulated(line.along(ticks, ss, ssd, ssdd)), (stop.final.position - s) * length_m, stop.duration_s)

    return SegmentMotion(SegmentKind.LINE, _tabulated(line.tabulate(times)), line.duration_s, target, line.duration_s + SETTLE_S, brake)


def goal_motion(start: Pose, target: Pose, limits) -> SegmentMotion:
    pole = GoalAttraction(target, limits.v_max_m_s, limits.w_max_rad_s)
    distance = float(np.linalg.norm(target.position - start.position))
    return SegmentMotion(SegmentKind.GOAL, setpoint_row(pole)[None, :], 0.0, target, distance / limits.v_max_m_s + GOAL_MARGIN_S)


def joint_motion(arm: Arm, q_start, q_target, limits, profile: Profile, period_s: float) -> SegmentMotion:
    """q(t) = q0 + s(t) (q1 - q0), s timed by the largest joint travel; tracked through its Cartesian image."""
    q0, q1 = np.asarray(q_start, dtype=float), np.asarray(q_target, dtype=float)
    travel = float(np.max(np.abs(q1 - q0)))
    target = Pose.from_matrix(arm.tool_pose(q1))
    if travel < 1e-9:
        return dwell_motion(target)
    timing = TimeScaling.fit(profile, limits.w_max_rad_s / travel, limits.alpha_max_rad_s2 / travel, limits.j_max_rad_s3 / travel)
    times = np.arange(0.0, timing.duration_s + period_s, period_s)
    s, sd, sdd = timing.evaluate(times)
    n = len(times)
    positions, rotations = np.empty((n, 3)), np.empty((n, 3, 3))
    velocities = np.empty((n, 6))
    for k in range(n):
        q = q0 + s[k] * (q1 - q0)
        T = arm.tool_pose(q)
        positions[k], rotations[k] = T[:3, 3], T[:3, :3]
        velocities[k] = arm.tool_jacobian(q) @ (sd[k] * (q1 - q0))
    accelerations = np.gradient(velocities, times, axis=0) if n > 1 else np.zeros((n, 6))
    table = CartesianTable(times, positions, rotations, velocities, accelerations)
    return SegmentMotion(SegmentKind.JOINTS, _tabulated(table), timing.duration_s, target, timing.duration_s + SETTLE_S)


def dwell_motion(pose: Pose) -> SegmentMotion:
    return SegmentMotion(SegmentKind.DWELL, setpoint_row(CartesianSample.at_rest(pose))[None, :], 0.0, None, np.inf)


def _legs(segment: plan.Segment, start: Pose, captured: dict[str, Pose], blend_at_end: bool) -> list[LineTo | ArcTo]:
    """A line or path segment as legs of a path from `start`; its last corner rounded only if `blend_at_end`."""
    end_blend = segment.blend_m if blend_at_end else 0.0
    if segment.kind is SegmentKind.LINE:
        return [LineTo(resolve_pose(segment.target, captured, start), end_blend)]
    points = [resolve_pose(p, captured, start) for p in segment.target.points]
    if segment.target.arc:
        return [ArcTo(tuple(float(v) for v in points[0].position), points[1], end_blend)]
    return [LineTo(p, segment.blend_m) for p in points[:-1]] + [LineTo(points[-1], end_blend)]


def chain_limits(segments) -> MotionLimits:
    """The limits a chain of blended motions moves within: the strictest of each, but the speed.

    The speed is the highest of the chain's: each motion keeps its own as a limit on its legs
    (`PathMotion.plan(leg_speeds_m_s=...)`).
    """
    limits = [s.limits for s in segments]
    strictest = {f.name: min(getattr(m, f.name) for m in limits) for f in fields(MotionLimits)}
    return MotionLimits(**{**strictest, "v_max_m_s": max(m.v_max_m_s for m in limits)})


def path_motion(segments, start: Pose, captured: dict[str, Pose], period_s: float) -> SegmentMotion:
    """Segments (one, or a chain of blended line and path segments) as one path under one jerk-limited timing.

    Each segment's legs follow the last one's target (a relative move is relative to where the
    previous one was going, since the motion never stops there); corners between segments are
    rounded within the blend of the segment before. `leg_ends_s` says when each segment's part ends.
    """
    legs, counts, at = [], [], start
    for k, segment in enumerate(segments):
        part = _legs(segment, at, captured, blend_at_end=k < len(segments) - 1)
        legs += part
        counts.append(len(part))
        at = part[-1].target
    limits = chain_limits(segments)
    try:
        path = build_path(start, legs, limits)
    except ValueError as why:  # a degenerate arc, or a zero-length path through captured frames
        raise SimulationError(f"the path cannot be followed: {why}") from None
    owner = [k for k, n in enumerate(counts) for _ in range(n)]  # the segment of each leg
    leg_speeds = [segments[owner[leg]].limits.v_max_m_s for leg in path.legs]  # the legs that go somewhere
    motion = PathMotion.plan(path, limits, leg_speeds_m_s=leg_speeds)
    times = np.arange(0.0, motion.duration_s + period_s, period_s)
    s_m = motion.timing.evaluate(times)[0]
    knots = path.orientation.knots_m  # at each leg's end (the middle of its rounded corner)
    # a segment ends at the knot after its last leg that goes somewhere (where it starts, if none does)
    last = np.cumsum(counts) - 1
    ends = [float(times[min(int(np.searchsorted(s_m, knots[sum(leg <= i for leg in path.legs)] - 1e-9)), len(times) - 1)]) for i in last]

    def brake(t_s: float) -> Brake | None:
        stop = motion.stop_at(t_s)
        ticks = np.arange(t_s, stop.motion.duration_s + period_s, period_s)
        return Brake(_tabulated(stop.motion.tabulate(ticks)), stop.distance_m, stop.duration_s)

    return SegmentMotion(SegmentKind.PATH, _tabulated(motion.tabulate(times)), motion.duration_s, at,
                         motion.duration_s + SETTLE_S, brake, motion, tuple(ends))


def segment_motion(
    segment: plan.Segment, arm: Arm, start: Pose, q_start, hold: Pose, captured: dict[str, Pose], period_s: float
) -> SegmentMotion:
    """The motion of `segment` starting at the tool pose `start` (joints `q_start`); a dwell holds `hold`."""
    match segment.kind:
        case SegmentKind.DWELL:
            return dwell_motion(hold)
        case SegmentKind.JOINTS:
            return joint_motion(arm, q_start, segment.target.q_rad, segment.limits, segment.profile, period_s)
        case SegmentKind.GOAL:
            return goal_motion(start, resolve_pose(segment.target, captured, start), segment.limits)
        case SegmentKind.LINE:
            return line_motion(start, resolve_pose(segment.target, captured, start), segment.limits, segment.profile, period_s)
        case SegmentKind.PATH:
            return path_motion([segment], start, captured, period_s)
    raise ValueError(f"no motion for a segment of kind {segment.kind!r}")
