"""Loops (`while`, `repeat`), `break` and `continue`, and the variables that become run-time values.

A loop whose condition is known at compile time, and every `repeat`, is unrolled: its passes are
compiled one after the other. A `while` on the robot's state is compiled once, between a
`Branch` and a `Jump` back. `break` and `continue` are decided at compile time where they can be
(directly in the body, or under an `if` known at compile time: the unrolling stops, or the pass
ends) and become `Jump`s where they depend on the robot (under an `if` on a measured condition).

A `let` variable keeps a value known at compile time as long as it can (it positions motions).
It becomes a run-time value (`RuntimeVariable`; its uses read `plan.VariableValue`) where the
program needs one (docs/language.md, "Run-time variables"):
- when a branch on the robot's state (`if` on a measured condition, a run-time `while`) assigns
  it: a `SetVariable` before the branch gives it its value so far, the assignments inside become
  `SetVariable`s computed at run time;
- after an unrolled loop that a run-time `break` may leave: at each such `break`, and at the
  loop's normal end, a `SetVariable` records the value it has there.
"""

from __future__ import annotations

from collections.abc import Sequence

from cosmos_lang.lang import ast, plan
from cosmos_lang.lang import units as U
from cosmos_lang.lang.context import MAX_UNROLLED, CompileContext, Loop
from cosmos_lang.lang.scope import BindingKind, Scope
from cosmos_lang.lang.values import Measured, Quantity, RuntimeVariable


class LoopExit(Exception):
    """A `break` or `continue` decided at compile time: unwinds the compiler to its loop (not an error)."""

    def __init__(self, statement: ast.Break | ast.Continue):
        super().__init__(type(statement).__name__.lower())
        self.statement = statement


# ---------------------------------------------------------------- break, continue
def break_statement(ctx: CompileContext, s: ast.Break, scope: Scope) -> None:
    loop = _innermost(ctx, s, "break")
    if ctx.depth == loop.depth:
        if loop.unrolled:
            raise LoopExit(s)  # the unrolling stops here
        ctx.emit(plan.Jump(-1, s.span))  # a run-time loop: always leaves from here
        loop.breaks.append(len(ctx.instructions) - 1)
        return
    record_values(ctx, loop.variables, scope, s.span)  # what they are if the loop ends here
    loop.breaks.append(ctx.emit(plan.Jump(-1, s.span)))
    ctx.pose = None


def continue_statement(ctx: CompileContext, s: ast.Continue, scope: Scope) -> None:
    loop = _innermost(ctx, s, "continue")
    if ctx.depth == loop.depth and loop.unrolled:
        raise LoopExit(s)  # the rest of this pass is not compiled
    if loop.unrolled:
        loop.continues.append(ctx.emit(plan.Jump(-1, s.span)))  # to the end of this pass
        loop.continued_at = s.span
    else:
        ctx.emit(plan.Jump(loop.start, s.span))  # back to the condition
    ctx.pose = None


def _innermost(ctx: CompileContext, s, word: str) -> Loop:
    if not ctx.loops:
        hint = "a procedure's body cannot leave the loop it is called from" if ctx.calls else None
        raise ctx.error(f"`{word}` is outside a loop", s.span, hint)
    return ctx.loops[-1]


# ---------------------------------------------------------------- loops
def while_statement(ctx: CompileContext, s: ast.While, scope: Scope) -> None:
    condition = ctx.condition(s.condition, scope, "`while`")
    if isinstance(condition, bool):
        passes = 0
        loop = _loop(ctx, s, scope, unrolled=True)
        while condition:
            passes += 1
            if passes > MAX_UNROLLED:
                raise ctx.error(f"this loop runs more than {MAX_UNROLLED} times", s.span, "its condition is known at compile time, so the loop is unrolled: did you mean a measured condition?")
            outcome = _pass(ctx, loop, s.body, scope, s.span)
            if outcome != "next":
                break
            condition = ctx.condition(s.condition, scope, "`while`")
            if isinstance(condition, Measured):
                raise ctx.error("the loop's condition changed from fixed to measured", s.condition.span,
                                "a variable it tests became a run-time value in the loop: test it with `if ... { break }`")
        _end(ctx, loop, scope)
        return
    make_runtime(ctx, assigned_names(s.body, scope), scope, s.span)
    condition = ctx.condition(s.condition, scope, "`while`")  # again: its variables may be run-time values now
    if isinstance(condition, bool):
        raise ctx.error("the loop's condition changed from measured to fixed", s.condition.span)
    start = ctx.emit(plan.Branch(condition.condition, -1, s.span))
    ctx.pose = None  # the body runs again from wherever the last pass ended
    ctx.depth += 1
    loop = _loop(ctx, s, scope, unrolled=False, start=start)
    ctx.loops.append(loop)
    try:
        ctx.block(s.body, scope.child())
    finally:
        ctx.loops.pop()
        ctx.depth -= 1
    ctx.emit(plan.Jump(start, s.span))
    ctx.instructions[start] = plan.Branch(condition.condition, len(ctx.instructions), s.span)
    _patch(ctx, loop.breaks, len(ctx.instructions))
    ctx.pose = None


