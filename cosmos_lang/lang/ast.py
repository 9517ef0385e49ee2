"""The typed syntax tree of a COSMOS program: frozen dataclasses, every node with its source span."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Union

from cosmos_lang.lang.source import Span

AXES = ("x", "y", "z", "rx", "ry", "rz")


# ---------------------------------------------------------------- kinds
# StrEnums: each member is its word of the language, so messages and listings print it as written.
class FrameRefKind(StrEnum):
    TOOL = "tool"
    WORLD = "world"
    NAMED = "named"


class WrenchKind(StrEnum):
    FORCE = "force"
    MOMENT = "moment"


class ShapeKind(StrEnum):
    BOX = "box"
    CYLINDER = "cylinder"
    CONE = "cone"
    SPHERE = "sphere"


class ObjectOptionKind(StrEnum):
    INFLUENCE = "influence"
    REPEL = "repel"
    VELOCITY = "velocity"  # moving velocity (vx, vy, vz)
    PATH = "path"  # moving path t0, F0, t1, F1, ...
    FRICTION = "friction"  # a fixture's coefficient of sliding friction, and its tolerance


class AxisSpecKind(StrEnum):
    FORCE = "force"
    MOMENT = "moment"
    STIFFNESS = "stiffness"
    HOLD = "hold"
    DEVIATION = "deviation"


class DeclareKind(StrEnum):
    CONST = "const"
    LET = "let"
    FRAME = "frame"


class Distribution(StrEnum):
    """How a tolerance's deviation is drawn: uniform within +-amount, or normal with sigma = amount."""

    UNIFORM = "uniform"
    NORMAL = "normal"


class ObjectKind(StrEnum):
    OBSTACLE = "obstacle"
    FIXTURE = "fixture"


class MotionKind(StrEnum):
    MOVE_TO = "move_to"
    MOVE_BY = "move_by"
    JOINTS = "joints"  # move joints to
    GO_TO = "go_to"
    APPROACH = "approach"
    DEPART = "depart"
    MOVE_THROUGH = "move_through"  # move through (F1, ..., Fn): target is Fn, vias F1 .. Fn-1
    MOVE_ARC = "move_arc"  # move arc via F1 to F2: target is F2, vias (F1,)


# ---------------------------------------------------------------- expressions
@dataclass(frozen=True)
class Quantity:
    value: float
    unit: str | None  # as written ("mm", "N m", ...), None for a bare number
    span: Span


@dataclass(frozen=True)
class String:
    value: str
    span: Span


@dataclass(frozen=True)
class Bool:
    value: bool
    span: Span


@dataclass(frozen=True)
class Name:
    name: str
    span: Span


@dataclass(frozen=True)
class Call:
    name: str
    args: tuple["Expr", ...]
    span: Span


@dataclass(frozen=True)
class Binary:
    op: str  # + - * /
    left: "Expr"
    right: "Expr"
    span: Span


@dataclass(frozen=True)
class Compare:
    op: str  # < <= > >= == !=
    left: "Expr"
    right: "Expr"
    span: Span


@dataclass(frozen=True)
class Logic:
    op: str  # and, or
    left: "Expr"
    right: "Expr"
    span: Span


@dataclass(frozen=True)
class Not:
    operand: "Expr"
    span: Span


@dataclass(frozen=True)
class Negate:
    operand: "Expr"
    span: Span


@dataclass(frozen=True)
class Vector:
    items: tuple["Expr", ...]
    span: Span


@dataclass(frozen=True)
class Here:
    span: Span


@dataclass(frozen=True)
class FrameRef:
    kind: FrameRefKind
    name: str | None
    span: Span


@dataclass(frozen=True)
class WrenchReading:
    kind: WrenchKind
    axis: str | None  # None: the magnitude
    frame: FrameRef | None  # None: the world (for the magnitude it does not matter)
    span: Span


@dataclass(frozen=True)
class AngleReading:
    """angle to FRAME (the whole rotation) or angle x|y|z to FRAME (between the tool's and the frame's axis)."""

    axis: str | None  # x, y, z; None: the rotation angle
    target: "Expr"
    span: Span


@dataclass(frozen=True)
class PositionReading:
    axis: str  # x, y or z
    frame: FrameRef | None  # None: the world
    span: Span


@dataclass(frozen=True)
class DistanceReading:
    target: "Expr"
    span: Span


@dataclass(frozen=True)
class ContactReading:
    span: Span


@dataclass(frozen=True)
class ClearanceReading:
    span: Span


Expr = Union[
    Quantity, String, Bool, Name, Call, Binary, Compare, Logic, Not, Negate, Vector, Here, WrenchReading, DistanceReading, ContactReading,
    ClearanceReading, PositionReading, AngleReading,
]


# ---------------------------------------------------------------- statement parts
@dataclass(frozen=True)
class Option:
    """A named setting: tool options, gains, motion options (speed, accel, jerk, turn, profile, blend)."""

    name: str
    value: Expr | str
    span: Span


@dataclass(frozen=True)
class UntilItem:
    condition: Expr | None  # None for a timeout
    timeout: Expr | None
    label: str | None
    span: Span


@dataclass(frozen=True)
class Shape:
    kind: ShapeKind
    dims: tuple[Expr, ...]
    span: Span


@dataclass(frozen=True)
class Part:
    shape: Shape
    at: Expr | None
    span: Span


