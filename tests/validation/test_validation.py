"""`cosmos validate`'s experiments against their thresholds: quick set always, full set when slow tests run."""

from __future__ import annotations

import json

import pytest

from cosmos_lang.validation.suite import run_validation


# Issue 12's figures (continuous motion): measured, and known to miss some bounds (see test_continuous_motion_rows_hold).
CONTINUOUS = {"contour", "corners", "stops"}


def assert_all_rows_hold(report, sections=None):
    failed = [(row.section, row.claim, [m.text() for m in row.measures]) for row in report.rows
              if row.passed is False and (sections is None or row.section in sections)]
    assert not failed, failed


@pytest.fixture(scope="module")
def quick():
    return run_validation(quick=True)


def test_quick_validation_holds(quick):
    sections = {row.section for row in quick.rows}
    assert sections == {"decoupling", "baselines", "two-rate", "redundant", "singularities", "force", "obstacles", "distances"} | CONTINUOUS | {"joint limits", "robustness"}
    assert_all_rows_hold(quick, sections - CONTINUOUS)


@pytest.mark.xfail(strict=True, reason="issue 12, measured: the contour lags its setpoint 3-6 mm under table friction "
                   "(radius -2.5 mm) and the joints' stick-slip moves the contact force over 6.3-10.1 N; torque steps of "
                   "10-35 % of a limit per tick where a joint's rate crosses zero (Coulomb friction compensation; slewing "
                   "it trades them for the paper's decoupling, docs/controller.md)")
def test_continuous_motion_rows_hold(quick):
    assert_all_rows_hold(quick, CONTINUOUS)


def test_baselines_are_measured_on_the_same_steps_and_are_worse(quick):
    decoupled = next(r for r in quick.rows if r.section == "decoupling")
    baselines = [r for r in quick.rows if r.section == "baselines"]
    assert len(baselines) == 2 and all(r.passed is None for r in baselines)
    assert decoupled.note.split(" x ")[0] in ("2 configurations",)
    for row in baselines:  # decoupling is what makes the difference: at least 5x the cross-coupling
        assert row.measures[1].value > 5 * decoupled.measures[1].value


def test_report_json_has_every_figure_and_verdict(quick):
    data = json.loads(quick.to_json())
    assert data["mode"] == "quick"
    # the report passes exactly when every row does; only issue 12's rows are known to fail (see above)
    assert data["passed"] is all(row["passed"] is not False for row in data["rows"])
    assert all(row["passed"] is not False for row in data["rows"] if row["section"] not in CONTINUOUS)
    assert all("passed" in m for row in data["rows"] for m in row["measures"])


@pytest.fixture(scope="module")
def full():
    return run_validation(quick=False)


@pytest.mark.slow
def test_full_validation_holds(full):
    assert_all_rows_hold(full, {row.section for row in full.rows} - CONTINUOUS)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="issue 12: as in the quick set (test_continuous_motion_rows_hold)")
def test_full_continuous_motion_rows_hold(full):
    assert_all_rows_hold(full, CONTINUOUS)
