"""Success rates and their Wilson intervals, failure modes, effects (cosmos_lang/sweeps/stats.py)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from cosmos_lang.sweeps.stats import Z_95, boundaries, boundary, effect, failure_modes, wilson
from cosmos_lang.sweeps.trial import TrialOutcome, TrialRow


@given(st.integers(1, 5000).flatmap(lambda n: st.tuples(st.integers(0, n), st.just(n))))
def test_wilson_bounds_solve_the_score_equation(kn):
    """Wilson's bounds are the p where the observed rate is z standard errors (at p) away: (k/n - p)^2 = z^2 p (1-p) / n."""
    k, n = kn
    r = wilson(k, n)
    assert 0.0 <= r.low <= k / n <= r.high <= 1.0
    for p in (r.low, r.high):
        if p in (0.0, 1.0) and (k in (0, n)):
            continue  # at k = 0 (k = n) the lower (upper) bound is 0 (1) exactly, a root too
        assert (k / n - p) ** 2 == pytest.approx(Z_95**2 * p * (1 - p) / n, rel=1e-9, abs=1e-15)


def test_wilson_at_published_values():
    # Brown, Cai and DasGupta (2001), and any table of the Wilson interval: 0 of 10 -> [0, 0.2775]; 5 of 10 -> [0.2366, 0.7634]
    assert wilson(0, 10).high == pytest.approx(0.27753, abs=5e-5) and wilson(0, 10).low == 0.0
    assert (wilson(5, 10).low, wilson(5, 10).high) == pytest.approx((0.23659, 0.76341), abs=5e-5)
    assert wilson(10, 10).high == 1.0
    assert math.isnan(wilson(0, 0).low) and wilson(0, 0).describe() == "no trials yet"
    with pytest.raises(ValueError):
        wilson(3, 2)


def _row(i, ok, line=None, reason="", **values):
    return TrialRow(i, i, TrialOutcome.SUCCESS if ok else TrialOutcome.FAILED, line, reason, values=values)


def test_failure_modes_group_by_line_and_reason_most_frequent_first():
    rows = [_row(0, True), _row(1, False, 20, "expect"), _row(2, False, 35, "stop"), _row(3, False, 35, "stop"),
            _row(4, False, 20, "guard"), _row(5, False, 35, "stop")]
    modes = failure_modes(rows, keep=2)
    assert [(m.line, m.reason, m.count) for m in modes] == [(35, "stop", 3), (20, "expect", 1), (20, "guard", 1)]
    assert modes[0].first_trials == (2, 3)


def test_an_effect_bins_equal_counts_and_finds_a_threshold():
    values = [i / 10 for i in range(40)]  # 0 .. 3.9
    ok = [v < 2.0 for v in values]
    e = effect("x", values, ok, bins=4)
    assert [r.trials for r in e.rates] == [10, 10, 10, 10]
    assert [r.rate for r in e.rates] == [1.0, 1.0, 0.0, 0.0] and e.spread == 1.0
    assert e.edges[0] == 0.0 and e.edges[-1] == 3.9
    assert effect("constant", [1.0] * 5, [True] * 5) is None


def test_a_boundary_is_the_cut_that_best_splits_success_from_failure():
    values = [-9.5 + 0.5 * k for k in range(30)]  # -9.5 .. 5
    ok = [v > -6.2 for v in values]
    b = boundary("table.z [mm]", values, ok)
    assert (b.cut, b.success_side, b.balanced_accuracy, b.separated) == (-6.25, "above", 1.0, True)
    assert (b.above.successes, b.above.trials, b.below.successes, b.below.trials) == (23, 23, 0, 7)
    assert "table.z [mm] > -6.25" in b.describe() and "chance" not in b.describe()
    # a quantity unrelated to the outcome: the best cut is hardly better than the commoner outcome, and flagged as chance
    noise = boundary("noise", [float(k) for k in range(20)], [k % 2 == 0 for k in range(20)])
    assert noise is None or (not noise.separated and "may be chance" in noise.describe())
    assert boundary("noise", [float(k) for k in range(8)], [True] * 4 + [False] * 4) is None  # too few for 5 a side
    # a rare success counts: 8 of 80 succeed, all at small values (accuracy alone would say "always fails")
    rare = boundary("d", [float(k) for k in range(80)], [k < 8 for k in range(80)])
    assert rare.success_side == "below" and rare.cut == 7.5 and rare.below.rate == 1.0 and rare.above.rate == 0.0


def test_a_tolerance_is_also_judged_by_its_size():
    rows = [_row(i, abs(d) < 1.0, None if abs(d) < 1.0 else 20, "stop", **{"block.x [mm]": d})
            for i, d in enumerate([-2.9, -2.5, -2.0, -1.7, -1.4, -0.8, -0.6, -0.3, 0.1, 0.2, 0.5, 0.7, 1.3, 1.6, 1.9, 2.2, 2.5, 2.8])]
    best = boundaries(rows)[0]
    assert best.name == "|block.x [mm]|" and best.success_side == "below" and best.balanced_accuracy == 1.0
    assert 0.7 < best.cut < 1.3
