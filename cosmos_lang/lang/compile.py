"""Checked program -> plan: the statements, in order, as instructions for the runtime.

The compiler runs the program's static part at compile time (constants,
frames, loops and branches whose conditions do not depend on the robot,
procedure calls, which are inlined) and emits instructions for the rest:
motion segments, captures, branches on measured conditions, expectations.
Errors are collected per statement, so `cosmos check` reports them all.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang import ast, plan
from cosmos_lang.lang import declarations as D
from cosmos_lang.lang import units as U
from cosmos_lang.lang.ast import AXES
from cosmos_lang.lang.check import BUILTINS, Binding, Checker, Scope
from cosmos_lang.lang.flow import MAX_UNROLLED, Flow, TooBig
from cosmos_lang.lang.parsing import keywords, parse
from cosmos_lang.lang.parsing.parse import MAX_BLOCK_DEPTH
from cosmos_lang.lang.physical import World
from cosmos_lang.lang.source import CompileError, CompileErrors, Reported, Sources, Span
from cosmos_lang.lang.values import CapturedFrame, Failed, Frame, Joints, Measured, Procedure, Quantity, Reading, Vector
from cosmos_lang.robot.params import ArmParams, load_arm_params
from cosmos_lang.robot.puma560 import Puma560
from cosmos_lang.robot.tools import sized_tool
from cosmos_lang.setpoints.task import ControllerConfig, TaskGains

MAX_NESTING = MAX_BLOCK_DEPTH  # blocks within blocks (the parser checks them first) and calls within calls
SETTINGS = (ast.ToolDecl, ast.StartDecl, ast.RatesDecl, ast.GainsDecl)


class Compiler(Flow):
    def __init__(self, filename: str, source: str, root: Path | None, params: ArmParams | None = None,
                 flags: tuple[str, ...] = ()):
        """`flags`: labels set by an earlier run on the same arm (the REPL), known here as flags."""
        self.params = params if params is not None else load_arm_params()
        self.sources = Sources()
        self.checker = Checker(self.sources)
        self.checker.tool_pose_at = lambda q_rad: Pose.from_matrix(self.ensure_world().arm.tool_pose(np.array(q_rad)))
        self.filename, self.source, self.root = filename, source, root
        self.errors: list[CompileError] = []
        self.instructions: list[plan.Instruction] = []
        self.files: list[str] = [filename]
        self.flags: list[str] = []
        self.obstacles, self.fixtures = [], []
        self.tool = plan.ToolSpec("none")
        self.start_q = tuple(self.params.configuration("qn"))
        self.gains, self.rates = TaskGains(), (1000.0, 250.0)
        self.settings_seen: dict[type, Span] = {}
        self.moved = False
        self.depth = 0  # run-time branches around the statement being compiled
        self.compliance = None
        self.guards: list[plan.Guard] = []
        self.calls: list[tuple[str, Span]] = []  # the procedure calls being expanded: (name, call site), outermost first
        self.call_chains: dict[int, tuple[tuple[str, Span], ...]] = {}  # id(error) -> the calls it was found in
        self.includes: list[Path] = []  # the files being included now (to find cycles)
        self.included: dict[Path, Span] = {}  # every file included, and where
        self.include_sources: list[tuple[str, str]] = []
        self.display_paths: dict[str, Path] = {}  # an included file's name in messages -> its path
        self.nesting: list[Scope] = []
        self.loop_passes = 0
        self.world: World | None = None
        self.pose: Pose | None = None  # where the tool will be, when the compiler can know it
        self.globals = Scope()
        g = self.globals.names
        g["world"] = Binding("builtin", Frame(Pose()), Span("<builtin>", 1, 1, 1, 1))
        for name, q in self.params.configurations_rad.items():
            g[name] = Binding("builtin", Joints(tuple(q)), Span("<builtin>", 1, 1, 1, 1))
        g["pi"] = Binding("builtin", Quantity(float(np.pi), U.NONE), Span("<builtin>", 1, 1, 1, 1))
        for label in flags:
            g[label] = Binding("flag", None, Span("<earlier input>", 1, 1, 1, 1))
            self.flags.append(label)

    # ------------------------------------------------------------ driver
    def compile(self) -> plan.Plan:
        program = parse(self.source, self.filename, self.sources)
        try:
            self.block(program.statements, self.globals, top=True)
        except TooBig as error:
            self.errors.append(error)
        if self.errors:
            raise CompileErrors(self._once_per_statement())
        return plan.Plan(
            filename=self.filename,
            files=tuple(self.files),
            source=self.source,
            include_sources=tuple(self.include_sources),
            tool=self.tool,
            start_q_rad=tuple(self.start_q),
            controller=ControllerConfig(gains=self.gains, servo_rate_hz=self.rates[0], parameter_rate_hz=self.rates[1]),
            obstacles=tuple(self.obstacles),
            fixtures=tuple(self.fixtures),
            instructions=tuple(self.instructions),
            flags=tuple(self.flags),
        )

    def _once_per_statement(self) -> list[CompileError]:
        """The errors, a procedure's once per statement of its body, with a note naming the calls it fails in."""
        groups: dict = {}
        for error in self.errors:
            chain = self.call_chains.get(id(error), ())
            key = error.span if chain else (error.span, error.message)
            groups.setdefault(key, []).append((error, chain))
        unique = []
        for found in groups.values():
            error, chains = found[0][0], list(dict.fromkeys(chain for _, chain in found if chain))
            if chains:
                error = error.with_calls(tuple(chains))
            unique.append(error)
        return unique

    def block(self, statements, scope: Scope, top: bool = False) -> None:
        if len(self.nesting) > MAX_NESTING and statements:  # the top level and MAX_NESTING blocks or calls
            raise self.error(f"blocks and calls nest more than {MAX_NESTING} deep here", statements[0].span)
        self.nesting.append(scope)
        try:
            self._statements(statements, scope, top)
        finally:
            self.nesting.pop()

    def _statements(self, statements, scope: Scope, top: bool) -> None:
        saved_guards = len(self.guards)
        for statement in statements:
            try:
                self.statement(statement, scope, top)
            except TooBig:
                raise
            except RecursionError:  # calls within calls, blocks within blocks: a bound of Python's, not ours
                self.errors.append(self.error("this statement nests too deeply to compile (procedure calls, blocks or "
                                              "expressions within each other)", statement.span))
                self.after_error(statement, scope)
            except CompileError as error:
                found = [e for e in (error.errors if isinstance(error, CompileErrors) else [error]) if not isinstance(e, Reported)]
                self.errors.extend(found)
                if self.calls:
                    for e in found:
                        self.call_chains.setdefault(id(e), tuple(self.calls))
                self.after_error(statement, scope)
            if len(self.instructions) > MAX_UNROLLED:
                raise self.too_big(f"the program expands to more than {MAX_UNROLLED} instructions", statement.span)
        del self.guards[saved_guards:]  # a guard holds to the end of its block

    def after_error(self, statement, scope: Scope) -> None:
        """Where the statements after one with an error are checked from (docs/language.md, section 12).

        After a motion: from its intended goal if it is known, else from nowhere (the
        pose-dependent checks resume at the next absolute motion). After a block, a call or an
        include whose error kept its body from being compiled: from nowhere too.
        """
        from cosmos_lang.lang.motion import intended_pose

        if isinstance(statement, (ast.Motion, ast.Wait)):
            self.ensure_world()  # (the first motion: the pose it starts from is the start configuration's)
            self.pose = intended_pose(self, statement, scope, self.pose)
            self.moved = True
        elif isinstance(statement, (ast.If, ast.While, ast.Repeat, ast.Comply, ast.CallStmt, ast.Include)):
            self.pose = None

    def emit(self, instruction) -> int:
        self.instructions.append(instruction)
        return len(self.instructions) - 1

    def error(self, message, span, hint=None):
        return self.checker.error(message, span, hint)

    def ensure_world(self) -> World:
        if self.world is None:
            arm = Puma560(sized_tool(self.params, self.tool.name, **dict(self.tool.options)), self.params)
            self.world = World(arm, np.array(self.start_q))
            for obstacle in self.obstacles:
                self.world.add_obstacle(obstacle)
            self.pose = Pose.from_matrix(arm.tool_pose(np.array(self.start_q)))
        return self.world

    # ------------------------------------------------------------ statements
    def statement(self, s, scope: Scope, top: bool) -> None:
        if isinstance(s, SETTINGS):
            self.setting(s, scope, top)
        elif isinstance(s, ast.Declare):
            try:
                value = self.declared_value(s, scope)
            except CompileError:
                if s.name not in scope.names:  # so that its uses do not repeat the error as 'unknown name'
                    scope.names[s.name] = Binding(s.kind, Failed(), s.span, self.depth)
                raise
            self.declare(s.name, s.kind, value, s.span, scope)
        elif isinstance(s, ast.Assign):
            self.assign(s, scope)
        elif isinstance(s, ast.ObjectDecl):
            self.object(s, scope)
        elif isinstance(s, ast.ProcDecl):
            self.procedure(s, scope)
        elif isinstance(s, ast.CallStmt):
            self.call(s, scope)
        elif isinstance(s, ast.Include):
            self.include(s, scope, top)
        elif isinstance(s, (ast.Motion, ast.Wait)):
            self.motion(s, scope)
        elif isinstance(s, ast.HereStmt):
            self.declare(s.name, "captured", None, s.span, scope, runtime=True)
            self.emit(plan.Capture(s.name, s.span))
            self.moved = True
        elif isinstance(s, ast.Comply):
            self.comply(s, scope)
        elif isinstance(s, ast.Guard):
            condition = self.measured(s.condition, scope, "a guard")
            self.guards.append(plan.Guard(condition, s.span))
        elif isinstance(s, ast.Expect):
            self.expect(s, scope)
        elif isinstance(s, ast.If):
            self.if_(s, scope)
        elif isinstance(s, ast.While):
            self.while_(s, scope)
        elif isinstance(s, ast.Repeat):
            self.repeat(s, scope)
        elif isinstance(s, ast.Print):
            self.print_(s, scope)
        elif isinstance(s, ast.Stop):
            self.emit(plan.Halt(s.span))
        else:  # pragma: no cover - the grammar has no other statement
            raise self.error("this statement is not supported", s.span)

    def setting(self, s, scope: Scope, top: bool) -> None:
        kind = type(s)
        words = {ast.ToolDecl: "tool", ast.StartDecl: "start", ast.RatesDecl: "rates", ast.GainsDecl: "gains"}[kind]
        if not top:
            raise self.error(f"`{words}` belongs at the top of the program, not in a block", s.span)
        if self.moved:
            raise self.error(f"`{words}` must come before the first motion", s.span)
        if kind in self.settings_seen:
            raise self.error(f"`{words}` is given twice", s.span, f"the first is at line {self.settings_seen[kind].line}")
        self.settings_seen[kind] = s.span
        if kind is ast.ToolDecl:
            self.tool = D.tool_spec(s, self.checker, scope, self.params)
        elif kind is ast.StartDecl:
            self.start_q = D.start_configuration(s, self.checker, scope, self.params)
        elif kind is ast.RatesDecl:
            self.rates = D.rates(s, self.checker, scope, self.params)
        else:
            self.gains = D.gains(s, self.checker, scope)

    def declared_value(self, s: ast.Declare, scope: Scope):
        value = self.checker.eval(s.value, scope)
        if s.kind == "frame" and not isinstance(value, (Frame, CapturedFrame)):
            raise self.error(f"'{s.name}' is declared a frame but its value is {_type(value)}", s.value.span)
        if isinstance(value, (Reading, Measured)):
            raise self.error("a measured value cannot be stored: use it in a condition", s.value.span)
        return value

    def declare(self, name, kind, value, span, scope: Scope, runtime: bool = False) -> None:
        if scope.lookup(name) is not None and scope.lookup(name).kind == "builtin":
            raise self.error(f"'{name}' is a predefined name", span, "choose another name")
        if name in BUILTINS:
            raise self.error(f"'{name}' is a built-in function", span, "choose another name")
        if name in keywords() and name not in AXES:
            raise self.error(f"'{name}' is a word of the language", span, "choose another name")
        if name in scope.names:
            raise self.error(f"'{name}' is already declared", span, f"at {scope.names[name].span}")
        scope.names[name] = Binding(kind, value, span, self.depth)

    def assign(self, s: ast.Assign, scope: Scope) -> None:
        if scope.lookup(s.name) is None and s.name not in scope.all_names():
            close = [n for n in scope.all_names() if n.lower() == s.name.lower()]
            hint = f"did you mean '{close[0]}'?" if close else f"declare it first: `let {s.name} = ...`"
            raise self.error(f"'{s.name}' is assigned but never declared", s.span, hint)
        binding = self.checker.lookup(s.name, s.span, scope)
        if binding.kind != "let":
            raise self.error(f"'{s.name}' cannot be changed: it is a {binding.kind}", s.span, "declare it with `let` to change it")
        if self.depth > binding.depth:
            raise self.error(
                f"'{s.name}' is changed inside a branch that depends on the robot's state",
                s.span,
                "values are computed when the program is compiled; only motions, captures and expectations run later",
            )
        value = self.declared_value(ast.Declare("let", s.name, s.value, s.span), scope)
        if _type(value) != _type(binding.value):
            raise self.error(f"'{s.name}' holds {_type(binding.value)}, not {_type(value)}", s.value.span)
        binding.value = value

    def object(self, s: ast.ObjectDecl, scope: Scope) -> None:
        if self.depth:
            raise self.error("objects are declared outside branches that depend on the robot", s.span)
        value = D.object_decl(s, self.checker, scope)
        self.declare(s.name, "object", value, s.span, scope)
        if isinstance(value, plan.Fixture):
            self.fixtures.append(value)
        else:
            self.obstacles.append(value)
            if self.world is not None:
                self.world.add_obstacle(value)

    def motion(self, s, scope: Scope) -> None:
        from cosmos_lang.lang.motion import build_segment

        # Labels are declared first, so that an error in the motion does not make every later test of them an error too.
        for item in s.until:
            label = item.label
            if label is None:
                continue
            if scope.lookup(label) is None:
                self.declare(label, "flag", None, item.span, self.globals, runtime=True)
                self.flags.append(label)
            elif scope.lookup(label).kind != "flag":
                raise self.error(f"'{label}' is already the name of something else", item.span, f"declared at line {scope.lookup(label).span.line}")
        self.emit(build_segment(self, s, scope))
        self.moved = True

    def comply(self, s: ast.Comply, scope: Scope) -> None:
        if self.compliance is not None:
            raise self.error("compliance blocks do not nest", s.span, "end the first one before starting another")
        self.compliance = D.compliance(s, self.checker, scope, self.gains)
        try:
            self.block(s.body, scope.child())
        finally:
            self.compliance = None

    def measured(self, expr, scope: Scope, what: str):
        value = self.checker.eval(expr, scope)
        if isinstance(value, Measured):
            return value.condition
        if isinstance(value, bool):
            raise self.error(f"{what} must depend on the robot's state; this one is always {str(value).lower()}", expr.span)
        raise self.error(f"{what} needs a condition, got {_type(value)}", expr.span)

    def expect(self, s: ast.Expect, scope: Scope) -> None:
        value = self.checker.eval(s.condition, scope)
        if isinstance(value, bool):
            if not value:
                raise self.error("this expectation is false already at compile time", s.condition.span)
            return
        if not isinstance(value, Measured):
            raise self.error(f"`expect` needs a condition, got {_type(value)}", s.condition.span)
        text = self.sources.statement(s.span) or "expect"
        self.emit(plan.Expect(value.condition, text, s.span))

    # ------------------------------------------------------------ control flow
    def print_(self, s: ast.Print, scope: Scope) -> None:
        items = []
        for expr in s.items:
            value = self.checker.eval(expr, scope)
            if isinstance(value, Reading):
                items.append(value.value)
            elif isinstance(value, Measured):  # true or false at run time
                items.append(plan.PrintCondition(value.condition))
            elif isinstance(value, CapturedFrame):
                items.append(plan.CapturedTarget(value.left, value.name, value.right))
            elif isinstance(value, str):
                items.append(value)
            elif isinstance(value, Procedure):
                raise self.error(f"'{value.name}' is a procedure: call it, do not print it", expr.span)
            else:
                items.append(_text(value))
        self.emit(plan.Print(tuple(items), s.span))


def _type(value) -> str:
    from cosmos_lang.lang.values import type_name

    return type_name(value)


def _text(value) -> str:
    if isinstance(value, Quantity):
        return U.format_quantity(value.value, value.dim)
    if isinstance(value, Frame):
        p = value.pose.position * 1e3
        return f"frame at ({p[0]:.1f}, {p[1]:.1f}, {p[2]:.1f}) mm"
    if isinstance(value, Joints):
        return "joints(" + ", ".join(f"{np.degrees(q):.1f} deg" for q in value.q_rad) + ")"
    if isinstance(value, Vector):
        return "(" + ", ".join(_text(item) for item in value.items) + ")"
    return str(value).lower() if isinstance(value, bool) else str(value)
