"""Run-time conditions: level-triggered predicates over the sensed state, in the frames the program named."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.transforms import rotx
from cosmos_lang.lang import plan
from cosmos_lang.geometry.shapes import PlacedShape, Sphere
from cosmos_lang.runtime.conditions import Sensed, observed, predicate, reader
from cosmos_lang.setpoints.obstacles import ConstantVelocity, Obstacle

DOWN = rotx(np.pi)[:3, :3]  # the tool pointing down


def sensed(force=(0.0, 0.0, 0.0), moment=(0.0, 0.0, 0.0), position=(0.5, 0.0, 0.3), rotation=DOWN, **kw) -> Sensed:
    return Sensed(np.array([*force, *moment], dtype=float), np.array(position), np.array(rotation), **kw)


def test_a_force_along_a_tool_axis_is_its_component_in_tool_axes():
    down_push = sensed(force=(0.0, 0.0, -7.0))  # robot pushes the environment down (world -z)
    in_tool = reader(plan.WrenchValue("force", 2, plan.FrameSpec("tool")))
    in_world = reader(plan.WrenchValue("force", 2, plan.FrameSpec("world")))
    assert in_tool(down_push) == pytest.approx(7.0)  # tool z points down
    assert in_world(down_push) == pytest.approx(-7.0)
    magnitude = reader(plan.WrenchValue("force", None, plan.FrameSpec("world")))
    assert magnitude(sensed(force=(3.0, 4.0, 0.0))) == pytest.approx(5.0)


def test_moments_and_fixed_frames():
    frame = Pose.from_matrix(rotx(np.pi / 2))  # its y axis is world z
    about_y = reader(plan.WrenchValue("moment", 1, plan.FrameSpec("fixed", frame)))
    assert about_y(sensed(moment=(0.0, 0.0, 2.0))) == pytest.approx(2.0)


def test_position_is_the_coordinate_in_the_frame_from_its_origin():
    mouth = Pose.from_matrix(np.block([[DOWN, np.array([[0.55], [-0.15], [0.25]])], [np.zeros((1, 3)), np.ones((1, 1))]]))
    depth = reader(plan.PositionValue(2, plan.FrameSpec("fixed", mouth)))
    assert depth(sensed(position=(0.55, -0.15, 0.21))) == pytest.approx(0.04)  # 40 mm into the hole (z down)
    captured = reader(plan.PositionValue(0, plan.FrameSpec("captured", Pose(), "p")))
    assert captured(sensed(position=(0.6, 0.0, 0.3), captured={"p": Pose((0.5, 0.0, 0.3))})) == pytest.approx(0.1)


def test_conditions_are_level_triggered_and_combine():
    pressing = plan.Compare(">", plan.WrenchValue("force", 2, plan.FrameSpec("tool")), 5.0)
    holds = predicate(pressing)
    assert holds(sensed(force=(0, 0, -6.0)))  # already pressing when the motion starts: it holds at once
    assert not holds(sensed(force=(0, 0, -4.0)))
    both = predicate(plan.Logic("and", pressing, plan.Negation(plan.Flag("late"))))
    assert both(sensed(force=(0, 0, -6.0), flags={"late": False}))
    assert not both(sensed(force=(0, 0, -6.0), flags={"late": True}))
    contact = predicate(plan.Contact())
    assert contact(sensed(force=(0, plan.CONTACT_THRESHOLD_N + 0.1, 0))) and not contact(sensed())


def test_distance_and_clearance():
    far = reader(plan.DistanceValue(plan.PoseTarget(Pose((0.5, 0.0, 0.0)))))
    assert far(sensed(position=(0.5, 0.0, 0.3))) == pytest.approx(0.3)
    assert reader(plan.ClearanceValue())(sensed(clearance_m=0.012)) == pytest.approx(0.012)


def test_distance_to_a_moving_obstacle_is_to_where_it_is_at_the_time_of_the_tick():
    ball = Obstacle("ball", (PlacedShape(Sphere(0.05)),), Pose((0.5, 0.0, 0.0)), motion=ConstantVelocity((0.0, 0.1, 0.0)))
    distance = reader(plan.DistanceValue(plan.ObstacleTarget("ball", ball.pose)))
    at = dict(position=(0.5, 0.0, 0.3), obstacles={"ball": ball})
    assert distance(sensed(time_s=0.0, **at)) == pytest.approx(0.3)
    assert distance(sensed(time_s=4.0, **at)) == pytest.approx(0.5)  # moved 0.4 m along y: a 0.3-0.4-0.5 triangle


def test_observed_names_the_values_compared():
    c = plan.Compare("<", plan.WrenchValue("moment", 2, plan.FrameSpec("tool")), 1.0)
    assert observed(c, sensed(moment=(0, 0, -0.5))) == "moment rz in tool = 0.50 N m"


def test_observed_shows_a_value_compared_twice_once_and_names_its_frame():
    surface = plan.FrameSpec("fixed", Pose.from_matrix(rotx(np.pi)), "surface")  # z down, into the table
    press = plan.WrenchValue("force", 2, surface)
    band = plan.Logic("and", plan.Compare(">", press, 9.0), plan.Compare("<", press, 11.0))
    assert observed(band, sensed(force=(0, 0, -10.04))) == "force z in surface = 10.04 N"  # not "force z = 10.04 N, force z = 10.04 N"
    both = plan.Logic("and", plan.Compare(">", press, 9.0), plan.Compare("<", plan.WrenchValue("force", 2, plan.FrameSpec("world")), 0.0))
    assert observed(both, sensed(force=(0, 0, -10.04))) == "force z in surface = 10.04 N, force z = -10.04 N"


# ---------------------------------------------------------------- angles, functions, run-time variables
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from cosmos_lang.geometry.rotations import exp_so3  # noqa: E402
from cosmos_lang.lang.builtins import NUMERIC  # noqa: E402

unit_axes = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.1)


@settings(max_examples=200, deadline=None)
@given(axis=unit_axes, angle=st.floats(0.0, 3.1), frame_axis=unit_axes, frame_angle=st.floats(-3.0, 3.0))
def test_the_angle_to_a_frame_is_the_angle_of_the_rotation_between_them(axis, angle, frame_axis, frame_angle):
    """R_tool = R_frame exp(angle u): the reading is `angle`, whatever the frame (1e-7 rad)."""
    R_frame = exp_so3(np.array(frame_axis) / np.linalg.norm(frame_axis) * frame_angle)
    R_tool = R_frame @ exp_so3(np.array(axis) / np.linalg.norm(axis) * angle)
    frame = Pose.from_matrix(np.block([[R_frame, np.zeros((3, 1))], [np.zeros((1, 3)), np.ones((1, 1))]]))
    value = reader(plan.AngleValue(plan.PoseTarget(frame), None))(sensed(rotation=R_tool))
    assert value == pytest.approx(angle, abs=1e-7)


@settings(max_examples=200, deadline=None)
@given(tilt=st.floats(0.0, 3.1), spin=st.floats(-3.1, 3.1))
def test_the_angle_of_an_axis_is_the_tilt_and_ignores_the_spin_about_it(tilt, spin):
    """A tool turned about its own z by `spin`, then tilted by `tilt` about x: angle z is `tilt` (1e-7 rad)."""
    R_tool = DOWN @ exp_so3(np.array([tilt, 0.0, 0.0])) @ exp_so3(np.array([0.0, 0.0, spin]))
    down = Pose.from_matrix(rotx(np.pi))
    value = reader(plan.AngleValue(plan.PoseTarget(down), 2))(sensed(rotation=R_tool))
    assert value == pytest.approx(tilt, abs=1e-7)


@settings(max_examples=300, deadline=None)
@given(name=st.sampled_from(sorted(NUMERIC)), a=st.floats(-50.0, 50.0), b=st.floats(-50.0, 50.0))
def test_a_function_of_readings_is_the_function_of_their_values(name, a, b):
    arity, _, function = NUMERIC[name]
    if name == "sqrt":
        a = abs(a)
    force_x, force_y = plan.WrenchValue("force", 0, plan.FrameSpec("world")), plan.WrenchValue("force", 1, plan.FrameSpec("world"))
    args = (force_x, force_y)[:arity]
    now = sensed(force=(a, b, 0.0))
    value = reader(plan.Apply(name, args, ""))(now)
    # the readings as read (the frame change may turn -0.0 into 0.0, which atan2 tells apart), then the function
    readings = [reader(arg)(now) for arg in args]
    assert readings == pytest.approx([a, b][:arity], abs=1e-12)
    assert value == function(*readings)


def test_arithmetic_and_run_time_variables_read_their_values():
    k = plan.VariableValue("k", "")
    twice_minus = plan.Apply("-", (plan.Apply("*", (k, 2.0), ""), plan.WrenchValue("force", 2, plan.FrameSpec("world"))), "")
    now = sensed(force=(0.0, 0.0, 1.5), variables={"k": 4.0})
    assert reader(twice_minus)(now) == 4.0 * 2.0 - 1.5
    assert predicate(plan.Compare("==", k, 4.0))(now) and not predicate(plan.Compare("!=", k, 4.0))(now)
    assert observed(plan.Compare("<", twice_minus, 9.0), now) == "((k * 2) - force z) = 6.5"
