"""The summary `cosmos run` prints: whole statements, counted nouns, each reading once."""

from __future__ import annotations

from rich.console import Console

from cosmos_lang import compile_source
from cosmos_lang.cli.main import main
from cosmos_lang.cli.summary import render_summary
from cosmos_lang.runtime.api import run_plan

PROGRAM = """\
tool probe
start at qdown
frame over = trans(550 mm, -150 mm, 300 mm) * rotx(180 deg)
move to over speed 150 mm/s        # one line
move by trans(0 mm, 0 mm, 20 mm) in tool speed 20 mm/s   # a comment that is not shown
    until force z in tool > 3 N as touched
expect position z in world < 400 mm
    and position z in world > 200 mm
"""


def text_of(renderable) -> str:
    console = Console(width=400, record=True, markup=False, highlight=False)
    console.print(renderable)
    return console.export_text()


def test_a_multi_line_statement_is_carried_whole_by_the_result_its_json_and_the_summary():
    result, recording = run_plan(compile_source(PROGRAM, "t.cos"))
    whole = "move by trans(0 mm, 0 mm, 20 mm) in tool speed 20 mm/s until force z in tool > 3 N as touched"
    assert [s.statement for s in result.segments] == ["move to over speed 150 mm/s", whole]
    assert [e.text for e in result.expectations] == ["expect position z in world < 400 mm and position z in world > 200 mm"]
    assert recording.meta["summary"]["segments"][1]["statement"] == whole  # --json and the meta: the same words
    text = text_of(render_summary(result))
    assert whole in text and result.expectations[0].text in text and "comment" not in text


def test_the_end_message_counts_in_the_singular_and_the_measured_column_says_each_reading_once(tmp_path):
    plan = compile_source("tool probe\nstart at qdown\nwait 0.05 s\nexpect force z in tool > -1 N and force z in tool < 1 N\n",
                          "t.cos")
    result, _ = run_plan(plan)
    assert result.ok and result.message == "done: 1 segment, 1 expectation met"
    (expectation,) = result.expectations
    assert expectation.observed.count("force z") == 1, expectation.observed
    assert expectation.observed in text_of(render_summary(result))


def test_cosmos_run_shows_a_multi_line_statement_whole(capsys, tmp_path):
    program = tmp_path / "ml.cos"
    program.write_text("tool peg\nstart at qdown\nwait until contact   # nothing to touch\n    or timeout 0.05 s as clear\n")
    assert main(["run", str(program), "--no-record"]) == 0
    assert "wait until contact or timeout 0.05 s as clear" in capsys.readouterr().out
