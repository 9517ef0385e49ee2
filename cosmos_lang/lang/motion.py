"""Motion statements -> `plan.Segment`s, with their limits, stop conditions, timeouts and checks."""

from __future__ import annotations

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang import ast, plan
from cosmos_lang.lang import units as U
from cosmos_lang.lang.declarations import check_joint_limits
from cosmos_lang.lang.physical import describe_point
from cosmos_lang.lang.source import CompileError
from cosmos_lang.lang.context import CompileContext
from cosmos_lang.lang.scope import BindingKind, Scope
from cosmos_lang.lang.values import CapturedFrame, Frame, Joints, Measured, type_name
from cosmos_lang.lang.motion_limits import motion_options
from cosmos_lang.setpoints.motion import MotionLimits
from cosmos_lang.setpoints.path_pieces import arc_through

SEGMENT_KIND = {  # the plan's segment kind of each motion statement
    ast.MotionKind.MOVE_TO: "line",
    ast.MotionKind.MOVE_BY: "line",
    ast.MotionKind.APPROACH: "line",
    ast.MotionKind.DEPART: "line",
    ast.MotionKind.GO_TO: "goal",
    ast.MotionKind.JOINTS: "joints",
    ast.MotionKind.MOVE_THROUGH: "path",
    ast.MotionKind.MOVE_ARC: "path",
}
ARC_CHORDS = 32  # an arc's obstacle check: the closest approach of this many chords (sagitta < 0.5 % of the radius)
DEFAULT_WAIT_S = 30.0  # `wait until ...` with no timeout of its own


def _stops(until, ctx, scope):
    stops, timeout, timeout_label, labels = [], None, None, []
    for item in until:
        if item.label is not None:
            if item.label in labels:
                raise ctx.error(f"the label '{item.label}' is used twice", item.span)
            labels.append(item.label)
        if item.timeout is not None:
            if timeout is not None:
                raise ctx.error("a motion has one timeout", item.span)
            timeout = ctx.checker.expect_positive(ctx.checker.eval(item.timeout, scope), U.TIME, "the timeout", item.timeout.span)
            timeout_label = item.label
            continue
        value = ctx.checker.eval(item.condition, scope)
        if isinstance(value, bool):
            raise ctx.error(f"this condition is always {str(value).lower()}: it does not depend on the robot", item.condition.span)
        if not isinstance(value, Measured):
            raise ctx.error("`until` needs a condition on the robot (force, distance, contact, ...)", item.condition.span)
        stops.append(plan.StopCondition(value.condition, item.label, item.span))
    return tuple(stops), timeout, timeout_label, tuple(labels)


def _frame_target(ctx, value, span) -> plan.Target:
    if isinstance(value, Frame):
        return plan.PoseTarget(value.pose)
    if isinstance(value, CapturedFrame):
        return plan.CapturedTarget(value.left, value.name, value.right)
    raise ctx.error(f"the target must be a frame, got {_type(value)}", span, "joint configurations go with `move joints to`")


def motion_statement(ctx: CompileContext, s: ast.Motion | ast.Wait, scope: Scope) -> None:
    """Compile a motion or a wait: its labels, then its segment."""
    # Labels are declared first, so that an error in the motion does not make every later test of them an error too.
    for item in s.until:
        label = item.label
        if label is None:
            continue
        existing = scope.lookup(label)
        if existing is None:
            ctx.declare(label, BindingKind.FLAG, None, item.span, ctx.globals)
            ctx.flags.append(label)
        elif existing.kind is not BindingKind.FLAG:
            raise ctx.error(f"'{label}' is already the name of something else", item.span, f"declared at line {existing.span.line}")
    ctx.emit(build_segment(ctx, s, scope))
    ctx.moved = True


def build_segment(ctx: CompileContext, s: ast.Motion | ast.Wait, scope: Scope) -> plan.Segment:
    checker = ctx.checker
    if isinstance(s, ast.Wait):
        stops, timeout, label, labels = _stops(s.until, ctx, scope)
        if s.duration is not None:
            timeout = checker.expect_positive(checker.eval(s.duration, scope), U.TIME, "`wait`", s.duration.span)
            return _segment(ctx, "dwell", None, MotionLimits(), "trapezoidal", (), timeout, None, True, (), s.span)
        if timeout is None:
            timeout = DEFAULT_WAIT_S
        return _segment(ctx, "dwell", None, MotionLimits(), "trapezoidal", stops, timeout, label, False, labels, s.span)

    limits, profile, blend_m = motion_options(s.options, checker, scope, s.kind, ctx.motion_defaults)
    stops, timeout, label, labels = _stops(s.until, ctx, scope)
    kind, target = motion_target(ctx, s, scope)
    _check_physical(ctx, kind, target, s.target.span, s)
    if stops:  # it may stop anywhere on the way
        ctx.pose = None
    return _segment(ctx, kind, target, limits, profile, stops, timeout, label, False, labels, s.span, blend_m)


