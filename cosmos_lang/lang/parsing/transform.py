"""Lark parse tree -> typed syntax tree (`cosmos_lang.lang.ast`), one method per grammar rule."""

from __future__ import annotations

import re

from lark import Token, Transformer, v_args

from cosmos_lang.lang import ast
from cosmos_lang.lang.source import CompileError, Span

_NUMBER_AND_UNIT = re.compile(r"([^ \tA-DF-Za-df-z/]+)[ \t]*(.*)")  # the QUANTITY token: digits, then the unit


def _is(kind):
    return lambda item: isinstance(item, kind)


@v_args(meta=True)
class ToAst(Transformer):
    """Builds the AST bottom-up; spans come from the rules' positions."""

    def __init__(self, filename: str):
        super().__init__(visit_tokens=False)
        self.filename = filename

    def _span(self, meta) -> Span:
        if getattr(meta, "empty", True):
            return Span(self.filename, 1, 1, 1, 1)
        return Span(self.filename, meta.line, meta.column, meta.end_line, meta.end_column)

    def _token_span(self, token: Token) -> Span:
        return Span(self.filename, token.line, token.column, token.end_line, token.end_column)

    # ------------------------------------------------------------ structure
    def start(self, meta, items):
        return tuple(items)

    def block(self, meta, items):
        return tuple(items)

    # ------------------------------------------------------------ setup
    def robot_decl(self, meta, items):
        token = items[0]
        if token.type == "STRING":
            return ast.RobotDecl(None, str(token)[1:-1], self._span(meta))
        return ast.RobotDecl(str(token), None, self._span(meta))

    def tool_decl(self, meta, items):
        options = items[1] if len(items) > 1 else ()
        return ast.ToolDecl(str(items[0]), options, self._span(meta))

    def tool_options(self, meta, items):
        return tuple(items)

    def tool_option(self, meta, items):
        return ast.Option(str(items[0]), items[1], self._span(meta))

    def start_decl(self, meta, items):
        return ast.StartDecl(items[0], self._span(meta))

    def rates_decl(self, meta, items):
        return ast.RatesDecl(items[0], items[1], self._span(meta))

    def gains_decl(self, meta, items):
        return ast.GainsDecl(tuple(items), self._span(meta))

    def _gain(name):  # noqa: N805 - a factory for the gain options
        def method(self, meta, items):
            return ast.Option(name, items[0], self._span(meta))

        return method

    gain_bandwidth = _gain("bandwidth")
    gain_ratio = _gain("ratio")
    gain_stiffness = _gain("stiffness")
    gain_damping = _gain("damping")
    gain_rotation_bandwidth = _gain("rotation bandwidth")

    # ------------------------------------------------------------ names
    def const_decl(self, meta, items):
        return ast.Declare(ast.DeclareKind.CONST, str(items[0]), items[1], self._span(meta), _vary(items[2:]))

    def let_decl(self, meta, items):
        return ast.Declare(ast.DeclareKind.LET, str(items[0]), items[1], self._span(meta))

    def frame_decl(self, meta, items):
        return ast.Declare(ast.DeclareKind.FRAME, str(items[0]), items[1], self._span(meta), _vary(items[2:]))

    # ------------------------------------------------------------ tolerances
    def pose_vary(self, meta, items):
        return ast.Vary(tuple(items), self._span(meta))

    def value_vary(self, meta, items):
        return ast.Vary((self._vary_item(meta, None, items),), self._span(meta))

    def pose_vary_item(self, meta, items):
        return self._vary_item(meta, items[0], items[1:])

    def _vary_item(self, meta, axis, items) -> ast.VaryItem:
        distribution = items[0] if len(items) == 2 else ast.Distribution.UNIFORM
        return ast.VaryItem(axis, distribution, items[-1], self._span(meta))

    def uniform_distribution(self, meta, items):
        return ast.Distribution.UNIFORM

    def normal_distribution(self, meta, items):
        return ast.Distribution.NORMAL

    def assign(self, meta, items):
        return ast.Assign(str(items[0]), items[1], self._span(meta))

    # ------------------------------------------------------------ objects
    def object_decl(self, meta, items):
        kind, name, parts, at, *rest = items
        vary = _vary(rest[:1])
        options = rest[1:] if vary is not None else rest
        return ast.ObjectDecl(kind, str(name), parts, at, tuple(options), self._span(meta), vary)

    def obstacle_kind(self, meta, items):
        return ast.ObjectKind.OBSTACLE

    def fixture_kind(self, meta, items):
        return ast.ObjectKind.FIXTURE

    def single_shape(self, meta, items):
        return (ast.Part(items[0], None, self._span(meta)),)

    def composite_shape(self, meta, items):
        return tuple(items)

    def part(self, meta, items):
        return ast.Part(items[0], items[1] if len(items) > 1 else None, self._span(meta))

    def box_shape(self, meta, items):
        return ast.Shape(ast.ShapeKind.BOX, tuple(items), self._span(meta))

    def cylinder_shape(self, meta, items):
        return ast.Shape(ast.ShapeKind.CYLINDER, tuple(items), self._span(meta))

    def cone_shape(self, meta, items):
        return ast.Shape(ast.ShapeKind.CONE, tuple(items), self._span(meta))

    def sphere_shape(self, meta, items):
        return ast.Shape(ast.ShapeKind.SPHERE, tuple(items), self._span(meta))

    def influence_option(self, meta, items):
        return ast.ObjectOption(ast.ObjectOptionKind.INFLUENCE, tuple(items), self._span(meta))

    def friction_option(self, meta, items):
        return ast.ObjectOption(ast.ObjectOptionKind.FRICTION, (items[0],), self._span(meta), _vary(items[1:]))

    def repel_option(self, meta, items):
        return ast.ObjectOption(ast.ObjectOptionKind.REPEL, tuple(items), self._span(meta))

    def velocity_option(self, meta, items):
        return ast.ObjectOption(ast.ObjectOptionKind.VELOCITY, tuple(items), self._span(meta))

    def path_option(self, meta, items):
        return ast.ObjectOption(ast.ObjectOptionKind.PATH, tuple(value for waypoint in items for value in waypoint), self._span(meta))

    def waypoint(self, meta, items):
        return tuple(items)

    # ------------------------------------------------------------ procedures
    def proc_decl(self, meta, items):
        name, *rest = items
        body = rest[-1]
        return ast.ProcDecl(str(name), tuple(rest[:-1]), body, self._span(meta))

    def param(self, meta, items):
        return ast.Param(str(items[0]), str(items[1]), self._span(meta))

    def call_stmt(self, meta, items):
        return ast.CallStmt(str(items[0]), tuple(items[1:]), self._span(meta))

    def include_stmt(self, meta, items):
        return ast.Include(str(items[0])[1:-1], self._span(meta))

    # ------------------------------------------------------------ motion
    def _motion(self, kind, meta, items, *, frame=None, distance=None):
        options = tuple(i for i in items if isinstance(i, ast.Option))
        until = next((i for i in items if isinstance(i, tuple)), ())
        return ast.Motion(kind, items[0], distance, frame, options, until, self._span(meta))

    def move_to(self, meta, items):
        return self._motion(ast.MotionKind.MOVE_TO, meta, items)

    def move_by(self, meta, items):
        frame = next((i for i in items[1:] if isinstance(i, ast.FrameRef)), None)
        return self._motion(ast.MotionKind.MOVE_BY, meta, items, frame=frame)

    def move_through(self, meta, items):
        vias = tuple(i for i in items if not isinstance(i, (ast.Option, tuple)))
        options = tuple(i for i in items if isinstance(i, ast.Option))
        until = next((i for i in items if isinstance(i, tuple)), ())
        return ast.Motion(ast.MotionKind.MOVE_THROUGH, vias[-1], None, None, options, until, self._span(meta), vias[:-1])

    def move_arc(self, meta, items):
        options = tuple(i for i in items if isinstance(i, ast.Option))
        until = next((i for i in items if isinstance(i, tuple)), ())
        return ast.Motion(ast.MotionKind.MOVE_ARC, items[1], None, None, options, until, self._span(meta), (items[0],))

    def joints_move(self, meta, items):
        return self._motion(ast.MotionKind.JOINTS, meta, items)

    def go_stmt(self, meta, items):
        return self._motion(ast.MotionKind.GO_TO, meta, items)

    def approach_stmt(self, meta, items):
        return self._motion(ast.MotionKind.APPROACH, meta, [items[0]] + items[2:], distance=items[1])

    def depart_stmt(self, meta, items):
        return self._motion(ast.MotionKind.DEPART, meta, items)

    def wait_for(self, meta, items):
        return ast.Wait(items[0], (), self._span(meta))

    def wait_until(self, meta, items):
        return ast.Wait(None, items[0], self._span(meta))

    def here_stmt(self, meta, items):
        return ast.HereStmt(str(items[0]), self._span(meta))

    def _option(name):  # noqa: N805
        def method(self, meta, items):
            value = str(items[0]) if isinstance(items[0], Token) else items[0]
            return ast.Option(name, value, self._span(meta))

        return method

    speed_option = _option("speed")
    accel_option = _option("accel")
    turn_option = _option("turn")
    profile_option = _option("profile")
    jerk_option = _option("jerk")
    blend_option = _option("blend")

    def until_clause(self, meta, items):
        return tuple(items)

    def until_item(self, meta, items):
        label = str(items[1]) if len(items) > 1 else None
        return ast.UntilItem(items[0], None, label, self._span(meta))

    def timeout_item(self, meta, items):
        label = str(items[1]) if len(items) > 1 else None
        return ast.UntilItem(None, items[0], label, self._span(meta))

    def tool_frame(self, meta, items):
        return ast.FrameRef(ast.FrameRefKind.TOOL, None, self._span(meta))

    def world_frame(self, meta, items):
        return ast.FrameRef(ast.FrameRefKind.WORLD, None, self._span(meta))

    def named_frame(self, meta, items):
        return ast.FrameRef(ast.FrameRefKind.NAMED, str(items[0]), self._span(meta))

    # ------------------------------------------------------------ compliance
    def comply_block(self, meta, items):
        frame, *rest = items
        on_tool = "attached" in rest
        axes = tuple(i for i in rest if isinstance(i, ast.AxisSpec))
        body = rest[-1]
        return ast.Comply(frame, on_tool, axes, body, self._span(meta))

    def attached(self, meta, items):
        return "attached"

    def _axis(kind):  # noqa: N805
        def method(self, meta, items):
            return ast.AxisSpec(items[0], kind, tuple(items[1:]), self._span(meta))

        return method

    force_axis = _axis(ast.AxisSpecKind.FORCE)
    moment_axis = _axis(ast.AxisSpecKind.MOMENT)
    stiffness_axis = _axis(ast.AxisSpecKind.STIFFNESS)
    hold_axis = _axis(ast.AxisSpecKind.HOLD)
    deviation_axis = _axis(ast.AxisSpecKind.DEVIATION)

    def axis_x(self, meta, items):
        return "x"

    def axis_y(self, meta, items):
        return "y"

    def axis_z(self, meta, items):
        return "z"

    def axis_rx(self, meta, items):
        return "rx"

    def axis_ry(self, meta, items):
        return "ry"

    def axis_rz(self, meta, items):
        return "rz"

    # ------------------------------------------------------------ supervision, control flow
    def guard_stmt(self, meta, items):
        return ast.Guard(items[0], self._span(meta))

    def expect_stmt(self, meta, items):
        return ast.Expect(items[0], self._span(meta))

    def if_stmt(self, meta, items):
        otherwise = ()
        if len(items) > 2:
            otherwise = items[2] if isinstance(items[2], tuple) else (items[2],)
        return ast.If(items[0], items[1], otherwise, self._span(meta))

    def while_stmt(self, meta, items):
        return ast.While(items[0], items[1], self._span(meta))

    def repeat_stmt(self, meta, items):
        return ast.Repeat(items[0], items[1], self._span(meta))

    def print_stmt(self, meta, items):
        return ast.Print(tuple(items), self._span(meta))

    def stop_stmt(self, meta, items):
        return ast.Stop(self._span(meta))

    def defaults_stmt(self, meta, items):
        return ast.Defaults(tuple(items), self._span(meta))

    def break_stmt(self, meta, items):
        return ast.Break(self._span(meta))

    def continue_stmt(self, meta, items):
        return ast.Continue(self._span(meta))

    # ------------------------------------------------------------ expressions
    def or_expr(self, meta, items):
        return ast.Logic("or", items[0], items[1], self._span(meta))

    def and_expr(self, meta, items):
        return ast.Logic("and", items[0], items[1], self._span(meta))

    def not_expr(self, meta, items):
        return ast.Not(items[0], self._span(meta))

    def compare_expr(self, meta, items):
        return ast.Compare(str(items[1]), items[0], items[2], self._span(meta))

    def binary_expr(self, meta, items):
        return ast.Binary(str(items[1]), items[0], items[2], self._span(meta))

    def neg_expr(self, meta, items):
        return ast.Negate(items[0], self._span(meta))

    def call_expr(self, meta, items):
        return ast.Call(str(items[0]), tuple(items[1:]), self._span(meta))

    def quantity(self, meta, items):
        token = items[0]
        number, unit = _NUMBER_AND_UNIT.match(str(token)).groups()
        try:
            value = float(number)
        except (ValueError, OverflowError):
            raise CompileError(f"'{number}' is not a number", self._token_span(token)) from None
        if value != value or value in (float("inf"), float("-inf")):
            raise CompileError(f"'{number}' is too large a number", self._token_span(token))
        unit = " ".join(unit.split()) if unit else None
        return ast.Quantity(value, unit, self._span(meta))

    def string(self, meta, items):
        return ast.String(str(items[0])[1:-1], self._span(meta))

    def true(self, meta, items):
        return ast.Bool(True, self._span(meta))

    def false(self, meta, items):
        return ast.Bool(False, self._span(meta))

    def name(self, meta, items):
        return ast.Name(str(items[0]), self._span(meta))

    def here_expr(self, meta, items):
        return ast.Here(self._span(meta))

    def vector(self, meta, items):
        return ast.Vector(tuple(items), self._span(meta))

    def _reading(kind):  # noqa: N805
        def method(self, meta, items):
            frame = next((i for i in items if isinstance(i, ast.FrameRef)), None)
            return ast.WrenchReading(kind, None, frame, self._span(meta))

        return method

    def axis_reading(self, meta, items):
        kind, axis = str(items[0]).split()
        frame = next((i for i in items if isinstance(i, ast.FrameRef)), None)
        if kind == "position":
            return ast.PositionReading(axis, frame, self._span(meta))
        return ast.WrenchReading(ast.WrenchKind(kind), axis, frame, self._span(meta))

    force_reading = _reading(ast.WrenchKind.FORCE)
    moment_reading = _reading(ast.WrenchKind.MOMENT)

    def position_reading(self, meta, items):
        axis = next(i for i in items if isinstance(i, str))
        frame = next((i for i in items if isinstance(i, ast.FrameRef)), None)
        return ast.PositionReading(axis, frame, self._span(meta))

    def distance_reading(self, meta, items):
        return ast.DistanceReading(items[0], self._span(meta))

    def angle_reading(self, meta, items):
        return ast.AngleReading(None, items[0], self._span(meta))

    def angle_axis_reading(self, meta, items):
        return ast.AngleReading(str(items[0]).split()[1], items[1], self._span(meta))

    def contact_reading(self, meta, items):
        return ast.ContactReading(self._span(meta))

    def clearance_reading(self, meta, items):
        return ast.ClearanceReading(self._span(meta))


def _vary(items) -> ast.Vary | None:
    """The declaration's `vary` clause, if it has one (it comes right after the value or the pose)."""
    return items[0] if items and isinstance(items[0], ast.Vary) else None
