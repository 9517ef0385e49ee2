"""Names, types and units: evaluating a program's expressions at compile time.

`Checker.eval` turns an expression into a value (`lang.values`), checking
every name, type and unit on the way; what is measured stays symbolic
(`Reading`, `Measured`). `Checker.expect` checks a value is of the kind a
statement needs, with a message that says what was wanted.
"""

from __future__ import annotations

import difflib
import math

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang import ast, plan
from cosmos_lang.lang import units as U
from cosmos_lang.lang.builtins import BUILTINS, NUMERIC, result_dim
from cosmos_lang.lang.scope import Binding, BindingKind, Scope
from cosmos_lang.lang.source import CompileError, Reported, Sources, Span
from cosmos_lang.lang.values import CapturedFrame, Failed, Frame, Joints, Measured, Quantity, Reading, RuntimeVariable, Vector, type_name

AXIS_INDEX = {"x": 0, "y": 1, "z": 2, "rx": 0, "ry": 1, "rz": 2}


class Checker:
    """Evaluates expressions; every problem is a CompileError at the expression's span."""

    def __init__(self, sources: Sources):
        self.sources = sources
        self.tool_pose_at = None  # q [rad] -> the tool point's Pose there (set by the compiler, which has the arm)
        self.moving_used: list[str] = []  # the moving obstacles named as values, in order (see `distance to`)
        self.joint_count = 6  # the arm's: `joints(...)` takes one angle per joint (set by the compiler)

    def error(self, message: str, span: Span, hint: str | None = None) -> CompileError:
        return self.sources.error(message, span, hint)

    # ------------------------------------------------------------ expectations
    def expect_dim(self, value, dim: U.Dim, what: str, span: Span) -> float:
        """The SI number of a quantity of dimension `dim`, or a clear error."""
        if isinstance(value, Quantity) and value.dim == dim:
            return value.value
        wanted = U.describe(dim)
        self.refuse_runtime(value, what, span)
        if isinstance(value, Quantity) and value.dim == U.NONE:
            raise self.error(f"{what} needs {wanted}, got a bare number", span, f"write the unit: {U.NAMES[dim][1]}" if dim in U.NAMES else None)
        raise self.error(f"{what} needs {wanted}, got {type_name(value)}", span)

    def expect_positive(self, value, dim: U.Dim, what: str, span: Span, at_most: float | None = None, unit: str | None = None) -> float:
        """The SI number of a positive quantity, no larger than `at_most` (SI) if given; messages in `unit`."""
        number = self.expect_dim(value, dim, what, span)
        if not number > 0:
            raise self.error(f"{what} must be greater than zero", span)
        if at_most is not None and number > at_most:
            raise self.error(f"{what} must be at most {U.format_quantity(at_most, dim, unit)}", span, f"got {U.format_quantity(number, dim, unit)}")
        return number

    def expect_at_least(self, number: float, at_least: float, dim: U.Dim, what: str, span: Span, unit: str | None = None) -> float:
        if number < at_least:
            raise self.error(f"{what} must be at least {U.format_quantity(at_least, dim, unit)}", span, f"got {U.format_quantity(number, dim, unit)}")
        return number

    def refuse_runtime(self, value, what: str, span: Span) -> None:
        """A clear error if `value` involves a run-time variable where a compile-time value is needed."""
        names = runtime_names(value.value) if isinstance(value, Reading) else []
        if names:
            raise self.error(
                f"{what} needs a value known when the program is compiled; '{names[0]}' is known only at run time here",
                span,
                "it changes in a branch on the robot's state, or a loop may stop early (docs/language.md, run-time variables)",
            )

    def expect_frame(self, value, what: str, span: Span) -> Pose:
        self.refuse_runtime(value, what, span)
        if isinstance(value, Frame):
            return value.pose
        hint = "frames come from trans(...), rotx(...), rpy(...), a named frame, or their products"
        if isinstance(value, CapturedFrame):
            hint = "a frame captured with `here` is known only at run time; use it as a motion target"
        raise self.error(f"{what} needs a frame, got {type_name(value)}", span, hint)

    def expect_bool(self, value, what: str, span: Span):
        if isinstance(value, (bool, Measured)):
            return value
        raise self.error(f"{what} needs a condition (true or false), got {type_name(value)}", span)

    # ------------------------------------------------------------ names
    def lookup(self, name: str, span: Span, scope: Scope) -> Binding:
        binding = scope.lookup(name)
        if binding is None:
            close = difflib.get_close_matches(name, sorted(scope.all_names()), n=1)
            hint = f"did you mean '{close[0]}'?" if close else "declare it first (const, let, frame, obstacle, proc)"
            raise self.error(f"unknown name '{name}'", span, hint)
        return binding

    # ------------------------------------------------------------ expressions
    def eval(self, expr, scope: Scope):
        """The value of `expr` in `scope` (a `lang.values` value), or a CompileError at its span."""
        match expr:
            case ast.Quantity():
                value = self._quantity(expr, scope)
            case ast.String():
                value = self._string(expr, scope)
            case ast.Bool():
                value = self._bool(expr, scope)
            case ast.Name():
                value = self._name(expr, scope)
            case ast.Vector():
                value = self._vector(expr, scope)
            case ast.Here():
                value = self._here(expr, scope)
            case ast.Negate():
                value = self._negate(expr, scope)
            case ast.Not():
                value = self._not(expr, scope)
            case ast.Logic():
                value = self._logic(expr, scope)
            case ast.Compare():
                value = self._compare(expr, scope)
            case ast.Binary():
                value = self._binary(expr, scope)
            case ast.WrenchReading():
                value = self._wrench_reading(expr, scope)
            case ast.PositionReading():
                value = self._position_reading(expr, scope)
            case ast.DistanceReading():
                value = self._distance_reading(expr, scope)
            case ast.AngleReading():
                value = self._angle_reading(expr, scope)
            case ast.ContactReading():
                value = self._contact_reading(expr, scope)
            case ast.ClearanceReading():
                value = self._clearance_reading(expr, scope)
            case ast.Call():
                value = self._call(expr, scope)
            case _:
                raise self.error("this is not a value", expr.span)
        if isinstance(value, Quantity) and not math.isfinite(value.value):
            raise self.error("this value is out of range (it overflows to infinity or is not a number)", expr.span, "use a finite value")
        return value

    def _quantity(self, e: ast.Quantity, scope: Scope):
        if e.unit is None:
            return Quantity(e.value, U.NONE)
        factor, dim = U.UNITS[e.unit]
        return Quantity(e.value * factor, dim)

    def _string(self, e: ast.String, scope: Scope):
        return e.value

    def _bool(self, e: ast.Bool, scope: Scope):
        return e.value

    def _name(self, e: ast.Name, scope: Scope):
        return self.name_value(e.name, e.span, scope)

    def name_value(self, name: str, span: Span, scope: Scope):
        """The value a name stands for here (a flag as a condition, an object as its frame at time 0)."""
        binding = self.lookup(name, span, scope)
        if isinstance(binding.value, Failed):
            raise Reported(span)
        if binding.kind is BindingKind.FLAG:
            return Measured(plan.Flag(name))
        if binding.kind is BindingKind.OBJECT:
            if getattr(binding.value, "moving", False):
                self.moving_used.append(name)
            return Frame(binding.value.pose)  # a moving obstacle's pose at time 0
        if binding.kind is BindingKind.CAPTURED:
            return CapturedFrame(Pose(), name, Pose())
        if isinstance(binding.value, RuntimeVariable):
            return Reading(plan.VariableValue(name, U.display_unit(binding.value.dim)), binding.value.dim)
        return binding.value

    def _vector(self, e: ast.Vector, scope: Scope):
        items = tuple(self.eval(item, scope) for item in e.items)
        for item, node in zip(items, e.items):
            if not isinstance(item, Quantity):
                raise self.error(f"a vector holds numbers, not {type_name(item)}", node.span)
        if len({i.dim for i in items}) > 1:
            raise self.error("the parts of a vector must have the same unit kind", e.span)
        return Vector(items)

    def _here(self, e: ast.Here, scope: Scope):
        raise self.error(
            "`here` is the pose at run time and cannot be computed here", e.span, "capture it with `here NAME`, then use NAME as a target"
        )

    def _negate(self, e: ast.Negate, scope: Scope):
        value = self.eval(e.operand, scope)
        if isinstance(value, Quantity):
            return Quantity(-value.value, value.dim)
        if isinstance(value, Reading):
            return Reading(plan.Apply("*", (-1.0, value.value), U.display_unit(value.dim)), value.dim)
        raise self.error(f"cannot negate {type_name(value)}", e.span)

    def _not(self, e: ast.Not, scope: Scope):
        value = self.expect_bool(self.eval(e.operand, scope), "`not`", e.operand.span)
        return (not value) if isinstance(value, bool) else Measured(plan.Negation(value.condition))

    def _logic(self, e: ast.Logic, scope: Scope):
        left = self.expect_bool(self.eval(e.left, scope), f"`{e.op}`", e.left.span)
        right = self.expect_bool(self.eval(e.right, scope), f"`{e.op}`", e.right.span)
        if isinstance(left, bool) and isinstance(right, bool):
            return (left and right) if e.op == "and" else (left or right)
        if isinstance(left, bool):
            left, right = right, left  # fold the known side
        if isinstance(right, bool):
            if e.op == "and":
                return left if right else False
            return True if right else left
        return Measured(plan.Logic(e.op, left.condition, right.condition))

    def _compare(self, e: ast.Compare, scope: Scope):
        left, right = self.eval(e.left, scope), self.eval(e.right, scope)
        if isinstance(left, Reading) or isinstance(right, Reading):
            measured, other = (left, right) if isinstance(left, Reading) else (right, left)
            if isinstance(other, Reading):
                if other.dim != measured.dim:
                    raise self.error(f"cannot compare {U.name_of(left.dim)} with {U.name_of(right.dim)}", e.span)
                number = other.value
            else:
                number = self.expect_dim(other, measured.dim, "this comparison", e.right.span if other is right else e.left.span)
            exact = is_runtime_number(measured.value) and (not isinstance(other, Reading) or is_runtime_number(other.value))
            if e.op in ("==", "!=") and not exact:
                raise self.error("a measured value is never exactly equal to a number: use < or >", e.span)
            sides = (measured.value, number) if other is right else (number, measured.value)
            return Measured(plan.Compare(e.op, *sides))
        if isinstance(left, Quantity) and isinstance(right, Quantity):
            if left.dim != right.dim:
                raise self.error(f"cannot compare {U.name_of(left.dim)} with {U.name_of(right.dim)}", e.span)
            a, b = left.value, right.value
            return {"<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b, "==": a == b, "!=": a != b}[e.op]
        if e.op in ("==", "!=") and type(left) is type(right) and isinstance(left, (bool, str)):
            return (left == right) == (e.op == "==")
        raise self.error(f"cannot compare {type_name(left)} with {type_name(right)}", e.span)

    def _binary(self, e: ast.Binary, scope: Scope):
        left, right = self.eval(e.left, scope), self.eval(e.right, scope)
        if e.op == "*" and isinstance(left, (Frame, CapturedFrame)) and isinstance(right, (Frame, CapturedFrame)):
            return self._compose(left, right, e.span)
        if isinstance(left, Reading) or isinstance(right, Reading):
            return self._measured_arithmetic(e, left, right)
        if isinstance(left, Quantity) and isinstance(right, Quantity):
            if e.op in "+-":
                if left.dim != right.dim:
                    raise self.error(f"cannot add {U.name_of(left.dim)} and {U.name_of(right.dim)}", e.span)
                return Quantity(left.value + right.value if e.op == "+" else left.value - right.value, left.dim)
            if e.op == "*":
                return Quantity(left.value * right.value, left.dim * right.dim)
            if right.value == 0:
                raise self.error("division by zero", e.right.span)
            return Quantity(left.value / right.value, left.dim / right.dim)
        if isinstance(left, Quantity) and isinstance(right, Vector) and e.op == "*":
            left, right = right, left  # a number times a vector scales it, from either side
        if isinstance(left, Vector) and isinstance(right, Quantity) and e.op in "*/":
            scale = right.value if e.op == "*" else 1.0 / right.value if right.value else None
            if scale is None:
                raise self.error("division by zero", e.right.span)
            dim = left.items[0].dim * right.dim if e.op == "*" else left.items[0].dim / right.dim
            return Vector(tuple(Quantity(i.value * scale, dim) for i in left.items))
        if isinstance(left, str) and isinstance(right, str) and e.op == "+":
            return left + right
        hint = None
        if isinstance(left, Reading) and isinstance(e.left, ast.DistanceReading):
            hint = "`distance to` takes one name or a parenthesised frame: distance to (a * trans(...))"
        raise self.error(f"cannot apply '{e.op}' to {type_name(left)} and {type_name(right)}", e.span, hint)

    def _measured_arithmetic(self, e: ast.Binary, left, right) -> Reading:
        """Arithmetic with a measured or run-time value: the same unit rules, evaluated when read."""
        sides = []
        for value, node in ((left, e.left), (right, e.right)):
            if isinstance(value, Reading):
                sides.append((value.value, value.dim))
            elif isinstance(value, Quantity):
                sides.append((value.value, value.dim))
            else:
                hint = None
                if isinstance(left, Reading) and isinstance(e.left, ast.DistanceReading):
                    hint = "`distance to` takes one name or a parenthesised frame: distance to (a * trans(...))"
                raise self.error(f"cannot apply '{e.op}' to {type_name(left)} and {type_name(right)}", e.span, hint)
        (a, a_dim), (b, b_dim) = sides
        if e.op in "+-":
            if a_dim != b_dim:
                raise self.error(f"cannot {'add' if e.op == '+' else 'subtract'} {U.name_of(a_dim)} and {U.name_of(b_dim)}", e.span)
            dim = a_dim
        elif e.op == "*":
            dim = a_dim * b_dim
        else:
            if isinstance(right, Quantity) and right.value == 0:
                raise self.error("division by zero", e.right.span)
            dim = a_dim / b_dim
        return Reading(plan.Apply(e.op, (a, b), U.display_unit(dim)), dim)

    def _compose(self, left, right, span: Span):
        if isinstance(left, Frame) and isinstance(right, Frame):
            return Frame(left.pose @ right.pose)
        if isinstance(left, Frame) and isinstance(right, CapturedFrame):
            return CapturedFrame(left.pose @ right.left, right.name, right.right)
        if isinstance(left, CapturedFrame) and isinstance(right, Frame):
            return CapturedFrame(left.left, left.name, left.right @ right.pose)
        raise self.error("two frames captured at run time cannot be composed", span)

    # ------------------------------------------------------------ readings
    def frame_spec(self, ref: ast.FrameRef | None, scope: Scope) -> plan.FrameSpec:
        if ref is None or ref.kind is ast.FrameRefKind.WORLD:
            return plan.FrameSpec("world")
        if ref.kind is ast.FrameRefKind.TOOL:
            return plan.FrameSpec("tool")
        value = self.name_value(ref.name, ref.span, scope)
        if isinstance(value, CapturedFrame):
            return plan.FrameSpec("captured", value.right, value.name)
        return plan.FrameSpec("fixed", self.expect_frame(value, f"`in {ref.name}`", ref.span), ref.name)

    def _wrench_reading(self, e: ast.WrenchReading, scope: Scope):
        is_force = e.kind is ast.WrenchKind.FORCE
        if e.axis is not None and is_force == e.axis.startswith("r"):
            wanted = "x, y or z" if is_force else "rx, ry or rz"
            raise self.error(f"a {e.kind} is along {wanted}, not {e.axis}", e.span)
        axis = None if e.axis is None else AXIS_INDEX[e.axis]
        value = plan.WrenchValue(e.kind, axis, self.frame_spec(e.frame, scope))
        return Reading(value, U.FORCE if is_force else U.TORQUE)

    def _position_reading(self, e: ast.PositionReading, scope: Scope):
        if e.axis not in ("x", "y", "z"):
            raise self.error(f"a position is along x, y or z, not {e.axis}", e.span)
        if e.frame is not None and e.frame.kind is ast.FrameRefKind.TOOL:
            raise self.error("the tool point is always at the tool frame's origin", e.frame.span, "give a fixed frame: position z in hole")
        return Reading(plan.PositionValue(AXIS_INDEX[e.axis], self.frame_spec(e.frame, scope)), U.LENGTH)

    def _distance_reading(self, e: ast.DistanceReading, scope: Scope):
        used = len(self.moving_used)
        value = self.eval(e.target, scope)
        moving = self.moving_used[used:]
        if moving:
            if not isinstance(e.target, ast.Name):
                raise self.error(
                    f"obstacle '{moving[0]}' moves: a frame built from it is where it was at the start",
                    e.target.span,
                    f"measure to where it is now with `distance to {moving[0]}`",
                )
            return Reading(plan.DistanceValue(plan.ObstacleTarget(e.target.name, value.pose)), U.LENGTH)
        target = self.target(value, e.target.span)
        if isinstance(target, plan.JointTarget):
            if self.tool_pose_at is None:
                raise self.error("`distance to` needs a frame here, not joints", e.target.span)
            target = plan.PoseTarget(self.tool_pose_at(target.q_rad))  # where the tool point is at those joints
        return Reading(plan.DistanceValue(target), U.LENGTH)

    def _angle_reading(self, e: ast.AngleReading, scope: Scope):
        used = len(self.moving_used)
        value = self.eval(e.target, scope)
        if self.moving_used[used:]:
            raise self.error(f"obstacle '{self.moving_used[used]}' moves: `angle to` takes a fixed frame", e.target.span)
        target = self.target(value, e.target.span)
        if isinstance(target, plan.JointTarget):
            if self.tool_pose_at is None:
                raise self.error("`angle to` needs a frame here, not joints", e.target.span)
            target = plan.PoseTarget(self.tool_pose_at(target.q_rad))  # the tool's orientation at those joints
        axis = None if e.axis is None else AXIS_INDEX[e.axis]
        return Reading(plan.AngleValue(target, axis), U.ANGLE)

    def _contact_reading(self, e: ast.ContactReading, scope: Scope):
        return Measured(plan.Contact())

    def _clearance_reading(self, e: ast.ClearanceReading, scope: Scope):
        return Reading(plan.ClearanceValue(), U.LENGTH)

    def target(self, value, span: Span) -> plan.Target:
        """A motion or distance target from a frame, a captured frame or joints."""
        if isinstance(value, Frame):
            return plan.PoseTarget(value.pose)
        if isinstance(value, CapturedFrame):
            return plan.CapturedTarget(value.left, value.name, value.right)
        if isinstance(value, Joints):
            return plan.JointTarget(value.q_rad)
        raise self.error(f"a target is a frame, got {type_name(value)}", span)

    # ------------------------------------------------------------ functions
    def _call(self, e: ast.Call, scope: Scope):
        function = BUILTINS.get(e.name)
        if function is None:
            binding = scope.lookup(e.name)
            if binding is not None and binding.kind is BindingKind.PROC:
                raise self.error(f"'{e.name}' is a procedure: call it as a statement", e.span)
            close = difflib.get_close_matches(e.name, sorted(BUILTINS), n=1)
            raise self.error(f"unknown function '{e.name}'", e.span, f"did you mean '{close[0]}'?" if close else f"functions: {', '.join(sorted(BUILTINS))}")
        arity, kinds, make = function
        if e.name == "joints":  # one angle per joint of the program's arm
            arity, kinds = self.joint_count, (U.ANGLE,) * self.joint_count
        if len(e.args) != arity:
            per_joint = " (one angle per joint of the arm)" if e.name == "joints" else ""
            raise self.error(f"{e.name}() takes {arity} argument{'s' if arity != 1 else ''}{per_joint}, got {len(e.args)}", e.span)
        if e.name in NUMERIC:
            values = [self.eval(arg, scope) for arg in e.args]
            if any(isinstance(v, Reading) for v in values):
                return self._measured_function(e, values)
            try:
                return make(*values)
            except ValueError as exc:
                raise self.error(f"{e.name}(): {exc}", e.span) from None
        args = []
        for arg, kind in zip(e.args, kinds):
            value = self.eval(arg, scope)
            if kind == "vector":
                if not (isinstance(value, Vector) and len(value.items) == 3 and value.items[0].dim == U.NONE):
                    raise self.error(f"{e.name}() needs an axis as a vector of 3 plain numbers, e.g. (0, 0, 1)", arg.span)
                args.append(np.array([i.value for i in value.items]))
            elif kind == "frame":
                args.append(self.expect_frame(value, f"{e.name}()", arg.span))
            elif kind == "any":
                args.append(value)
            else:
                args.append(self.expect_dim(value, kind, f"{e.name}()", arg.span))
        try:
            return make(*args)
        except ValueError as exc:
            raise self.error(f"{e.name}(): {exc}", e.span) from None

    def _measured_function(self, e: ast.Call, values: list) -> Reading:
        """abs(force x), max(distance to a, distance to b), ...: evaluated when read, with the unit rules."""
        for value, arg in zip(values, e.args):
            if not isinstance(value, (Reading, Quantity)):
                raise self.error(f"{e.name}() takes numbers and measured values, got {type_name(value)}", arg.span)
        try:
            dim = result_dim(e.name, [v.dim for v in values])
        except ValueError as exc:
            raise self.error(f"{e.name}(): {exc}", e.span) from None
        return Reading(plan.Apply(e.name, tuple(v.value for v in values), U.display_unit(dim)), dim)


def is_runtime_number(value) -> bool:
    """A value computed from run-time variables and constants only (no sensor reading in it)."""
    if isinstance(value, plan.VariableValue):
        return True
    if isinstance(value, plan.Apply):
        return all(isinstance(a, float) or is_runtime_number(a) for a in value.args)
    return False


def runtime_names(value) -> list[str]:
    """The run-time variables a plan value reads, in order."""
    if isinstance(value, plan.VariableValue):
        return [value.name]
    if isinstance(value, plan.Apply):
        return list(dict.fromkeys(name for a in value.args for name in runtime_names(a)))
    return []
