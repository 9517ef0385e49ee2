"""`cosmos validate`: the paper's claims, measured on the simulated arm."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


from cosmos_lang.cli.common import add_controller_options, add_plant_options, console, controller_from_args, plant_from_args, say_if_compiling
from cosmos_lang.errors import CosmosError
from cosmos_lang.robot.params import BUILT_IN_ARMS, DEFAULT_ARM
from cosmos_lang.wording import counted

VERDICT = {True: "pass", False: "FAIL", None: "info"}


def add_parser(commands) -> None:
    parser = commands.add_parser(
        "validate",
        help="measure the controller against the paper's claims (decoupling, redundancy, singularities, two rates)",
        description="Run each claim of Khatib 1987 as an experiment on the simulated PUMA 560 (or, with --robot panda, the "
        "redundant arm's rows) and print a table "
        "(claim, figure, threshold, pass/fail). Step responses are compared with the ideal unit-mass response; "
        "baselines (J^T kp without Lambda, joint PD on an IK target) run the same steps for comparison. "
        "Exit code 1 if a required figure fails.",
    )
    parser.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    parser.add_argument("--markdown", metavar="FILE", help="also write the table as Markdown (for docs/controller.md)")
    parser.add_argument("--quick", action="store_true", help="2 configurations and 3 singular cases instead of 8 and 9 (what pytest runs)")
    parser.add_argument("--robot", metavar="NAME", choices=sorted(BUILT_IN_ARMS), default=DEFAULT_ARM,
                        help="the arm: puma560 (the paper's claims, the default) or panda (the redundant arm's rows: "
                        "decoupling, null space, force, an elbow obstacle, singularities; ideal plant; docs/robots.md)")
    add_plant_options(parser)
    add_controller_options(parser)
    parser.add_argument(
        "--beside", metavar="PLANT",
        help="also run every experiment on PLANT (ideal, realistic or a plant file; the same seed, --model and "
        "--observer, whose defaults are PLANT's own) and "
        "write its figures beside the first plant's in the --markdown table (issue 13's side-by-side, docs/controller.md)",
    )
    parser.set_defaults(run=run)


def render(report):
    from rich.table import Table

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


def _run_redundant(args: argparse.Namespace, plant_spec, beside_spec, out) -> int:
    """--robot panda: validation/redundant_suite.py's rows, on the ideal plant."""
    from cosmos_lang.validation.redundant_suite import run_redundant_validation

    if not plant_spec.is_ideal or beside_spec is not None or args.model != "auto" or args.observer != "auto":
        print(f"cosmos validate: error: the {args.robot}'s experiments run on the ideal plant, with the paper's controller",
              file=sys.stderr)
        print("  hint: leave out --plant, --beside, --model and --observer (a realistic plant for it is not done yet; "
              "docs/robots.md)", file=sys.stderr)
        return 2
    say_if_compiling("validate")
    out.print(f"running the experiments on the {args.robot}...")
    report = run_redundant_validation(quick=args.quick, progress=lambda name: out.print(f"  {name}"))
    return _report(args, report, out)


def _report(args: argparse.Namespace, report, out, markdown: str | None = None) -> int:
    out.print(render(report))
    failed = [row for row in report.rows if row.passed is False]
    held = len(report.rows) - len(failed)
    out.print(f"{held} of {counted(len(report.rows), 'row')} {'holds' if held == 1 else 'hold'}; {report.wall_time_s:.1f} s wall time")
    if args.json:
        Path(args.json).write_text(report.to_json())
        out.print(f"figures written to {args.json}")
    if args.markdown:
        Path(args.markdown).write_text(report.to_markdown() if markdown is None else markdown)
        out.print(f"table written to {args.markdown}")
    return 1 if failed else 0


def run(args: argparse.Namespace) -> int:
    from cosmos_lang.plant.plant_spec import load_plant_spec
    from cosmos_lang.validation.report import side_by_side_markdown
    from cosmos_lang.validation.suite import run_validation

    out = console()
    try:
        plant_spec, seed = plant_from_args(args)
        model, observer_rad_s = controller_from_args(args)
        beside_spec = load_plant_spec(args.beside) if args.beside else None
    except CosmosError as error:
        print(f"cosmos validate: error: {error}", file=sys.stderr)
        return 2
    if beside_spec is not None and not args.markdown:
        print("cosmos validate: error: --beside writes its figures into the --markdown table", file=sys.stderr)
        print("  hint: add --markdown FILE", file=sys.stderr)
        return 2
    if args.robot != DEFAULT_ARM:
        return _run_redundant(args, plant_spec, beside_spec, out)
    say_if_compiling("validate")
    from cosmos_lang.runtime.controller_choice import identifies

    if identifies(plant_spec, model):
        out.print("the controller's model is identified on each arm before its experiments (--model identified)")
    out.print("running the experiments..." + ("" if plant_spec.is_ideal else f" (plant: {plant_spec.name}, seed {seed})"))
    report = run_validation(quick=args.quick, progress=lambda name: out.print(f"  {name}"), plant_spec=plant_spec, seed=seed,
                            observer_rad_s=observer_rad_s, model=model)
    markdown = None
    if beside_spec is not None:
        out.print(f"running the experiments again beside it (plant: {beside_spec.name})...")
        beside = run_validation(quick=args.quick, progress=lambda name: out.print(f"  {name}"), plant_spec=beside_spec, seed=seed,
                                observer_rad_s=observer_rad_s, model=model)
        held_beside = sum(row.passed is not False for row in beside.rows)
        out.print(f"beside it, on {beside.plant}: {held_beside} of {counted(len(beside.rows), 'row')} {'holds' if held_beside == 1 else 'hold'}")
        markdown = side_by_side_markdown(report, beside)
    return _report(args, report, out, markdown)
