"""Incremental compilation (cosmos_lang/lang/session.py): what an input keeps, where its errors point."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.lang.plan import RelativeTarget
from cosmos_lang.lang.session import (
    INPUT,
    SessionProgram,
    frame_literal,
    joints_literal,
)
from cosmos_lang.lang.source import CompileError
from cosmos_lang.robot.params import load_arm_params

QDOWN = tuple(load_arm_params().configuration("qdown"))


def test_declarations_are_kept_and_statements_run_from_where_the_arm_is():
    session = SessionProgram()
    compiled = session.compile("tool peg\nframe above = trans(550 mm, -150 mm, 300 mm) * rotx(180 deg)\nmove to above", QDOWN)
    assert [d.name for d in compiled.declarations] == ["above"] and compiled.has_statements
    assert compiled.plan.tool.name == "peg" and len(compiled.plan.segments()) == 1
    np.testing.assert_allclose(compiled.plan.start_q_rad, QDOWN, atol=1e-8)  # joints_literal keeps 1e-6 deg
    session.keep(compiled)
    q = np.array(QDOWN) + 0.1
    later = session.compile("move by trans(0 mm, 0 mm, 20 mm)", q)
    assert later.declarations == () and isinstance(later.plan.segments()[0].target, RelativeTarget)
    np.testing.assert_allclose(later.plan.start_q_rad, q, atol=1e-8)
    assert later.plan.tool.name == "peg" and "above" in later.bindings  # the session's declarations come along


def test_an_error_points_at_the_input_line_with_a_caret():
    session = SessionProgram()
    session.keep(session.compile("frame a = trans(550 mm, 0 mm, 300 mm) * rotx(180 deg)", QDOWN))
    with pytest.raises(CompileError) as caught:
        session.compile("move to a\nmove to trans(600, 0 mm, 300 mm)", QDOWN)
    error = caught.value.errors[0]
    assert (error.filename, error.line, error.column) == (INPUT, 2, 15)
    assert error.format().splitlines()[1:3] == ["    move to trans(600, 0 mm, 300 mm)", "                  ^~~"]
    with pytest.raises(CompileError, match="unknown name 'b'"):
        session.compile("move to b", QDOWN)
    with pytest.raises(CompileError, match="'a' holds a frame, not a length"):  # declared again: the same kind of value
        session.compile("frame a = 5 mm", QDOWN)


def test_start_and_include_are_refused_with_a_hint():
    session = SessionProgram()
    with pytest.raises(CompileError, match="the arm is where it is") as caught:
        session.compile("start at qn", QDOWN)
    assert "reset" in caught.value.hint
    with pytest.raises(CompileError, match="include") as caught:
        session.compile('include "x.cos"', QDOWN)
    assert "load" in caught.value.hint


def test_a_tool_typed_later_replaces_the_sessions_tool():
    session = SessionProgram()
    session.keep(session.compile("tool peg", QDOWN))
    compiled = session.compile("tool probe\nmove by trans(0 mm, 0 mm, 5 mm)", QDOWN)
    assert compiled.plan.tool.name == "probe" and compiled.settings == {"tool": "tool probe"}


def test_a_frame_literal_is_the_pose_it_was_made_from():
    session = SessionProgram()
    made = session.compile("frame g = trans(512.3 mm, -98.7 mm, 301 mm) * rpy(171 deg, 7 deg, -33 deg)", QDOWN)
    original = made.bindings["g"].value.pose
    again = session.compile(f"frame f = {frame_literal(original.position_m, original.quat_wxyz)}", QDOWN).bindings["f"].value.pose
    np.testing.assert_allclose(again.matrix(), original.matrix(), atol=1e-7)  # 0.1 um, 1e-9 in the quaternion
    assert joints_literal([0.0, np.pi / 2]) == "joints(0.000000 deg, 90.000000 deg)"


def test_names_and_show():
    session = SessionProgram()
    session.keep(session.compile("const d = 20 mm\nframe a = trans(550 mm, 0 mm, 300 mm) * rotx(180 deg)\n"
                                 "obstacle post sphere radius 30 mm at trans(300 mm, 300 mm, 300 mm)", QDOWN))
    names = session.names()
    assert names["const"] == ["d"] and names["frame"] == ["a"] and names["object"] == ["post"]
    assert session.show("d").startswith("d (const): 20 mm")
    assert "(550.0, 0.0, 300.0) mm rpy(180.0, 0.0, 0.0) deg" in session.show("a")
    assert "obstacle post sphere" in session.show("post") and session.show("nope") is None


def test_an_arm_a_hair_past_a_joint_limit_can_still_be_moved():
    params = load_arm_params()
    q = np.array(QDOWN)
    q[2] = params.links[2].q_min_rad - np.radians(0.3)  # e.g. where a fault left it
    compiled = SessionProgram().compile("move joints to qdown", q)
    assert compiled.plan.start_q_rad[2] == pytest.approx(params.links[2].q_min_rad, abs=1e-8)


def test_a_value_declared_again_is_assigned_and_what_was_made_from_it_keeps_its_value():
    session = SessionProgram()
    session.keep(session.compile("tool peg\nframe a = trans(550 mm, 0 mm, 300 mm) * rotx(180 deg)\nframe b = a * trans(0 mm, 0 mm, 10 mm)", QDOWN))
    again = session.compile("frame a = trans(500 mm, 100 mm, 300 mm) * rotx(180 deg)\nmove to a\nmove to b", QDOWN)
    assert again.redefined == ("a",) and again.text.startswith("a = trans(500 mm")
    first, second = (s.target.pose.position_m for s in again.plan.segments())
    np.testing.assert_allclose(first, (0.5, 0.1, 0.3), atol=1e-12)  # the new a
    np.testing.assert_allclose(second, (0.55, 0.0, 0.29), atol=1e-12)  # b, made from the old a (rotx(180): z down)
    session.keep(again)
    assert [d.text.split()[0] for d in session.declarations if d.name in ("a", "b")] == ["let", "frame", "a"]  # a, b, a = ...
    assert session.compile("move to a", QDOWN).plan.segments()[0].target.pose.position_m == pytest.approx((0.5, 0.1, 0.3))


def test_objects_and_procedures_are_still_declared_once():
    session = SessionProgram()
    session.keep(session.compile("obstacle ball sphere radius 20 mm at trans(0 mm, 500 mm, 300 mm)", QDOWN))
    with pytest.raises(CompileError) as caught:
        session.compile("obstacle ball sphere radius 30 mm at trans(0 mm, 500 mm, 300 mm)", QDOWN)
    assert "already declared" in caught.value.errors[0].message


def test_an_error_in_a_procedure_of_the_session_names_the_call_on_the_input_line():
    session = SessionProgram()
    session.keep(session.compile("proc visit(f: frame) {\n    move to f\n}", QDOWN))
    with pytest.raises(CompileError) as caught:
        session.compile("wait 1 s\nvisit(trans(2 m, 0 mm, 300 mm) * rotx(180 deg))", QDOWN)
    [error] = caught.value.errors
    assert "cannot reach" in error.message
    assert error.notes == ("called from <input>:2",)  # the procedure is the session's, its call the input's line 2
