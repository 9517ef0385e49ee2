"""What a sweep's trials say: the success rate with its interval, the failure modes, each varied quantity's effect."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Iterable, Sequence

from cosmos_lang.sweeps.trial import TrialRow

Z_95 = 1.959963984540054  # the standard normal's 97.5 % quantile: a two-sided 95 % interval
EFFECT_BINS = 4  # a varied quantity's range is cut into this many bins of equal counts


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


def effect(name: str, values: Sequence[float], succeeded: Sequence[bool], bins: int = EFFECT_BINS) -> Effect | None:
    """The success rate per bin of `values` (None when the quantity did not vary)."""
    pairs = sorted(zip(values, succeeded))
    if len(pairs) < 2 or pairs[0][0] == pairs[-1][0]:
        return None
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
