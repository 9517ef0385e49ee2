"""The plan: what a compiled program asks the runtime to do, as plain values.

A plan is a small state machine: a list of instructions run from the first,
where `Branch` and `Jump` redirect the flow on conditions measured at run
time. Motion instructions (`Segment`) carry everything the controller needs
for one stretch of motion: the target or goal, the limits, the compliance
(frame, selection, forces), the termination conditions, the timeout, the
guards in force, and the source span they came from. All values are SI.

The kinds the runtime dispatches on are `StrEnum`s (`SegmentKind`, `FrameKind`,
`WrenchKind`; the profile is `setpoints.profiles.Profile`): each member equals
its string, so the plan's JSON (`to_dict`) and every comparison with the
string stay as they were, and a dataclass given the string holds the member.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Union

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.shapes import PlacedShape
from cosmos_lang.lang.ast import Distribution
from cosmos_lang.lang.plan_json import from_plain, to_plain
from cosmos_lang.lang.source import Span, code_of, statement_code
from cosmos_lang.robot.choice import DEFAULT_ROBOT, RobotChoice
from cosmos_lang.setpoints.compliance import Compliance
from cosmos_lang.setpoints.motion import MotionLimits
from cosmos_lang.setpoints.obstacles import Obstacle
from cosmos_lang.setpoints.profiles import Profile
from cosmos_lang.setpoints.task import ControllerConfig

CONTACT_THRESHOLD_N = 2.0  # `contact`: the sensed force is above this


class SegmentKind(StrEnum):
    """How a motion segment moves (runtime/segment_motion.py)."""

    LINE = "line"  # a straight line to the target, timed by the profile
    GOAL = "goal"  # the target is an attractive pole (Khatib 1987, section 10): no trajectory
    JOINTS = "joints"  # a joint-space move to a configuration
    DWELL = "dwell"  # stay where the tool is
    PATH = "path"  # through via frames (straight legs), or along an arc (setpoints/path.py)


class FrameKind(StrEnum):
    """The frame a reading or a relative move is expressed in."""

    WORLD = "world"
    TOOL = "tool"  # the tool frame at this tick
    FIXED = "fixed"  # a pose known when the program is compiled
    CAPTURED = "captured"  # a pose recorded by `here NAME` (composed with a fixed right factor)


class WrenchKind(StrEnum):
    """Which half of the sensed wrench a reading takes."""

    FORCE = "force"  # [N]
    MOMENT = "moment"  # [N m], about the tool point


# ---------------------------------------------------------------- targets
@dataclass(frozen=True)
class PoseTarget:
    """An absolute pose of the tool point in the world."""

    pose: Pose


@dataclass(frozen=True)
class CapturedTarget:
    """left * (the pose captured by `here name`) * right."""

    left: Pose
    name: str
    right: Pose


@dataclass(frozen=True)
class RelativeTarget:
    """The pose at the segment's start moved by `delta`, expressed in `frame` (`FrameKind.TOOL`, `.WORLD` or a fixed pose)."""

    delta: Pose
    frame: Union[FrameKind, Pose]

    def __post_init__(self) -> None:
        if not isinstance(self.frame, Pose):
            frame = FrameKind(self.frame)
            if frame not in (FrameKind.TOOL, FrameKind.WORLD):
                raise ValueError(f"a relative move is in the tool, the world or a fixed pose, not {frame.value!r}")
            object.__setattr__(self, "frame", frame)

    def apply(self, start: Pose) -> Pose:
        """The target for a segment that starts at `start`."""
        match self.frame:
            case FrameKind.TOOL:
                return start @ self.delta
            case FrameKind.WORLD:
                R = np.eye(3)
            case Pose() as fixed:
                R = fixed.rotation
        T = np.eye(4)
        T[:3, :3] = R @ self.delta.rotation @ R.T @ start.rotation
        T[:3, 3] = start.position + R @ self.delta.position
        return Pose.from_matrix(T)


@dataclass(frozen=True)
class JointTarget:
    q_rad: tuple[float, ...]


@dataclass(frozen=True)
class ObstacleTarget:
    """The frame of the moving obstacle `name` where it is at the tick (`distance to NAME`); `start`: at time 0."""

    name: str
    start: Pose


@dataclass(frozen=True)
class PathTarget:
    """The frames a path passes, in order, the last where it ends (each a pose or a captured frame).

    `arc`: the circular arc from the start through points[0]'s position to points[1]
    (`move arc via F1 to F2`); else straight legs through every point (`move through (...)`).
    """

    points: tuple[Union[PoseTarget, CapturedTarget], ...]
    arc: bool = False


Target = Union[PoseTarget, CapturedTarget, RelativeTarget, JointTarget, ObstacleTarget, PathTarget]


