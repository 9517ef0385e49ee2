"""`observed`: what an expectation or a condition measured, each reading once, in the program's words
(a reading's frame named as the program named it; the world's is the default and goes unsaid)."""

from __future__ import annotations

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.transforms import rotx
from cosmos_lang.lang import plan
from cosmos_lang.runtime.conditions import Sensed, observed

DOWN = rotx(np.pi)[:3, :3]  # the tool pointing down: tool z is world -z
TOOL, WORLD = plan.FrameSpec("tool"), plan.FrameSpec("world")


def sensed(force=(0.0, 0.0, 0.0)) -> Sensed:
    return Sensed(np.array([*force, 0.0, 0.0, 0.0]), np.array([0.5, 0.0, 0.3]), DOWN)


def test_a_reading_compared_twice_is_shown_once():
    force_z = plan.WrenchValue("force", 2, TOOL)
    between = plan.Logic("and", plan.Compare(">", force_z, 9.0), plan.Compare("<", force_z, 11.0))
    assert observed(between, sensed(force=(0.0, 0.0, -10.04))) == "force z in tool = 10.04 N"


def test_different_readings_are_each_shown_in_order():
    both = plan.Logic("or", plan.Compare(">", plan.WrenchValue("force", None, TOOL), 3.0),
                      plan.Logic("and", plan.Compare("<", plan.ClearanceValue(), 0.01), plan.Negation(plan.Contact())))
    text = observed(both, Sensed(np.array([3.0, 4.0, 0.0, 0, 0, 0]), np.zeros(3), DOWN, clearance_m=0.02))
    assert text == "force in tool = 5.00 N, clearance = 20.0 mm, |force| = 5.00 N"


def test_the_same_quantity_in_two_frames_names_the_frames():
    condition = plan.Logic("and", plan.Compare(">", plan.WrenchValue("force", 2, TOOL), 3.0),
                           plan.Compare("<", plan.WrenchValue("force", 2, WORLD), 0.0))
    assert observed(condition, sensed(force=(0.0, 0.0, -7.0))) == "force z in tool = 7.00 N, force z = -7.00 N"
    at_here = plan.PositionValue(2, plan.FrameSpec("captured", Pose(), "p"))
    at_mouth = plan.PositionValue(2, plan.FrameSpec("fixed", Pose((0.0, 0.0, 0.1)), "mouth"))
    s = sensed()
    s.captured["p"] = Pose((0.5, 0.0, 0.2))
    text = observed(plan.Logic("or", plan.Compare(">", at_here, 0.0), plan.Compare(">", at_mouth, 0.0)), s)
    assert text == "position z in p = 100.0 mm, position z in mouth = 200.0 mm"
