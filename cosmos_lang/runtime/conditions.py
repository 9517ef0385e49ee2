"""Plan conditions as functions of what the robot senses now, evaluated every servo tick.

Conditions are level-triggered: a condition holds at a tick if it is true on
that tick's measurement, whatever it was before (an `until force > 5 N` that
starts in contact fires at once, not never). Forces and moments are those
the robot applies to the environment, from the wrist sensor, moved to the
tool point; a reading "in" a frame gives its components along that frame's
axes (the moment still about the tool point). `distance to` a moving obstacle
measures to where the obstacle is at the tick's time.
"""

from __future__ import annotations

import math
import operator

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang import plan
from cosmos_lang.lang import units as U
from cosmos_lang.lang.builtins import NUMERIC
from cosmos_lang.lang.plan import CONTACT_THRESHOLD_N, FrameKind, WrenchKind
from cosmos_lang.runtime.targets import resolve_pose
from cosmos_lang.setpoints.obstacles import Obstacle


@dataclass
class Sensed:
    """The measurement of one tick, and the run's memory conditions may refer to."""

    wrench_world: np.ndarray  # (6,) robot on environment, world axes, moment about the tool point [N, N m]
    position_m: np.ndarray  # (3,) tool point
    rotation: np.ndarray  # (3, 3) R_world_tool
    clearance_m: float = float("inf")  # smallest arm-obstacle distance, at the last parameter evaluation
    captured: dict[str, Pose] = field(default_factory=dict)  # `here` poses
    flags: dict[str, bool] = field(default_factory=dict)  # which labelled condition stopped its motion
    time_s: float = 0.0  # [s] the task time of this measurement (where the moving obstacles are)
    obstacles: dict[str, Obstacle] = field(default_factory=dict)  # the plan's obstacles, by name
    variables: dict[str, float] = field(default_factory=dict)  # run-time variables (SI), set by `SetVariable`


Predicate = Callable[[Sensed], bool]
Reader = Callable[[Sensed], float]


def _pose(frame: plan.FrameSpec) -> Callable[[Sensed], tuple[np.ndarray, np.ndarray]]:
    """(R_world_frame, origin) of the world, a fixed or a captured frame, at this tick."""
    match frame.kind:
        case FrameKind.WORLD:
            eye, zero = np.eye(3), np.zeros(3)
            return lambda s: (eye, zero)
        case FrameKind.FIXED:
            R, p = frame.pose.rotation, frame.pose.position
            return lambda s: (R, p)
        case FrameKind.CAPTURED:
            name, right = frame.name, frame.pose

            def captured(s: Sensed):
                pose = s.captured[name] @ right
                return pose.rotation, pose.position

            return captured
    raise ValueError(f"a position is not measured in a frame of kind {frame.kind!r}")


def _axes(frame: plan.FrameSpec) -> Callable[[Sensed], np.ndarray]:
    """R_world_frame of a sensing frame, at this tick."""
    match frame.kind:
        case FrameKind.WORLD:
            eye = np.eye(3)
            return lambda s: eye
        case FrameKind.TOOL:
            return lambda s: s.rotation
        case FrameKind.FIXED:
            R = frame.pose.rotation
            return lambda s: R
        case FrameKind.CAPTURED:
            name = frame.name
            return lambda s: s.captured[name].rotation
    raise ValueError(f"not a sensing frame: {frame.kind!r}")


def reader(value) -> Reader:
    """A function giving the value of a `WrenchValue` or `DistanceValue` (SI) at a tick."""
    if isinstance(value, plan.WrenchValue):
        start = 0 if value.kind is WrenchKind.FORCE else 3
        axes, axis = _axes(value.frame), value.axis
        if axis is None:
            return lambda s: math.hypot(*s.wrench_world[start : start + 3])
        return lambda s: float(axes(s)[:, axis] @ s.wrench_world[start : start + 3])
    if isinstance(value, plan.PositionValue):
        pose, axis = _pose(value.frame), value.axis

        def coordinate(s: Sensed) -> float:
            R, origin = pose(s)
            return float(R[:, axis] @ (s.position_m - origin))

        return coordinate
    if isinstance(value, plan.DistanceValue):
        target = value.target
        if isinstance(target, plan.ObstacleTarget):
            name = target.name

            def to_obstacle(s: Sensed) -> float:
                p = s.obstacles[name].pose_at(s.time_s)[0].position_m
                return math.dist(p, s.position_m)

            return to_obstacle
        return lambda s: float(np.linalg.norm(resolve_pose(target, s.captured).position - s.position_m))
    if isinstance(value, plan.ClearanceValue):
        return lambda s: s.clearance_m
    if isinstance(value, plan.AngleValue):
        return _angle_reader(value)
    if isinstance(value, plan.VariableValue):
        name = value.name
        return lambda s: s.variables[name]
    if isinstance(value, plan.Apply):
        args = tuple(reader(a) for a in value.args)
        function = _ARITHMETIC.get(value.function) or NUMERIC[value.function][2]
        return lambda s: float(function(*(a(s) for a in args)))
    number = float(value)
    return lambda s: number


_ARITHMETIC = {"+": lambda a, b: a + b, "-": lambda a, b: a - b, "*": lambda a, b: a * b, "/": lambda a, b: a / b}