# ---------------------------------------------------------------- conditions (evaluated every servo tick)
@dataclass(frozen=True)
class FrameSpec:
    """A frame for sensing: the world, the tool, a fixed pose (`pose`), or a captured one (`name` @ `pose`)."""

    kind: FrameKind
    pose: Pose | None = None
    name: str | None = None  # the frame's name in the program (captured: the `here` name; fixed: as written)

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", FrameKind(self.kind))


@dataclass(frozen=True)
class WrenchValue:
    """The sensed force or moment (robot on environment): along one axis of `frame`, or the magnitude."""

    kind: WrenchKind
    axis: int | None  # 0, 1, 2 for x, y, z; None: the magnitude
    frame: FrameSpec

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", WrenchKind(self.kind))


@dataclass(frozen=True)
class PositionValue:
    """The tool point's coordinate along one axis of `frame`, from the frame's origin [m]."""

    axis: int  # 0, 1, 2 for x, y, z
    frame: FrameSpec


@dataclass(frozen=True)
class DistanceValue:
    """How far the tool point is from the target's position [m]."""

    target: Target


@dataclass(frozen=True)
class ClearanceValue:
    """The smallest distance between the arm (links and tool) and any obstacle [m]; inf without obstacles."""


@dataclass(frozen=True)
class AngleValue:
    """How far the tool is turned from a frame [rad], in [0, pi].

    `axis` None: the angle of the rotation from the frame's orientation to the tool's. `axis`
    0, 1, 2: the angle between the tool's x, y or z axis and the frame's (a tilt).
    """

    target: "Target"  # whose orientation counts (a pose or a captured frame)
    axis: int | None


@dataclass(frozen=True)
class VariableValue:
    """A program variable whose value is known only at run time (docs/language.md, run-time variables)."""

    name: str
    unit: str = ""  # the unit it is shown in (lang.units.display_unit); '' for a plain number


@dataclass(frozen=True)
class Apply:
    """A function of values at least one of which is measured, evaluated when it is read (SI).

    `function`: abs, min, max, sqrt, sin, cos, tan, atan2, or an arithmetic operator + - * /;
    the compiler has checked the units.
    """

    function: str
    args: tuple["Value", ...]
    unit: str = ""  # the result's unit as shown (lang.units.display_unit); '' for a plain number


Value = Union[WrenchValue, PositionValue, DistanceValue, ClearanceValue, AngleValue, VariableValue, Apply, float]


@dataclass(frozen=True)
class Compare:
    op: str  # < <= > >= == !=
    left: Value
    right: Value


@dataclass(frozen=True)
class Flag:
    """True if the labelled condition `name` stopped the last motion that could set it."""

    name: str


@dataclass(frozen=True)
class Contact:
    """The sensed force exceeds CONTACT_THRESHOLD_N."""


@dataclass(frozen=True)
class Logic:
    op: str  # and, or
    left: "Condition"
    right: "Condition"


@dataclass(frozen=True)
class Negation:
    operand: "Condition"


Condition = Union[Compare, Flag, Contact, Logic, Negation, bool]


@dataclass(frozen=True)
class StopCondition:
    """Ends a motion when `condition` holds (level-triggered); `label` becomes a flag."""

    condition: Condition
    label: str | None
    span: Span


@dataclass(frozen=True)
class Guard:
    """Must hold throughout: when it does not, the task stops safely."""

    condition: Condition
    span: Span


# ---------------------------------------------------------------- instructions
@dataclass(frozen=True)
class Segment:
    """One stretch of motion: line (straight), path (through vias or along an arc), goal (attraction), joints, or dwell (stay)."""

    kind: SegmentKind
    target: Target | None  # None for a dwell
    limits: MotionLimits
    profile: Profile  # the time scaling of a line or a joint move
    compliance: Compliance | None  # None: plain motion
    stops: tuple[StopCondition, ...]
    timeout_s: float | None  # None: no timeout
    timeout_label: str | None  # the timeout handled by the program (a flag), or None: an error of the run
    timeout_is_end: bool  # a dwell: reaching the timeout is the normal end
    guards: tuple[Guard, ...]
    labels: tuple[str, ...]  # the flags this motion sets (each true iff its condition stopped it)
    span: Span
    blend_m: float = 0.0  # > 0: hand over to the next motion without stopping, the corner rounded within this

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", SegmentKind(self.kind))
        object.__setattr__(self, "profile", Profile(self.profile))


@dataclass(frozen=True)
class Capture:
    """`here name`: remember the tool pose now."""

    name: str
    span: Span


@dataclass(frozen=True)
class Branch:
    """Go on at instruction `target` unless `condition` holds now."""

    condition: Condition
    target: int
    span: Span


@dataclass(frozen=True)
class Jump:
    target: int
    span: Span


@dataclass(frozen=True)
class Expect:
    condition: Condition
    text: str  # as written
    span: Span


@dataclass(frozen=True)
class PrintCondition:
    """A condition printed as true or false, as it is when the print runs."""

    condition: "Condition"


@dataclass(frozen=True)
class PrintValue:
    """A measured or run-time value for `print`, shown in `unit` (lang.units.display_unit)."""

    value: Value
    unit: str  # '' for a plain number


