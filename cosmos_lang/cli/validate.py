"""`cosmos validate`: the paper's claims, measured on the simulated arm."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rich.table import Table

from cosmos_lang.cli.common import add_plant_options, console, plant_from_args, say_if_compiling
from cosmos_lang.errors import CosmosError
from cosmos_lang.wording import counted

VERDICT = {True: "pass", False: "FAIL", None: "info"}


def add_parser(commands) -> None:
    parser = commands.add_parser(
        "validate",
        help="measure the controller against the paper's claims (decoupling, redundancy, singularities, two rates)",
        description="Run each claim of Khatib 1987 as an experiment on the simulated PUMA 560 and print a table "
        "(claim, figure, threshold, pass/fail). Step responses are compared with the ideal unit-mass response; "
        "baselines (J^T kp without Lambda, joint PD on an IK target) run the same steps for comparison. "
        "Exit code 1 if a required figure fails.",
    )
    parser.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    parser.add_argument("--markdown", metavar="FILE", help="also write the table as Markdown (for docs/controller.md)")
    parser.add_argument("--quick", action="store_true", help="2 configurations and 3 singular cases instead of 8 and 9 (what pytest runs)")
    add_plant_options(parser)
    parser.set_defaults(run=run)


def render(report) -> Table:
    table = Table(title=f"cosmos validate ({report.mode}, plant: {report.plant}) - {report.measured_at} - {report.machine}", title_justify="left")
    for header in ("section", "claim", "figure", "threshold", "result"):
        table.add_column(header, overflow="fold")
    for row in report.rows:
        table.add_row(
            row.section,
            row.claim + (f"\n({row.note})" if row.note else ""),
            "\n".join(m.text() for m in row.measures),
            "\n".join(m.bound() for m in row.measures),
            VERDICT[row.passed],
        )
    return table


def run(args: argparse.Namespace) -> int:
    from cosmos_lang.validation.suite import run_validation

    out = console()
    try:
        plant_spec, seed = plant_from_args(args)
    except CosmosError as error:
        print(f"cosmos validate: error: {error}", file=sys.stderr)
        return 2
    say_if_compiling("validate")
    out.print("running the experiments..." + ("" if plant_spec.is_ideal else f" (plant: {plant_spec.name}, seed {seed})"))
    report = run_validation(quick=args.quick, progress=lambda name: out.print(f"  {name}"), plant_spec=plant_spec, seed=seed)
    out.print(render(report))
    failed = [row for row in report.rows if row.passed is False]
    held = len(report.rows) - len(failed)
    out.print(f"{held} of {counted(len(report.rows), 'row')} {'holds' if held == 1 else 'hold'}; {report.wall_time_s:.1f} s wall time")
    if args.json:
        Path(args.json).write_text(report.to_json())
        out.print(f"figures written to {args.json}")
    if args.markdown:
        Path(args.markdown).write_text(report.to_markdown())
        out.print(f"table written to {args.markdown}")
    return 1 if failed else 0
