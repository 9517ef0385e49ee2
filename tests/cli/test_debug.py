"""cli/debug.py: a bug in COSMOS is one line for the user, its traceback behind --debug or in the recording."""

from __future__ import annotations

import argparse
import io
import shlex
import subprocess
import sys

import pytest

from cosmos_lang import compile_source
from cosmos_lang.cli import debug
from cosmos_lang.runtime.api import run_plan
from cosmos_lang.runtime.outcome import SHOW_TRACEBACK, RunResult, describe_internal_error, outcome_line

LINE = "internal error (a bug in COSMOS): ZeroDivisionError: division by zero"


def divide_by_zero():
    return 1 / 0


def raised() -> BaseException:
    try:
        divide_by_zero()
    except ZeroDivisionError as exc:
        return exc
    raise AssertionError("unreachable")


def test_an_escaped_exception_is_one_line_with_the_advice_and_a_failure_exit_code():
    out = io.StringIO()
    assert debug.report_internal_error(raised(), False, "check", file=out) == debug.EXIT_INTERNAL_ERROR == 1
    assert out.getvalue() == f"cosmos check: {LINE}; rerun with --debug to see the traceback\n"


def test_with_debug_the_traceback_comes_first_naming_the_raising_function():
    out = io.StringIO()
    debug.report_internal_error(raised(), True, "run", file=out)
    text = out.getvalue()
    assert text.startswith("Traceback (most recent call last):") and "in divide_by_zero" in text
    assert text.splitlines()[-2] == "ZeroDivisionError: division by zero"
    assert text.splitlines()[-1] == f"cosmos run: {LINE}; the traceback is above"


def test_the_line_without_a_command_or_a_message():
    out = io.StringIO()
    debug.report_internal_error(AssertionError(), False, None, file=out)
    assert out.getvalue() == "cosmos: internal error (a bug in COSMOS): AssertionError; rerun with --debug to see the traceback\n"


def test_a_loop_that_goes_on_gets_the_line_and_shows_the_traceback_its_own_way():
    shown = []
    assert describe_internal_error(raised(), False, shown.append) == f"{LINE}; rerun with --debug to see the traceback"
    assert shown == []
    assert describe_internal_error(raised(), True, shown.append) == f"{LINE}; the traceback is above"
    assert len(shown) == 1 and shown[0].startswith("Traceback") and shown[0].endswith("ZeroDivisionError: division by zero")


def parser_like_cosmos() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="cosmos")
    debug.add_debug_option(parser)
    commands = parser.add_subparsers(dest="command")
    run = commands.add_parser("run")
    run.add_argument("file")
    debug.add_debug_option(run)
    commands.add_parser("check").add_argument("file")  # a subcommand without its own --debug
    return parser


@pytest.mark.parametrize("argv, expected", [
    (["run", "p.cos"], False),
    (["--debug", "run", "p.cos"], True),  # not undone by the subcommand's default
    (["run", "p.cos", "--debug"], True),
    (["run", "--debug", "p.cos"], True),
    (["--debug", "check", "p.cos"], True),
    (["check", "p.cos"], False),
])
def test_debug_is_read_before_or_after_the_subcommand(argv, expected):
    assert debug.debug_requested(parser_like_cosmos().parse_args(argv)) is expected


def test_debug_has_help():
    assert "--debug" in parser_like_cosmos().format_help() and "traceback" in parser_like_cosmos().format_help()


class BrokenObserver:
    def tick(self, t_s, recorder):
        if t_s > 0.1:
            self.redraw()

    def redraw(self):
        raise KeyError("arm")


@pytest.fixture(scope="module")
def broken_run(tmp_path_factory):
    """A run a bug ended, recorded under a path with a space (the advice must quote it)."""
    path = tmp_path_factory.mktemp("debug") / "my runs" / "r.npz"
    path.parent.mkdir()
    result, _ = run_plan(compile_source("tool peg\nstart at qdown\nwait 1 s\n", "t.cos"), record=path,
                         observers=(BrokenObserver(),))
    assert result.traceback is not None and result.recording_path == str(path)
    return result, path


def test_a_runs_line_says_where_its_traceback_is(broken_run):
    result, path = broken_run
    shown = []
    text = outcome_line(result, False, shown.append)
    assert shown == []
    assert text.startswith("internal error (a bug in COSMOS): KeyError: 'arm'; the traceback is in the recording (")
    assert text.endswith("), or rerun with --debug") and "\n" not in text
    command = text[text.index("recording (") + len("recording (") : text.index(" prints it")]
    assert shlex.split(command) == ["cosmos", "traceback", str(path)]


def test_with_debug_a_runs_traceback_is_shown_before_its_line(broken_run):
    result, _ = broken_run
    shown = []
    text = outcome_line(result, True, shown.append)
    assert shown == [result.traceback.rstrip("\n")] and "in redraw" in shown[0]
    assert text == f"{result.message}; the traceback is above and in the recording"


