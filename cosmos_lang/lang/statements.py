"""Statements that declare, assign, set up or report: settings, names, objects, guards, expectations, print.

Each function compiles one statement in a `CompileContext`; control flow and procedures are in
flow.py, motions in motion.py.
"""

from __future__ import annotations

import numpy as np

from cosmos_lang.lang import ast, plan
from cosmos_lang.lang import declarations as D
from cosmos_lang.lang import tolerances as T
from cosmos_lang.lang import units as U
from cosmos_lang.lang.check import is_runtime_number
from cosmos_lang.lang.context import CompileContext
from cosmos_lang.lang.motion_limits import defaults_statement
from cosmos_lang.lang.scope import Binding, BindingKind, Scope
from cosmos_lang.lang.source import CompileError
from cosmos_lang.errors import ModelError
from cosmos_lang.robot.choice import RobotChoice, built_in, built_in_names, from_file
from cosmos_lang.lang.values import CapturedFrame, Failed, Frame, Joints, Measured, Procedure, Quantity, Reading, RuntimeVariable, Vector, type_name

SETTINGS = (ast.ToolDecl, ast.StartDecl, ast.RatesDecl, ast.GainsDecl)
SETTING_WORDS = {ast.ToolDecl: "tool", ast.StartDecl: "start", ast.RatesDecl: "rates", ast.GainsDecl: "gains"}


def setting(ctx: CompileContext, s: ast.ToolDecl | ast.StartDecl | ast.RatesDecl | ast.GainsDecl, scope: Scope, top: bool) -> None:
    kind = type(s)
    words = SETTING_WORDS[kind]
    if not top:
        raise ctx.error(f"`{words}` belongs at the top of the program, not in a block", s.span)
    if ctx.moved:
        raise ctx.error(f"`{words}` must come before the first motion", s.span)
    if kind in ctx.settings_seen:
        raise ctx.error(f"`{words}` is given twice", s.span, f"the first is at line {ctx.settings_seen[kind].line}")
    ctx.settings_seen[kind] = s.span
    match s:
        case ast.ToolDecl():
            ctx.tool = D.tool_spec(s, ctx.checker, scope, ctx.params)
        case ast.StartDecl():
            ctx.start_q = D.start_configuration(s, ctx.checker, scope, ctx.params)
        case ast.RatesDecl():
            ctx.rates = D.rates(s, ctx.checker, scope, ctx.params)
        case ast.GainsDecl():
            ctx.gains = D.gains(s, ctx.checker, scope)


def robot(ctx: CompileContext, s: ast.RobotDecl, top: bool) -> None:
    """`robot ...` where the compiler's first look (Compiler._choose_robot) did not take it: misplaced."""
    if ctx.settings_seen.get(ast.RobotDecl) == s.span:
        return
    if s.span.filename != ctx.filename:
        raise ctx.error("`robot` belongs in the program itself, not in an included file", s.span,
                        "make it the first statement of the program that includes this file")
    raise ctx.error("`robot` must be the program's first statement", s.span,
                    "the arm decides every check after it (reach, joint limits, tools): name it before anything else")


def robot_choice(ctx: CompileContext, s: ast.RobotDecl) -> RobotChoice:
    """The arm `robot NAME` or `robot "FILE"` names (a file: in the program's folder, as an include)."""
    if s.name is not None:
        try:
            return built_in(s.name)
        except ModelError:
            raise ctx.error(f"unknown robot '{s.name}'", s.span, f"the built-in robots are {', '.join(built_in_names())}; "
                            "for an arm of your own, name its file: robot \"my_arm.urdf\" (docs/robots.md)") from None
    if ctx.root is None:
        raise ctx.error("this program has no folder to read an arm's file from", s.span, "compile it from a file")
    path = (ctx.root / s.path).resolve()
    if not path.is_relative_to(ctx.root.resolve()):
        raise ctx.error(f"'{s.path}' is outside the program's folder", s.span, "a program may read only files in its own folder")
    if not path.is_file():
        raise ctx.error(f"cannot read '{s.path}': {'it is a directory' if path.is_dir() else 'no such file'}", s.span,
                        "the path is relative to the program's folder")
    try:
        choice = from_file(path, s.path)
        choice.models()  # read and checked now: its errors belong to this statement
    except ModelError as error:
        where = f" ({error.where})" if getattr(error, "where", None) else ""
        raise ctx.error(f"'{s.path}' is not an arm COSMOS can load: {error.message}{where}", s.span, error.hint) from None
    return choice


