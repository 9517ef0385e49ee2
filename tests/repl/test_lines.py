"""Messages of the REPL name the user's lines, and say a failure once (cosmos_lang/repl/lines.py, loop.py)."""

from __future__ import annotations

import io

from cosmos_lang.repl.input import PlainReader
from cosmos_lang.repl.lines import LineMap
from cosmos_lang.repl.loop import HOLDS, report, repl, result_line
from cosmos_lang.repl.state import Outcome, ReplSession
from cosmos_lang.runtime.outcome import RunResult, SegmentResult


def test_lines_of_the_compiled_program_become_the_inputs_lines():
    lines = LineMap(input_line=6, first_line=20, prefix=(None, None, "line 4", "line 2 of start.cos", None))
    assert lines.where(6) == "line 20" and lines.where(8) == "line 22"
    assert lines.relocate("line 7: guard: guard at line 3 (guard force < 2 N)") == "line 21: guard: guard at line 4 (guard force < 2 N)"
    assert lines.relocate("guard at line 4 (g)") == "guard at line 2 of start.cos (g)"
    assert lines.relocate("guard at line 2 (g)") == "guard in an earlier input (g)"  # not known: not a wrong number
    assert lines.relocate("a straight line, 3 mm off") == "a straight line, 3 mm off"


def interrupted(where: int) -> RunResult:
    segment = SegmentResult(0, where, "wait 120 s", "dwell", "interrupted", "Ctrl-C", end_s=2.0)
    return RunResult("<session>", "interrupted", f"stopped at line {where} by Ctrl-C", [segment])


def test_ctrl_c_during_a_motion_is_said_once():
    result = interrupted(6)
    shown: list[str] = []
    shown.append(result_line(result.segments[0]))
    report(Outcome(result, lines=LineMap(6)), shown.append)
    assert shown == ["  wait 120 s: interrupted (Ctrl-C)  [2.00 s, max error 0.0 mm, max force 0.0 N]", HOLDS]


def test_ctrl_c_between_motions_is_said_once_too():
    result = RunResult("<session>", "interrupted", "interrupted (Ctrl-C)")
    shown: list[str] = []
    failure = report(Outcome(result, lines=LineMap(6)), shown.append)
    assert shown == ["interrupted (Ctrl-C); the session goes on"] and failure.code == 130


def test_at_a_prompt_a_guard_of_an_earlier_input_is_named_by_its_text_and_the_session_goes_on(capsys):
    inputs = "tool peg\nguard force > 1000 N\nwait 0.1 s\nwhere\n"
    assert repl(ReplSession(), PlainReader(io.StringIO(inputs)), script=False) == 0
    out = capsys.readouterr().out
    assert "wait 0.1 s: guard: guard in an earlier input (guard force > 1000 N) did not hold" in out
    assert f"{HOLDS}\ntool   (" in out  # ... and `where` ran after it


def test_from_a_pipe_a_guard_of_the_start_file_is_named_by_its_line_there(tmp_path, capsys):
    start = tmp_path / "start.cos"
    start.write_text("tool peg\nstart at qdown\n\nguard force > 1000 N\n")
    assert repl(ReplSession(start), PlainReader(io.StringIO("wait 0.1 s\n"))) == 1
    out, err = capsys.readouterr()
    assert f"guard at line 4 of {start} (guard force > 1000 N) did not hold" in out
    assert "stopped at line 1 of the input (the task failed)" in err
