"""`cosmos bench` exits 1 when a target is missed and names it; its files are written either way.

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

    def run_bench(repeats, robot=None):
        asked.append(robot)
        return list(chosen)

    monkeypatch.setattr(suite, "run_bench", run_bench)
    chosen.asked = asked
    return chosen


def test_a_missed_target_exits_1_and_is_named_with_its_figure(rows, tmp_path, capsys):
    rows += [UNTARGETED, MET, MISSED]
    assert main(["bench", "--json", str(tmp_path / "b.json")]) == 1
    out = capsys.readouterr().out
    assert ("target missed: one simulated ms, 3 obstacles and a force-controlled axis (press and slide): "
            "200 us (9.50x mj_step), target <= 8x mj_step") in out
    assert "1 target of 2 missed" in out
    assert [r["met"] for r in json.loads((tmp_path / "b.json").read_text())["rows"]] == [None, True, False]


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
