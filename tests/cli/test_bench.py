"""`cosmos bench` names a missed target; `--check` exits 1 on one; its files are written either way.

The timings themselves are not run here (they belong to `cosmos bench`): the suite is replaced by
rows whose `met` is known.
"""

from __future__ import annotations

import json

import pytest

from cosmos_lang.bench import suite
from cosmos_lang.bench.suite import BenchRow
from cosmos_lang.cli.main import main

MET = BenchRow("real-time factor of the 10 s task", 55.0, "sim s / wall s", None, ">= 40", True)
MISSED = BenchRow("one simulated ms, 3 obstacles and a force-controlled axis (press and slide)", 200.0, "us", 9.5,
                  "<= 8x mj_step", False)
UNTARGETED = BenchRow("bare mj_step of the same model (the unit)", 21.0, "us", 1.0)


@pytest.fixture()
def rows(monkeypatch):
    class Rows(list):
        asked: list

    chosen = Rows()
    asked = []

    def run_bench(repeats, robot=None, only=None):
        asked.append(robot)
        return list(chosen)

    monkeypatch.setattr(suite, "run_bench", run_bench)
    chosen.asked = asked
    return chosen


def test_a_missed_target_is_named_with_its_figure_and_fails_only_with_check(rows, tmp_path, capsys):
    rows += [UNTARGETED, MET, MISSED]
    assert main(["bench", "--check", "--json", str(tmp_path / "b.json")]) == 1
    out = capsys.readouterr().out
    assert ("target missed: one simulated ms, 3 obstacles and a force-controlled axis (press and slide): "
            "200 us (9.5x mj_step), target <= 8x mj_step") in out
    assert "1 target of 2 missed" in out
    assert [r["met"] for r in json.loads((tmp_path / "b.json").read_text())["rows"]] == [None, True, False]
    assert main(["bench"]) == 0  # a report: the miss is named, the exit is 0
    assert "1 target of 2 missed" in capsys.readouterr().out


def test_every_target_met_exits_0(rows, capsys):
    rows += [UNTARGETED, MET]
    assert main(["bench"]) == 0
    assert "1 target met" in capsys.readouterr().out


def test_an_unwritable_file_or_no_repeats_is_a_one_line_error(rows, tmp_path, capsys):
    rows += [MET]
    (tmp_path / "file").write_text("")
    assert main(["bench", "--markdown", str(tmp_path / "file" / "dir.md")]) == 2  # below a regular file
    captured = capsys.readouterr()
    assert captured.err.startswith("cosmos bench: error: --markdown") and "is a file, not a folder" in captured.err
    assert "Traceback" not in captured.err and "benchmarking" not in captured.out  # refused before the timing
    assert main(["bench", "--repeats", "0"]) == 2
    assert "--repeats must be at least 1" in capsys.readouterr().err


def test_robot_panda_benches_the_panda(rows, capsys):
    rows += [UNTARGETED, MET]
    assert main(["bench", "--robot", "panda"]) == 0
    assert main(["bench", "--robot", "puma560"]) == 0
    assert rows.asked == ["panda", None]  # the default arm: every row (None)


def test_only_picks_a_group_of_rows(rows, capsys):
    rows += [MET]
    assert main(["bench", "--only", "latency"]) == 0
    with pytest.raises(SystemExit) as usage:
        main(["bench", "--only", "nothing"])
    assert usage.value.code == 2 and "invalid choice" in capsys.readouterr().err


def test_the_latency_rows_divide_by_the_floor_they_name():
    """The rows themselves, small: every targeted row's ratio is its value over the floor row measured beside it."""
    from cosmos_lang.bench.latency_rows import big_program, check_rows
    from cosmos_lang.lang.api import compile_source

    assert len(compile_source(big_program(50), "big.cos").segments()) == 50  # every generated move is reachable
    measured = check_rows(1, statements=100)
    check, version, big, lark, growth = measured
    assert check.floor == "cosmos --version" and check.ratio == pytest.approx(check.value / version.value)
    assert big.floor == "Lark alone" and big.ratio == pytest.approx(big.value / lark.value)
    assert growth.met is not None and all(row.met is not None for row in (check, big))
