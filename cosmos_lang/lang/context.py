"""The state of compiling one program, and the operations every kind of statement uses.

`Compiler` (compile.py) owns one `CompileContext` and dispatches each statement to a function of
`statements.py`, `flow.py` or `motion.py`; those functions take the context and read or change
only what it declares here. Blocks compile back through `block`, which calls the compiler's loop
over statements (`compile_statements`), so the statement modules need not import the compiler.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang import ast, plan
from cosmos_lang.lang import units as U
from cosmos_lang.lang.ast import AXES
from cosmos_lang.lang.builtins import BUILTINS
from cosmos_lang.lang.check import Checker
from cosmos_lang.lang.motion_limits import MotionDefaults
from cosmos_lang.lang.parsing import keywords
from cosmos_lang.lang.parsing.parse import MAX_BLOCK_DEPTH
from cosmos_lang.lang.physical import World
from cosmos_lang.lang.scope import Binding, BindingKind, Scope
from cosmos_lang.lang.source import CompileError, Sources, Span
from cosmos_lang.lang.values import Frame, Joints, Measured, Quantity, type_name
from cosmos_lang.robot.choice import DEFAULT_ROBOT, RobotChoice
from cosmos_lang.robot.params import ArmParams
from cosmos_lang.robot.arm import Arm
from cosmos_lang.robot.tools import sized_tool
from cosmos_lang.setpoints.compliance import Compliance
from cosmos_lang.setpoints.obstacles import Obstacle
from cosmos_lang.setpoints.task import TaskGains

MAX_NESTING = MAX_BLOCK_DEPTH  # blocks within blocks (the parser checks them first) and calls within calls
MAX_UNROLLED = 10_000  # instructions a program may expand to (loops and calls unrolled)
MAX_PASSES = 100_000  # loop passes in one compile, all loops together (empty bodies emit nothing)
BUILTIN_SPAN = Span("<builtin>", 1, 1, 1, 1)

StatementsCompiler = Callable[[Sequence[ast.Statement], Scope, bool], None]  # (statements, scope, top level?)


class TooBig(CompileError):
    """The program's expansion exceeds a budget: compilation stops here (not one error per pass)."""


@dataclass
class Loop:
    """A loop being compiled, for the `break`s and `continue`s in its body (loops.py)."""

    span: Span
    unrolled: bool  # its passes are compiled one by one (a condition known at compile time, or repeat)
    depth: int  # ctx.depth in its body: a break at this depth is decided when compiling, deeper at run time
    variables: tuple[str, ...]  # the outer `let` variables its body assigns
    start: int = -1  # a run-time loop: the index of its Branch (where `continue` goes)
    breaks: list[int] = field(default_factory=list)  # run-time breaks: Jumps to patch to the loop's end
    continues: list[int] = field(default_factory=list)  # run-time continues of this pass: Jumps to patch to its end
    continued_at: Span | None = None  # a run-time continue in this pass: no outer variable may change after it