@dataclass(frozen=True)
class ObjectOption:
    kind: ObjectOptionKind
    values: tuple[Expr, ...]  # path: time, frame, time, frame, ...
    span: Span
    vary: "Vary | None" = None  # friction's tolerance


@dataclass(frozen=True)
class AxisSpec:
    axis: str  # x y z rx ry rz
    kind: AxisSpecKind
    values: tuple[Expr, ...]  # force/moment: (value, limit); stiffness: (k,) or (k, damping); deviation: (d,)
    span: Span


@dataclass(frozen=True)
class Param:
    name: str
    type: str
    span: Span


# ---------------------------------------------------------------- statements
@dataclass(frozen=True)
class ToolDecl:
    name: str
    options: tuple[Option, ...]
    span: Span


@dataclass(frozen=True)
class RobotDecl:
    """`robot panda` (`name`) or `robot "my_arm.urdf"` (`path`, as written): the arm the program is for."""

    name: str | None
    path: str | None
    span: Span


@dataclass(frozen=True)
class StartDecl:
    at: Expr
    span: Span


@dataclass(frozen=True)
class RatesDecl:
    servo: Expr
    parameters: Expr
    span: Span


@dataclass(frozen=True)
class GainsDecl:
    options: tuple[Option, ...]
    span: Span


@dataclass(frozen=True)
class VaryItem:
    """One varied coordinate: `x 2 mm`, `rz normal 1 deg` (axis None for a const's `vary 0.2 mm`)."""

    axis: str | None  # x y z rx ry rz
    distribution: Distribution
    amount: Expr
    span: Span


@dataclass(frozen=True)
class Vary:
    """A tolerance: `vary x 2 mm, y 2 mm, rz 3 deg` after a frame's or an object's pose, `vary 0.2 mm` after a const."""

    items: tuple[VaryItem, ...]
    span: Span


@dataclass(frozen=True)
class Declare:
    """const / let / frame NAME = expr [vary ...]."""

    kind: DeclareKind
    name: str
    value: Expr
    span: Span
    vary: Vary | None = None


@dataclass(frozen=True)
class Assign:
    name: str
    value: Expr
    span: Span


@dataclass(frozen=True)
class ObjectDecl:
    kind: ObjectKind
    name: str
    parts: tuple[Part, ...]
    at: Expr
    options: tuple[ObjectOption, ...]
    span: Span
    vary: Vary | None = None  # the pose's tolerance on the real cell


@dataclass(frozen=True)
class ProcDecl:
    name: str
    params: tuple[Param, ...]
    body: tuple["Statement", ...]
    span: Span


@dataclass(frozen=True)
class CallStmt:
    name: str
    args: tuple[Expr, ...]
    span: Span


@dataclass(frozen=True)
class Include:
    path: str
    span: Span


@dataclass(frozen=True)
class Motion:
    """move to / move by / move through / move arc / move joints to / go to / approach / depart."""

    kind: MotionKind
    target: Expr  # the pose, the offset, the joints, or (depart) the distance
    distance: Expr | None  # approach: how far before the target
    frame: FrameRef | None  # move by ... in FRAME
    options: tuple[Option, ...]
    until: tuple[UntilItem, ...]
    span: Span
    vias: tuple[Expr, ...] = ()  # move through: the frames before the last; move arc: the point it passes


@dataclass(frozen=True)
class Wait:
    duration: Expr | None
    until: tuple[UntilItem, ...]
    span: Span


@dataclass(frozen=True)
class HereStmt:
    name: str
    span: Span


@dataclass(frozen=True)
class Comply:
    frame: FrameRef
    on_tool: bool
    axes: tuple[AxisSpec, ...]
    body: tuple["Statement", ...]
    span: Span


@dataclass(frozen=True)
class Guard:
    condition: Expr
    span: Span


@dataclass(frozen=True)
class Expect:
    condition: Expr
    span: Span


@dataclass(frozen=True)
class If:
    condition: Expr
    then: tuple["Statement", ...]
    otherwise: tuple["Statement", ...]
    span: Span


@dataclass(frozen=True)
class While:
    condition: Expr
    body: tuple["Statement", ...]
    span: Span


@dataclass(frozen=True)
class Repeat:
    count: Expr
    body: tuple["Statement", ...]
    span: Span


@dataclass(frozen=True)
class Print:
    items: tuple[Expr, ...]
    span: Span


@dataclass(frozen=True)
class Stop:
    span: Span


@dataclass(frozen=True)
class Defaults:
    """defaults speed V accel A jerk J turn W profile P blend R: for the Cartesian motions after it, to the block's end."""

    options: tuple[Option, ...]
    span: Span


@dataclass(frozen=True)
class Break:
    """Leave the innermost loop."""

    span: Span


@dataclass(frozen=True)
class Continue:
    """Go on with the innermost loop's next pass."""

    span: Span


Statement = Union[
    RobotDecl, ToolDecl, StartDecl, RatesDecl, GainsDecl, Declare, Assign, ObjectDecl, ProcDecl, CallStmt, Include,
    Motion, Wait, HereStmt, Comply, Guard, Expect, If, While, Repeat, Print, Stop, Break, Continue, Defaults,
]  # fmt: skip


@dataclass(frozen=True)
class Program:
    filename: str
    statements: tuple[Statement, ...]
