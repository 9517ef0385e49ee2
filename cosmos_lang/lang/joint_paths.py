"""Joint limits along a straight-line motion: the check `World.path_joint_limits` makes, in words.

A `line` segment's tool pose runs straight in position and about one fixed axis
in orientation (`setpoints.motion.StraightLine`); the operational-space
controller tracks it, and the joints follow continuously from where they are
(`robot.branch`). A motion is refused when on that branch a joint
- goes past its limit: at run time the arm stops there (`JOINT_LIMIT`), or
- comes within the controller's joint-limit margin of it without passing it
  (`LIMIT_ZONE`): the controller's joint-limit potential (`ControllerConfig.
  joint_limit_zone_rad`, Khatib 1987 eq. (47) in joint space) repels a joint
  within its zone; within half of it the push is strong enough to hold the
  arm off its target (measured: joint 6 from `qdown`, a target 3 deg from the
  limit is reached, one 2 deg from it stops short);
- or the path leaves the arm's reach between two reachable ends (`OUT_OF_REACH`).
A joint that starts within the margin may stay there; it may not turn closer.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from enum import StrEnum
from typing import Callable

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.rotations import exp_so3, exp_so3_many, log_so3
from cosmos_lang.robot.analytic_ik import TWO_PI
from cosmos_lang.robot.branch import BranchPath, Exit, PathFollower
from cosmos_lang.robot.ik import closed_form_seeds, has_closed_form, reach
from cosmos_lang.robot.numeric_branch import NumericPathFollower, joined
from cosmos_lang.robot.arm import Arm
from cosmos_lang.setpoints.task import ControllerConfig

CHECKED_SIZE = 20_000  # motions remembered by PathLimits.check (a few kB each): a 10,000-line program twice over
_CHECKED: OrderedDict = OrderedDict()  # (arm, margin, start, goal, start joints) -> (arm parameters, the answer)
ZONE_FRACTION = 0.5  # of the controller's joint-limit zone: the margin a path must keep from a limit
MIRROR_MIN_RAD = np.radians(175.0)  # "turn the other way" to the mirrored goal: only when it is this near (10 deg)
LONG_WAY_MIN_RAD = np.pi / 2  # the long way round in two moves: only for turns this large (each half <= 135 deg)


class PathProblem(StrEnum):
    JOINT_LIMIT = "joint limit"  # a joint goes past its limit
    LIMIT_ZONE = "limit zone"  # a joint comes within the margin of its limit, not past it
    OUT_OF_REACH = "out of reach"  # no configuration at all reaches the path there


class OtherBranch(StrEnum):
    """Which other configuration holds the pose where the branch leaves the range, within the limits."""

    NONE = "none"  # none: the pose itself is beyond the limits
    WHOLE_TURN = "whole turn"  # the same branch with a joint a whole turn back
    WRIST_FLIP = "wrist flip"  # the wrist flipped (q4 + pi, -q5, q6 + pi): only through the wrist singularity
    ARM = "arm"  # another shoulder or elbow configuration


@dataclass(frozen=True, eq=False)
class JointLimitHit:
    """Where a straight-line motion's joint path leaves the joints' range, and what to do about it."""

    problem: PathProblem
    joint: int  # 1-based, as the docs name them (0 for OUT_OF_REACH)
    angle_rad: float  # the farthest the path turns the joint towards the limit
    limit_rad: float
    margin_rad: float
    fraction: float  # of the way (the path parameter): where it passes the limit, or enters the margin
    along_m: float  # [m] from the start, along the path
    turned_rad: float  # of the motion's rotation, by then
    point_m: np.ndarray  # (3,) the tool point there
    other_branch: OtherBranch
    hint: str

    def where(self) -> str:
        into = f"{self.along_m * 1e3:.0f} mm from the start" if self.along_m >= 5e-4 else f"{_deg(self.turned_rad)} deg into the turn"
        return f"at {self.fraction * 100:.0f} % of the way ({into}, at {_point(self.point_m)})"

    def message(self) -> str:
        j, limit = self.joint, _deg(self.limit_rad)
        if self.problem is PathProblem.OUT_OF_REACH:
            return f"the straight path leaves the arm's reach {self.where()}"
        if self.problem is PathProblem.LIMIT_ZONE:
            gap = _deg(abs(self.limit_rad - self.angle_rad))
            return (
                f"the path turns joint {j} to {_deg(self.angle_rad)} deg, {gap} deg from its limit of {limit} deg "
                f"and comes within {_deg(self.margin_rad)} deg of it {self.where()}; so near a limit the controller's "
                "joint-limit repulsion pushes the arm off its path and can stop it short"
            )
        text = f"the path turns joint {j} past its limit of {limit} deg {self.where()}; it would need {_deg(self.angle_rad)} deg"
        return text + _BRANCH_NOTE[self.other_branch].format(j=j)


_BRANCH_NOTE = {
    OtherBranch.NONE: "",
    OtherBranch.WHOLE_TURN: " (the arm could hold that pose with joint {j} a whole turn round, but cannot get there along this path)",
    OtherBranch.WRIST_FLIP: " (the arm could hold that pose with its wrist flipped, but only through the wrist singularity)",
    OtherBranch.ARM: " (the arm could hold that pose only in another shoulder or elbow configuration)",
}


def _deg(angle_rad: float) -> str:
    """An angle in degrees to 0.1 deg, without trailing zeros: 266, -90.5."""
    text = f"{np.degrees(angle_rad):.1f}".rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def _joints(q_rad) -> str:
    return "joints(" + ", ".join(f"{_deg(v)} deg" for v in q_rad) + ")"


def _point(p) -> str:
    return "(" + ", ".join(f"{1e3 * v:.0f}" for v in p) + ") mm"


def straight_path(start: Pose, goal: Pose) -> Callable[[np.ndarray], np.ndarray]:
    """T_world_tool(s), (n,) -> (n, 4, 4), of the straight-line motion from `start` to `goal`: the position
    linear in s, the orientation about one fixed axis (the shortest way), as `StraightLine.tabulate`."""
    p0, dp = start.position, goal.position - start.position
    R0, w = start.rotation, log_so3(goal.rotation @ start.rotation.T)

    def pose_at(s: np.ndarray) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        T = np.tile(np.eye(4), (len(s), 1, 1))
        T[:, :3, :3] = exp_so3_many(np.outer(s, w)) @ R0
        T[:, :3, 3] = p0 + np.outer(s, dp)
        return T

    return pose_at


@dataclass(frozen=True, eq=False)
class _Followed:
    path: BranchPath
    follower: PathFollower | NumericPathFollower
    exit: Exit | None  # where it passes the limit (JOINT_LIMIT) or comes within the margin (LIMIT_ZONE)
    problem: PathProblem | None


class PathLimits:
    """The joint-limit check of straight-line motions for `arm` under the controller `config`."""

    def __init__(self, arm: Arm, config: ControllerConfig | None = None):
        config = config if config is not None else ControllerConfig()
        self.arm = arm
        self.margin_rad = ZONE_FRACTION * config.joint_limit_zone_rad if config.joint_limit_avoidance else 0.0

    def follow(self, start: Pose, goal: Pose, q_near_rad) -> tuple[np.ndarray, _Followed] | None:
        """(the start configuration, what the branch does); None if the goal has no configuration at all."""
        if not has_closed_form(self.arm):
            return self._follow_numeric(start, goal, q_near_rad)
        follower = PathFollower(self.arm, straight_path(start, goal))
        initial = follower.initial()
        if not np.isfinite(initial[1][-1, :, 0]).any():
            return None  # the goal is out of reach: the reach check says why
        q0 = follower.start(q_near_rad, initial[1][0])
        if q0 is None:
            return None  # the start pose itself is out of reach (not a pose the arm is at)
        path = follower.follow(q0, initial)
        if not path.complete:
            return q0, _Followed(path, follower, None, PathProblem.OUT_OF_REACH)
        crossing = follower.first_exit(path, self.arm.q_min, self.arm.q_max)
        if crossing is not None:  # past a limit: where it passes it (whatever came within the margin before)
            return q0, _Followed(path, follower, crossing, PathProblem.JOINT_LIMIT)
        exit = follower.first_exit(path, *self.bounds(q0))
        return q0, _Followed(path, follower, exit, None if exit is None else PathProblem.LIMIT_ZONE)

    def _follow_numeric(self, start: Pose, goal: Pose, q_near_rad) -> tuple[np.ndarray, _Followed] | None:
        """`follow` for an arm without the closed form (robot/numeric_branch.py): a joint path within the margin's
        range; where there is none, on within the limits (LIMIT_ZONE), then past them (JOINT_LIMIT)."""
        follower = NumericPathFollower(self.arm, straight_path(start, goal))
        q0 = follower.start(q_near_rad)
        if q0 is None or reach(self.arm, goal.matrix(), q0) is None:
            return None  # the start is not a pose the arm is at, or the goal is out of reach: the reach check says why
        low, high = self.bounds(q0)
        within_margin = follower.follow(q0, 0.0, low, high)
        if not within_margin.stopped:
            return q0, _Followed(within_margin.path, follower, None, None)
        path = within_margin.path
        for problem, (low_next, high_next) in ((PathProblem.LIMIT_ZONE, (self.arm.q_min, self.arm.q_max)),
                                               (PathProblem.JOINT_LIMIT, follower.unbounded())):
            onward = follower.follow(path.q_rad[-1], path.end_s, low_next, high_next)
            path = joined(path, onward.path)
            if not onward.stopped:
                exit_low, exit_high = (low, high) if problem is PathProblem.LIMIT_ZONE else (self.arm.q_min, self.arm.q_max)
                return q0, _Followed(path, follower, _first_outside(path, exit_low, exit_high), problem)
        return q0, _Followed(path, follower, None, PathProblem.OUT_OF_REACH)

    def bounds(self, q0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The range a path must keep: the limits less the margin; a joint that starts within the margin may stay."""
        low, high = self.arm.q_min + self.margin_rad, self.arm.q_max - self.margin_rad
        return np.minimum(low, q0), np.maximum(high, q0)

    def accepts(self, start: Pose, goal: Pose, q_near_rad) -> np.ndarray | None:
        """The joints at the end of the motion if it keeps within the range, else None."""
        found = self.follow(start, goal, q_near_rad)
        if found is None or found[1].problem is not None:
            return None
        return found[1].path.q_rad[-1]

    def check(self, start: Pose, goal: Pose, q_near_rad) -> tuple[JointLimitHit | None, np.ndarray | None]:
        """(the hit, or None; the joints at the end of the motion when it has none).

        Remembered (`_CHECKED`): the same motion from the same joints on the same arm gives the same answer, and
        an editor checks a program again at every keystroke, all of it but the line typed unchanged."""
        q_near = np.asarray(q_near_rad, dtype=float)
        key = (id(self.arm.params), self.arm.tool, self.margin_rad, start.position_m, start.quat_wxyz,
               goal.position_m, goal.quat_wxyz, q_near.tobytes())
        found = _CHECKED.get(key)
        if found is not None and found[0] is self.arm.params:  # (the parameters held: their id is not another's)
            try:
                _CHECKED.move_to_end(key)
            except KeyError:  # dropped meanwhile by another thread (the language server checks on two)
                pass
            hit, q_end = found[1]
        else:
            hit, q_end = self._check(start, goal, q_near)
            _CHECKED[key] = (self.arm.params, (hit, q_end))
            while len(_CHECKED) > CHECKED_SIZE:
                _CHECKED.popitem(last=False)
        return hit, (q_end.copy() if q_end is not None else None)

    def _check(self, start: Pose, goal: Pose, q_near_rad) -> tuple[JointLimitHit | None, np.ndarray | None]:
        found = self.follow(start, goal, q_near_rad)
        if found is None:
            return None, None
        q0, followed = found
        if followed.problem is None:
            return None, followed.path.q_rad[-1]
        return self._hit(start, goal, q0, followed), None

    # ------------------------------------------------------------ the report
    def _hit(self, start: Pose, goal: Pose, q0: np.ndarray, f: _Followed) -> JointLimitHit:
        length_m = float(np.linalg.norm(goal.position - start.position))
        angle_rad = float(np.linalg.norm(log_so3(goal.rotation @ start.rotation.T)))
        if f.problem is PathProblem.OUT_OF_REACH:
            s = f.path.end_s
            point = f.follower.pose_at(np.array([s]))[0, :3, 3]
            hint = ("go through a via frame further from the base's vertical axis (the shoulder cannot pass within 150 mm of it)"
                    if has_closed_form(self.arm) else "go through a via frame nearer the arm's base, or move the path")
            return JointLimitHit(PathProblem.OUT_OF_REACH, 0, 0.0, 0.0, self.margin_rad, s, s * length_m, s * angle_rad,
                                 point, OtherBranch.NONE, hint)
        j, s, q_at = f.exit.joint, f.exit.s, f.exit.q_rad
        upper = bool(q_at[j] > f.exit.bound_rad)
        limit = float(self.arm.q_max[j] if upper else self.arm.q_min[j])
        extreme = float(np.max(f.path.q_rad[:, j]) if upper else np.min(f.path.q_rad[:, j]))
        point = f.follower.pose_at(np.array([s]))[0, :3, 3]
        other = self._other_branch(f.follower, s, q_at)
        hint = self._hint(start, goal, q0, j, angle_rad, length_m)
        return JointLimitHit(f.problem, j + 1, extreme, limit, self.margin_rad, s, s * length_m, s * angle_rad, point, other, hint)

    def _other_branch(self, follower, s: float, q_rad: np.ndarray) -> OtherBranch:
        """Which other solution of the pose at `s` is within the limits (the nearest kind of switch)."""
        if isinstance(follower, NumericPathFollower):
            return OtherBranch.NONE  # a redundant arm's other solutions are its self-motion, which the path has used
        table = follower.solutions(np.array([s]))[0]
        finite = np.isfinite(table[:, 0])
        # the branch's own slot: the solution equal to q_rad up to whole turns
        wrapped = np.mod(table - q_rad + np.pi, TWO_PI) - np.pi
        own = int(np.nanargmin(np.where(finite, np.linalg.norm(wrapped, axis=1), np.nan)))
        # each angle's first whole-turn variant above q_min; strictly within, so that the branch itself, a hair
        # past its limit, does not count
        low, high = self.arm.q_min + 1e-9, self.arm.q_max - 1e-9
        lowest = table + TWO_PI * np.ceil((low - table) / TWO_PI)
        within = finite & np.all(lowest <= high, axis=1)
        if within[own]:
            return OtherBranch.WHOLE_TURN
        if within[own ^ 1]:  # slots 2k and 2k + 1: one arm solution, its two wrists
            return OtherBranch.WRIST_FLIP
        return OtherBranch.ARM if within.any() else OtherBranch.NONE

    def _hint(self, start: Pose, goal: Pose, q0: np.ndarray, j: int, angle_rad: float, length_m: float) -> str:
        reverse = self._reverse_hint(start, goal, q0, angle_rad, length_m)
        if reverse:
            return reverse
        other = self._other_start(start, goal, q0)
        if other is not None:
            q, what = other
            return f"start it from another configuration of the same pose ({what}): move joints to {_joints(q)} first"
        low, high = self.arm.q_min + self.margin_rad, self.arm.q_max - self.margin_rad
        for q in closed_form_seeds(self.arm, goal.matrix(), q0):  # nearest the start first
            if np.all((q >= low) & (q <= high)):
                return f"reach the goal with a joint move instead (its path is not straight): move joints to {_joints(q)}"
        return (f"go through a via frame, or choose a goal orientation nearer the start's, so that joint {j + 1} stays "
                f"within {_deg(low[j])} to {_deg(high[j])} deg")

    def _reverse_hint(self, start: Pose, goal: Pose, q0: np.ndarray, angle_rad: float, length_m: float) -> str | None:
        """"Turn the other way", if that keeps within the range: to the mirrored goal when it is near this one,
        and, for a pure turn, the long way round to this very goal in two moves."""
        if angle_rad < LONG_WAY_MIN_RAD:
            return None
        w = log_so3(goal.rotation @ start.rotation.T)  # world axes
        axis_world, axis_tool = w / angle_rad, start.rotation.T @ w / angle_rad

        def named(angle: float) -> str:  # the turn about the motion's axis, as a program writes it
            found = _named_rotation(axis_tool, angle, " in tool") or _named_rotation(axis_world, angle, "")
            return found or f"{_deg(angle)} deg about the same axis"

        options = []
        mirrored = Pose.from_matrix(_with(goal.position, exp_so3(-w) @ start.rotation))
        if angle_rad >= MIRROR_MIN_RAD and self.accepts(start, mirrored, q0) is not None:
            options.append(f"{named(-angle_rad)} ({_deg(TWO_PI - 2.0 * angle_rad)} deg from this goal)")
        if length_m < 5e-4:  # a pure turn: the long way round, in two halves
            half = -(TWO_PI - angle_rad) / 2.0
            middle = Pose.from_matrix(_with(start.position, exp_so3(half * w / angle_rad) @ start.rotation))
            q_middle = self.accepts(start, middle, q0)
            if q_middle is not None and self.accepts(middle, goal, q_middle) is not None:
                options.append(f"{named(half)} twice, for this very orientation")
        if not options:
            return None
        return f"turn the other way instead of {named(angle_rad)}: " + ", or ".join(options)

    def _other_start(self, start: Pose, goal: Pose, q0: np.ndarray) -> tuple[np.ndarray, str] | None:
        """Another configuration of the start pose within the limits from which the path keeps within the range."""
        others = [(q, _switch(q0, q)) for q in closed_form_seeds(self.arm, start.matrix(), q0) if np.max(np.abs(q - q0)) > 1e-6]
        others.sort(key=lambda item: list(OtherBranch).index(item[1]))  # the simplest change first (sort is stable)
        for q, kind in others:
            if self.accepts(start, goal, q) is not None:
                return q, _SWITCH_WORDS[kind].format(turned=_turned(q0, q))
        return None


