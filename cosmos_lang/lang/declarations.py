"""Declarations that configure the task: tool, start, rates, gains, objects, compliance blocks."""

from __future__ import annotations

import numpy as np

from cosmos_lang.errors import ModelError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.shapes import Box, Cone, Cylinder, PlacedShape, Sphere
from cosmos_lang.lang import ast, plan
from cosmos_lang.lang import units as U
from cosmos_lang.lang.check import Checker
from cosmos_lang.lang.scope import Scope
from cosmos_lang.lang.values import CapturedFrame, Frame, Joints, Quantity, Vector
from cosmos_lang.robot.params import ArmParams
from cosmos_lang.robot.tools import sized_tool
from cosmos_lang.setpoints.compliance import Compliance
from cosmos_lang.setpoints.obstacles import ConstantVelocity, Obstacle, Waypoints, eta_for
from cosmos_lang.setpoints.task import TaskGains

TOOL_OPTIONS = {  # tool -> its options and their dimensions
    "none": {},
    "peg": {"length": U.LENGTH, "radius": U.LENGTH, "mass": U.MASS},
    "probe": {"length": U.LENGTH, "radius": U.LENGTH, "tip": U.LENGTH, "mass": U.MASS},
}
DEFAULT_RHO0_M = 0.10
# Sanity bounds [SI]: far beyond any sensible task, near enough that the arithmetic stays finite.
TOOL_OPTION_MAX = {"length": 1.0, "radius": 0.2, "tip": 0.1, "mass": 10.0}  # [m], [kg]
TOOL_OPTION_MIN = {"length": 0.005, "radius": 0.001, "tip": 0.001, "mass": 0.001}  # [m], [kg]
MAX_INFLUENCE_M = 5.0
MIN_REPULSION_DISTANCE_M = 1e-4
MAX_FORCE_N = 1e4
MAX_BANDWIDTH_RAD_S = 1000.0
MAX_STIFFNESS_1_S2 = 1e6
MAX_DAMPING_1_S = 1e4
MIN_RATE_HZ = 1.0
DEFAULT_REPULSION = (50.0, 0.02)  # [N] at [m]


def tool_spec(decl: ast.ToolDecl, checker: Checker, scope: Scope, params: ArmParams) -> plan.ToolSpec:
    if decl.name not in params.tools:
        raise checker.error(f"unknown tool '{decl.name}'", decl.span, f"the tools are: {', '.join(sorted(params.tools))}")
    allowed = TOOL_OPTIONS.get(decl.name, {})  # a tool of the arm's own file (the Panda's hand) is as it is drawn
    options = []
    for option in decl.options:
        if option.name not in allowed:
            if not allowed:
                what = "the bare flange" if decl.name == "none" else f"the {decl.name}"
                raise checker.error(f"{what} (`tool {decl.name}`) has no options", option.span, "choose a peg or a probe to size a tool")
            raise checker.error(f"the {decl.name} has no option '{option.name}'", option.span, f"its options: {', '.join(allowed)}")
        value = checker.expect_positive(checker.eval(option.value, scope), allowed[option.name], f"the tool's {option.name}", option.span, TOOL_OPTION_MAX[option.name])
        checker.expect_at_least(value, TOOL_OPTION_MIN[option.name], allowed[option.name], f"the tool's {option.name}", option.span)
        options.append((option.name, value))
    if len({name for name, _ in options}) != len(options):
        raise checker.error("an option of the tool is given twice", decl.span)
    try:
        sized_tool(params, decl.name, **dict(options))
    except ModelError as error:
        raise checker.error(error.message, decl.span, "the tip's radius must leave a rod: length > 2 tip") from None
    return plan.ToolSpec(decl.name, tuple(options))


def start_configuration(decl: ast.StartDecl, checker: Checker, scope: Scope, params: ArmParams) -> tuple[float, ...]:
    value = checker.eval(decl.at, scope)
    if not isinstance(value, Joints):
        raise checker.error("`start at` needs a joint configuration", decl.at.span, "a named one (qn, qz, qr, qs) or joints(...)")
    check_joint_limits(value.q_rad, checker, decl.at.span, params)
    return value.q_rad


def check_joint_limits(q, checker: Checker, span, params: ArmParams) -> None:
    for i, (link, angle) in enumerate(zip(params.links, q), start=1):
        if not link.q_min_rad - 1e-9 <= angle <= link.q_max_rad + 1e-9:
            raise checker.error(
                f"joint {i} at {np.degrees(angle):.1f} deg is outside its limits",
                span,
                f"joint {i} turns from {np.degrees(link.q_min_rad):.0f} to {np.degrees(link.q_max_rad):.0f} deg",
            )


