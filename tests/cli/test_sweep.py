"""`cosmos sweep` as a user runs it: a sweep, an interrupted one resumed, a rerun, misuse."""

from __future__ import annotations

import json
import signal
from pathlib import Path

from cosmos_lang.cli.main import main

TOUCH = Path(__file__).parents[1] / "sweeps" / "programs" / "touch.cos"


def _indices(folder: Path) -> list[int]:
    return [json.loads(line)["index"] for line in (folder / "trials.jsonl").read_text().splitlines()]


def test_a_sweep_reports_its_success_rate_and_its_failure_modes(tmp_path, capsys):
    assert main(["sweep", str(TOUCH), "-n", "6", "--plant", "ideal", "--jobs", "1", "--out", str(tmp_path / "s")]) == 0
    out = capsys.readouterr().out
    assert "success: " in out and "(95 %: " in out and "of 6 trials" in out
    assert "x line 9: expect" in out  # the draws of seed 0 leave the table out of reach once
    assert sorted(_indices(tmp_path / "s")) == list(range(6))
    # a rerun of a trial is the same run, bit for bit
    assert main(["sweep", "--rerun", str(tmp_path / "s"), "3"]) == 0
    assert "the same run as in the sweep" in capsys.readouterr().out
    assert (tmp_path / "s" / "reruns" / "trial-00003.npz").is_file()


def test_ctrl_c_stops_a_sweep_and_resume_runs_exactly_the_rest(tmp_path, cosmos_child):
    out = tmp_path / "s"
    child = cosmos_child("sweep", TOUCH, "-n", "40", "--plant", "ideal", "--jobs", "2", "--out", out)
    child.wait_for(r"^trial \d+ \(seed \d+\)")
    child.send_signal(signal.SIGINT)
    code, _, err = child.finish()
    assert code == 130, err
    assert f"cosmos sweep --resume {out}" in err
    done = _indices(out)
    assert 1 <= len(done) < 40 and len(set(done)) == len(done)
    assert not list((out / "failures").glob(".pending-*")) if (out / "failures").exists() else True
    resumed = cosmos_child("sweep", "--resume", out, "--jobs", "2")
    code, stdout, err = resumed.finish()
    assert code == 0, err
    assert f"{len(done)} done before" in err
    assert sorted(_indices(out)) == list(range(40))  # none lost, none twice
    assert json.loads((out / "summary.json").read_text())["complete"]


def test_misuse_is_one_clear_line(tmp_path, capsys):
    assert main(["sweep"]) == 2
    assert "give a program to sweep" in capsys.readouterr().err
    (tmp_path / "notes").mkdir()
    assert main(["sweep", "--resume", str(tmp_path / "notes")]) == 2
    assert "not a sweep's folder" in capsys.readouterr().err
    assert main(["sweep", str(TOUCH), "--plant", "ideal", "--jobs", "0", "--out", str(tmp_path / "z")]) == 2
    assert "--jobs must be >= 1" in capsys.readouterr().err and not (tmp_path / "z").exists()
    assert main(["sweep", str(Path(__file__).parents[2] / "programs" / "01_first_move.cos"), "--plant", "ideal"]) == 2
    assert "nothing varies" in capsys.readouterr().err