def repeat_statement(ctx: CompileContext, s: ast.Repeat, scope: Scope) -> None:
    count = ctx.checker.eval(s.count, scope)
    ctx.checker.refuse_runtime(count, "`repeat`", s.count.span)
    if not (isinstance(count, Quantity) and count.dim == U.NONE and float(count.value).is_integer() and count.value >= 0):
        raise ctx.error("`repeat` needs a whole number of times, e.g. repeat 3 { ... }", s.count.span)
    loop = _loop(ctx, s, scope, unrolled=True)
    for _ in range(int(count.value)):
        if _pass(ctx, loop, s.body, scope, s.span) != "next":
            break
        if len(ctx.instructions) > MAX_UNROLLED:
            raise ctx.too_big(f"the program expands to more than {MAX_UNROLLED} instructions", s.span)
    _end(ctx, loop, scope)


def _loop(ctx: CompileContext, s, scope: Scope, unrolled: bool, start: int = -1) -> Loop:
    return Loop(s.span, unrolled, ctx.depth, assigned_names(s.body, scope), start)


def _pass(ctx: CompileContext, loop: Loop, body: Sequence[ast.Statement], scope: Scope, span) -> str:
    """Compile one pass of an unrolled loop: 'next', 'break' (compile-time), or 'error' (stop unrolling)."""
    ctx.count_pass(span)
    errors = len(ctx.errors)
    loop.continues, loop.continued_at = [], None
    ctx.loops.append(loop)
    outcome = "next"
    try:
        ctx.block(body, scope.child())
    except LoopExit as exit_:
        outcome = "break" if isinstance(exit_.statement, ast.Break) else "next"
    finally:
        ctx.loops.pop()
    _patch(ctx, loop.continues, len(ctx.instructions))
    if loop.continues:
        ctx.pose = None  # the pass may have ended early
    if len(ctx.errors) > errors:
        ctx.pose = None  # the passes not compiled would have moved on from here
        return "error"  # every further pass would repeat the error, and the condition may hang on it
    return outcome


def _end(ctx: CompileContext, loop: Loop, scope: Scope) -> None:
    """After an unrolled loop: if a run-time break may have left it, its variables are run-time values."""
    if not loop.breaks:
        return
    record_values(ctx, loop.variables, scope, loop.span)  # the values when every pass ran
    _patch(ctx, loop.breaks, len(ctx.instructions))
    for name in loop.variables:
        binding = scope.lookup(name)
        if isinstance(binding.value, Quantity):
            binding.value = RuntimeVariable(binding.value.dim, loop.span)
    ctx.pose = None


def _patch(ctx: CompileContext, jumps: list[int], target: int) -> None:
    for index in jumps:
        ctx.instructions[index] = plan.Jump(target, ctx.instructions[index].span)


# ---------------------------------------------------------------- run-time variables
def assigned_names(statements: Sequence[ast.Statement], scope: Scope) -> tuple[str, ...]:
    """The `let` variables of `scope` that `statements` (and the blocks within them) assign, in order."""
    declared: set[str] = set()
    found: dict[str, None] = {}

    def visit(block):
        for s in block:
            if isinstance(s, ast.Declare):
                declared.add(s.name)  # a name declared inside is not the outer one (when it shadows it)
            elif isinstance(s, ast.Assign):
                found.setdefault(s.name)
            elif isinstance(s, ast.If):
                visit(s.then)
                visit(s.otherwise)
            elif isinstance(s, (ast.While, ast.Repeat)):
                visit(s.body)
            elif isinstance(s, ast.Comply):
                visit(s.body)

    visit(statements)
    names = []
    for name in found:
        binding = scope.lookup(name)
        if name not in declared and binding is not None and binding.kind is BindingKind.LET:
            names.append(name)
    return tuple(names)


def make_runtime(ctx: CompileContext, names: Sequence[str], scope: Scope, span) -> None:
    """Before a branch on the robot's state that assigns them: the numbers among `names` become run-time values."""
    for name in names:
        binding = scope.lookup(name)
        if isinstance(binding.value, Quantity):
            ctx.emit(plan.SetVariable(name, binding.value.value, span))
            binding.value = RuntimeVariable(binding.value.dim, span)


def record_values(ctx: CompileContext, names: Sequence[str], scope: Scope, span) -> None:
    """SetVariable for each of `names` that holds a number known now (for the code after a loop)."""
    for name in names:
        binding = scope.lookup(name)
        if isinstance(binding.value, Quantity):
            ctx.emit(plan.SetVariable(name, binding.value.value, span))
