"""`cosmos check` and `cosmos compile`: exit codes, error format, JSON, every example program."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from cosmos_lang.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
PROGRAMS = sorted((ROOT / "programs").glob("*.cos"))


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_there_are_tutorial_programs_and_each_says_what_it_shows():
    assert len(PROGRAMS) >= 6
    for path in PROGRAMS:
        first = path.read_text().splitlines()[0]
        assert first.startswith("# ") and len(first) > 10, path.name


@pytest.mark.parametrize("path", PROGRAMS, ids=lambda p: p.name)
def test_every_example_program_checks_clean(capsys, path):
    code, out, err = run(capsys, "check", str(path))
    assert code == 0, err
    assert out.startswith(f"{path}: ok")


def test_errors_are_printed_with_location_caret_and_hint_and_exit_1(capsys, tmp_path):
    bad = tmp_path / "bad.cos"
    bad.write_text("const depth = 20 mm\nwait 2\nmove to trans(600 mm, 0 mm, deph)\n")
    code, out, err = run(capsys, "check", str(bad))
    assert code == 1 and out == ""
    lines = err.splitlines()
    assert lines[0] == f"{bad}:2:6: error: `wait` needs a duration (e.g. 2 s), got a bare number"
    assert lines[1:4] == ["    wait 2", "         ^", "  hint: write the unit: 2 s"]
    assert f"{bad}:3:29: error: unknown name 'deph'" in err and "did you mean 'depth'?" in err
    assert lines[-1] == f"{bad}: 2 errors"


def test_json_output_lists_every_file_and_error(capsys, tmp_path):
    bad = tmp_path / "bad.cos"
    bad.write_text("wait 2 mm\n")
    code, out, _ = run(capsys, "check", "--json", str(PROGRAMS[0]), str(bad))
    assert code == 1
    files = json.loads(out)["files"]
    assert files[0] == {"file": str(PROGRAMS[0]), "errors": []}
    [error] = files[1]["errors"]
    assert (error["line"], error["column"], error["end_column"]) == (1, 6, 10)
    assert "duration" in error["message"]


def test_a_missing_file_is_a_usage_error(capsys, tmp_path):
    code, _, err = run(capsys, "check", str(tmp_path / "none.cos"))
    assert code == 2 and "no such file" in err


def test_compile_prints_the_plan_listing_or_json(capsys, tmp_path):
    code, out, _ = run(capsys, "compile", str(PROGRAMS[0]))
    assert code == 0 and "motion segments" in out and " line " in out
    target = tmp_path / "plan.json"
    code, out, _ = run(capsys, "compile", str(PROGRAMS[0]), "--json", "-o", str(target))
    assert code == 0 and json.loads(target.read_text())["type"] == "Plan"


def test_compile_of_a_bad_program_exits_1(capsys, tmp_path):
    bad = tmp_path / "bad.cos"
    bad.write_text("move to\n")
    code, _, err = run(capsys, "compile", str(bad))
    assert code == 1 and "bad.cos:1:8: error: unexpected end of the file" in err


def test_the_installed_command_checks_without_a_traceback(tmp_path):
    bad = tmp_path / "bad.cos"
    bad.write_bytes(b"\xff\xfe garbage \x00")
    result = subprocess.run([sys.executable, "-m", "cosmos_lang.cli.main", "check", str(bad)], capture_output=True, text=True)
    assert result.returncode == 1 and "Traceback" not in result.stderr and "not UTF-8" in result.stderr


def test_compile_to_an_unwritable_place_is_one_line_exit_2(capsys, tmp_path):
    (tmp_path / "file").write_text("")
    for target, words in ((tmp_path / "file" / "plan.txt", "is a file, not a folder"), (tmp_path, "is a folder"),
                          (Path("/sys/plan.txt"), "cannot write in /sys")):
        code, out, err = run(capsys, "compile", str(PROGRAMS[0]), "-o", str(target))
        assert code == 2 and words in err and "Traceback" not in err and len(err.strip().splitlines()) <= 2, err
    assert not list(tmp_path.glob(".*.part"))


@pytest.mark.parametrize("argv", [["compile", "--json", str(PROGRAMS[0])], ["check", *map(str, PROGRAMS)]],
                         ids=["compile", "check"])
def test_a_reader_that_goes_away_stops_the_output_quietly(argv):
    # `cosmos ... | head`: the reading end is closed before the command writes a byte
    child = subprocess.Popen([sys.executable, "-m", "cosmos_lang.cli.main", *argv],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    child.stdout.close()
    err = child.stderr.read()
    assert child.wait(timeout=300) == 141, err  # 128 + SIGPIPE, as for any tool whose reader went away
    assert err == "", err  # no BrokenPipeError, no "Exception ignored"


def test_a_stray_argument_shows_the_subcommand_usage(capsys, tmp_path):
    with pytest.raises(SystemExit) as done:
        main(["compile", str(PROGRAMS[0]), str(PROGRAMS[1])])
    err = capsys.readouterr().err
    assert done.value.code == 2 and err.startswith("usage: cosmos compile ") and "unrecognized arguments" in err
    with pytest.raises(SystemExit):
        main(["--bogus", "check", str(PROGRAMS[0])])  # before the command it is the top level's
    assert capsys.readouterr().err.startswith("usage: cosmos [-h]")
