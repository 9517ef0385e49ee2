"""`cosmos validate --robot panda` (validation/redundant_suite.py, the experiments of validation/redundant_arm.py):
its rows, which of them hold, and the comparisons the rows report beside their figures.

Quick mode (2 step configurations). The rows' bounds are issue 15's where it gives one, else the PUMA's (the
rows' thresholds). The rows that fail are named with the reason (measured): a row that starts to pass must
leave the list, and one that starts to fail is a regression.
"""

from __future__ import annotations

import pytest

from cosmos_lang.validation.redundant_suite import run_redundant_validation

NOT_YET: set[str] = set()  # every row holds (the full run's too: `cosmos validate --robot panda`)


@pytest.fixture(scope="module")
def report():
    return run_redundant_validation(quick=True)


def test_every_section_is_there(report):
    assert {row.section for row in report.rows} == {"decoupling", "null space", "force", "obstacles", "singularities"}
    assert report.plant == "ideal, Franka Emika Panda" and report.mode == "quick"


def test_the_rows_that_hold_and_those_that_do_not_yet(report):
    failing = {row.claim for row in report.rows if row.passed is False}
    assert failing == NOT_YET, failing
    assert len(report.rows) == 18
    assert all(row.passed is not None for row in report.rows)  # every row has a bound


def test_the_cli_runs_it_and_refuses_another_plant(capsys):
    from cosmos_lang.cli.main import main

    assert main(["validate", "--robot", "panda", "--plant", "realistic"]) == 2
    assert "run on the ideal plant" in capsys.readouterr().err


def measure(report, claim_start: str, name: str) -> float:
    """The value of the measure `name` in the row whose claim starts with `claim_start`."""
    row = next(r for r in report.rows if r.claim.startswith(claim_start))
    return next(m.value for m in row.measures if m.name == name)


def test_the_experiments_show_what_they_claim(report):
    """Each scenario does what it is built to: the plain posture task drives joint 1 into its limit (measured 1.2 deg
    past, the tool 7.9 mm off), the unsensed push moves the tool without the observer (0.89 deg), the links repelled
    through the task leave the tool 27 mm off program 12's line (0.02 mm through the null space)."""
    assert measure(report, "a posture task pulling joint 1", "without the potential: closest to a limit") < 0.5
    assert measure(report, "the elbow pushed", "without the observer: tool") > 0.2
    assert measure(report, "the tool straight along 500 mm", "links repelled through the task: tool off its line") > 10.0
    assert measure(report, "the elbow pushed", "joints swing") > 5.0  # the push does swing the elbow
    # FIRAS alone stops in front of the box's face (a local minimum, measured 0.33 m short); the circulation goes round
    assert measure(report, "goal behind a box", "FIRAS alone (no circulation): goal error") > 100.0
