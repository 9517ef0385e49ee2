"""A sweep end to end on the ideal plant with a program whose table height varies (tests/sweeps/programs/touch.cos).

The probe aims 6 mm below the drawn table top and stops at 3 N: a trial succeeds exactly when the
table is less than about 6 mm low, which checks that each trial's draw reaches the simulation.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import cosmos_lang
from cosmos_lang.sweeps.store import CSV, REPORT, SUMMARY, TRIALS, SweepError, SweepFolder
from cosmos_lang.sweeps.trial import TrialOutcome

TOUCH = Path(__file__).parent / "programs" / "touch.cos"
N = 8


@pytest.fixture(scope="module")
def in_process(tmp_path_factory):
    return cosmos_lang.sweep(TOUCH, n=N, jobs=1, plant="ideal", out=tmp_path_factory.mktemp("sweeps") / "one")


def test_each_trial_meets_the_table_its_draw_placed(in_process):
    rows = in_process.rows
    assert sorted(rows) == list(range(N))
    lows = [r.values["table.z [mm]"] for r in rows.values()]
    assert min(lows) < -7 and max(lows) > -5  # the draws of seed 0 fall on both sides of the threshold
    for r in rows.values():
        z = r.values["table.z [mm]"]
        if z < -6.5:  # beyond the aim: the guarded move ends without touching, `expect touched` fails
            assert (r.outcome, r.line, r.reason) == (TrialOutcome.FAILED, 9, "expect"), r
        elif z > -5.5:
            assert r.succeeded, r


def test_the_summary_counts_the_rows_and_the_files_are_written(in_process):
    folder = in_process.folder
    summary = json.loads((folder / SUMMARY).read_text())
    rows = in_process.rows.values()
    successes = sum(r.succeeded for r in rows)
    assert summary["success"]["successes"] == successes and summary["success"]["trials"] == N and summary["complete"]
    assert summary["success"]["low_95"] <= successes / N <= summary["success"]["high_95"]
    modes = summary["failure_modes"]
    assert sum(m["count"] for m in modes) == N - successes
    assert all(Path(p).is_file() for m in modes for p in m["recordings"])
    assert [e["name"] for e in summary["effects"]] == ["table.z [mm]"]
    assert (folder / CSV).read_text().count("\n") == N + 1 and (folder / REPORT).stat().st_size > 1000


def test_worker_processes_give_the_same_rows_as_one_process(in_process, tmp_path):
    pooled = cosmos_lang.sweep(TOUCH, n=N, jobs=2, plant="ideal", out=tmp_path / "two")
    assert sorted(pooled.rows) == sorted(in_process.rows)
    for i, row in in_process.rows.items():
        assert pooled.rows[i].same_run(row), (pooled.rows[i], row)
    assert (pooled.folder / CSV).read_bytes() == (in_process.folder / CSV).read_bytes()


def test_a_stopped_sweep_resumes_with_no_trial_lost_or_run_twice(in_process, tmp_path):
    def stop_after_three(row, rows):
        if len(rows) == 3:
            raise KeyboardInterrupt

    first = cosmos_lang.sweep(TOUCH, n=N, jobs=1, plant="ideal", out=tmp_path / "s", on_row=stop_after_three)
    assert first.interrupted and len(first.rows) == 3 and not first.summary["complete"]
    second = cosmos_lang.sweep(resume=tmp_path / "s")
    assert second.complete
    lines = (tmp_path / "s" / TRIALS).read_text().splitlines()
    assert sorted(json.loads(line)["index"] for line in lines) == list(range(N))  # each trial once
    for i, row in in_process.rows.items():
        assert second.rows[i].same_run(row)


def test_a_trial_that_raises_is_a_fault_not_a_crashed_sweep(monkeypatch, tmp_path):
    import cosmos_lang.runtime.api as api

    real = api.run_plan

    def sometimes_broken(plan, **options):
        if options["as_built"].poses["table"].position_m[2] < 0.2275:  # the table more than 2.5 mm low
            raise RuntimeError("a bug")
        return real(plan, **options)

    monkeypatch.setattr(api, "run_plan", sometimes_broken)
    result = cosmos_lang.sweep(TOUCH, n=4, jobs=1, plant="ideal", out=tmp_path / "f")
    faults = [r for r in result.rows.values() if r.outcome == TrialOutcome.FAULT]
    assert len(result.rows) == 4 and faults
    assert all(r.reason == "internal error" and "RuntimeError: a bug" in r.detail for r in faults)
    assert all(r.values["table.z [mm]"] < -2.5 for r in faults)


def test_a_draw_the_program_does_not_compile_with_is_a_failed_trial(tmp_path):
    program = tmp_path / "far.cos"
    program.write_text("tool probe\nconst reach = 700 mm vary 400 mm\nmove to trans(reach, 0 mm, 400 mm) * rotx(180 deg) speed 100 mm/s\n")
    result = cosmos_lang.sweep(program, n=6, plant="ideal", out=tmp_path / "c")
    refused = [r for r in result.rows.values() if r.reason == "does not compile"]
    # a row holds each tolerance's deviation from the nominal: reach = 700 mm + it
    assert refused and all(r.line == 3 and abs(r.values["reach [mm]"]) > 250 for r in refused)
    assert any("cannot reach the target" in r.detail for r in refused)
    assert all(r.succeeded for r in result.rows.values() if abs(r.values["reach [mm]"]) < 150)


def test_nothing_to_vary_and_bad_options_are_refused(tmp_path):
    with pytest.raises(SweepError, match="nothing varies"):
        cosmos_lang.sweep(Path(__file__).parents[2] / "programs" / "01_first_move.cos", n=3, plant="ideal", out=tmp_path / "x")
    with pytest.raises(SweepError, match="at least one trial"):
        cosmos_lang.sweep(TOUCH, n=0, plant="ideal", out=tmp_path / "y")
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_a_changed_program_does_not_resume(tmp_path):
    program = tmp_path / "touch.cos"
    program.write_text(TOUCH.read_text())
    cosmos_lang.sweep(program, n=1, plant="ideal", out=tmp_path / "s")
    program.write_text(TOUCH.read_text().replace("vary z 10 mm", "vary z 9 mm"))
    folder = SweepFolder.open(tmp_path / "s")
    with pytest.raises(SweepError, match="has changed since the sweep started"):
        cosmos_lang.sweep(resume=folder.path)