def motion_target(ctx: CompileContext, s: ast.Motion, scope: Scope) -> tuple[str, plan.Target]:
    """The segment kind and the target of a motion statement (not yet checked against the arm)."""
    checker = ctx.checker
    value = checker.eval(s.target, scope)
    kind = SEGMENT_KIND[s.kind]
    if s.kind in (ast.MotionKind.MOVE_TO, ast.MotionKind.GO_TO):
        target = _frame_target(ctx, value, s.target.span)
    elif s.kind is ast.MotionKind.APPROACH:
        distance = checker.expect_positive(checker.eval(s.distance, scope), U.LENGTH, "`approach ... by`", s.distance.span)
        offset = Pose((0.0, 0.0, -distance))  # back along the target's approach axis (its z)
        target = _frame_target(ctx, value, s.target.span)
        target = plan.PoseTarget(target.pose @ offset) if isinstance(target, plan.PoseTarget) else plan.CapturedTarget(target.left, target.name, target.right @ offset)
    elif s.kind is ast.MotionKind.DEPART:
        distance = checker.expect_positive(value, U.LENGTH, "`depart`", s.target.span)
        target = plan.RelativeTarget(Pose((0.0, 0.0, -distance)), "tool")
    elif s.kind in (ast.MotionKind.MOVE_THROUGH, ast.MotionKind.MOVE_ARC):
        points = [_frame_target(ctx, checker.eval(v, scope), v.span) for v in s.vias]
        target = plan.PathTarget((*points, _frame_target(ctx, value, s.target.span)), arc=s.kind is ast.MotionKind.MOVE_ARC)
    elif s.kind is ast.MotionKind.MOVE_BY:
        delta = checker.expect_frame(value, "`move by`", s.target.span)
        if s.frame is None or s.frame.kind is ast.FrameRefKind.WORLD:
            frame = "world"
        elif s.frame.kind is ast.FrameRefKind.TOOL:
            frame = "tool"
        else:
            frame = checker.expect_frame(checker.name_value(s.frame.name, s.frame.span, scope), "`move by ... in`", s.frame.span)
        target = plan.RelativeTarget(delta, frame)
    else:  # joints
        if not isinstance(value, Joints):
            raise ctx.error(f"`move joints to` needs a joint configuration, got {_type(value)}", s.target.span, "qn, qr, ... or joints(...)")
        check_joint_limits(value.q_rad, checker, s.target.span, ctx.params)
        target = plan.JointTarget(value.q_rad)
    return kind, target


def intended_pose(ctx: CompileContext, s: ast.Motion | ast.Wait, scope: Scope, start: Pose | None) -> Pose | None:
    """Where a motion that has an error was meant to end, if the ctx can tell; None if not.

    The statements after it are checked from there (`cosmos check` goes on after an error). Not
    known: a guarded motion (it may stop anywhere), one in a `comply` block, a target captured
    at run time, a relative move from an unknown pose, or a target that cannot be computed.
    """
    if isinstance(s, ast.Wait):
        return start  # a dwell stays where it is
    if s.until or ctx.compliance is not None:
        return None
    try:
        _, target = motion_target(ctx, s, scope)
    except CompileError:
        if s.kind is not ast.MotionKind.JOINTS:
            return None
        try:  # joints outside their limits: still where the tool would be
            value = ctx.checker.eval(s.target, scope)
        except CompileError:
            return None
        target = plan.JointTarget(value.q_rad) if isinstance(value, Joints) else None
    if isinstance(target, plan.PathTarget):
        target = target.points[-1]
    if isinstance(target, plan.PoseTarget):
        return target.pose
    if isinstance(target, plan.RelativeTarget):
        return target.apply(start) if start is not None else None
    if isinstance(target, plan.JointTarget):
        return Pose.from_matrix(ctx.ensure_world().arm.tool_pose(np.array(target.q_rad)))
    return None


def _segment(ctx, kind, target, limits, profile, stops, timeout, label, timeout_is_end, labels, span, blend_m=0.0) -> plan.Segment:
    return plan.Segment(
        kind=kind,
        target=target,
        limits=limits,
        profile=profile,
        compliance=ctx.compliance,
        stops=stops,
        timeout_s=timeout,
        timeout_label=label,
        timeout_is_end=timeout_is_end,
        guards=tuple(ctx.guards),
        labels=labels,
        span=span,
        blend_m=blend_m,
    )


