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

from dataclasses import dataclass

import numpy as np

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.osc import setpoint_row, table_rows
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang import plan
from cosmos_lang.lang.plan import SegmentKind
from cosmos_lang.robot.puma560 import Puma560
from cosmos_lang.runtime.targets import resolve_pose
from cosmos_lang.setpoints.motion import CartesianSample, CartesianTable, GoalAttraction, StraightLine
from cosmos_lang.setpoints.profiles import Profile, TimeScaling

SETTLE_S = 3.0  # [s] after its trajectory, the time a motion has to settle at its target
GOAL_MARGIN_S = 10.0  # [s] beyond its straight-line time at full speed, the time `go to` has to arrive


@dataclass(frozen=True, eq=False)
class SegmentMotion:
    """Kernel rows for the ticks of a segment; the last one holds after the trajectory ends."""

    kind: SegmentKind
    rows: np.ndarray  # (n, ROW_SIZE): row k for tick k; ticks beyond n use rows[-1]
    trajectory_s: float  # [s] the trajectory's length (0 for goal and dwell)
    target: Pose | None  # where the motion ends (None: a dwell holds where it started)
    limit_s: float  # [s] by when it must be done, at the latest (timeouts aside)

    def row(self, k: int) -> np.ndarray:
        return self.rows[k] if k < len(self.rows) else self.rows[-1]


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
    return SegmentMotion(SegmentKind.LINE, _tabulated(line.tabulate(times)), line.duration_s, target, line.duration_s + SETTLE_S)


def goal_motion(start: Pose, target: Pose, limits) -> SegmentMotion:
    pole = GoalAttraction(target, limits.v_max_m_s, limits.w_max_rad_s)
    distance = float(np.linalg.norm(target.position - start.position))
    return SegmentMotion(SegmentKind.GOAL, setpoint_row(pole)[None, :], 0.0, target, distance / limits.v_max_m_s + GOAL_MARGIN_S)


def joint_motion(arm: Puma560, q_start, q_target, limits, profile: Profile, period_s: float) -> SegmentMotion:
    """q(t) = q0 + s(t) (q1 - q0), s timed by the largest joint travel; tracked through its Cartesian image."""
    q0, q1 = np.asarray(q_start, dtype=float), np.asarray(q_target, dtype=float)
    travel = float(np.max(np.abs(q1 - q0)))
    target = Pose.from_matrix(arm.tool_pose(q1))
    if travel < 1e-9:
        return dwell_motion(target)
    timing = TimeScaling.fit(profile, limits.w_max_rad_s / travel, limits.alpha_max_rad_s2 / travel)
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


def segment_motion(
    segment: plan.Segment, arm: Puma560, start: Pose, q_start, hold: Pose, captured: dict[str, Pose], period_s: float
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
    raise ValueError(f"no motion for a segment of kind {segment.kind!r}")