@dataclass(frozen=True)
class SetVariable:
    """Give a run-time variable its value (a number, or a function of measured and run-time values)."""

    name: str
    value: Value
    span: Span


@dataclass(frozen=True)
class Print:
    """Text, readings, conditions and captured poses, printed when the instruction runs."""

    items: tuple[Union[str, WrenchValue, PositionValue, DistanceValue, ClearanceValue, PrintValue, PrintCondition, CapturedTarget], ...]
    span: Span


@dataclass(frozen=True)
class Halt:
    span: Span


Instruction = Union[Segment, Capture, Branch, Jump, Expect, Print, SetVariable, Halt]


# ---------------------------------------------------------------- the plan
class TargetKind(StrEnum):
    """What a tolerance varies: an object's pose in the world, or a frame's or a const's value in the program."""

    OBJECT = "object"  # its pose
    FRICTION = "friction"  # a fixture's friction
    FRAME = "frame"
    CONST = "const"


@dataclass(frozen=True)
class Tolerance:
    """One coordinate's range on the real cell (`vary`): drawn per trial by `cosmos sweep`, nominal otherwise.

    A pose's deviation is a translation along the world's axes (x y z) and a rotation about them
    (rx ry rz) at the pose's origin; a const's is added to its value.
    """

    target: str  # the object's, frame's or const's name
    target_kind: TargetKind
    axis: str | None  # x y z rx ry rz (None: a const)
    distribution: Distribution
    amount: float  # half-width (uniform) or sigma (normal), SI [m, rad, or the const's unit]
    unit: str  # the unit values are shown in ("mm", "deg", the const's display unit; "" for a number)
    span: Span

    @property
    def label(self) -> str:
        """The name a sweep gives the drawn value: `block.x`, `block.friction`, `gap`."""
        if self.target_kind is TargetKind.FRICTION:
            return f"{self.target}.friction"
        return self.target if self.axis is None else f"{self.target}.{self.axis}"


@dataclass(frozen=True)
class AsBuilt:
    """The cell as a sweep's trial builds it, where it differs from the program's declarations (lang/tolerances.py):
    still objects placed off their declared pose, fixtures of another friction. The program keeps its declarations."""

    poses: dict = field(default_factory=dict)  # object name -> Pose in the world
    friction: dict = field(default_factory=dict)  # fixture name -> coefficient of sliding friction

    def __bool__(self) -> bool:
        return bool(self.poses or self.friction)


@dataclass(frozen=True)
class ToolSpec:
    name: str
    options: tuple[tuple[str, float], ...] = ()  # (length, radius, tip, mass) in SI, as given


@dataclass(frozen=True)
class Fixture:
    """An object that may be touched: physical, not repulsive."""

    name: str
    parts: tuple[PlacedShape, ...]
    pose: Pose
    friction: float | None = None  # its coefficient of sliding friction (None: the simulation's default, 1)


@dataclass(frozen=True)
class Plan:
    filename: str
    files: tuple[str, ...]  # the program and its includes
    source: str  # the program's text
    include_sources: tuple[tuple[str, str], ...]  # (file, text) of every included file
    tool: ToolSpec
    start_q_rad: tuple[float, ...]
    controller: ControllerConfig
    obstacles: tuple[Obstacle, ...]
    fixtures: tuple[Fixture, ...]
    instructions: tuple[Instruction, ...]
    flags: tuple[str, ...]
    tolerances: tuple[Tolerance, ...] = ()  # the program's `vary`s, in the order declared
    robot: RobotChoice = DEFAULT_ROBOT  # the arm (the program's `robot` statement; none: the PUMA)

    def segments(self) -> list[Segment]:
        return [i for i in self.instructions if isinstance(i, Segment)]

    def source_line(self, span: Span) -> str:
        """The line of source a span starts on, as written (stripped), or '' if unknown."""
        texts = {self.filename: self.source, **dict(self.include_sources)}
        lines = texts.get(span.filename, "").splitlines()
        return code_of(lines[span.line - 1]) if 1 <= span.line <= len(lines) else ""

    def statement_text(self, span: Span) -> str:
        """The whole statement at `span` (a statement may continue over several lines), or '' if unknown."""
        texts = {self.filename: self.source, **dict(self.include_sources)}
        lines = texts.get(span.filename, "").splitlines()
        return statement_code(lines[span.line - 1 : max(span.line, span.end_line)]) if 1 <= span.line <= len(lines) else ""

    def to_dict(self) -> dict:
        """The plan as JSON values (lang/plan_json.py): what `cosmos compile --json` prints, a recording keeps."""
        return to_plain(self)

    @classmethod
    def from_dict(cls, data: dict) -> Plan:
        """The plan `to_dict` gave `data` (a recording's `meta["plan"]`); `PlanFormatError` if it is not one."""
        return from_plain(data, cls, "plan")

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1)

