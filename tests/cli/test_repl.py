"""`cosmos repl`, driven as a user would: through a pseudo-terminal (pexpect), and from a pipe."""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import pexpect
import pytest

from cosmos_lang import load_recording
from cosmos_lang.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
PROMPT = "cosmos>"  # prompt_toolkit draws the space after it as a cursor move


def spawn(tmp_path, *args: str, term: str = "xterm") -> pexpect.spawn:
    env = dict(os.environ, TERM=term, COSMOS_HISTORY=str(tmp_path / "history"), PROMPT_TOOLKIT_NO_CPR="1")
    child = pexpect.spawn(sys.executable, ["-m", "cosmos_lang.cli.main", "repl", *args], env=env, cwd=str(tmp_path),
                          encoding="utf-8", timeout=30, dimensions=(50, 200))
    child.expect(PROMPT)
    return child


def piped(monkeypatch, capsys, steps: list[str], *args: str) -> tuple[int, str, str]:
    monkeypatch.setattr(sys, "stdin", io.StringIO("\n".join(steps) + "\n"))
    code = main(["repl", *args])
    out, err = capsys.readouterr()
    return code, out, err


def test_piped_input_with_keep_going_runs_every_line_names_its_lines_and_exits_2(monkeypatch, capsys, tmp_path):
    steps = [
        "help",
        "frame a = trans(550 mm, -150 mm, 300 mm) * rotx(180 deg)",
        "move to trans(600, 0 mm, 0 mm)",
        "proc nudge(d: length) {",
        "    move by trans(0 mm, 0 mm, d)",
        "}",
        "list",
        "show a",
        "show nope",
        f"save {tmp_path / 'decl.cos'}",
        "record x.npz",
        "",
        "repeat 1 {",
        "    move to trans(1 mm, 2 mm, 3)",
        "}",
    ]
    code, out, err = piped(monkeypatch, capsys, steps, "--keep-going")
    assert code == 2
    assert "record FILE" in out and "monitor commands" in out  # help
    assert "<input>:3:15: error: trans() needs a length (e.g. 20 mm), got a bare number\n" \
           "    move to trans(600, 0 mm, 0 mm)\n                  ^~~\n  hint: write the unit: 20 mm" in out
    assert "<input>:14:31: error: trans() needs a length" in out  # the second line of a block, counted through the input
    assert "frame     a" in out and "proc      nudge" in out
    assert "a (frame): (550.0, -150.0, 300.0) mm rpy(180.0, 0.0, 0.0) deg" in out
    assert "<input>:9: error: 'nope' is not declared in this session" in out
    assert "<input>:11: error: nothing has run yet" in out
    assert "cosmos repl: 4 inputs failed; the exit code is that of line 3 (a bad statement)" in err
    saved = (tmp_path / "decl.cos").read_text()
    assert "proc nudge(d: length) {\n    move by trans(0 mm, 0 mm, d)\n}" in saved
    assert main(["check", str(tmp_path / "decl.cos")]) == 0


def test_piped_input_stops_at_the_first_bad_statement_with_exit_2(monkeypatch, capsys, tmp_path):
    steps = ["frame a = trans(550 mm, -150 mm, 300 mm) * rotx(180 deg)", "# a comment", "move to a speed 1",
             f"save {tmp_path / 'never.cos'}"]
    code, out, err = piped(monkeypatch, capsys, steps)
    assert code == 2 and "<input>:3:" in out and "error" in out
    assert err.strip() == "cosmos repl: stopped at line 3 of the input (a bad statement); the rest of the input is not run " \
                          "(--keep-going runs it)"
    assert not (tmp_path / "never.cos").exists()  # the line after the error did not run


def test_piped_input_stops_at_a_failed_task_with_exit_1_naming_its_line(monkeypatch, capsys, tmp_path):
    steps = ["tool peg", "", "guard force < 50 N", "wait 0.05 s",
             "wait until force z in tool > 100 N or timeout 0.05 s", f"save {tmp_path / 'never.cos'}"]
    code, out, err = piped(monkeypatch, capsys, steps)
    assert code == 1, out + err
    assert "  wait until force z in tool > 100 N or timeout 0.05 s: timeout: after 0.05 s (not handled: no `as` label)" in out
    assert "the session goes on" not in out
    assert err.strip() == "cosmos repl: stopped at line 5 of the input (the task failed); the rest of the input is not run " \
                          "(--keep-going runs it)"
    assert not (tmp_path / "never.cos").exists()


def test_a_guard_from_an_earlier_line_of_the_input_is_named_by_that_line(monkeypatch, capsys):
    steps = ["tool peg", "guard force > 1000 N   # never holds: trips at once", "", "wait 0.2 s"]
    code, out, err = piped(monkeypatch, capsys, steps)
    assert code == 1
    assert "wait 0.2 s: guard: guard at line 2 (guard force > 1000 N) did not hold" in out
    assert "stopped at line 4 of the input (the task failed)" in err


def test_piped_input_without_errors_exits_0(monkeypatch, capsys):
    code, out, err = piped(monkeypatch, capsys, ["tool peg", "wait 0.05 s", "expect force < 5 N"])
    assert code == 0 and err == ""
    assert "  expect force < 5 N: ok (force = " in out


def test_a_bad_file_is_reported_like_cosmos_check(capsys, tmp_path):
    bad = tmp_path / "bad.cos"
    bad.write_text("tool peg\nframe a = trans(1, 0 mm, 0 mm)\n")
    assert main(["repl", str(bad)]) == 2
    assert f"{bad}:2:17: error: trans() needs a length" in capsys.readouterr().err


