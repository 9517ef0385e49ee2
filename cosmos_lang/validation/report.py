"""Validation rows: a claim, its measured figures, their thresholds, pass or fail."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from datetime import datetime, timezone

from cosmos_lang.platform_info import describe_machine


@dataclass(frozen=True)
class Measure:
    """One measured figure and, if it is a requirement, its bound (`value <= limit` or `value >= at_least`)."""

    name: str
    value: float
    unit: str = ""
    limit: float | None = None  # None: reported for comparison, not required
    at_least: float | None = None

    @property
    def passed(self) -> bool | None:
        if self.limit is None and self.at_least is None:
            return None
        ok = math.isfinite(self.value)
        if self.limit is not None:
            ok = ok and self.value <= self.limit
        if self.at_least is not None:
            ok = ok and self.value >= self.at_least
        return bool(ok)

    def text(self) -> str:
        return f"{self.name} {_number(self.value)}{(' ' + self.unit) if self.unit else ''}".strip()

    def bound(self) -> str:
        unit = f" {self.unit}" if self.unit else ""
        if self.at_least is not None:
            return f"{self.name} >= {_number(self.at_least)}{unit}"
        if self.limit is None:
            return "-"
        return f"{self.name} <= {_number(self.limit)}{unit}"


@dataclass(frozen=True)
class Row:
    section: str
    claim: str
    measures: tuple[Measure, ...]
    note: str = ""

    @property
    def passed(self) -> bool | None:
        """True if every required figure holds, None if nothing here is required."""
        verdicts = [m.passed for m in self.measures if m.passed is not None]
        return None if not verdicts else all(verdicts)


@dataclass(frozen=True)
class Report:
    rows: tuple[Row, ...]
    mode: str  # "full" or "quick"
    wall_time_s: float
    plant: str = "ideal"  # the plant the experiments ran on (docs/plant.md), with its seed when not the ideal one
    measured_at: str = field(default_factory=lambda: datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"))
    machine: str = field(default_factory=describe_machine)

    @property
    def passed(self) -> bool:
        return all(row.passed is not False for row in self.rows)

    def to_json(self) -> str:
        data = asdict(self)
        for row, raw in zip(self.rows, data["rows"]):
            raw["passed"] = row.passed
            for measure, raw_measure in zip(row.measures, raw["measures"]):
                raw_measure["passed"] = measure.passed
        data["passed"] = self.passed
        return json.dumps(data, indent=2)


    def to_markdown(self) -> str:
        lines = [
            f"Measured {self.measured_at} on {self.machine} ({self.mode} run, {self.wall_time_s:.0f} s, plant: {self.plant}).",
            "",
            "| section | claim | figure | threshold | result |",
            "|---|---|---|---|---|",
        ]
        for row in self.rows:
            claim = row.claim + (f" ({row.note})" if row.note else "")
            figures = "<br>".join(m.text() for m in row.measures)
            bounds = "<br>".join(m.bound() for m in row.measures)
            verdict = {True: "pass", False: "**FAIL**", None: "info"}[row.passed]
            lines.append(_table_row(row.section, claim, figures, bounds, verdict))
        return "\n".join(lines) + "\n"


def side_by_side_markdown(report: Report, beside: Report) -> str:
    """`report`'s table with `beside`'s figures and verdicts next to its own (rows matched by section and claim)."""
    others = {(row.section, row.claim): row for row in beside.rows}
    verdict = {True: "pass", False: "**FAIL**", None: "info"}
    lines = [
        f"Measured {report.measured_at} on {report.machine} ({report.mode} runs, {report.wall_time_s:.0f} s and "
        f"{beside.wall_time_s:.0f} s).",
        "",
        f"| section | claim | {report.plant} | {beside.plant} | threshold | {report.plant} | {beside.plant} |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in report.rows:
        other = others.get((row.section, row.claim))
        claim = row.claim + (f" ({row.note})" if row.note else "")
        figures = "<br>".join(m.text() for m in row.measures)
        other_figures = "<br>".join(m.text() for m in other.measures) if other else "-"
        bounds = "<br>".join(m.bound() for m in row.measures)
        lines.append(
            _table_row(row.section, claim, figures, other_figures, bounds, verdict[row.passed], verdict[other.passed] if other else "-")
        )
    return "\n".join(lines) + "\n"


def _table_row(*cells: str) -> str:
    """A Markdown table row; a `|` inside a cell (`max |error|`) is escaped, or it would end the cell."""
    return "| " + " | ".join(cell.replace("|", "\\|") for cell in cells) + " |"


def _number(value: float) -> str:
    if not math.isfinite(value):
        return str(value)
    if value == int(value) and abs(value) < 1e6:
        return str(int(value))
    return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"
