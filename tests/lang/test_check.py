"""The checker: values, units, names and types of expressions, through `compile_source`."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosmos_lang.lang import plan

# A pose the PUMA reaches with every tool, the tool pointing down.
REACHABLE = "trans(550 mm, -150 mm, 300 mm) * rotx(180 deg)"


def print_value(compile_ok, expr: str) -> str:
    """What `print expr` prints: the value the compiler computed, in display units."""
    [instruction] = compile_ok(f"print {expr}").instructions
    assert isinstance(instruction, plan.Print)
    return instruction.items[0]


@pytest.mark.parametrize(
    "expr, shown",
    [
        ("20 mm + 2 cm", "40 mm"),
        ("1 m - 250 mm", "750 mm"),
        ("90 deg + pi / 2 * 1 rad", "180 deg"),
        ("10 N * 2", "20 N"),
        ("10 N * 50 mm", "0.5 N m"),
        ("100 mm / 2 s", "50 mm/s"),
        ("1500 ms", "1.5 s"),
        ("sqrt(100 /s^2)", "10 /s"),
        ("max(2 mm, 1 cm)", "10 mm"),
        ("abs(-3 N)", "3 N"),
        ("2 * 3 + 4", "10"),
        ("-(2 mm) * -1", "2 mm"),
    ],
)
def test_arithmetic_is_dimensional_and_si_inside(compile_ok, expr, shown):
    assert print_value(compile_ok, expr) == shown


@pytest.mark.parametrize(
    "text, message, hint",
    [
        ("print 20 mm + 2 s", "cannot add", None),
        ("wait 2", "got a bare number", "write the unit: 2 s"),
        ("move to trans(1, 2 mm, 3 mm)", "needs a length (e.g. 20 mm), got a bare number", "write the unit: 20 mm"),
        ("wait 2 mm", "needs a duration", None),
        ("const c = 1 mm\nconst c = 2 mm", "'c' is already declared", "at t.cos:1:1"),
        ("const c = 1 mm\nc = 2 mm", "cannot be changed", "declare it with `let`"),
        ("const depth = 1 mm\nwait deptt", "unknown name 'deptt'", "did you mean 'depth'?"),
        ("print 1 mm / 0 s", "division by zero", None),
        ("print sqrt(-4 /s^2)", "sqrt()", None),
        ("print trans(1 mm, 2 mm)", "trans", None),
        ("guard force == 5 N", "never exactly equal", None),
        ("guard force < 5 mm", "needs a force", None),
        ("const qn = 3", "predefined", None),
        ("print here", "`here` is the pose at run time", "capture it with `here NAME`"),
    ],
)
def test_mistakes_are_errors_with_a_hint(error_of, text, message, hint):
    error = error_of(text)
    assert message in error.message, error.format()
    if hint is not None:
        assert error.hint is not None and hint in error.hint, error.format()


def test_the_error_is_located_at_the_offending_expression(error_of):
    error = error_of("const a = 1 mm\nwait a + 2 mm")
    assert (error.line, error.column) == (2, 6)
    assert error.format().splitlines()[1:3] == ["    wait a + 2 mm", "         ^~~~~~~~"]


def test_frames_compose_left_to_right_in_the_moving_frame(compile_ok):
    # trans then rotz: the rotation about the translated frame's z; the position stays.
    p = compile_ok(f"move to {REACHABLE} * trans(10 mm, 0 mm, 0 mm)").instructions[0]
    # the tool's x after rotx(180 deg) is still world x: 10 mm further in world x
    np.testing.assert_allclose(p.target.pose.position_m, (0.56, -0.15, 0.3), atol=1e-12)
    q = compile_ok(f"move to {REACHABLE} * trans(0 mm, 10 mm, 0 mm)").instructions[0]
    np.testing.assert_allclose(q.target.pose.position_m, (0.55, -0.16, 0.3), atol=1e-12)  # rotx(180): y flips


def test_rotation_builtins_agree_with_each_other(compile_ok):
    def rotation(expr):
        segment = compile_ok(f"move to {REACHABLE} * {expr}").instructions[0]
        return segment.target.pose.rotation

    R = rotation("rpy(10 deg, -20 deg, 40 deg)")
    np.testing.assert_allclose(R, rotation("rotz(40 deg) * roty(-20 deg) * rotx(10 deg)"), atol=1e-12)
    np.testing.assert_allclose(rotation("rotz(30 deg)"), rotation("rot((0, 0, 2), 30 deg)"), atol=1e-12)
    half = float(np.sqrt(0.5))  # (a half turn, rotz(180 deg) = quat(0, 0, 0, 1), is refused from qdown: joint 6 would pass its limit)
    np.testing.assert_allclose(rotation("rotz(-90 deg)"), rotation(f"quat({half!r}, 0, 0, {-half!r})"), atol=1e-12)
    np.testing.assert_allclose(rotation("rotx(30 deg) * inverse(rotx(10 deg))"), rotation("rotx(20 deg)"), atol=1e-12)


def test_quaternions_are_normalised_and_a_zero_one_is_an_error(compile_ok, error_of):
    segment = compile_ok("move to trans(550 mm, -150 mm, 300 mm) * quat(0, 2, 0, 0)").instructions[0]
    np.testing.assert_allclose(segment.target.pose.rotation, np.diag([1.0, -1.0, -1.0]), atol=1e-12)
    assert "quat" in error_of("print quat(0, 0, 0, 0)").message


def test_readings_become_conditions_on_the_robot(compile_ok):
    [guard_segment] = compile_ok(f"guard force z in tool < 20 N and not contact\nmove to {REACHABLE}").instructions
    [guard] = guard_segment.guards
    c = guard.condition
    assert isinstance(c, plan.Logic) and c.op == "and"
    assert c.left == plan.Compare("<", plan.WrenchValue("force", 2, plan.FrameSpec("tool")), 20.0)
    assert c.right == plan.Negation(plan.Contact())


def test_conditions_known_at_compile_time_are_folded(compile_ok, error_of):
    # `true or contact` is always true: a guard must depend on the robot
    assert "always true" in error_of("guard true or contact").message
    [segment] = compile_ok(f"move to {REACHABLE} until contact and true").instructions
    assert segment.stops[0].condition == plan.Contact()


def test_moments_and_distances_have_their_units(compile_ok, error_of):
    [segment] = compile_ok(f"move to {REACHABLE} until moment rz > 0.5 N m or distance to world < 2 m").instructions
    a, b = (stop.condition for stop in segment.stops)  # `or` between until items: two stop conditions
    assert a.left.kind == "moment" and a.left.axis == 2 and a.right == 0.5  # the moment about z
    assert isinstance(b.left, plan.DistanceValue) and math.isclose(b.right, 2.0)
    assert "needs a moment" in error_of(f"move to {REACHABLE} until moment > 5 N").message


@pytest.mark.parametrize(
    "text, message",
    [
        ("let x = 1e300 mm * 1e300", "this value is out of range"),
        ("obstacle o sphere radius 10 mm at world influence 10 m", "the influence distance must be at most 5000 mm"),
        ("obstacle o sphere radius 10 mm at world repel 50 N at 0.01 mm", "the repulsion's distance must be at least 0.1 mm"),
        ("tool peg(radius 1 m)", "the tool's radius must be at most 200 mm"),
        ("tool peg(length 1e-320 mm)", "the tool's length must be at least 5 mm"),
        ("rates servo 0.5 Hz parameters 0.5 Hz", "the servo rate must be at least 1 Hz"),
        ("gains bandwidth 5000 rad/s", "the bandwidth must be at most 1000 rad/s"),
        ("comply in tool with z force 1e5 N limit 10 mm/s { wait 1 s }", "the force on z must be at most 10000"),
    ],
)
def test_values_far_outside_any_task_are_errors_not_overflows(error_of, text, message):
    assert error_of(text).message.startswith(message)


def test_distance_to_joints_is_the_distance_to_the_tool_point_there(compile_ok):
    from cosmos_lang.robot.puma560 import Puma560
    from cosmos_lang.robot.tools import sized_tool
    from cosmos_lang.robot.params import load_arm_params

    plan_ = compile_ok("tool peg\nexpect distance to qdown < 2 mm\n")
    target = plan_.instructions[0].condition.left.target
    params = load_arm_params()
    arm = Puma560(sized_tool(params, "peg"), params)
    T = arm.tool_pose(params.configuration("qdown"))  # the arm model's forward kinematics, independently
    assert isinstance(target, plan.PoseTarget)
    np.testing.assert_allclose(target.pose.position_m, T[:3, 3], atol=1e-12)


# ---------------------------------------------------------------- functions on numbers and readings
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from cosmos_lang.lang import plan as P  # noqa: E402
from cosmos_lang.lang.api import compile_source  # noqa: E402


def _printed(expr: str) -> str:
    return compile_source(f"print {expr}\n", "t.cos").instructions[0].items[0]


@settings(max_examples=50, deadline=None)
@given(degrees=st.floats(-720.0, 720.0))
def test_trigonometry_takes_angles_in_any_unit(degrees):
    assert float(_printed(f"sin({degrees!r} deg)")) == pytest.approx(math.sin(math.radians(degrees)), rel=1e-5, abs=1e-5)
    assert float(_printed(f"cos({math.radians(degrees)!r} rad)")) == pytest.approx(math.cos(math.radians(degrees)), rel=1e-5, abs=1e-5)


def test_atan2_is_an_angle_and_functions_check_units(error_of):
    assert _printed("atan2(1 mm, -1 mm)") == "135 deg"
    assert _printed("sqrt(4 mm * 9 mm)") == "6 mm"
    assert "needs an angle, got a plain number (write the unit: 30 deg)" in error_of("print sin(3)").message
    assert "same kind" in error_of("print atan2(1 mm, 1 N)").message
    assert "same kind" in error_of("print max(1 mm, 1 N)").message


def test_functions_and_arithmetic_of_readings_are_evaluated_at_run_time(compile_ok, error_of):
    [e] = compile_ok("expect abs(force x) < 2 N").instructions
    force_x = P.WrenchValue("force", 0, P.FrameSpec("world"))
    assert e.condition == P.Compare("<", P.Apply("abs", (force_x,), "N"), 2.0)
    [e] = compile_ok("expect force x - force y > 1 N").instructions
    assert e.condition.left.function == "-" and e.condition.left.unit == "N"
    assert "cannot compare a force with a length" in error_of("expect abs(force x) > distance to world").message
    assert "sqrt()" in error_of("expect sqrt(force x) > 1").message
    assert "never exactly equal" in error_of("expect abs(force x) == 1 N").message


def test_angle_readings_name_an_axis_or_the_whole_rotation(compile_ok, error_of):
    [whole, tilt] = compile_ok("frame t = rotx(180 deg)\nexpect angle to t < 2 deg\nexpect angle z to t < 1 deg").instructions
    assert isinstance(whole.condition.left, P.AngleValue) and whole.condition.left.axis is None
    assert tilt.condition.left.axis == 2 and tilt.condition.right == pytest.approx(math.radians(1))
    assert "needs an angle" in error_of("frame t = rotx(180 deg)\nexpect angle to t < 2 mm").message
    error = error_of("obstacle o sphere radius 10 mm at trans(0.5 m, 0 m, 0.3 m) moving velocity (0 mm/s, 1 mm/s, 0 mm/s)\n"
                     "expect angle to o < 2 deg")
    assert "moves" in error.message