def rates(decl: ast.RatesDecl, checker: Checker, scope: Scope, params: ArmParams) -> tuple[float, float]:
    servo = checker.expect_positive(checker.eval(decl.servo, scope), U.FREQUENCY, "the servo rate", decl.servo.span, 1.0 / params.timestep_s, "Hz")
    parameters = checker.expect_positive(checker.eval(decl.parameters, scope), U.FREQUENCY, "the parameter rate", decl.parameters.span)
    checker.expect_at_least(servo, MIN_RATE_HZ, U.FREQUENCY, "the servo rate", decl.servo.span, "Hz")
    checker.expect_at_least(parameters, MIN_RATE_HZ, U.FREQUENCY, "the parameter rate", decl.parameters.span, "Hz")
    steps = 1.0 / (servo * params.timestep_s)
    if abs(steps - round(steps)) > 1e-9 * steps or round(steps) < 1:
        rate = 1.0 / params.timestep_s
        raise checker.error(
            f"a servo rate of {servo:g} Hz is not a whole number of simulation steps",
            decl.servo.span,
            f"use {rate:g} Hz divided by a whole number: {rate:g}, {rate / 2:g}, {rate / 4:g}, {rate / 8:g} Hz",
        )
    if parameters > servo:
        raise checker.error("the parameter rate cannot exceed the servo rate", decl.parameters.span)
    return servo, parameters


def gains(decl: ast.GainsDecl, checker: Checker, scope: Scope) -> TaskGains:
    given = {}
    for option in decl.options:
        if option.name in given:
            raise checker.error(f"`{option.name}` is given twice", option.span)
        given[option.name] = (checker.eval(option.value, scope), option.span)
    bandwidth_form = {"bandwidth", "ratio", "rotation bandwidth"} & set(given)
    direct_form = {"stiffness", "damping"} & set(given)
    if bandwidth_form and direct_form:
        raise checker.error("give either bandwidth (and ratio) or stiffness and damping, not both", decl.span)
    if direct_form:
        if set(given) != {"stiffness", "damping"}:
            raise checker.error("stiffness and damping go together", decl.span, "gains stiffness 100 /s^2 damping 20 /s")
        kp = checker.expect_dim(given["stiffness"][0], U.STIFFNESS_GAIN, "the stiffness", given["stiffness"][1])
        kv = checker.expect_dim(given["damping"][0], U.FREQUENCY, "the damping", given["damping"][1])
        if kp < 0 or kv <= 0:
            raise checker.error("the stiffness must be >= 0 and the damping > 0", decl.span)
        if kp > MAX_STIFFNESS_1_S2 or kv > MAX_DAMPING_1_S:
            raise checker.error(f"the stiffness must be at most {MAX_STIFFNESS_1_S2:g} /s^2 and the damping at most {MAX_DAMPING_1_S:g} /s", decl.span)
        return TaskGains((kp,) * 6, (kv,) * 6)
    if "bandwidth" not in given:
        raise checker.error("the gains need a bandwidth", decl.span, "gains bandwidth 10 rad/s ratio 1")

    units = {o.name: getattr(o.value, "unit", None) for o in decl.options}

    def angular(name):
        value, span = given[name]
        if isinstance(value, Quantity) and value.dim == U.FREQUENCY:
            if units.get(name) != "Hz":
                raise checker.error(f"the {name} is an angular frequency: write it in rad/s (or Hz)", span, "gains bandwidth 10 rad/s")
            value = Quantity(2.0 * np.pi * value.value, U.ANGULAR_SPEED)  # from Hz
        return checker.expect_positive(value, U.ANGULAR_SPEED, f"the {name}", span, MAX_BANDWIDTH_RAD_S, "rad/s")

    wn = angular("bandwidth")
    zeta = checker.expect_positive(given["ratio"][0], U.NONE, "the damping ratio", given["ratio"][1], 100.0) if "ratio" in given else 1.0
    wr = angular("rotation bandwidth") if "rotation bandwidth" in given else wn
    return TaskGains.from_bandwidth(wn, zeta, wr)


def _shape(shape: ast.Shape, checker: Checker, scope: Scope):
    values = [checker.expect_positive(checker.eval(d, scope), U.LENGTH, f"the {shape.kind}'s size", d.span) for d in shape.dims]
    if shape.kind is ast.ShapeKind.BOX:
        return Box(tuple(0.5 * v for v in values))  # written as full sizes
    if shape.kind is ast.ShapeKind.CYLINDER:
        return Cylinder(values[0], 0.5 * values[1])
    if shape.kind is ast.ShapeKind.CONE:
        return Cone(values[0], values[1])
    return Sphere(values[0])


