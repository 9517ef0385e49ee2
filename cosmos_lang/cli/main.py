"""`cosmos`: the command line. Each subcommand lives in its own module."""

from __future__ import annotations

import argparse
import sys

from cosmos_lang import __version__
from cosmos_lang.errors import CosmosError

EXIT_OK, EXIT_TASK_FAILED, EXIT_USAGE = 0, 1, 2

DESCRIPTION = """\
COSMOS: Control in Operational Space of a Manipulator-with-Obstacles System.
A task language and operational-space controller (Khatib 1987) driving a
simulated PUMA 560 (MuJoCo plant, pinocchio model)."""

EPILOG = """\
examples:
  cosmos run programs/05_peg_in_hole.cos    run a program on the simulated PUMA, print a summary
  cosmos run programs/02_obstacle_course.cos --viz    ... and watch it live in Meshcat
  cosmos plot runs/05_peg_in_hole-*.npz    plot a recorded run
  cosmos replay runs/05_peg_in_hole-*.npz --html run.html    the run as one HTML page
  cosmos repl                      an interactive session on the simulated arm
  cosmos check programs/*.cos      parse and check programs: every error, with file:line:col
  cosmos compile prog.cos          the plan a program compiles to (--json for all of it)
  cosmos info                      the arm: joints, limits, configurations, tools
  cosmos info --tool peg           ... with the peg mounted
  cosmos hold qn --seconds 2       hold qn under gravity compensation, print the error
  cosmos validate --json v.json    measure the controller against the paper's claims
  cosmos bench                     time the controller against a bare mj_step

exit codes: 0 success, 1 the task failed, 2 bad input or misuse, 130 interrupted."""


def build_parser() -> argparse.ArgumentParser:
    from cosmos_lang.cli import bench, check, hold, info, plot, repl, replay, run, validate

    parser = argparse.ArgumentParser(
        prog="cosmos", description=DESCRIPTION, epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--version", action="version", version=f"cosmos {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in (run, check, plot, replay, repl, info, hold, validate, bench):
        module.add_parser(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_USAGE
    try:
        return args.run(args)
    except CosmosError as exc:
        print(f"cosmos {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"cosmos {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