def declaration(ctx: CompileContext, s: ast.Declare, scope: Scope) -> None:
    if s.kind is ast.DeclareKind.LET:
        value = ctx.checker.eval(s.value, scope)
        if isinstance(value, Reading) and is_runtime_number(value.value):  # `let j = k * 2`, k a run-time value
            ctx.declare(s.name, BindingKind.LET, RuntimeVariable(value.dim, s.span), s.span, scope)
            ctx.emit(plan.SetVariable(s.name, value.value, s.span))
            return
    try:
        value = declared_value(ctx, s, scope)
        if s.vary is not None:
            T.check_place(ctx.checker, s.vary.span, top_level=_top_level(ctx, scope))
            found = T.tolerances(s.vary, s.name, plan.TargetKind(s.kind.value), value, ctx.checker, scope)
            ctx.tolerances.extend(found)
            value = T.deviated_value(value, found, ctx.deviations)
    except CompileError:
        if s.name not in scope.names:  # so that its uses do not repeat the error as 'unknown name'
            scope.names[s.name] = Binding(BindingKind(s.kind), Failed(), s.span, ctx.depth)
        raise
    ctx.declare(s.name, BindingKind(s.kind), value, s.span, scope)


def _top_level(ctx: CompileContext, scope: Scope) -> bool:
    """Whether a declaration is part of the program's setup: not in a procedure, a loop or a branch."""
    return scope is ctx.globals and not ctx.calls and not ctx.loops and ctx.depth == 0


def declared_value(ctx: CompileContext, s: ast.Declare, scope: Scope):
    value = ctx.checker.eval(s.value, scope)
    if s.kind is ast.DeclareKind.FRAME and not isinstance(value, (Frame, CapturedFrame)):
        raise ctx.error(f"'{s.name}' is declared a frame but its value is {type_name(value)}", s.value.span)
    if isinstance(value, (Reading, Measured)):
        raise ctx.error("a measured value cannot be stored: use it in a condition", s.value.span)
    return value


def assignment(ctx: CompileContext, s: ast.Assign, scope: Scope) -> None:
    if scope.lookup(s.name) is None and s.name not in scope.all_names():
        close = [n for n in scope.all_names() if n.lower() == s.name.lower()]
        hint = f"did you mean '{close[0]}'?" if close else f"declare it first: `let {s.name} = ...`"
        raise ctx.error(f"'{s.name}' is assigned but never declared", s.span, hint)
    binding = ctx.checker.lookup(s.name, s.span, scope)
    if binding.kind is not BindingKind.LET:
        raise ctx.error(f"'{s.name}' cannot be changed: it is a {binding.kind}", s.span, "declare it with `let` to change it")
    for loop in ctx.loops:
        if loop.continued_at is not None and s.name in loop.variables:
            raise ctx.error(
                f"'{s.name}' is changed after a `continue` that depends on the robot (line {loop.continued_at.line})",
                s.span,
                "the loop is unrolled, so its passes are planned as if each ran to its end: change it before the `continue`",
            )
    if isinstance(binding.value, RuntimeVariable):
        runtime_assignment(ctx, s, binding, scope)
        return
    if ctx.depth > binding.depth:
        raise ctx.error(
            f"'{s.name}' is changed inside a branch that depends on the robot's state",
            s.span,
            "only a number can change at run time (it becomes a run-time variable); frames, joints and other values are computed when the program is compiled",
        )
    value = declared_value(ctx, ast.Declare(ast.DeclareKind.LET, s.name, s.value, s.span), scope)
    if type_name(value) != type_name(binding.value):
        raise ctx.error(f"'{s.name}' holds {type_name(binding.value)}, not {type_name(value)}", s.value.span)
    binding.value = value


def runtime_assignment(ctx: CompileContext, s: ast.Assign, binding: Binding, scope: Scope) -> None:
    """`k = k + 1` for a run-time variable: computed when the instruction runs."""
    value = ctx.checker.eval(s.value, scope)
    if isinstance(value, Quantity):
        number = value.value
    elif isinstance(value, Reading) and is_runtime_number(value.value):
        number = value.value
    elif isinstance(value, Reading):
        raise ctx.error("a measured value cannot be stored: use it in a condition", s.value.span)
    else:
        raise ctx.error(f"'{s.name}' holds {U.name_of(binding.value.dim)}, not {type_name(value)}", s.value.span)
    if value.dim != binding.value.dim:
        raise ctx.error(f"'{s.name}' holds {U.name_of(binding.value.dim)}, not {U.name_of(value.dim)}", s.value.span)
    ctx.emit(plan.SetVariable(s.name, number, s.span))


