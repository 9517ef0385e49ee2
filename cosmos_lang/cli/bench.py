"""`cosmos bench`: timings of the controller, as ratios to a bare mj_step measured in the same run."""

from __future__ import annotations

import argparse
import json
from datetime import datetime, timezone
from pathlib import Path

from rich.table import Table

from cosmos_lang.cli.common import console
from cosmos_lang.platform_info import describe_machine


def add_parser(commands) -> None:
    parser = commands.add_parser(
        "bench",
        help="time the servo, the parameter evaluation and a whole simulated task, against a bare mj_step",
        description="Benchmark the two-rate controller on the simulated PUMA 560. Every figure is a median over "
        "repeats and a ratio to one bare mujoco.mj_step of the same model measured in the same run, so it "
        "means something on a shared machine. A peer (the usual Python OSC recomputing everything each tick "
        "with MuJoCo's functions) runs side by side. Run it on an otherwise idle core.",
    )
    parser.add_argument("--json", metavar="FILE", help="also write the table as JSON")
    parser.add_argument("--markdown", metavar="FILE", help="also write the table as Markdown (for docs/controller.md)")
    parser.add_argument("--repeats", type=int, default=7, help="repeats per micro-benchmark (default 7)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from cosmos_lang.bench.suite import run_bench, to_dict

    out = console()
    out.print("benchmarking (the first run compiles the controller, ~15 s)...")
    rows = run_bench(repeats=max(1, args.repeats))
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    machine = describe_machine()
    table = Table(title=f"cosmos bench - {stamp} - {machine}", title_justify="left")
    for header, justify in (("measure", "left"), ("median", "right"), ("x mj_step", "right"), ("target", "left"), ("met", "left")):
        table.add_column(header, justify=justify)
    for row in rows:
        table.add_row(
            row.name,
            f"{row.value:.3g} {row.unit}",
            "" if row.ratio_to_mj_step is None else f"{row.ratio_to_mj_step:.2f}",
            row.target,
            {True: "yes", False: "NO", None: ""}[row.met],
        )
    out.print(table)
    if args.json:
        Path(args.json).write_text(json.dumps({"measured_at": stamp, "machine": machine, "rows": to_dict(rows)}, indent=2))
        out.print(f"figures written to {args.json}")
    if args.markdown:
        lines = [f"Measured {stamp} on {machine}.", "", "| measure | median | x mj_step | target | met |", "|---|---|---|---|---|"]
        for row in rows:
            ratio = "" if row.ratio_to_mj_step is None else f"{row.ratio_to_mj_step:.2f}"
            met = {True: "yes", False: "**no**", None: ""}[row.met]
            lines.append(f"| {row.name} | {row.value:.3g} {row.unit} | {ratio} | {row.target} | {met} |")
        Path(args.markdown).write_text("\n".join(lines) + "\n")
        out.print(f"table written to {args.markdown}")
    return 0
