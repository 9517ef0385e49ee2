"""A sweep's results as files: `summary.json`, `trials.csv` and `report.png` (docs/sweeps.md)."""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path
from typing import Sequence

from cosmos_lang.sweeps.stats import Effect, FailureMode, boundaries, effects, failure_modes, wilson
from cosmos_lang.sweeps.store import CSV, REPORT, SUMMARY, SweepFolder
from cosmos_lang.sweeps.trial import TrialOutcome, TrialRow

SHOWN_EFFECTS = 4  # report.png plots the success rate against the quantities that seem to matter most


def summary(folder: SweepFolder, rows: Sequence[TrialRow], *, wall_s: float, interrupted: bool) -> dict:
    """The sweep as JSON values: the success rate, the outcomes, the failure modes, the expectations, the effects."""
    s = folder.settings
    rows = sorted(rows, key=lambda r: r.index)
    kept = set(folder.kept_recordings())
    modes = failure_modes(rows)
    expects: dict[int, dict] = {}
    for row in rows:
        for e in row.expects:
            entry = expects.setdefault(e["line"], {"line": e["line"], "text": e["text"], "met": 0, "passed": 0})
            entry["met"] += 1
            entry["passed"] += bool(e["passed"])
    return {
        "program": s.program, "plant": s.plant, "seed": s.seed, "model": s.model, "observer": s.observer,
        "n": s.n, "finished": len(rows), "complete": len(rows) == s.n and not interrupted,
        "success": wilson(sum(r.succeeded for r in rows), len(rows)).to_dict(),
        "outcomes": {o.value: sum(r.outcome == o for r in rows) for o in TrialOutcome},
        "failure_modes": [{**m.to_dict(), "recordings": [str(folder.failure_recording(i)) for i in _indices(rows, m) if i in kept]}
                          for m in modes],
        "expects": [{**e, "pass_rate": wilson(e["passed"], e["met"]).to_dict()} for _, e in sorted(expects.items())],
        "effects": [e.to_dict() for e in effects(rows)],
        "boundaries": [b.to_dict() | {"text": b.describe()} for b in boundaries(rows)],
        "simulated_s": sum(r.simulated_s for r in rows),
        "wall_s": {"sweep": wall_s, "trials": sum(r.wall_s for r in rows)},
    }  # fmt: skip


def _indices(rows: Sequence[TrialRow], mode: FailureMode) -> list[int]:
    return [r.index for r in rows if not r.succeeded and r.mode == (mode.line, mode.reason)]


def trials_csv(rows: Sequence[TrialRow]) -> str:
    """One row per trial in index order; a column per varied quantity and two per `expect` (passed, observed).

    Every cell is a function of the trial alone, so a sweep gives the same file on every backend, byte for
    byte: the wall-clock time, which is not, stays in trials.jsonl."""
    rows = sorted(rows, key=lambda r: r.index)
    names = sorted({name for r in rows for name in r.values})
    expect_lines = sorted({e["line"] for r in rows for e in r.expects})
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["index", "seed", "outcome", "line", "reason", "detail", "simulated_s", *names,
                     *(f"expect_{line}_{part}" for line in expect_lines for part in ("passed", "observed"))])
    for r in rows:
        by_line = {e["line"]: e for e in r.expects}
        expect_cells = []
        for line in expect_lines:
            e = by_line.get(line)
            expect_cells += ["", ""] if e is None else [int(bool(e["passed"])), e["observed"]]
        writer.writerow([r.index, r.seed, r.outcome.value, "" if r.line is None else r.line, r.reason, r.detail,
                         repr(r.simulated_s), *(repr(r.values[n]) if n in r.values else "" for n in names),
                         *expect_cells])
    return out.getvalue()


def write_reports(folder: SweepFolder, rows: Sequence[TrialRow], *, wall_s: float, interrupted: bool) -> dict:
    """Write summary.json, trials.csv and report.png (each whole or not at all); returns the summary."""
    data = summary(folder, rows, wall_s=wall_s, interrupted=interrupted)
    folder.write_json(SUMMARY, data)
    _write_text(folder.path / CSV, trials_csv(rows))
    if rows:
        _plot(folder.path / REPORT, data, _telling(sorted(rows, key=lambda r: r.index)))
    return data


def _telling(rows: Sequence[TrialRow]) -> list[tuple[Effect, list[float]]]:
    """(effect, the cuts to mark) of the quantities with the most telling boundaries (a tolerance's size |d| < c
    is marked at -c and c), at most SHOWN_EFFECTS."""
    by_name = {e.name: e for e in effects(rows)}
    shown: dict[str, list[float]] = {}
    for b in boundaries(rows):
        name = b.name.strip("|")
        if name in by_name and name not in shown and len(shown) < SHOWN_EFFECTS:
            shown[name] = [-b.cut, b.cut] if b.name.startswith("|") else [b.cut]
    return [(by_name[name], cuts) for name, cuts in shown.items()]


def _write_text(path: Path, text: str) -> None:
    temporary = path.with_name(f".{path.name}.{os.getpid()}.part")
    temporary.write_text(text, encoding="utf-8")
    os.replace(temporary, path)


def _plot(path: Path, data: dict, shown: Sequence[tuple[Effect, list[float]]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = 1 + len(shown)
    fig, axes = plt.subplots(1, panels, figsize=(4.2 * panels, 3.6), squeeze=False)
    ax = axes[0][0]
    modes = data["failure_modes"][:8]
    labels = ["success"] + [f"line {m['line']}: {m['reason']}" if m["line"] is not None else m["reason"] for m in modes]
    counts = [data["success"]["successes"]] + [m["count"] for m in modes]
    ax.barh(range(len(counts))[::-1], counts, color=["tab:green"] + ["tab:red"] * len(modes))
    ax.set_yticks(range(len(counts))[::-1], labels, fontsize=8)
    s = data["success"]
    ax.set_title(f"{s['successes']}/{s['trials']} succeeded\n95 %: {100 * s['low_95']:.0f}-{100 * s['high_95']:.0f} %", fontsize=9)
    ax.set_xlabel("trials")
    for ax, (e, cuts) in zip(axes[0][1:], shown):
        centres = [(a + b) / 2 for a, b in zip(e.edges, e.edges[1:])]
        rates = [r.rate for r in e.rates]
        low = [r.rate - r.low for r in e.rates]
        high = [r.high - r.rate for r in e.rates]
        ax.errorbar(centres, rates, yerr=[low, high], fmt="o-", capsize=3)
        for cut in cuts:
            ax.axvline(cut, color="tab:gray", linestyle="--", linewidth=1)
        ax.set_ylim(-0.05, 1.05)
        ax.set_xlabel(e.name, fontsize=8)
        ax.set_ylabel("success rate")
        ax.set_title("per bin (equal counts), 95 % intervals;\n--: the boundary (summary.json)", fontsize=8)
    fig.suptitle(Path(data["program"]).name, fontsize=10)
    fig.tight_layout()
    temporary = path.with_name(f".{path.name}.{os.getpid()}.part.png")
    fig.savefig(temporary, dpi=90)
    plt.close(fig)
    os.replace(temporary, path)