def _angle_reader(value: plan.AngleValue) -> Reader:
    """The tool's angle from a frame: the rotation's angle, or between one axis of each [rad]."""
    target, axis = value.target, value.axis

    def angle(s: Sensed) -> float:
        R_world_frame = resolve_pose(target, s.captured).rotation
        if axis is None:  # the angle of R_frame_tool = R_frame^T R_tool, from its trace
            cosine = 0.5 * (float(np.trace(R_world_frame.T @ s.rotation)) - 1.0)
        else:
            cosine = float(R_world_frame[:, axis] @ s.rotation[:, axis])
        return math.acos(min(1.0, max(-1.0, cosine)))

    return angle


_OPS = {  # (Python's own comparisons: on two floats what numpy's ufuncs give, without a ufunc call every tick)
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
    "==": operator.eq,  # run-time variables only (the checker refuses them on sensor readings)
    "!=": operator.ne,
}


def predicate(condition) -> Predicate:
    """A function telling whether `condition` (a plan condition) holds at a tick."""
    if isinstance(condition, bool):
        return lambda s: condition
    if isinstance(condition, plan.Compare):
        left, right, op = reader(condition.left), reader(condition.right), _OPS[condition.op]
        return lambda s: bool(op(left(s), right(s)))
    if isinstance(condition, plan.Flag):
        name = condition.name
        return lambda s: s.flags.get(name, False)
    if isinstance(condition, plan.Contact):
        return lambda s: math.hypot(*s.wrench_world[:3]) > CONTACT_THRESHOLD_N
    if isinstance(condition, plan.Negation):
        operand = predicate(condition.operand)
        return lambda s: not operand(s)
    if isinstance(condition, plan.Logic):
        a, b = predicate(condition.left), predicate(condition.right)
        if condition.op == "and":
            return lambda s: a(s) and b(s)
        return lambda s: a(s) or b(s)
    raise TypeError(f"not a plan condition: {condition!r}")


def observed(condition, sensed: Sensed) -> str:
    """The measured values a condition compared, in words (for messages: `force z in tool = 5.2 N`)."""
    parts: list[str] = []

    def visit(c):
        if isinstance(c, plan.Compare):
            for side in (c.left, c.right):
                if isinstance(side, plan.WrenchValue):
                    unit = "N" if side.kind is WrenchKind.FORCE else "N m"
                    axis = "" if side.axis is None else " " + ("r" if side.kind is WrenchKind.MOMENT else "") + "xyz"[side.axis]
                    parts.append(f"{side.kind}{axis}{_in(side.frame)} = {reader(side)(sensed):.2f} {unit}")
                elif isinstance(side, plan.DistanceValue):
                    parts.append(f"distance = {reader(side)(sensed) * 1e3:.1f} mm")
                elif isinstance(side, plan.PositionValue):
                    parts.append(f"position {'xyz'[side.axis]}{_in(side.frame)} = {reader(side)(sensed) * 1e3:.1f} mm")
                elif isinstance(side, plan.ClearanceValue):
                    parts.append(f"clearance = {sensed.clearance_m * 1e3:.1f} mm")
                elif isinstance(side, plan.AngleValue):
                    name = "angle" if side.axis is None else f"angle {'xyz'[side.axis]}"
                    parts.append(f"{name} = {math.degrees(reader(side)(sensed)):.1f} deg")
                elif isinstance(side, (plan.VariableValue, plan.Apply)):
                    parts.append(f"{value_text(side)} = {shown(reader(side)(sensed), side.unit)}")
        elif isinstance(c, plan.Contact):
            parts.append(f"|force| = {np.linalg.norm(sensed.wrench_world[:3]):.2f} N")
        elif isinstance(c, plan.Logic):
            visit(c.left)
            visit(c.right)
        elif isinstance(c, plan.Negation):
            visit(c.operand)

    visit(condition)
    return ", ".join(dict.fromkeys(parts))  # a value compared twice (`force z > 9 N and force z < 11 N`) is shown once


def _in(frame: plan.FrameSpec) -> str:
    """' in tool', ' in NAME' for a reading's frame ('' for the world's)."""
    if frame.kind is FrameKind.TOOL:
        return " in tool"
    return f" in {frame.name}" if frame.kind is not FrameKind.WORLD and frame.name else ""


def shown(value_si: float, unit: str) -> str:
    """A run-time value in its display unit: '3', '12.5 mm', '4.20 N'."""
    number = U.in_unit(value_si, unit)
    if unit in ("", "SI"):
        return f"{number:g}" + (" (SI)" if unit else "")
    decimals = 2 if unit in ("N", "N m") else 1
    return f"{number:.{decimals}f} {unit}"


def value_text(value) -> str:
    """A run-time value's expression in words, for messages: 'abs(force x)', 'k', '(distance - 2)'."""
    if isinstance(value, plan.VariableValue):
        return value.name
    if isinstance(value, plan.Apply):
        args = [value_text(a) for a in value.args]
        if value.function in _ARITHMETIC:
            return f"({args[0]} {value.function} {args[1]})"
        return f"{value.function}({', '.join(args)})"
    if isinstance(value, plan.WrenchValue):
        axis = "" if value.axis is None else " " + ("r" if value.kind is WrenchKind.MOMENT else "") + "xyz"[value.axis]
        return f"{value.kind}{axis}{_in(value.frame)}"
    if isinstance(value, plan.PositionValue):
        return f"position {'xyz'[value.axis]}{_in(value.frame)}"
    if isinstance(value, plan.DistanceValue):
        return "distance"
    if isinstance(value, plan.ClearanceValue):
        return "clearance"
    if isinstance(value, plan.AngleValue):
        return "angle" if value.axis is None else f"angle {'xyz'[value.axis]}"
    return f"{float(value):g}"