@dataclass(eq=False, slots=True)  # slots: a statement module cannot add state the context does not declare
class CompileContext:
    filename: str
    source: str
    root: Path | None  # the folder `include`s may read from; None: the program has no file
    params: ArmParams
    compile_statements: StatementsCompiler
    sources: Sources = field(default_factory=Sources)
    robot: RobotChoice = DEFAULT_ROBOT  # which arm `params` is (the program's `robot`, or the caller's)
    checker: Checker = field(init=False)
    errors: list[CompileError] = field(default_factory=list)

    # what the plan will hold
    instructions: list[plan.Instruction] = field(default_factory=list)
    files: list[str] = field(init=False)  # the program, then each included file as named in messages
    include_sources: list[tuple[str, str]] = field(default_factory=list)  # (file, text) of every include
    flags: list[str] = field(default_factory=list)  # labels of `until ... as NAME`, in order
    obstacles: list[Obstacle] = field(default_factory=list)
    fixtures: list[plan.Fixture] = field(default_factory=list)
    tool: plan.ToolSpec = plan.ToolSpec("none")
    start_q: tuple[float, ...] = field(init=False)  # [rad]
    gains: TaskGains = field(default_factory=TaskGains)
    rates: tuple[float, float] = (1000.0, 250.0)  # (servo, parameters) [Hz]
    tolerances: list[plan.Tolerance] = field(default_factory=list)  # the `vary`s, in order
    deviations: Mapping[str, float] = field(default_factory=dict)  # a sweep trial's: tolerance label -> SI (none: nominal)

    # where the compiler is
    globals: Scope = field(default_factory=Scope)
    nesting: list[Scope] = field(default_factory=list)  # the scopes of the blocks being compiled, outermost first
    settings_seen: dict[type, Span] = field(default_factory=dict)  # tool/start/rates/gains -> where given
    moved: bool = False  # a motion (or a capture) has been compiled: settings may no longer change
    depth: int = 0  # run-time branches around the statement being compiled
    compliance: Compliance | None = None  # the `comply` block being compiled
    guards: list[plan.Guard] = field(default_factory=list)  # the guards in force
    motion_defaults: MotionDefaults = MotionDefaults()  # of `defaults`, for the motions after it in its block
    calls: list[tuple[str, Span]] = field(default_factory=list)  # procedure calls being expanded (name, site), outermost first
    call_chains: dict[int, tuple[tuple[str, Span], ...]] = field(default_factory=dict)  # id(error) -> the calls it was found in
    includes: list[Path] = field(default_factory=list)  # the files being included now (to find cycles)
    included: dict[Path, Span] = field(default_factory=dict)  # every file included, and where
    display_paths: dict[str, Path] = field(default_factory=dict)  # an included file's name in messages -> its path
    loop_passes: int = 0
    loops: list[Loop] = field(default_factory=list)  # the loops around the statement, innermost last
    world: World | None = None  # the arm and the static obstacles, built at the first motion
    pose: Pose | None = None  # where the tool will be, when the compiler can know it

    def __post_init__(self) -> None:
        self.checker = Checker(self.sources)
        self.checker.joint_count = self.params.dof
        self.checker.tool_pose_at = lambda q_rad: Pose.from_matrix(self.ensure_world().arm.tool_pose(np.array(q_rad)))
        self.files = [self.filename]
        self.start_q = tuple(self.params.configuration("qdown"))
        plant_hz = 1.0 / self.params.timestep_s
        if plant_hz < self.rates[0] * (1.0 - 1e-9):  # an arm simulated slower than 1 kHz: servo at its step
            self.rates = (plant_hz, min(self.rates[1], plant_hz))
        names = self.globals.names
        names["world"] = Binding(BindingKind.BUILTIN, Frame(Pose()), BUILTIN_SPAN)
        for name, q in self.params.configurations_rad.items():
            names[name] = Binding(BindingKind.BUILTIN, Joints(tuple(q)), BUILTIN_SPAN)
        names["pi"] = Binding(BindingKind.BUILTIN, Quantity(float(np.pi), U.NONE), BUILTIN_SPAN)

    # ------------------------------------------------------------ output
    def emit(self, instruction: plan.Instruction) -> int:
        """Append an instruction; its index (for a Branch or Jump to be patched later)."""
        self.instructions.append(instruction)
        return len(self.instructions) - 1

    def error(self, message: str, span: Span, hint: str | None = None) -> CompileError:
        return self.checker.error(message, span, hint)

    def too_big(self, message: str, span: Span) -> TooBig:
        error = self.checker.error(message, span, "loops and calls are unrolled at compile time; use fewer repetitions")
        return TooBig(error.message, error.span, error.hint, error.source_line)

    def count_pass(self, span: Span) -> None:
        self.loop_passes += 1
        if self.loop_passes > MAX_PASSES:
            raise self.too_big(f"the loops of this program run more than {MAX_PASSES} passes in all", span)

    # ------------------------------------------------------------ blocks and names
    def block(self, statements: Sequence[ast.Statement], scope: Scope, top: bool = False) -> None:
        """Compile a block's statements in `scope` (a new scope for a body, the caller's for an include)."""
        if len(self.nesting) > MAX_NESTING and statements:  # the top level and MAX_NESTING blocks or calls
            raise self.error(f"blocks and calls nest more than {MAX_NESTING} deep here", statements[0].span)
        self.nesting.append(scope)
        try:
            self.compile_statements(statements, scope, top)
        finally:
            self.nesting.pop()

    def declare(self, name: str, kind: BindingKind, value, span: Span, scope: Scope) -> None:
        existing = scope.lookup(name)
        if existing is not None and existing.kind is BindingKind.BUILTIN:
            raise self.error(f"'{name}' is a predefined name", span, "choose another name")
        if name in BUILTINS:
            raise self.error(f"'{name}' is a built-in function", span, "choose another name")
        if name in keywords() and name not in AXES:
            raise self.error(f"'{name}' is a word of the language", span, "choose another name")
        if name in scope.names:
            raise self.error(f"'{name}' is already declared", span, f"at {scope.names[name].span}")
        scope.names[name] = Binding(kind, value, span, self.depth)

    # ------------------------------------------------------------ conditions
    def condition(self, expr, scope: Scope, what: str) -> bool | Measured:
        """A condition known now (bool) or measured at run time; `what` names the statement for messages."""
        value = self.checker.eval(expr, scope)
        if isinstance(value, (bool, Measured)):
            return value
        raise self.error(f"{what} needs a condition, got {type_name(value)}", expr.span)

    def measured(self, expr, scope: Scope, what: str) -> plan.Condition:
        """A condition that must depend on the robot's state (a guard's, an `until`'s)."""
        value = self.checker.eval(expr, scope)
        if isinstance(value, Measured):
            return value.condition
        if isinstance(value, bool):
            raise self.error(f"{what} must depend on the robot's state; this one is always {str(value).lower()}", expr.span)
        raise self.error(f"{what} needs a condition, got {type_name(value)}", expr.span)

    # ------------------------------------------------------------ the physical world
    def ensure_world(self) -> World:
        """The arm with its tool and the obstacles declared so far (built at the first motion)."""
        if self.world is None:
            arm = Arm(sized_tool(self.params, self.tool.name, **dict(self.tool.options)), self.params)
            self.world = World(arm, np.array(self.start_q))
            for obstacle in self.obstacles:
                self.world.add_obstacle(obstacle)
            self.pose = Pose.from_matrix(arm.tool_pose(np.array(self.start_q)))
        return self.world

