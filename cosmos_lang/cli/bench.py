"""`cosmos bench`: timings of the controller, as ratios to a bare mj_step measured in the same run."""

from __future__ import annotations

import argparse
import json
from datetime import datetime, timezone


from cosmos_lang.cli.common import console, say_if_compiling
from cosmos_lang.errors import CosmosError
from cosmos_lang.bench import ROW_GROUPS
from cosmos_lang.robot.params import BUILT_IN_ARMS, DEFAULT_ARM
from cosmos_lang.recording.files import check_destination, write_atomically
from cosmos_lang.platform_info import describe_machine
from cosmos_lang.wording import counted


def add_parser(commands) -> None:
    parser = commands.add_parser(
        "bench",
        help="time the servo, the parameter evaluation and a whole simulated task, against a bare mj_step",
        description="Benchmark the two-rate controller on the simulated PUMA 560, and what a user waits for. Every "
        "figure is a median (a latency: the fastest) over repeats and a ratio to its floor measured in the same run, "
        "so it means something on a shared machine: one bare mujoco.mj_step of the same model, or the floor the row "
        "names (a warm run, `cosmos --version`, Lark's parse alone, pinocchio's computeAllTerms). A peer (the usual "
        "Python OSC recomputing everything each tick with MuJoCo's functions) runs side by side. Absolute real-time "
        "factors are reported, not targeted. Run it on an otherwise idle machine.",
        epilog="Each missed target is named after the table. exit codes: 0 done (with --check: every target met), "
        "1 with --check, a target missed, 2 misuse (a --json or --markdown file that cannot be written, found before "
        "the timing starts; --repeats below 1).",
    )
    parser.add_argument("--check", action="store_true", help="exit 1 if a target is missed (default: report and exit 0)")
    parser.add_argument("--only", choices=ROW_GROUPS, default=None,
                        help="only the controller's rows (servo, parameters, loop, task program, contact, sweep) or "
                        "only the latency rows (first run on an empty cache, cosmos check, parameter level floor, the editor's "
                        "diagnostics from cosmos lsp)")
    parser.add_argument("--json", metavar="FILE", help="also write the table as JSON")
    parser.add_argument("--markdown", metavar="FILE", help="also write the table as Markdown (for docs/controller.md)")
    parser.add_argument("--repeats", type=int, default=7, help="repeats per micro-benchmark (default 7)")
    parser.add_argument("--robot", metavar="NAME", choices=sorted(BUILT_IN_ARMS), default=None,
                        help="another built-in arm (panda): the controller's rows on it, from its ready pose; the task "
                        "program, contact and sweep rows are the PUMA's (default: puma560, every row)")
    parser.set_defaults(run=run)


def _write(path: str, text: str, what: str) -> None:
    """Write a table atomically, like every other output (the folders on the way are created)."""
    write_atomically(path, lambda out: out.write(text.encode("utf-8")))


def _figure(row) -> str:
    ratio = "" if row.ratio is None else f" ({row.ratio:.3g}x {row.floor})"
    return f"{row.value:.3g} {row.unit}{ratio}"


def _ratio(row) -> str:
    return "" if row.ratio is None else f"{row.ratio:.3g}x {row.floor}"


def run(args: argparse.Namespace) -> int:
    from rich.table import Table

    from cosmos_lang.bench.suite import run_bench, to_dict

    if args.repeats < 1:
        raise CosmosError(f"--repeats must be at least 1, got {args.repeats}")
    for option, path in (("--json", args.json), ("--markdown", args.markdown)):
        if path:  # before minutes of timing: a bad path is found now, not after
            check_destination(path, option)
    out = console()
    say_if_compiling("bench")
    out.print("benchmarking...")
    rows = run_bench(repeats=args.repeats, robot=None if args.robot in (None, DEFAULT_ARM) else args.robot, only=args.only)
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    machine = describe_machine()
    table = Table(title=f"cosmos bench - {stamp} - {machine}", title_justify="left")
    for header, justify in (("measure", "left"), ("median", "right"), ("ratio to its floor", "right"), ("target", "left"), ("met", "left")):
        table.add_column(header, justify=justify)
    for row in rows:
        table.add_row(
            row.name,
            f"{row.value:.3g} {row.unit}",
            _ratio(row),
            row.target,
            {True: "yes", False: "NO", None: ""}[row.met],
        )
    out.print(table)
    if args.json:  # the figures are kept whether or not the targets are met
        _write(args.json, json.dumps({"measured_at": stamp, "machine": machine, "rows": to_dict(rows)}, indent=2), "figures")
        out.print(f"figures written to {args.json}")
    if args.markdown:
        lines = [f"Measured {stamp} on {machine}.", "", "| measure | median | ratio to its floor | target | met |", "|---|---|---|---|---|"]
        for row in rows:
            ratio = _ratio(row)
            met = {True: "yes", False: "**no**", None: ""}[row.met]
            lines.append(f"| {row.name} | {row.value:.3g} {row.unit} | {ratio} | {row.target} | {met} |")
        _write(args.markdown, "\n".join(lines) + "\n", "table")
        out.print(f"table written to {args.markdown}")
    targets = [row for row in rows if row.met is not None]
    missed = [row for row in targets if not row.met]
    for row in missed:
        out.print(f"target missed: {row.name.strip()}: {_figure(row)}, target {row.target}", soft_wrap=True)
    if missed:
        out.print(f"{counted(len(missed), 'target')} of {len(targets)} missed")
        return 1 if args.check else 0
    out.print(f"{'all ' if len(targets) > 1 else ''}{counted(len(targets), 'target')} met")
    return 0