def test_help_describes_the_commands(capsys):
    with pytest.raises(SystemExit):
        main(["repl", "--help"])
    out = capsys.readouterr().out
    for word in ("where", "here NAME", "list", "show NAME", "reset", "load FILE", "save FILE", "record FILE", "--viz",
                 "--keep-going", "set -e", "1 a task failed", "2 a bad statement", "130 interrupted"):
        assert word in " ".join(out.split()), word


@pytest.mark.slow
def test_a_session_in_a_terminal(tmp_path):
    """The prompt_toolkit path: an error, a block, motions, here, where, completion, Ctrl-C, save, record, Ctrl-D."""
    start = tmp_path / "start.cos"
    start.write_text("tool peg\nstart at qdown\nframe above = trans(550 mm, -150 mm, 350 mm) * rotx(180 deg)\nmove to above\n")
    child = spawn(tmp_path, str(start))
    child.sendline("move to trans(600, 0 mm, 0 mm)")
    child.expect(r"<input>:1:15: error: trans\(\) needs a length.*\r\n    move to trans\(600, 0 mm, 0 mm\)\r\n {18}\^~~")
    child.expect(PROMPT)
    child.sendline("move to above speed 200 mm/s")  # the first motion may compile kernels
    child.expect(r"move to above speed 200 mm/s: reached", timeout=180)
    child.expect(PROMPT)
    child.sendline("here spot1")
    child.expect(r"frame spot1 = trans\(")
    child.expect(PROMPT)
    child.sendline("repeat 2 {")  # a block: Enter continues it
    child.sendline("    move by trans(0 mm, 0 mm, -10 mm) in world")
    child.sendline("}")
    child.expect(r"reached.*\r\n.*reached")
    child.expect(PROMPT)
    child.send("move to spo")  # Tab completes a declared name (spot1: the only word so starting)
    child.expect("spo")  # echoed
    child.send("\t")
    child.expect(r"t1", timeout=60)  # the completion, drawn after the echo (the prompt redraws only what changed)
    child.send("\r")
    child.expect(r"move to spot1: reached")
    child.expect(PROMPT)
    child.sendline("where")
    child.expect(r"tool   \((\S+), (\S+), (\S+)\) mm")
    x, y, z = (float(v) for v in child.match.groups())
    assert (x, y, z) == pytest.approx((550.0, -150.0, 350.0), abs=1.5)  # spot1 is where `above` was reached
    child.expect(PROMPT)
    child.send("move to nowhere")
    child.sendintr()  # Ctrl-C at the prompt drops the line
    child.expect(PROMPT)
    child.sendline(f"save {tmp_path / 'session.cos'}")
    child.expect("saved the session")
    child.expect(PROMPT)
    child.sendline("record session.npz")
    child.expect(r"recorded (\d+) ticks")
    child.expect(PROMPT)
    child.sendeof()
    child.expect(pexpect.EOF)
    child.close()
    assert child.exitstatus == 0
    rec = load_recording(tmp_path / "session.npz")
    assert rec.meta["plan"]["tool"]["name"] == "peg" and len(set(rec.instruction) - {-1}) == 4
    assert (tmp_path / "history").read_text().count("here spot1") == 1
    run = subprocess.run([sys.executable, "-m", "cosmos_lang.cli.main", "run", str(tmp_path / "session.cos"), "--no-record"],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.count("reached") >= 4


@pytest.mark.slow
def test_ctrl_c_stops_a_motion_not_the_session(tmp_path):
    child = spawn(tmp_path, term="dumb")
    child.sendline("repeat 1 {")
    child.sendline('    print "waiting"')
    child.sendline("    wait 500 s")  # simulated: it takes more than half a minute of wall time, Ctrl-C comes well before
    child.sendline("}")
    child.expect(r"\nwaiting\r?\n", timeout=180)  # printed (not the echo of the input): the wait has begun
    child.sendintr()
    child.expect(PROMPT, timeout=60)
    said = child.before
    # said once, with no line of the compiled program: "  wait 500 s: interrupted (Ctrl-C)  [...]" and what follows
    # (a Ctrl-C that lands between two instructions: "interrupted (Ctrl-C); the session goes on")
    assert said.count("interrupted") == 1 and "interrupted (Ctrl-C)" in said and "the session goes on" in said, said
    assert "line" not in said, said
    child.sendline("where")
    child.expect(r"joints \(")
    child.expect(PROMPT)
    child.sendline("quit")
    child.expect(pexpect.EOF)
    child.close()
    assert child.exitstatus == 0


def test_viz_that_cannot_start_says_so_and_the_session_goes_on(monkeypatch, capsys):
    from cosmos_lang.viz import live
    from cosmos_lang.viz.errors import VizError

    def refuse(cls, **kwargs):
        raise VizError("cannot bind 127.0.0.1:7000 (address in use)")

    monkeypatch.setattr(live.LiveView, "start", classmethod(refuse))
    monkeypatch.setattr(sys, "stdin", io.StringIO("where\nquit\n"))
    assert main(["repl", "--viz"]) == 0
    out, err = capsys.readouterr()
    assert "the live view did not start: cannot bind 127.0.0.1:7000 (address in use); going on without it" in err
    assert "joints (" in out


@pytest.mark.slow
def test_viz_serves_the_session_on_localhost(tmp_path):
    child = spawn(tmp_path, "--viz", "--speed", "4", term="dumb")
    assert "live view: http://127.0.0.1:" in child.before
    child.sendline("tool probe")
    child.expect(PROMPT)
    child.sendline("move by trans(0 mm, 0 mm, 20 mm) speed 100 mm/s")
    child.expect("reached", timeout=180)
    child.expect(PROMPT)
    child.sendline("exit")
    child.expect(pexpect.EOF)
    child.close()
    assert child.exitstatus == 0
