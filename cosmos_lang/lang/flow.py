"""Program structure: procedures, includes, and `if` (loops are in loops.py).

Each function compiles one statement in a `CompileContext`. Conditions known at compile time
are decided then (loops unrolled, one branch of an `if` compiled); conditions on the robot
become `Branch` and `Jump` instructions the runtime follows.
"""

from __future__ import annotations

import difflib
from pathlib import Path

from cosmos_lang.lang import ast, plan
from cosmos_lang.lang import units as U
from cosmos_lang.lang.ast import AXES
from cosmos_lang.lang.builtins import BUILTINS
from cosmos_lang.lang.check import Checker
from cosmos_lang.lang.context import CompileContext
from cosmos_lang.lang.loops import assigned_names, make_runtime
from cosmos_lang.lang.files import Unreadable, decode, read_bytes
from cosmos_lang.lang.parsing import keywords, parse
from cosmos_lang.lang.scope import Binding, BindingKind, Scope
from cosmos_lang.lang.source import Span
from cosmos_lang.lang.values import (
    CapturedFrame,
    Frame,
    Joints,
    Procedure,
    Quantity,
    type_name,
)
from cosmos_lang.wording import counted


def procedure(ctx: CompileContext, s: ast.ProcDecl, scope: Scope) -> None:
    names = set()
    for param in s.params:
        if param.type not in PARAM_TYPES:
            close = difflib.get_close_matches(param.type, PARAM_TYPES, n=1)
            hint = f"did you mean '{close[0]}'?" if close else f"the types: {', '.join(PARAM_TYPES)}"
            raise ctx.error(f"unknown parameter type '{param.type}'", param.span, hint)
        if param.name in names:
            raise ctx.error(f"'{param.name}' is a parameter twice", param.span)
        if (param.name in keywords() and param.name not in AXES) or param.name in BUILTINS:
            raise ctx.error(f"'{param.name}' is a word of the language", param.span, "choose another name")
        names.add(param.name)
    ctx.declare(s.name, BindingKind.PROC, Procedure(s.name, s.params, s.body, scope), s.span, scope)


def call(ctx: CompileContext, s: ast.CallStmt, scope: Scope) -> None:
    binding = ctx.checker.lookup(s.name, s.span, scope)
    if binding.kind is not BindingKind.PROC:
        raise ctx.error(f"'{s.name}' is not a procedure", s.span)
    proc: Procedure = binding.value
    if s.name in (name for name, _ in ctx.calls):
        raise ctx.error(f"'{s.name}' calls itself", s.span, "procedures are expanded at compile time and cannot recurse")
    if len(s.args) != len(proc.params):
        raise ctx.error(f"'{s.name}' takes {counted(len(proc.params), 'argument')}, got {len(s.args)}", s.span)
    local = proc.scope.child()
    for param, arg in zip(proc.params, s.args):
        value = ctx.checker.eval(arg, scope)
        _check_param(param, value, arg.span, ctx.checker)
        local.names[param.name] = Binding(BindingKind.PARAM, value, param.span, ctx.depth)
    ctx.calls.append((s.name, s.span))
    loops, ctx.loops = ctx.loops, []  # a procedure's `break` cannot leave the caller's loop
    try:
        ctx.block(proc.body, local)
    finally:
        ctx.calls.pop()
        ctx.loops = loops


def include(ctx: CompileContext, s: ast.Include, scope: Scope, top: bool) -> None:
    if not top:
        raise ctx.error("`include` belongs at the top of the program", s.span)
    if ctx.root is None:
        raise ctx.error("this program has no folder to include from", s.span, "compile it from a file")
    including = ctx.display_paths.get(s.span.filename)  # None: the program itself
    base = including.parent if including is not None else ctx.root
    path = (base / s.path).resolve()
    if not path.is_relative_to(ctx.root.resolve()):
        raise ctx.error(f"'{s.path}' is outside the program's folder", s.span, "a program may include only files in its own folder")
    if path in ctx.includes or str(path) == str(Path(ctx.filename).resolve()):
        raise ctx.error(f"'{s.path}' is already being included: an include cycle", s.span)
    if path in ctx.included:
        raise ctx.error(f"'{s.path}' is already included", s.span, f"at {ctx.included[path]}; a file is included once")
    ctx.included[path] = s.span
    try:
        data = read_bytes(path)  # a regular file only: a FIFO would block for ever
    except Unreadable as why:
        raise ctx.error(f"cannot read '{s.path}': {why}", s.span, "include a .cos file" if "regular" in str(why) or "directory" in str(why) else None) from None
    # named as the program is (relative to where it was given from), so messages read alike
    shown = str(Path(ctx.filename).parent / path.relative_to(ctx.root.resolve()))
    text = decode(data, shown, (f"included at {s.span}",))
    ctx.display_paths[shown] = path
    ctx.files.append(shown)
    ctx.include_sources.append((shown, text))
    ctx.includes.append(path)
    try:
        program = parse(text, shown, ctx.sources)
        ctx.compile_statements(program.statements, scope, True)  # in the including scope, at the top level
    finally:
        ctx.includes.pop()


def if_statement(ctx: CompileContext, s: ast.If, scope: Scope) -> None:
    condition = ctx.condition(s.condition, scope, "`if`")
    if isinstance(condition, bool):
        ctx.block(s.then if condition else s.otherwise, scope.child())
        return
    make_runtime(ctx, assigned_names(s.then + s.otherwise, scope), scope, s.span)
    branch = ctx.emit(plan.Branch(condition.condition, -1, s.span))
    ctx.depth += 1
    try:
        ctx.block(s.then, scope.child())
        jump = ctx.emit(plan.Jump(-1, s.span)) if s.otherwise else None
        ctx.instructions[branch] = plan.Branch(condition.condition, len(ctx.instructions), s.span)
        ctx.block(s.otherwise, scope.child())
        if jump is not None:
            ctx.instructions[jump] = plan.Jump(len(ctx.instructions), s.span)
    finally:
        ctx.depth -= 1
    ctx.pose = None  # which branch ran is known only at run time


PARAM_TYPES = {
    "frame": lambda v: isinstance(v, (Frame, CapturedFrame)),
    "joints": lambda v: isinstance(v, Joints),
    "bool": lambda v: isinstance(v, bool),
    "string": lambda v: isinstance(v, str),
    "number": lambda v: isinstance(v, Quantity) and v.dim == U.NONE,
    "length": lambda v: isinstance(v, Quantity) and v.dim == U.LENGTH,
    "angle": lambda v: isinstance(v, Quantity) and v.dim == U.ANGLE,
    "force": lambda v: isinstance(v, Quantity) and v.dim == U.FORCE,
    "moment": lambda v: isinstance(v, Quantity) and v.dim == U.TORQUE,
    "time": lambda v: isinstance(v, Quantity) and v.dim == U.TIME,
    "speed": lambda v: isinstance(v, Quantity) and v.dim == U.SPEED,
    "mass": lambda v: isinstance(v, Quantity) and v.dim == U.MASS,
}


def _check_param(param: ast.Param, value, span: Span, checker: Checker) -> None:
    check = PARAM_TYPES.get(param.type)
    if check is None:
        raise checker.error(f"unknown parameter type '{param.type}'", param.span, f"the types: {', '.join(PARAM_TYPES)}")
    if not check(value):
        raise checker.error(f"'{param.name}' is a {param.type}, got {type_name(value)}", span)
