"""The table `cosmos run` ends with: segments, expectations, totals."""

from __future__ import annotations

import math

from rich.console import Group
from rich.table import Table
from rich.text import Text

from cosmos_lang.lang.plan import SegmentKind
from cosmos_lang.runtime.outcome import RunResult


def _mm(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{value:.1f}"


def _opt(value: float | None, decimals: int) -> str:
    return "-" if value is None else f"{value:.{decimals}f}"


def render_summary(result: RunResult) -> Group:
    """The summary of `result`: its segments and expectations, each statement whole, and the totals."""
    segments = Table(title="segments", title_justify="left")
    for header, justify in (("line", "right"), ("statement", "left"), ("outcome", "left"), ("time [s]", "right"),
                            ("max position\nerror [mm]", "right"), ("max force [N]", "right"), ("min clearance [mm]", "right")):
        segments.add_column(header, justify=justify, overflow="fold")
    for s in result.segments:
        outcome = s.outcome + (f" ({s.label})" if s.label else "") + (f": {s.detail}" if s.detail and s.failed else "")
        if s.stop_distance_mm is not None and not s.failed:
            outcome += f", braked {s.stop_distance_mm:.1f} mm"
        error = "-" if s.kind == SegmentKind.GOAL else f"{s.max_error_mm:.2f}"
        segments.add_row(str(s.line), s.statement, outcome, f"{s.duration_s:.2f}", error, f"{s.max_force_N:.1f}",
                         _mm(s.min_clearance_mm))
    parts = [segments]
    along = [s for s in result.segments if s.path_length_mm is not None and s.kind == SegmentKind.PATH or s.stop_distance_mm is not None]
    if along:
        paths = Table(title="along the paths", title_justify="left")
        for header in ("line", "statement", "length [mm]", "max deviation\nfrom the path [mm]", "min speed [mm/s]", "braked [mm]"):
            paths.add_column(header, justify="left" if header == "statement" else "right", overflow="fold")
        for s in along:
            paths.add_row(str(s.line), s.statement, _opt(s.path_length_mm, 1), _opt(s.max_deviation_mm, 2),
                          _opt(s.min_speed_mm_s, 1), _opt(s.stop_distance_mm, 1))
        parts.append(paths)
    if result.expectations:
        expectations = Table(title="expectations", title_justify="left")
        for header in ("line", "expectation", "result", "measured"):
            expectations.add_column(header, overflow="fold")
        for e in result.expectations:
            expectations.add_row(str(e.line), e.text, "ok" if e.passed else "FAILED", e.observed)
        parts.append(expectations)
    parts.append(Text(f"simulated {result.simulated_s:.2f} s in {result.wall_s:.2f} s of wall time "
                      f"({result.realtime_factor:.1f}x real time)"))
    return Group(*parts)
