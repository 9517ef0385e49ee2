"""The values a program computes when it is compiled, and the measured ones it can only name.

Everything that does not depend on the robot's state is computed at compile
time: quantities (SI value and dimension), frames, joint configurations,
booleans, strings. What is measured (the sensed wrench, distances, contact,
condition flags, poses captured with `here`) stays symbolic and is evaluated
by the runtime every servo tick.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang import plan
from cosmos_lang.lang.units import Dim


@dataclass(frozen=True)
class Quantity:
    value: float  # SI
    dim: Dim


@dataclass(frozen=True)
class Frame:
    pose: Pose  # T_world_frame


@dataclass(frozen=True)
class CapturedFrame:
    """left * (the pose captured by `here name`) * right, known at run time."""

    left: Pose
    name: str
    right: Pose


@dataclass(frozen=True)
class Joints:
    q_rad: tuple[float, ...]


@dataclass(frozen=True)
class Vector:
    items: tuple[Quantity, ...]


@dataclass(frozen=True)
class Reading:
    """A number known only at run time (a sensed force, a distance, a run-time variable, a function of them), of dimension `dim`."""

    value: plan.Value  # a reading, a run-time variable, or a function of them
    dim: Dim


@dataclass(frozen=True)
class RuntimeVariable:
    """A `let` variable whose value is known only at run time (a loop may leave early, or a branch on
    the robot's state changed it): the value of its binding; its uses read `plan.VariableValue`."""

    dim: Dim
    since: object  # the Span of the statement that made it run-time (for messages)


@dataclass(frozen=True)
class Measured:
    """A measured truth value (a condition)."""

    condition: plan.Condition


@dataclass(frozen=True)
class Failed:
    """The value of a name whose declaration had an error (already reported)."""


@dataclass(frozen=True)
class Procedure:
    name: str
    params: tuple  # ast.Param
    body: tuple  # ast statements
    scope: object  # the scope it was declared in (lexical)


Value = Union[Quantity, Frame, CapturedFrame, Joints, Vector, Reading, Measured, bool, str, Procedure]


def type_name(value) -> str:
    from cosmos_lang.lang.units import name_of

    if isinstance(value, Quantity):
        return name_of(value.dim)
    return {
        Frame: "a frame",
        CapturedFrame: "a frame captured with `here`",
        Joints: "a joint configuration",
        Vector: "a vector",
        Reading: "a measured value",
        RuntimeVariable: "a run-time value",
        Measured: "a measured condition",
        bool: "a truth value",
        str: "a string",
        Procedure: "a procedure",
    }.get(type(value), type(value).__name__)