_SWITCH_WORDS = {
    OtherBranch.WHOLE_TURN: "{turned} a whole turn round",
    OtherBranch.WRIST_FLIP: "the wrist flipped",
    OtherBranch.ARM: "another shoulder or elbow configuration",
}


def _first_outside(path: BranchPath, low: np.ndarray, high: np.ndarray) -> Exit:
    """The first sample of `path` outside [low, high] (a path that leaves them), as an `Exit`."""
    outside = np.any((path.q_rad < low) | (path.q_rad > high), axis=1)
    k = int(np.argmax(outside))
    q = path.q_rad[k]
    joint = int(np.argmax(np.maximum(low - q, q - high)))
    return Exit(joint, float(path.s[k]), q, float(high[joint] if q[joint] > high[joint] else low[joint]))


def _switch(q_from: np.ndarray, q_to: np.ndarray) -> OtherBranch:
    """How two configurations of one pose differ: whole turns of some joints, a wrist flip, or the arm."""
    d = q_to - q_from
    if np.all(np.abs(d - TWO_PI * np.round(d / TWO_PI)) < 1e-6):
        return OtherBranch.WHOLE_TURN
    if np.all(np.abs(d[:3] - TWO_PI * np.round(d[:3] / TWO_PI)) < 1e-6):
        return OtherBranch.WRIST_FLIP
    return OtherBranch.ARM


def _turned(q_from: np.ndarray, q_to: np.ndarray) -> str:
    return " and ".join(f"joint {k + 1}" for k in range(len(q_to)) if abs(q_to[k] - q_from[k]) > np.pi)


def _named_rotation(axis: np.ndarray, angle_rad: float, frame: str) -> str | None:
    """"rotz(-179 deg) in tool" (`frame` " in tool") when `axis` is one of the frame's axes (either sign), else None."""
    k = int(np.argmax(np.abs(axis)))
    if abs(axis[k]) < 1.0 - 1e-9:
        return None
    return f"rot{'xyz'[k]}({_deg(np.sign(axis[k]) * angle_rad)} deg){frame}"


def _with(position: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = rotation, position
    return T