def test_without_a_recording_the_advice_is_debug_alone():
    result = RunResult("t.cos", "failed", "internal error (a bug in COSMOS): KeyError: 'arm'", traceback="Traceback ...\n")
    assert outcome_line(result, False, print) == f"{result.message}; rerun with --debug to see the traceback"


def test_a_run_without_a_bug_keeps_its_message():
    result = RunResult("t.cos", "failed", "line 3: not reached: 20.0 mm and 0.9 deg from the target after 4.4 s")
    shown = []
    assert outcome_line(result, True, shown.append) == result.message and shown == []


def test_the_advertised_command_prints_the_recorded_traceback(broken_run):
    result, path = broken_run
    code = "import sys; sys.argv[0] = 'cosmos'; from cosmos_lang.cli.main import main; raise SystemExit(main())"
    done = subprocess.run([sys.executable, "-c", code, "traceback", str(path)], capture_output=True, text=True)
    assert (done.returncode, done.stdout, done.stderr) == (0, result.traceback, "")


def test_a_recording_without_an_internal_error_or_not_a_recording(tmp_path, capsys):
    path = tmp_path / "ok.npz"
    run_plan(compile_source("tool peg\nstart at qdown\nwait 10 ms\n", "t.cos"), record=path)
    assert debug.show_recorded_traceback(str(path)) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{path}: no internal error ended this run (success: done: ") and err.endswith(")\n")
    text = tmp_path / "notes.npz"
    text.write_text("not a recording")
    assert debug.show_recorded_traceback(str(text)) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{SHOW_TRACEBACK}: error: {text}") and "Traceback" not in err


# ---------------------------------------------------------------- wired into the commands


def test_a_bug_escaping_a_command_is_one_line_and_debug_shows_its_traceback(monkeypatch, capsys):
    from cosmos_lang.cli import info, main as cli

    monkeypatch.setattr(info, "run", lambda args: divide_by_zero())
    assert cli.main(["info"]) == debug.EXIT_INTERNAL_ERROR
    assert capsys.readouterr().err == f"cosmos info: {LINE}; rerun with --debug to see the traceback\n"
    for argv in (["info", "--debug"], ["--debug", "info"]):
        assert cli.main(argv) == debug.EXIT_INTERNAL_ERROR
        err = capsys.readouterr().err
        assert err.startswith("Traceback (most recent call last):") and "in divide_by_zero" in err
        assert err.splitlines()[-1] == f"cosmos info: {LINE}; the traceback is above"


def test_cosmos_run_says_where_a_runs_traceback_is_and_debug_prints_it(monkeypatch, tmp_path, capsys):
    import cosmos_lang.runtime.api as api
    from cosmos_lang.cli import main as cli

    real = api.run_plan
    monkeypatch.setattr(api, "run_plan", lambda plan, **kw: real(plan, **{**kw, "observers": (BrokenObserver(),)}))
    program = tmp_path / "p.cos"
    program.write_text("tool peg\nstart at qdown\nwait 1 s\n")
    record = tmp_path / "r.npz"
    assert cli.main(["run", str(program), "--record", str(record), "-q"]) == 1
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    assert f"FAILED: internal error (a bug in COSMOS): KeyError: 'arm'; the traceback is in the recording " \
           f"({SHOW_TRACEBACK} {record} prints it), or rerun with --debug" in " ".join(out.split())
    assert load_recording_traceback(record).endswith("KeyError: 'arm'\n")
    assert cli.main(["run", str(program), "--record", str(tmp_path / "r2.npz"), "-q", "--debug"]) == 1
    out, err = capsys.readouterr()
    assert err.startswith("Traceback (most recent call last):") and "in redraw" in err
    assert "the traceback is above and in the recording" in " ".join(out.split())


def load_recording_traceback(path) -> str:
    from cosmos_lang import load_recording

    return load_recording(path).meta["traceback"]


def test_a_bug_in_a_repl_command_is_one_line_and_the_session_goes_on(monkeypatch, tmp_path):
    from cosmos_lang.repl import loop
    from cosmos_lang.repl.state import ReplSession

    path = tmp_path / "start.cos"
    path.write_text("tool peg\nstart at qdown\n")
    session = ReplSession(path)
    monkeypatch.setattr(loop, "run_command", lambda *a: divide_by_zero())
    written = []
    failure = loop.handle(session, "where", written.append)
    assert written == [f"{LINE}; rerun with --debug to see the traceback"]
    assert failure.code == debug.EXIT_INTERNAL_ERROR
    written.clear()
    loop.handle(session, "where", written.append, debug=True)
    assert "in divide_by_zero" in written[0] and written[1] == f"{LINE}; the traceback is above"
