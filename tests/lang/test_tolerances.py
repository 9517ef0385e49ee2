"""`vary`: tolerances declared, checked and listed; a trial's deviations applied (cosmos_lang/lang/tolerances.py)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from cosmos_lang import compile_source
from cosmos_lang.geometry.pose import POSE_AXES, Pose, deviated
from cosmos_lang.lang.listing import listing
from cosmos_lang.lang.plan import TargetKind

PROGRAM = """\
tool probe
const depth = 20 mm vary normal 0.5 mm
frame p = trans(550 mm, -150 mm, 300 mm) * rotx(180 deg) vary x 2 mm, rz 3 deg
fixture table box size(300 mm, 300 mm, 40 mm) at trans(550 mm, -150 mm, 230 mm) vary z 4 mm
move to p * trans(0 mm, 0 mm, depth) speed 50 mm/s
"""


def test_tolerances_are_in_the_plan_in_si_in_the_order_declared(compile_ok):
    p = compile_ok(PROGRAM)
    assert [(t.label, t.target_kind, t.distribution.value, t.unit, t.span.line) for t in p.tolerances] == [
        ("depth", TargetKind.CONST, "normal", "mm", 2),
        ("p.x", TargetKind.FRAME, "uniform", "mm", 3),
        ("p.rz", TargetKind.FRAME, "uniform", "deg", 3),
        ("table.z", TargetKind.OBJECT, "uniform", "mm", 4),
    ]
    assert [t.amount for t in p.tolerances] == pytest.approx([0.0005, 0.002, np.radians(3), 0.004])
    text = listing(p)
    assert "depth: the const, normal, sigma 0.5 mm" in text and "table.z: the object's pose in the world, uniform within +-4 mm" in text


def test_without_deviations_every_value_is_nominal_and_with_them_frames_and_consts_move(compile_ok):
    nominal = compile_ok(PROGRAM)
    moved = compile_source(PROGRAM, "t.cos", deviations={"depth": 0.001, "p.x": 0.002, "p.rz": 0.01, "table.z": 0.003})
    a, b = nominal.segments()[0].target.pose, moved.segments()[0].target.pose
    # the target is p * trans(0, 0, depth): x moves by 2 mm, and depth (along p's z, pointing down) by 1 mm more
    assert np.subtract(b.position_m, a.position_m) == pytest.approx([0.002, 0.0, -0.001], abs=1e-12)
    R = b.rotation @ a.rotation.T  # rz about the frame's origin, along the world's z
    assert np.arctan2(R[1, 0], R[0, 0]) == pytest.approx(0.01, abs=1e-12)
    assert moved.fixtures[0].pose == nominal.fixtures[0].pose  # an object's deviation is the world's, not the plan's


@pytest.mark.parametrize("text, message", [
    ("const c = 1 mm vary 2 deg", "the tolerance of 'c' needs a length"),
    ("frame f = world vary x 2 mm, x 1 mm", "the axis x varies twice"),
    ("frame f = world vary rx 2 mm", "along rx needs an angle"),
    ("frame f = world vary x 2 m", "must be at most 1000 mm"),
    ("obstacle o sphere radius 10 mm at world vary x 0 mm", "must be greater than zero"),
    ("repeat 2 { const c = 1 mm vary 1 mm }", "declared at the program's top level"),
    ("proc p() { frame f = world vary x 1 mm }\np()", "declared at the program's top level"),
    ("here h\nframe f = h vary x 1 mm", "known only at run time"),
    ("const v = (1 mm, 2 mm) vary 1 mm", "only a number varies"),
    ("obstacle o sphere radius 10 mm at trans(500 mm, 0 mm, 300 mm) vary x 1 mm moving velocity (0 mm/s, 10 mm/s, 0 mm/s)",
     "only a still object's pose varies"),
])
def test_a_malformed_tolerance_is_an_error_at_its_place(error_of, text, message):
    error = error_of(text)
    assert message in error.message, error.format()
    assert error.span.line == text[: text.index("vary")].count("\n") + 1  # at the tolerance, not at a use


def test_vary_needs_an_axis_on_a_pose_and_none_on_a_const(errors_of):
    assert errors_of("frame f = world vary 2 mm")  # a syntax error: which axis?
    assert errors_of("const c = 1 mm vary x 2 mm")


@given(st.dictionaries(st.sampled_from(POSE_AXES[:3]), st.floats(-0.01, 0.01)))
def test_a_translation_adds_to_the_position_and_leaves_the_rotation(offsets):
    pose = Pose((0.5, -0.1, 0.3), (0.0, 1.0, 0.0, 0.0))
    moved = deviated(pose, offsets)
    expected = np.add(pose.position_m, [offsets.get(a, 0.0) for a in ("x", "y", "z")])
    assert moved.position_m == pytest.approx(expected, abs=1e-15)
    assert np.allclose(moved.rotation, pose.rotation, atol=1e-15)


@given(st.sampled_from(POSE_AXES[3:]), st.floats(-0.5, 0.5))
def test_a_rotation_turns_about_the_poses_origin_along_the_worlds_axis(axis, angle):
    pose = Pose((0.5, -0.1, 0.3), (0.7071067811865476, 0.0, 0.7071067811865476, 0.0))
    moved = deviated(pose, {axis: angle})
    assert moved.position_m == pytest.approx(pose.position_m, abs=1e-15)
    turn = moved.rotation @ pose.rotation.T
    k = "xyz".index(axis[1])
    assert turn[:, k] == pytest.approx(np.eye(3)[k], abs=1e-12)  # the world's axis is the turn's axis
    assert np.degrees(np.arccos(np.clip((np.trace(turn) - 1) / 2, -1, 1))) == pytest.approx(np.degrees(abs(angle)), abs=1e-6)


def test_a_fixtures_friction_and_its_tolerance(compile_ok, error_of):
    from cosmos_lang.lang.plan import TargetKind
    from cosmos_lang.lang.tolerances import as_built

    p = compile_ok("fixture t box size(100 mm, 100 mm, 10 mm) at trans(500 mm, 0 mm, 0 mm) vary x 1 mm friction 0.5 vary normal 0.1\n")
    assert p.fixtures[0].friction == 0.5
    assert [(t.label, t.target_kind, t.unit) for t in p.tolerances] == [("t.x", TargetKind.OBJECT, "mm"), ("t.friction", TargetKind.FRICTION, "")]
    built = as_built(p, {"t.x": 0.001, "t.friction": -0.2})
    assert built.friction == {"t": pytest.approx(0.3)} and built.poses["t"].position_m == pytest.approx((0.501, 0.0, 0.0))
    assert as_built(p, {"t.friction": -3.0}).friction["t"] == pytest.approx(0.05)  # a tenth of the nominal at least
    assert "an obstacle is avoided, not touched" in error_of("obstacle o sphere radius 10 mm at world friction 0.5").message
    assert "would vary down to -0.1" in error_of("fixture t sphere radius 10 mm at world friction 0.5 vary 0.6").message
    assert "greater than zero" in error_of("fixture t sphere radius 10 mm at world friction 0").message
    assert "given twice" in error_of("fixture t sphere radius 10 mm at world friction 0.5 friction 0.4").message
