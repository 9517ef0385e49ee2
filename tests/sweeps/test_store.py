"""A sweep's folder: settings, the append-only trials file, torn lines, refusals (cosmos_lang/sweeps/store.py)."""

from __future__ import annotations

import json

import pytest

from cosmos_lang.sweeps.store import TRIALS, SweepError, SweepFolder, SweepSettings
from cosmos_lang.sweeps.trial import TrialOutcome, TrialRow, trial_seed

SETTINGS = SweepSettings("/p.cos", "d" * 64, 10, 0, "realistic", "auto", "auto", 3)


def test_rows_come_back_as_written(tmp_path):
    folder = SweepFolder.create(tmp_path / "s", SETTINGS)
    rows = [TrialRow(i, trial_seed(0, i), TrialOutcome.FAILED if i % 2 else TrialOutcome.SUCCESS, 7 if i % 2 else None,
                     "expect" if i % 2 else "", expects=({"line": 7, "text": "expect a", "passed": False, "observed": "x"},),
                     values={"block.x [mm]": 0.1 * i}, simulated_s=1.5, wall_s=0.2) for i in range(4)]
    for row in rows:
        folder.append(row)
    again = SweepFolder.open(tmp_path / "s")
    assert again.settings == SETTINGS
    assert again.rows() == {r.index: r for r in rows}


def test_a_torn_last_line_is_no_trial_and_is_cut_off(tmp_path):
    folder = SweepFolder.create(tmp_path / "s", SETTINGS)
    folder.append(TrialRow(0, 1, TrialOutcome.SUCCESS))
    with open(tmp_path / "s" / TRIALS, "ab") as f:
        f.write(b'{"index": 1, "seed"')  # a crash in mid-write
    assert list(folder.rows()) == [0]
    folder.append(TrialRow(1, 2, TrialOutcome.SUCCESS))
    assert list(folder.rows()) == [0, 1]
    assert all(json.loads(line) for line in (tmp_path / "s" / TRIALS).read_text().splitlines())


def test_a_sweep_never_writes_into_a_folder_that_holds_something(tmp_path):
    (tmp_path / "taken").mkdir()
    (tmp_path / "taken" / "notes.txt").write_text("mine")
    with pytest.raises(SweepError, match="not empty") as error:
        SweepFolder.create(tmp_path / "taken", SETTINGS)
    assert "--resume" in error.value.hint
    with pytest.raises(SweepError, match="not a sweep's folder"):
        SweepFolder.open(tmp_path / "taken")


def test_trial_seeds_depend_on_the_sweep_seed_and_the_index_only():
    seeds = {trial_seed(s, i) for s in range(3) for i in range(100)}
    assert len(seeds) == 300  # distinct
    assert trial_seed(2, 17) == trial_seed(2, 17)
    with pytest.raises(ValueError):
        trial_seed(-1, 0)