def object_decl(decl: ast.ObjectDecl, checker: Checker, scope: Scope):
    """An `Obstacle` or a `plan.Fixture`."""
    parts = []
    for part in decl.parts:
        pose = Pose() if part.at is None else checker.expect_frame(checker.eval(part.at, scope), "a part's `at`", part.at.span)
        parts.append(PlacedShape(_shape(part.shape, checker, scope), pose))
    pose = checker.expect_frame(checker.eval(decl.at, scope), f"the {decl.kind}'s `at`", decl.at.span)
    friction = [o for o in decl.options if o.kind is ast.ObjectOptionKind.FRICTION]
    if decl.kind is ast.ObjectKind.FIXTURE:
        others = [o for o in decl.options if o.kind is not ast.ObjectOptionKind.FRICTION]
        if others:
            raise checker.error("a fixture does not repel or move", others[0].span, "make it an obstacle for that")
        if len(friction) > 1:
            raise checker.error("`friction` is given twice", friction[1].span)
        mu = fixture_friction(friction[0], checker, scope) if friction else None
        return plan.Fixture(decl.name, tuple(parts), pose, mu)
    if friction:
        raise checker.error("an obstacle is avoided, not touched: friction is a fixture's", friction[0].span,
                            "make it a fixture to give its friction")
    rho0, repulsion, motion, seen = DEFAULT_RHO0_M, None, None, set()
    for option in decl.options:
        kind = "moving" if option.kind in (ast.ObjectOptionKind.VELOCITY, ast.ObjectOptionKind.PATH) else option.kind
        if kind in seen:
            what = "an obstacle moves one way: `moving velocity` or `moving path`" if kind == "moving" else f"`{option.kind}` is given twice"
            raise checker.error(what, option.span)
        seen.add(kind)
        if option.kind is ast.ObjectOptionKind.INFLUENCE:
            rho0 = checker.expect_positive(checker.eval(option.values[0], scope), U.LENGTH, "the influence distance", option.span, MAX_INFLUENCE_M)
        elif option.kind is ast.ObjectOptionKind.REPEL:
            force = checker.expect_positive(checker.eval(option.values[0], scope), U.FORCE, "the repulsion", option.values[0].span, MAX_FORCE_N)
            at = checker.expect_positive(checker.eval(option.values[1], scope), U.LENGTH, "the repulsion's distance", option.values[1].span)
            checker.expect_at_least(at, MIN_REPULSION_DISTANCE_M, U.LENGTH, "the repulsion's distance", option.values[1].span)
            repulsion = (force, at, option.span)
        elif option.kind is ast.ObjectOptionKind.VELOCITY:
            motion = ConstantVelocity(_velocity(checker.eval(option.values[0], scope), checker, option.values[0].span))
        else:
            motion = _waypoints(option, checker, scope)
            pose = motion.poses[0]  # the path's poses are world poses and replace `at` (docs/language.md, section 7)
    if repulsion is not None:
        force, at = repulsion[0], repulsion[1]
        if not at < rho0:
            raise checker.error(f"the repulsion is given at {at * 1e3:g} mm, outside the influence distance ({rho0 * 1e3:g} mm)", repulsion[2])
    else:  # the default: 50 N at 20 mm, or at a fifth of a smaller influence distance
        force, at = DEFAULT_REPULSION[0], min(DEFAULT_REPULSION[1], 0.2 * rho0)
    return Obstacle(decl.name, tuple(parts), pose, rho0_m=rho0, eta=eta_for(force, at, rho0), motion=motion)


MAX_FRICTION = 5.0  # a coefficient of sliding friction; rubber on rough concrete is about 1


def fixture_friction(option: ast.ObjectOption, checker: Checker, scope: Scope) -> float:
    """A fixture's coefficient of sliding friction (> 0, at most MAX_FRICTION)."""
    return checker.expect_positive(checker.eval(option.values[0], scope), U.NONE, "the friction", option.values[0].span, MAX_FRICTION)


def _velocity(value, checker: Checker, span) -> tuple[float, float, float]:
    if not (isinstance(value, Vector) and len(value.items) == 3 and value.items[0].dim == U.SPEED):
        raise checker.error("a velocity is a vector of 3 speeds, e.g. (0 mm/s, 50 mm/s, 0 mm/s)", span)
    return tuple(i.value for i in value.items)


