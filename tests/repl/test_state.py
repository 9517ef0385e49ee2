"""The REPL's session (cosmos_lang/repl/state.py, runtime/session.py): runs on one arm, save, record, reset."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang import load_recording
from cosmos_lang.lang.api import compile_file
from cosmos_lang.lang.source import CompileError
from cosmos_lang.repl.state import ReplSession, where_text
from cosmos_lang.runtime.outcome import SegmentOutcome

START = """tool peg
start at qdown
frame above = trans(550 mm, -150 mm, 350 mm) * rotx(180 deg)
move to above   # a motion: not loaded
"""


@pytest.fixture
def session(tmp_path):
    path = tmp_path / "start.cos"
    path.write_text(START)
    return ReplSession(path)


def test_a_file_gives_its_declarations_and_start_not_its_motions(session):
    assert session.names() == {"frame": ["above"]}
    assert session.plan.tool.name == "peg" and session.arm.settled is False
    np.testing.assert_allclose(session.arm.q_rad, session.arm.start_q_rad, atol=1e-12)
    assert [e.text for e in session.entries] == ["frame above = trans(550 mm, -150 mm, 350 mm) * rotx(180 deg)"]


def test_motions_continue_on_one_arm_and_the_saved_program_runs_them_again(session, tmp_path):
    outcome = session.execute("move by trans(0 mm, 0 mm, -20 mm) in world speed 100 mm/s")
    assert outcome.result.ok and outcome.result.segments[0].outcome == SegmentOutcome.REACHED
    z_after_first = session.tool_pose().position_m[2]
    assert z_after_first == pytest.approx(START_Z := session.arm.setup.arm.tool_pose(np.array(session.arm.start_q_rad))[2, 3] - 0.020, abs=1.5e-3)
    t_after_first = session.arm.t_s
    session.here("p1")
    outcome = session.execute("repeat 2 {\n    move by trans(0 mm, 0 mm, 10 mm) in world speed 100 mm/s\n}")
    assert outcome.result.ok and len(outcome.result.segments) == 2
    assert session.tool_pose().position_m[2] == pytest.approx(START_Z + 0.020, abs=1.5e-3)
    assert outcome.result.segments[0].start_s == pytest.approx(t_after_first)  # the clock goes on
    with pytest.raises(CompileError):
        session.execute("move to p2")  # a mistake changes nothing
    assert len(session.entries) == 4

    text, starts = session.program_text()
    saved = session.save(tmp_path / "saved.cos")
    plan = compile_file(saved)  # the saved program compiles: start, tool, frames, motions
    np.testing.assert_allclose(plan.start_q_rad, session.arm.start_q_rad, atol=1e-8)
    assert len(plan.segments()) == 3 and plan.tool.name == "peg"

    recording_path = tmp_path / "session.npz"
    session.recording().save(recording_path)
    rec = load_recording(recording_path)
    assert rec.time_s[0] == 0.0 and np.all(np.diff(rec.time_s) > 0)  # one clock across the runs
    lines = text.splitlines()
    moving = sorted({int(v) for v in rec.line[rec.instruction >= 0]})
    assert [lines[n - 1].strip() for n in moving] == [
        "move by trans(0 mm, 0 mm, -20 mm) in world speed 100 mm/s", "move by trans(0 mm, 0 mm, 10 mm) in world speed 100 mm/s"]
    assert starts[0] == lines.index("frame above = trans(550 mm, -150 mm, 350 mm) * rotx(180 deg)") + 1
    assert rec.meta["source"] == text and len(rec.meta["plan"]["instructions"]) == 3 == len(set(rec.instruction) - {-1})


def test_a_failed_motion_leaves_the_arm_where_it_is_and_is_saved_as_a_comment(session):
    before = session.arm.q_rad
    outcome = session.execute("wait until force z in tool > 100 N or timeout 0.05 s")
    assert not outcome.result.ok and "timeout" in outcome.result.message
    assert np.max(np.abs(session.arm.q_rad - before)) < np.radians(0.5)
    text, _ = session.program_text()
    assert "# wait until force z in tool > 100 N or timeout 0.05 s" in text.splitlines()
    assert "joints (" in where_text(session)
    assert session.execute("wait 0.05 s").result.ok  # the session goes on


def test_a_new_obstacle_rebuilds_the_plant_at_the_current_joints_and_reset_goes_back(session):
    session.execute("move by trans(0 mm, 0 mm, -20 mm) in world")
    q = session.arm.q_rad
    plant = session.arm.setup.plant
    session.execute("obstacle post sphere radius 30 mm at trans(200 mm, 400 mm, 300 mm)")
    assert session.arm.setup.plant is not plant and session.names()["object"] == ["post"]
    np.testing.assert_allclose(session.arm.q_rad, q, atol=1e-12)
    session.execute("wait 0.05 s")
    rec = session.recording()
    assert rec.obstacle_names == ["post"]
    first = rec.instruction == 0  # the motion before the obstacle existed: infinite clearance
    assert np.all(np.isinf(rec.clearance_m[first])) and np.all(np.isfinite(rec.obstacle_position_m))
    session.reset()
    np.testing.assert_allclose(session.arm.q_rad, session.arm.start_q_rad, atol=1e-12)
    assert "move joints to joints(" in session.program_text()[0].splitlines()[-1]


def test_a_tripped_guard_stops_safely_and_the_session_goes_on(session):
    session.execute("fixture table box size(500 mm, 700 mm, 40 mm) at trans(550 mm, -150 mm, 230 mm)\nguard force < 5 N")
    outcome = session.execute("move by trans(0 mm, 0 mm, 300 mm) in tool speed 50 mm/s")  # from z = 501 mm to 50 mm under the table top
    assert outcome.result.status == "failed" and outcome.result.segments[-1].outcome == "guard"
    z = session.tool_pose().position_m[2]
    assert 0.245 < z < 0.255  # held on the table, not through it
    assert np.linalg.norm(session.arm.wrench_world[:3]) < 15.0
    assert session.execute("move by trans(0 mm, 0 mm, 30 mm) in world speed 50 mm/s").result.ok  # up, away again
    assert session.tool_pose().position_m[2] == pytest.approx(z + 0.030, abs=1.5e-3)


def test_load_adds_declarations_and_a_bad_file_changes_nothing(session, tmp_path):
    more = tmp_path / "more.cos"
    more.write_text("const d = 20 mm\nobstacle post sphere radius 30 mm at trans(200 mm, 400 mm, 300 mm)\nmove by trans(0 mm, 0 mm, d)\n")
    assert session.load(more) == 2
    assert session.names() == {"frame": ["above"], "const": ["d"], "object": ["post"]}
    assert session.plan.obstacles[0].name == "post"
    bad = tmp_path / "bad.cos"
    bad.write_text("frame b = trans(1, 0 mm, 0 mm)\n")
    with pytest.raises(CompileError) as caught:
        session.load(bad)
    assert (caught.value.filename, caught.value.line) == (str(bad), 1)
    clash = tmp_path / "clash.cos"
    clash.write_text("const d = 30 mm\n")
    with pytest.raises(CompileError, match="already declared"):
        session.load(clash)
    assert session.names() == {"frame": ["above"], "const": ["d"], "object": ["post"]} and len(session.entries) == 3


def test_a_flag_set_by_one_input_is_tested_by_the_next(session):
    session.execute("fixture table box size(500 mm, 700 mm, 40 mm) at trans(550 mm, -150 mm, 230 mm)")
    session.execute("move to above")  # 100 mm over the table top (z 250 mm)
    touch = session.execute("move by trans(0 mm, 0 mm, 150 mm) in tool speed 20 mm/s until force z in tool > 3 N as touched")
    assert touch.result.segments[-1].label == "touched"
    assert session.execute('if touched { print "yes" } else { print "no" }').result.printed == ["yes"]
    assert session.execute("move by trans(0 mm, 0 mm, -40 mm) in tool speed 50 mm/s").result.ok  # away, up
    # a miss clears it: the same label, a motion that ends before touching
    assert session.execute("move by trans(0 mm, 0 mm, 10 mm) in tool speed 20 mm/s until force z in tool > 3 N as touched").result.ok
    assert session.execute('if touched { print "yes" } else { print "no" }').result.printed == ["no"]
    assert session.names()["flag"] == ["touched"]


def test_here_again_moves_the_frame_and_the_saved_program_says_so(session, tmp_path):
    session.execute("move to above")
    session.here("spot")
    session.execute("move by trans(0 mm, 0 mm, 20 mm) in world")  # up 20 mm, to z = 370 mm
    session.here("spot")  # VAL's HERE: the point moves
    session.execute("move by trans(0 mm, 0 mm, -20 mm) in world\nmove to spot")
    assert session.tool_pose().position_m[2] == pytest.approx(0.370, abs=1.5e-3)  # the second spot, not the first
    text = session.save(tmp_path / "s.cos").read_text()
    assert text.count("let spot = ") == 1 and text.count("\nspot = ") == 1
    plan = compile_file(tmp_path / "s.cos")
    assert plan.segments()[-1].target.pose.position_m[2] == pytest.approx(0.370, abs=1.5e-3)


def test_saving_after_a_tool_change_says_the_program_has_one_tool(session, tmp_path):
    assert session.save_warnings() == []
    session.execute("tool probe")  # before any motion: nothing to say
    assert session.save_warnings() == []
    session.execute("move by trans(0 mm, 0 mm, 10 mm) in tool")
    session.execute("tool peg")
    [warning] = session.save_warnings()
    assert "`tool probe` to `tool peg`" in warning and "one tool, `tool peg`" in warning


class _BrokenObserver:
    def tick(self, t_s, recorder):
        raise KeyError("arm")


def test_a_bug_that_ended_an_input_keeps_its_traceback_in_the_sessions_recording(session):
    session.observers = (_BrokenObserver(),)
    outcome = session.execute("wait 50 ms")
    assert outcome.result.traceback is not None and "internal error (a bug in COSMOS)" in outcome.result.message
    session.observers = ()
    assert session.execute("wait 10 ms").result.ok
    meta = session.recording().meta
    assert meta["traceback"] == outcome.result.traceback and "KeyError: 'arm'" in meta["traceback"]


def test_a_session_on_the_panda_runs_saves_and_refuses_another_arms_statement(tmp_path):
    from cosmos_lang.errors import CosmosError
    from cosmos_lang.robot.choice import built_in

    session = ReplSession(robot=built_in("panda"))
    assert len(session.arm.q_rad) == 7  # at its qdown (it has no qn)
    outcome = session.execute("move by trans(0 mm, 0 mm, 20 mm) in world speed 100 mm/s")
    assert outcome.result.ok and outcome.result.segments[0].outcome == SegmentOutcome.REACHED
    with pytest.raises(CompileError, match="the session's arm is panda \\(built-in\\)"):
        session.execute("robot puma560")
    plan = compile_file(session.save(tmp_path / "saved.cos"))  # the saved program names its arm
    assert plan.robot == built_in("panda") and len(plan.segments()) == 1
    (tmp_path / "puma.cos").write_text("tool peg\n")
    with pytest.raises(CosmosError, match="is a program for puma560 \\(built-in\\); this session's arm is panda"):
        session.load(tmp_path / "puma.cos")


def test_a_file_for_the_panda_gives_the_session_its_arm(tmp_path):
    from cosmos_lang.errors import CosmosError
    from cosmos_lang.robot.choice import built_in

    path = tmp_path / "p.cos"
    path.write_text("robot panda\ntool peg\n")
    assert ReplSession(path).program.robot == built_in("panda")
    with pytest.raises(CosmosError, match="is a program for panda \\(built-in\\), not puma560"):
        ReplSession(path, robot=built_in("puma560"))
