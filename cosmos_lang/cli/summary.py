"""The table `cosmos run` ends with: segments, expectations, totals."""

from __future__ import annotations

import math
from dataclasses import replace

from rich.console import Group
from rich.table import Table
from rich.text import Text

from cosmos_lang.lang.plan import Expect, Plan
from cosmos_lang.runtime.outcome import ExpectationResult, RunResult, SegmentResult


def _mm(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{value:.1f}"


def _whole(plan: Plan, span) -> str:
    """The statement at `span`, its lines joined as the source has them (comments left out)."""
    lines = (plan.source_line(replace(span, line=k)) for k in range(span.line, span.end_line + 1))
    return " ".join(line for line in lines if line)


def statement_text(segment: SegmentResult, plan: Plan | None = None) -> str:
    """The segment's whole statement; without the plan, its first line (what the result carries)."""
    if plan is None or not 0 <= segment.instruction < len(plan.instructions):
        return segment.statement
    return _whole(plan, plan.instructions[segment.instruction].span) or segment.statement


def expectation_text(expectation: ExpectationResult, plan: Plan | None = None) -> str:
    """The whole `expect` statement; without the plan, its first line."""
    for instruction in plan.instructions if plan is not None else ():
        if isinstance(instruction, Expect) and instruction.span.line == expectation.line and instruction.text == expectation.text:
            return _whole(plan, instruction.span) or expectation.text
    return expectation.text


def render_summary(result: RunResult, plan: Plan | None = None) -> Group:
    """The summary of `result`; with the run's `plan`, multi-line statements are shown whole."""
    segments = Table(title="segments", title_justify="left")
    for header, justify in (("line", "right"), ("statement", "left"), ("outcome", "left"), ("time [s]", "right"),
                            ("max position\nerror [mm]", "right"), ("max force [N]", "right"), ("min clearance [mm]", "right")):
        segments.add_column(header, justify=justify, overflow="fold")
    for s in result.segments:
        outcome = s.outcome + (f" ({s.label})" if s.label else "") + (f": {s.detail}" if s.detail and s.failed else "")
        error = "-" if s.kind == "goal" else f"{s.max_error_mm:.2f}"
        segments.add_row(str(s.line), statement_text(s, plan), outcome, f"{s.duration_s:.2f}", error, f"{s.max_force_N:.1f}",
                         _mm(s.min_clearance_mm))
    parts = [segments]
    if result.expectations:
        expectations = Table(title="expectations", title_justify="left")
        for header in ("line", "expectation", "result", "measured"):
            expectations.add_column(header, overflow="fold")
        for e in result.expectations:
            expectations.add_row(str(e.line), expectation_text(e, plan), "ok" if e.passed else "FAILED", e.observed)
        parts.append(expectations)
    parts.append(Text(f"simulated {result.simulated_s:.2f} s in {result.wall_s:.2f} s of wall time "
                      f"({result.realtime_factor:.1f}x real time)"))
    return Group(*parts)
