"""Checked program -> plan: the statements, in order, as instructions for the runtime.

The compiler runs the program's static part at compile time (constants,
frames, loops and branches whose conditions do not depend on the robot,
procedure calls, which are inlined) and emits instructions for the rest:
motion segments, captures, branches on measured conditions, expectations.
Errors are collected per statement, so `cosmos check` reports them all.

This module is the driver: it owns the `CompileContext` (context.py), dispatches each statement
to the function that compiles it (statements.py, flow.py, motion.py) and decides where checking
goes on from after an error.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from cosmos_lang.lang import ast, flow, loops, plan, statements
from cosmos_lang.lang.context import MAX_UNROLLED, CompileContext, TooBig
from cosmos_lang.lang.motion import intended_pose, motion_statement
from cosmos_lang.lang.parsing import parse
from cosmos_lang.lang.scope import Binding, BindingKind, Scope
from cosmos_lang.lang.source import CompileError, CompileErrors, Reported, Sources, Span
from cosmos_lang.robot.choice import DEFAULT_ROBOT, RobotChoice
from cosmos_lang.setpoints.task import ControllerConfig, NullSpaceGains


REDUNDANT_POSTURE_KP_1_S2 = 25.0  # [1/s^2] the posture task of an arm with joints to spare (docs/robots.md)


def null_space_for(n_joints: int, start_q_rad) -> NullSpaceGains:
    """The null space's task in a program: on an arm of more than 6 joints a posture holding the start configuration
    (its self-motion would otherwise drift with whatever its model misses: 0.04 rad/s measured, the Panda with
    its masses 10 % off), on the PUMA damping alone (the paper's)."""
    if n_joints > 6:
        return NullSpaceGains(kp_1_s2=REDUNDANT_POSTURE_KP_1_S2, q_posture_rad=tuple(start_q_rad))
    return NullSpaceGains()


class Compiler:
    def __init__(self, filename: str, source: str, root: Path | None, robot: RobotChoice | None = None,
                 flags: tuple[str, ...] = (), deviations: Mapping[str, float] | None = None):
        """`robot`: the arm, when the caller has chosen it (the REPL's `--robot`): a program's `robot`
        statement must then name the same one; None: the program's `robot` statement, or the PUMA.
        `flags`: labels set by an earlier run on the same arm (the REPL), known here as flags.
        `deviations`: a sweep trial's drawn value per tolerance label (lang/tolerances.py; none: nominal)."""
        self._filename, self._source, self._root, self._flags = filename, source, root, tuple(flags)
        self._deviations = dict(deviations or {})
        self._chosen = robot
        self.ctx = self._context(robot if robot is not None else DEFAULT_ROBOT)

    def _context(self, robot: RobotChoice, sources: Sources | None = None) -> CompileContext:
        ctx = CompileContext(self._filename, self._source, self._root, robot.model(), compile_statements=self.statements,
                             sources=sources if sources is not None else Sources(), deviations=self._deviations, robot=robot)
        for label in self._flags:
            ctx.globals.names[label] = Binding(BindingKind.FLAG, None, Span("<earlier input>", 1, 1, 1, 1))
            ctx.flags.append(label)
        return ctx

    @property
    def globals(self) -> Scope:
        """The program's top-level names once compiled (the REPL keeps them between inputs)."""
        return self.ctx.globals

    # ------------------------------------------------------------ driver
    def compile(self, program: ast.Program | None = None) -> plan.Plan:
        """The plan; every error at once (`CompileErrors`). `program`: the source's syntax tree, if the caller
        parsed it already (the language server, which walks the tree too)."""
        if program is None:
            program = parse(self.ctx.source, self.ctx.filename, self.ctx.sources)
        else:
            self.ctx.sources.add(self.ctx.filename, self.ctx.source)
        self._choose_robot(program.statements)
        ctx = self.ctx
        try:
            ctx.block(program.statements, ctx.globals, top=True)
        except TooBig as error:
            ctx.errors.append(error)
        if ctx.errors:
            raise CompileErrors(self._once_per_statement())
        return plan.Plan(
            filename=ctx.filename,
            files=tuple(ctx.files),
            source=ctx.source,
            include_sources=tuple(ctx.include_sources),
            robot=ctx.robot,
            tool=ctx.tool,
            start_q_rad=tuple(ctx.start_q),
            controller=ControllerConfig(gains=ctx.gains, servo_rate_hz=ctx.rates[0], parameter_rate_hz=ctx.rates[1],
                                        null_space=null_space_for(ctx.params.dof, ctx.start_q)),
            obstacles=tuple(ctx.obstacles),
            fixtures=tuple(ctx.fixtures),
            instructions=tuple(ctx.instructions),
            flags=tuple(ctx.flags),
            tolerances=tuple(ctx.tolerances),
        )

    def _choose_robot(self, program: Sequence[ast.Statement]) -> None:
        """The arm of the program's first statement, `robot ...`, if it has one (statements.robot checks the rest)."""
        first = program[0] if program else None
        if not isinstance(first, ast.RobotDecl):
            return
        try:
            robot = statements.robot_choice(self.ctx, first)
            if self._chosen is not None and robot != self._chosen:
                raise self.ctx.error(f"this program is for {robot.describe()}, but the arm here is {self._chosen.describe()}",
                                     first.span, "the REPL's arm is chosen when it starts: cosmos repl --robot NAME")
        except CompileError as error:
            self.ctx.errors.append(error)
        else:
            if robot != self.ctx.robot:
                self.ctx = self._context(robot, self.ctx.sources)  # the same sources: the parse's text stays known to messages
        self.ctx.settings_seen[ast.RobotDecl] = first.span  # compiled (or refused) here, once

    def _once_per_statement(self) -> list[CompileError]:
        """The errors, a procedure's once per statement of its body, with a note naming the calls it fails in."""
        groups: dict = {}
        for error in self.ctx.errors:
            chain = self.ctx.call_chains.get(id(error), ())
            key = error.span if chain else (error.span, error.message)
            groups.setdefault(key, []).append((error, chain))
        unique = []
        for found in groups.values():
            error, chains = found[0][0], list(dict.fromkeys(chain for _, chain in found if chain))
            if chains:
                error = error.with_calls(tuple(chains))
            unique.append(error)
        return unique

    def statements(self, statements: Sequence[ast.Statement], scope: Scope, top: bool) -> None:
        """Compile statements one by one, collecting each one's errors and going on after it."""
        ctx = self.ctx
        saved_guards, saved_defaults = len(ctx.guards), ctx.motion_defaults
        try:
            self._each(statements, scope, top)
        finally:  # a guard and `defaults` hold to the end of their block (also when a `break` leaves it)
            del ctx.guards[saved_guards:]
            ctx.motion_defaults = saved_defaults

    def _each(self, statements: Sequence[ast.Statement], scope: Scope, top: bool) -> None:
        ctx = self.ctx
        for statement in statements:
            try:
                self.statement(statement, scope, top)
            except TooBig:
                raise
            except RecursionError:  # calls within calls, blocks within blocks: a bound of Python's, not ours
                ctx.errors.append(ctx.error("this statement nests too deeply to compile (procedure calls, blocks or "
                                            "expressions within each other)", statement.span))
                self.after_error(statement, scope)
            except CompileError as error:
                found = [e for e in (error.errors if isinstance(error, CompileErrors) else [error]) if not isinstance(e, Reported)]
                ctx.errors.extend(found)
                if ctx.calls:
                    for e in found:
                        ctx.call_chains.setdefault(id(e), tuple(ctx.calls))
                self.after_error(statement, scope)
            if len(ctx.instructions) > MAX_UNROLLED:
                raise ctx.too_big(f"the program expands to more than {MAX_UNROLLED} instructions", statement.span)

    def after_error(self, statement: ast.Statement, scope: Scope) -> None:
        """Where the statements after one with an error are checked from (docs/language.md, section 12).

        After a motion: from its intended goal if it is known, else from nowhere (the
        pose-dependent checks resume at the next absolute motion). After a block, a call or an
        include whose error kept its body from being compiled: from nowhere too.
        """
        ctx = self.ctx
        if isinstance(statement, (ast.Motion, ast.Wait)):
            ctx.ensure_world()  # (the first motion: the pose it starts from is the start configuration's)
            ctx.pose = intended_pose(ctx, statement, scope, ctx.pose)
            ctx.moved = True
        elif isinstance(statement, (ast.If, ast.While, ast.Repeat, ast.Comply, ast.CallStmt, ast.Include)):
            ctx.pose = None

    # ------------------------------------------------------------ dispatch
    def statement(self, s: ast.Statement, scope: Scope, top: bool) -> None:
        ctx = self.ctx
        match s:
            case ast.RobotDecl():
                statements.robot(ctx, s, top)
            case ast.ToolDecl() | ast.StartDecl() | ast.RatesDecl() | ast.GainsDecl():
                statements.setting(ctx, s, scope, top)
            case ast.Declare():
                statements.declaration(ctx, s, scope)
            case ast.Assign():
                statements.assignment(ctx, s, scope)
            case ast.ObjectDecl():
                statements.object_declaration(ctx, s, scope)
            case ast.ProcDecl():
                flow.procedure(ctx, s, scope)
            case ast.CallStmt():
                flow.call(ctx, s, scope)
            case ast.Include():
                flow.include(ctx, s, scope, top)
            case ast.Motion() | ast.Wait():
                motion_statement(ctx, s, scope)
            case ast.HereStmt():
                statements.capture(ctx, s, scope)
            case ast.Comply():
                statements.comply(ctx, s, scope)
            case ast.Guard():
                statements.guard(ctx, s, scope)
            case ast.Expect():
                statements.expectation(ctx, s, scope)
            case ast.If():
                flow.if_statement(ctx, s, scope)
            case ast.While():
                loops.while_statement(ctx, s, scope)
            case ast.Repeat():
                loops.repeat_statement(ctx, s, scope)
            case ast.Defaults():
                statements.defaults(ctx, s, scope)
            case ast.Break():
                loops.break_statement(ctx, s, scope)
            case ast.Continue():
                loops.continue_statement(ctx, s, scope)
            case ast.Print():
                statements.print_statement(ctx, s, scope)
            case ast.Stop():
                ctx.emit(plan.Halt(s.span))
            case _:  # pragma: no cover - the grammar has no other statement
                raise ctx.error("this statement is not supported", s.span)
