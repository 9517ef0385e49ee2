"""`cosmos validate --robot panda` (validation/redundant_suite.py): its rows, and which of them hold.

Quick mode (2 step configurations). The rows that fail are named with the reason (measured): a row that starts
to pass must leave the list, and one that starts to fail is a regression.
"""

from __future__ import annotations

import pytest

from cosmos_lang.validation.redundant_suite import run_redundant_validation

NOT_YET = {  # the goal attraction stops behind the box (0.33 m short, a local minimum of the potentials; in the full run
    "goal behind a box obstacle (FIRAS on every link)",  # the composite too, 0.12 m short, without touching it)
}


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