def object_declaration(ctx: CompileContext, s: ast.ObjectDecl, scope: Scope) -> None:
    if ctx.depth:
        raise ctx.error("objects are declared outside branches that depend on the robot", s.span)
    value = D.object_decl(s, ctx.checker, scope)
    # the plan keeps the declared pose and friction: the world's deviate (lang/tolerances.py)
    if s.vary is not None:
        T.check_place(ctx.checker, s.vary.span, top_level=_top_level(ctx, scope))
        if getattr(value, "moving", False):
            raise ctx.error(f"'{s.name}' moves along its path: only a still object's pose varies", s.vary.span)
        ctx.tolerances.extend(T.tolerances(s.vary, s.name, plan.TargetKind.OBJECT, None, ctx.checker, scope))
    for option in s.options:
        if option.vary is not None:
            T.check_place(ctx.checker, option.vary.span, top_level=_top_level(ctx, scope))
            ctx.tolerances.extend(T.tolerances(option.vary, s.name, plan.TargetKind.FRICTION, value.friction, ctx.checker, scope))
    ctx.declare(s.name, BindingKind.OBJECT, value, s.span, scope)
    if isinstance(value, plan.Fixture):
        ctx.fixtures.append(value)
    else:
        ctx.obstacles.append(value)
        if ctx.world is not None:
            ctx.world.add_obstacle(value)


def capture(ctx: CompileContext, s: ast.HereStmt, scope: Scope) -> None:
    ctx.declare(s.name, BindingKind.CAPTURED, None, s.span, scope)
    ctx.emit(plan.Capture(s.name, s.span))
    ctx.moved = True


def comply(ctx: CompileContext, s: ast.Comply, scope: Scope) -> None:
    if ctx.compliance is not None:
        raise ctx.error("compliance blocks do not nest", s.span, "end the first one before starting another")
    ctx.compliance = D.compliance(s, ctx.checker, scope, ctx.gains)
    try:
        ctx.block(s.body, scope.child())
    finally:
        ctx.compliance = None


def defaults(ctx: CompileContext, s: ast.Defaults, scope: Scope) -> None:
    ctx.motion_defaults = defaults_statement(s.options, ctx.checker, scope, ctx.motion_defaults)


def guard(ctx: CompileContext, s: ast.Guard, scope: Scope) -> None:
    ctx.guards.append(plan.Guard(ctx.measured(s.condition, scope, "a guard"), s.span))


def expectation(ctx: CompileContext, s: ast.Expect, scope: Scope) -> None:
    value = ctx.checker.eval(s.condition, scope)
    if isinstance(value, bool):
        if not value:
            raise ctx.error("this expectation is false already at compile time", s.condition.span)
        return
    if not isinstance(value, Measured):
        raise ctx.error(f"`expect` needs a condition, got {type_name(value)}", s.condition.span)
    text = ctx.sources.statement(s.span) or "expect"
    ctx.emit(plan.Expect(value.condition, text, s.span))


def print_statement(ctx: CompileContext, s: ast.Print, scope: Scope) -> None:
    items = []
    for expr in s.items:
        value = ctx.checker.eval(expr, scope)
        if isinstance(value, Reading):
            if isinstance(value.value, (plan.WrenchValue, plan.PositionValue, plan.DistanceValue, plan.ClearanceValue)):
                items.append(value.value)  # shown as they always were: N, N m, mm
            else:
                items.append(plan.PrintValue(value.value, U.display_unit(value.dim)))
        elif isinstance(value, Measured):  # true or false at run time
            items.append(plan.PrintCondition(value.condition))
        elif isinstance(value, CapturedFrame):
            items.append(plan.CapturedTarget(value.left, value.name, value.right))
        elif isinstance(value, str):
            items.append(value)
        elif isinstance(value, Procedure):
            raise ctx.error(f"'{value.name}' is a procedure: call it, do not print it", expr.span)
        else:
            items.append(text_of(value))
    ctx.emit(plan.Print(tuple(items), s.span))


def text_of(value) -> str:
    """A value known at compile time, as `print` shows it."""
    if isinstance(value, Quantity):
        return U.format_quantity(value.value, value.dim)
    if isinstance(value, Frame):
        p = value.pose.position * 1e3
        return f"frame at ({p[0]:.1f}, {p[1]:.1f}, {p[2]:.1f}) mm"
    if isinstance(value, Joints):
        return "joints(" + ", ".join(f"{np.degrees(q):.1f} deg" for q in value.q_rad) + ")"
    if isinstance(value, Vector):
        return "(" + ", ".join(text_of(item) for item in value.items) + ")"
    return str(value).lower() if isinstance(value, bool) else str(value)
