"""Program structure: procedures, includes, and control flow (if, while, repeat).

A mixin of `Compiler`. Conditions known at compile time are decided then
(loops unrolled, one branch of an `if` compiled); conditions on the robot
become `Branch` and `Jump` instructions the runtime follows.
"""

from __future__ import annotations

import difflib
from pathlib import Path

from cosmos_lang.lang import ast, plan
from cosmos_lang.lang import units as U
from cosmos_lang.lang.check import BUILTINS, Binding, Checker, Scope
from cosmos_lang.lang.files import Unreadable, decode, read_bytes
from cosmos_lang.lang.ast import AXES
from cosmos_lang.lang.parsing import keywords, parse
from cosmos_lang.lang.source import CompileError, Span
from cosmos_lang.lang.values import (
    CapturedFrame,
    Frame,
    Joints,
    Measured,
    Procedure,
    Quantity,
    type_name,
)
from cosmos_lang.wording import counted

MAX_UNROLLED = 10_000  # instructions a program may expand to (loops and calls unrolled)
MAX_PASSES = 100_000  # loop passes in one compile, all loops together (empty bodies emit nothing)


class TooBig(CompileError):
    """The program's expansion exceeds a budget: compilation stops here (not one error per pass)."""


class Flow:
    """Procedures, includes and control flow, for `Compiler` (which provides block, emit, error, declare)."""

    def procedure(self, s: ast.ProcDecl, scope: Scope) -> None:
        names = set()
        for param in s.params:
            if param.type not in PARAM_TYPES:
                close = difflib.get_close_matches(param.type, PARAM_TYPES, n=1)
                hint = f"did you mean '{close[0]}'?" if close else f"the types: {', '.join(PARAM_TYPES)}"
                raise self.error(f"unknown parameter type '{param.type}'", param.span, hint)
            if param.name in names:
                raise self.error(f"'{param.name}' is a parameter twice", param.span)
            if (param.name in keywords() and param.name not in AXES) or param.name in BUILTINS:
                raise self.error(f"'{param.name}' is a word of the language", param.span, "choose another name")
            names.add(param.name)
        self.declare(s.name, "proc", Procedure(s.name, s.params, s.body, scope), s.span, scope)

    def call(self, s: ast.CallStmt, scope: Scope) -> None:
        binding = self.checker.lookup(s.name, s.span, scope)
        if binding.kind != "proc":
            raise self.error(f"'{s.name}' is not a procedure", s.span)
        proc: Procedure = binding.value
        if s.name in (name for name, _ in self.calls):
            raise self.error(f"'{s.name}' calls itself", s.span, "procedures are expanded at compile time and cannot recurse")
        if len(s.args) != len(proc.params):
            raise self.error(f"'{s.name}' takes {counted(len(proc.params), 'argument')}, got {len(s.args)}", s.span)
        local = proc.scope.child()
        for param, arg in zip(proc.params, s.args):
            value = self.checker.eval(arg, scope)
            _check_param(param, value, arg.span, self.checker)
            local.names[param.name] = Binding("param", value, param.span, self.depth)
        self.calls.append((s.name, s.span))
        try:
            self.block(proc.body, local)
        finally:
            self.calls.pop()

    def include(self, s: ast.Include, scope: Scope, top: bool) -> None:
        if not top:
            raise self.error("`include` belongs at the top of the program", s.span)
        if self.root is None:
            raise self.error("this program has no folder to include from", s.span, "compile it from a file")
        including = self.display_paths.get(s.span.filename)  # None: the program itself
        base = including.parent if including is not None else self.root
        path = (base / s.path).resolve()
        if not path.is_relative_to(self.root.resolve()):
            raise self.error(f"'{s.path}' is outside the program's folder", s.span, "a program may include only files in its own folder")
        if path in self.includes or str(path) == str(Path(self.filename).resolve()):
            raise self.error(f"'{s.path}' is already being included: an include cycle", s.span)
        if path in self.included:
            raise self.error(f"'{s.path}' is already included", s.span, f"at {self.included[path]}; a file is included once")
        self.included[path] = s.span
        try:
            data = read_bytes(path)  # a regular file only: a FIFO would block for ever
        except Unreadable as why:
            raise self.error(f"cannot read '{s.path}': {why}", s.span, "include a .cos file" if "regular" in str(why) or "directory" in str(why) else None) from None
        # named as the program is (relative to where it was given from), so messages read alike
        shown = str(Path(self.filename).parent / path.relative_to(self.root.resolve()))
        text = decode(data, shown, (f"included at {s.span}",))
        self.display_paths[shown] = path
        self.files.append(shown)
        self.include_sources.append((shown, text))
        self.includes.append(path)
        try:
            program = parse(text, shown, self.sources)
            self._statements(program.statements, scope, top=True)
        finally:
            self.includes.pop()

    def condition(self, expr, scope: Scope, what: str):
        value = self.checker.eval(expr, scope)
        if isinstance(value, (bool, Measured)):
            return value
        raise self.error(f"{what} needs a condition, got {type_name(value)}", expr.span)

    def if_(self, s: ast.If, scope: Scope) -> None:
        condition = self.condition(s.condition, scope, "`if`")
        if isinstance(condition, bool):
            self.block(s.then if condition else s.otherwise, scope.child())
            return
        branch = self.emit(plan.Branch(condition.condition, -1, s.span))
        self.depth += 1
        try:
            self.block(s.then, scope.child())
            jump = self.emit(plan.Jump(-1, s.span)) if s.otherwise else None
            self.instructions[branch] = plan.Branch(condition.condition, len(self.instructions), s.span)
            self.block(s.otherwise, scope.child())
            if jump is not None:
                self.instructions[jump] = plan.Jump(len(self.instructions), s.span)
        finally:
            self.depth -= 1
        self.pose = None  # which branch ran is known only at run time

    def while_(self, s: ast.While, scope: Scope) -> None:
        condition = self.condition(s.condition, scope, "`while`")
        if isinstance(condition, bool):
            count = 0
            while condition:
                count += 1
                if count > MAX_UNROLLED:
                    raise self.error(f"this loop runs more than {MAX_UNROLLED} times", s.span, "its condition is known at compile time, so the loop is unrolled: did you mean a measured condition?")
                self.count_pass(s.span)
                errors = len(self.errors)
                self.block(s.body, scope.child())
                if len(self.errors) > errors:
                    self.pose = None  # the passes not compiled would have moved on from here
                    return  # every further pass would repeat the error, and the condition may hang on it
                condition = self.condition(s.condition, scope, "`while`")
                if isinstance(condition, Measured):
                    raise self.error("the loop's condition changed from fixed to measured", s.condition.span)
            return
        start = len(self.instructions)
        branch = self.emit(plan.Branch(condition.condition, -1, s.span))
        self.pose = None  # the body runs again from wherever the last pass ended
        self.depth += 1
        try:
            self.block(s.body, scope.child())
        finally:
            self.depth -= 1
        self.emit(plan.Jump(start, s.span))
        self.instructions[branch] = plan.Branch(condition.condition, len(self.instructions), s.span)
        self.pose = None

    def count_pass(self, span: Span) -> None:
        self.loop_passes += 1
        if self.loop_passes > MAX_PASSES:
            raise self.too_big(f"the loops of this program run more than {MAX_PASSES} passes in all", span)

    def too_big(self, message: str, span: Span) -> TooBig:
        error = self.checker.error(message, span, "loops and calls are unrolled at compile time; use fewer repetitions")
        return TooBig(error.message, error.span, error.hint, error.source_line)

    def repeat(self, s: ast.Repeat, scope: Scope) -> None:
        count = self.checker.eval(s.count, scope)
        if not (isinstance(count, Quantity) and count.dim == U.NONE and float(count.value).is_integer() and count.value >= 0):
            raise self.error("`repeat` needs a whole number of times, e.g. repeat 3 { ... }", s.count.span)
        for _ in range(int(count.value)):
            self.count_pass(s.span)
            errors = len(self.errors)
            self.block(s.body, scope.child())
            if len(self.errors) > errors:
                self.pose = None  # the passes not compiled would have moved on from here
                return  # every further pass would repeat the error
            if len(self.instructions) > MAX_UNROLLED:
                raise self.too_big(f"the program expands to more than {MAX_UNROLLED} instructions", s.span)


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