def _check_physical(ctx, kind, target, span, s=None) -> None:
    """Reach, joint limits and obstacle influence of the targets known at compile time."""
    world = ctx.ensure_world()
    start = ctx.pose
    if isinstance(target, plan.PathTarget):
        _check_path(ctx, target, s)
        return
    if isinstance(target, plan.JointTarget):
        ctx.pose = Pose.from_matrix(world.arm.tool_pose(np.array(target.q_rad)))
        world.seed = np.array(target.q_rad)
        return
    if isinstance(target, plan.RelativeTarget):
        if start is None:
            return
        goal = target.apply(start)
    elif isinstance(target, plan.PoseTarget):
        goal = target.pose
    else:
        ctx.pose = None
        return
    # before the reach: an accepted path leaves the world's seed at its end, on the branch the arm follows
    if kind == "line" and start is not None and (hit := world.path_joint_limits(start, goal)) is not None:
        raise ctx.error(hit.message(), span, hit.hint)
    _check_goal(ctx, goal, span)
    if kind == "line" and start is not None and ctx.compliance is None:
        near = world.path_influence(start, goal)
        if near is not None:
            raise ctx.error(_path_message(near, start), span, "use `go to` to let the obstacles steer the arm around, or move the path")
    ctx.pose = goal if not ctx.compliance else None


def _check_goal(ctx: CompileContext, goal: Pose, span) -> None:
    """The arm reaches `goal`, and (outside compliance) no obstacle's influence holds it off."""
    world = ctx.world
    if world.reach(goal) is None:
        detail, hint = world.why_unreachable(goal)
        raise ctx.error(f"the {world.arm.name} cannot reach the target {describe_point(goal.position)}: {detail}", span, hint)
    hit = world.influence(goal.position)
    if hit is not None and ctx.compliance is None:
        obstacle, distance = hit
        raise ctx.error(
            f"the target is {distance * 1e3:.0f} mm from obstacle '{obstacle.name}', inside its influence distance ({obstacle.rho0_m * 1e3:.0f} mm)",
            span,
            "the obstacle's repulsion would stop the arm short: move the target away or reduce the influence",
        )


def _check_path(ctx: CompileContext, target: plan.PathTarget, s: ast.Motion) -> None:
    """Each point of a path as a target of its own, each leg's closest approach to the obstacles, an arc's circle."""
    start, spans = ctx.pose, [v.span for v in s.vias] + [s.target.span]
    ends = []
    for point, span in zip(target.points, spans):
        if not isinstance(point, plan.PoseTarget):
            ctx.pose = None  # a captured frame: known at run time only, and so is the rest of the path
            return
        if target.arc and point is target.points[0]:
            continue  # an arc's via fixes the circle: the tool passes its position, not its orientation
        _check_goal(ctx, point.pose, span)
        ends.append(point.pose)
    if start is None:
        ctx.pose = ends[-1] if not ctx.compliance else None
        return
    world = ctx.world
    if target.arc:
        via, end = target.points[0].pose, target.points[1].pose
        try:
            arc = arc_through(start.position, via.position, end.position)
        except ValueError as why:
            raise ctx.error(f"`move arc`: {why}", s.span, "the arc goes from where the tool is, through the via's position, to the target") from None
        chords = [arc.frame(u)[0] for u in np.linspace(0.0, arc.length_m, ARC_CHORDS + 1)]
        legs = [(Pose(a), Pose(b)) for a, b in zip(chords, chords[1:])]
    else:
        corners = [start, *ends]
        legs = list(zip(corners, corners[1:]))
    if ctx.compliance is None:
        for (a, b), span in zip(legs, spans if not target.arc else [s.span] * len(legs)):
            near = world.path_influence(a, b)
            if near is not None:
                raise ctx.error(_path_message(near, a), span, "use `go to` to let the obstacles steer the arm around, or move the path")
    ctx.pose = ends[-1] if not ctx.compliance else None


def _path_message(near, start: Pose) -> str:
    """Where the tool point's straight path comes closest to the obstacle, in words."""
    name, along_mm = near.obstacle.name, 1e3 * float(np.linalg.norm(near.on_path_m - start.position))
    where = f"{describe_point(near.on_path_m)} on the path ({along_mm:.0f} mm from its start)"
    if near.distance_m <= 0.0:
        return f"the tool point's straight path runs into obstacle '{name}': {-near.distance_m * 1e3:.0f} mm deep at {where}"
    return (
        f"the tool point's straight path comes within {near.distance_m * 1e3:.0f} mm of obstacle '{name}', inside its "
        f"influence distance ({near.obstacle.rho0_m * 1e3:.0f} mm): closest at {where}, "
        f"to {describe_point(near.on_obstacle_m)} on the obstacle's surface"
    )


def _type(value) -> str:
    return type_name(value)
