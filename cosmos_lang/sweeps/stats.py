"""What a sweep's trials say: the success rate with its interval, the failure modes, each varied quantity's effect."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Iterable, Sequence

from cosmos_lang.sweeps.trial import TrialRow

Z_95 = 1.959963984540054  # the standard normal's 97.5 % quantile: a two-sided 95 % interval
EFFECT_BINS = (4, 10)  # a varied quantity's range is cut into bins of equal counts: N // 25 of them, within these


@dataclass(frozen=True)
class Rate:
    """k successes of n, with the Wilson score interval at 95 % (Wilson, JASA 1927; Brown, Cai and DasGupta,
    "Interval estimation for a binomial proportion", Statistical Science 2001: it keeps its coverage near 0 and 1,
    where the normal approximation's interval collapses)."""

    successes: int
    trials: int
    low: float
    high: float

    @property
    def rate(self) -> float:
        return self.successes / self.trials if self.trials else math.nan

    def to_dict(self) -> dict:
        return {"successes": self.successes, "trials": self.trials, "rate": self.rate, "low_95": self.low, "high_95": self.high}

    def describe(self) -> str:
        """`12/20 = 60.0 % (95 %: 38.7-78.1 %)`."""
        if not self.trials:
            return "no trials yet"
        return f"{self.successes}/{self.trials} = {100 * self.rate:.1f} % (95 %: {100 * self.low:.1f}-{100 * self.high:.1f} %)"


def wilson(successes: int, trials: int, z: float = Z_95) -> Rate:
    """The rate of `successes` in `trials` and its Wilson score interval (nan bounds for no trials)."""
    if not 0 <= successes <= trials:
        raise ValueError(f"need 0 <= successes <= trials, got {successes} of {trials}")
    if trials == 0:
        return Rate(0, 0, math.nan, math.nan)
    p, n, z2 = successes / trials, trials, z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    # at k = 0 or k = n the bound is 0 or 1 exactly; rounding must not put it a hair beyond
    return Rate(successes, trials, 0.0 if successes == 0 else max(0.0, centre - half),
                1.0 if successes == trials else min(1.0, centre + half))


@dataclass(frozen=True)
class FailureMode:
    """The failed trials that ended at one source line for one reason."""

    line: int | None
    reason: str
    count: int
    first_trials: tuple[int, ...]  # the indices of the first few, in index order

    def to_dict(self) -> dict:
        return {"line": self.line, "reason": self.reason, "count": self.count, "first_trials": list(self.first_trials)}

    def describe(self) -> str:
        where = f"line {self.line}" if self.line is not None else "no line"
        return f"{where}: {self.reason}"


def failure_modes(rows: Iterable[TrialRow], keep: int = 5) -> list[FailureMode]:
    """The failed rows grouped by (line, reason), the most frequent first (ties: the earlier line)."""
    groups: dict[tuple[int | None, str], list[int]] = {}
    for row in sorted(rows, key=lambda r: r.index):
        if not row.succeeded:
            groups.setdefault(row.mode, []).append(row.index)
    ordered = sorted(groups.items(), key=lambda item: (-len(item[1]), item[0][0] if item[0][0] is not None else -1, item[0][1]))
    return [FailureMode(line, reason, len(indices), tuple(indices[:keep])) for (line, reason), indices in ordered]


@dataclass(frozen=True)
class Effect:
    """A varied quantity's effect on success: the success rate in bins of its value (equal counts per bin)."""

    name: str
    edges: tuple[float, ...]  # bin i is [edges[i], edges[i + 1]] (the last bin closed)
    rates: tuple[Rate, ...]

    @property
    def spread(self) -> float:
        """The largest difference of the bins' success rates: how much the quantity seems to matter."""
        known = [r.rate for r in self.rates if r.trials]
        return max(known) - min(known) if known else 0.0

    def to_dict(self) -> dict:
        return {"name": self.name, "edges": list(self.edges), "bins": [r.to_dict() for r in self.rates], "spread": self.spread}


def effect(name: str, values: Sequence[float], succeeded: Sequence[bool], bins: int | None = None) -> Effect | None:
    """The success rate per bin of `values` (None when the quantity did not vary); `bins` by default N // 25
    within EFFECT_BINS."""
    pairs = sorted(zip(values, succeeded))
    if len(pairs) < 2 or pairs[0][0] == pairs[-1][0]:
        return None
    if bins is None:
        bins = max(EFFECT_BINS[0], min(EFFECT_BINS[1], len(pairs) // 25))
    bins = max(1, min(bins, len(pairs) // 2))
    cuts = [round(i * len(pairs) / bins) for i in range(bins + 1)]
    edges, rates = [pairs[0][0]], []
    for a, b in zip(cuts, cuts[1:]):
        chunk = pairs[a:b]
        edges.append(chunk[-1][0])
        rates.append(wilson(sum(ok for _, ok in chunk), len(chunk)))
    return Effect(name, tuple(float(e) for e in edges), tuple(rates))


def effects(rows: Sequence[TrialRow]) -> list[Effect]:
    """Every varied quantity's effect, the largest spread first."""
    names = Counter(name for row in rows for name in row.values)
    found = []
    for name in sorted(names):
        pairs = [(row.values[name], row.succeeded) for row in rows if name in row.values]
        e = effect(name, [v for v, _ in pairs], [ok for _, ok in pairs])
        if e is not None:
            found.append(e)
    return sorted(found, key=lambda e: -e.spread)


@dataclass(frozen=True)
class Boundary:
    """The one cut of a quantity that best tells success from failure: success on one side (a decision stump,
    the one-split tree of Breiman et al., "Classification and Regression Trees", 1984), chosen by balanced
    accuracy (the mean of the rule's rates on successes and on failures, Youden's J + 1/2) so that a rare
    outcome counts as much as a common one; with each side's success rate."""

    name: str
    cut: float  # halfway between the two trials it falls between
    success_side: str  # "below" or "above"
    balanced_accuracy: float  # (successes on the success side / successes + failures beyond / failures) / 2
    below: Rate
    above: Rate

    @property
    def separated(self) -> bool:
        """Whether the two sides' 95 % intervals do not overlap: the cut is not a chance of the draw."""
        return self.below.high < self.above.low or self.above.high < self.below.low

    def to_dict(self) -> dict:
        return {"name": self.name, "cut": self.cut, "success_side": self.success_side,
                "balanced_accuracy": self.balanced_accuracy, "separated": self.separated,
                "below": self.below.to_dict(), "above": self.above.to_dict()}

    def describe(self) -> str:
        side = "<" if self.success_side == "below" else ">"
        inside, outside = (self.below, self.above) if self.success_side == "below" else (self.above, self.below)
        chance = "" if self.separated else "; the two rates' intervals overlap: it may be chance"
        return f"{self.name} {side} {self.cut:.3g}: success {inside.describe()} there, {outside.describe()} beyond{chance}"


MIN_SIDE = 5  # trials on each side of a cut, at least (and a tenth of them): a cut past the last few is chance


def boundary(name: str, values: Sequence[float], succeeded: Sequence[bool]) -> Boundary | None:
    """The cut of `values` whose rule "success below" or "success above" has the best balanced accuracy, with at
    least MIN_SIDE trials (and a tenth) on each side (None: no such cut, or only one outcome)."""
    pairs = sorted(zip(values, succeeded))
    n = len(pairs)
    side_min = max(MIN_SIDE, n // 10)
    total_ok = sum(ok for _, ok in pairs)
    total_bad = n - total_ok
    if n < 2 * side_min or pairs[0][0] == pairs[-1][0] or total_ok == 0 or total_bad == 0:
        return None
    best = None
    ok_below = 0
    for k in range(1, n):
        ok_below += pairs[k - 1][1]
        if pairs[k - 1][0] == pairs[k][0] or not side_min <= k <= n - side_min:
            continue  # a cut between equal values is no cut; one past the last few, chance
        bad_below, ok_above = k - ok_below, total_ok - ok_below
        bad_above = total_bad - bad_below
        for score, side in (((ok_below / total_ok + bad_above / total_bad) / 2, "below"),
                            ((ok_above / total_ok + bad_below / total_bad) / 2, "above")):
            if best is None or score > best[0]:
                best = (score, side, k, ok_below)
    if best is None or best[0] <= 0.5:
        return None
    score, side, k, ok_below = best
    cut = (pairs[k - 1][0] + pairs[k][0]) / 2
    return Boundary(name, float(cut), side, score, wilson(ok_below, k), wilson(total_ok - ok_below, n - k))


def boundaries(rows: Sequence[TrialRow]) -> list[Boundary]:
    """Each varied quantity's best cut, and a tolerance's (a deviation, centred on 0) by its size too; the most
    telling first. Plant quantities (`plant.*`) are taken as they are."""
    found = []
    names = sorted({name for row in rows for name in row.values})
    for name in names:
        pairs = [(row.values[name], row.succeeded) for row in rows if name in row.values]
        forms = [(name, [v for v, _ in pairs])]
        if not name.startswith("plant."):
            forms.append((f"|{name}|", [abs(v) for v, _ in pairs]))
        for label, values in forms:
            b = boundary(label, values, [ok for _, ok in pairs])
            if b is not None:
                found.append(b)
    return sorted(found, key=lambda b: (not b.separated, -b.balanced_accuracy))