def _waypoints(option: ast.ObjectOption, checker: Checker, scope: Scope) -> Waypoints:
    """The path's waypoints: world poses of the obstacle's frame at the given times."""
    times, poses = [], []
    for time_expr, frame_expr in zip(option.values[0::2], option.values[1::2]):
        times.append(checker.expect_dim(checker.eval(time_expr, scope), U.TIME, "a waypoint's time", time_expr.span))
        poses.append(checker.expect_frame(checker.eval(frame_expr, scope), "a waypoint", frame_expr.span))
    if len(times) < 2 or any(b <= a for a, b in zip(times, times[1:])):
        raise checker.error("a path needs at least two waypoints at increasing times", option.span)
    return Waypoints(tuple(times), tuple(poses))


def compliance(block: ast.Comply, checker: Checker, scope: Scope, task_gains: TaskGains) -> Compliance:
    """The block's compliance frame and per-axis selection (Khatib 1987, section 9)."""
    K = ast.AxisSpecKind
    attached, frame = block.on_tool, Pose()
    if block.frame.kind is ast.FrameRefKind.TOOL:
        attached = True
    elif block.frame.kind is ast.FrameRefKind.NAMED:
        value = checker.name_value(block.frame.name, block.frame.span, scope)
        if isinstance(value, CapturedFrame):
            raise checker.error("a compliance frame must be known when the program is compiled", block.frame.span)
        if not isinstance(value, Frame):
            raise checker.error(f"'{block.frame.name}' is not a frame", block.frame.span)
        frame = value.pose
    force_axes, wrench = [False] * 6, [0.0] * 6
    kp, kv = list(task_gains.kp_1_s2), list(task_gains.kv_1_s)
    deviation, limits = [float("inf")] * 6, [0.05, 0.05, 0.05, 0.5, 0.5, 0.5]
    seen: dict[str, list[ast.AxisSpec]] = {}
    for spec in block.axes:
        i = ("x", "y", "z", "rx", "ry", "rz").index(spec.axis)
        rotational = spec.axis.startswith("r")
        kinds = {spec.kind, *(other.kind for other in seen.get(spec.axis, ()))}
        if spec.axis in seen and (spec.kind is not K.DEVIATION) == any(o.kind is not K.DEVIATION for o in seen[spec.axis]):
            raise checker.error(f"axis {spec.axis} is given twice", spec.span, "give each axis one of force, moment, stiffness or hold (and at most one deviation)")
        if K.DEVIATION in kinds and kinds & {K.FORCE, K.MOMENT}:
            raise checker.error(
                f"axis {spec.axis} is force-controlled: a deviation limit applies to position axes only",
                spec.span,
                "a force axis's motion is bounded by its velocity limit",
            )
        seen.setdefault(spec.axis, []).append(spec)
        values = [checker.eval(v, scope) for v in spec.values]
        if spec.kind in (K.FORCE, K.MOMENT):
            if (spec.kind is K.MOMENT) != rotational:
                wanted = "moment" if rotational else "force"
                raise checker.error(f"axis {spec.axis} takes a {wanted}, not a {spec.kind}", spec.span)
            wrench[i] = checker.expect_dim(values[0], U.TORQUE if rotational else U.FORCE, f"the {spec.kind} on {spec.axis}", spec.values[0].span)
            if abs(wrench[i]) > MAX_FORCE_N:
                raise checker.error(f"the {spec.kind} on {spec.axis} must be at most {MAX_FORCE_N:g} in size", spec.values[0].span)
            limits[i] = checker.expect_positive(
                values[1], U.ANGULAR_SPEED if rotational else U.SPEED, f"the velocity limit on {spec.axis}", spec.values[1].span
            )
            force_axes[i] = True
        elif spec.kind is K.STIFFNESS:
            kp[i] = checker.expect_dim(values[0], U.STIFFNESS_GAIN, f"the stiffness on {spec.axis}", spec.values[0].span)
            if not 0 <= kp[i] <= MAX_STIFFNESS_1_S2:
                raise checker.error(f"a stiffness is between 0 and {MAX_STIFFNESS_1_S2:g} /s^2", spec.values[0].span)
            if len(values) > 1:
                kv[i] = checker.expect_positive(values[1], U.FREQUENCY, f"the damping on {spec.axis}", spec.values[1].span, MAX_DAMPING_1_S)
            elif kp[i] > 0.0:
                kv[i] = 2.0 * np.sqrt(kp[i])  # critically damped, as the task's own gains are
        elif spec.kind is K.DEVIATION:
            deviation[i] = checker.expect_positive(values[0], U.ANGLE if rotational else U.LENGTH, f"the deviation on {spec.axis}", spec.values[0].span)
    return Compliance(
        frame=frame,
        attached_to_tool=attached,
        force_axes=tuple(force_axes),
        wrench_N=tuple(wrench),
        stiffness_1_s2=tuple(kp),
        damping_1_s=tuple(kv),
        max_deviation=tuple(deviation),
        velocity_limit=tuple(limits),
    )
