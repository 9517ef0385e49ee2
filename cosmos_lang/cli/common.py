"""Options and helpers several subcommands share."""

from __future__ import annotations

import argparse

from rich.console import Console

from cosmos_lang.robot.params import ArmParams, load_arm_params


def add_model_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--params", metavar="FILE", help="arm parameter file (default: the shipped sim/puma560.toml)"
    )
    parser.add_argument("--tool", default="none", help="tool on the flange: none, peg, probe (default: none)")


def load_params(args: argparse.Namespace) -> ArmParams:
    params = load_arm_params(args.params)
    params.tool(args.tool)  # an unknown tool is reported before any work
    return params


def console() -> Console:
    """A console for tables. Markup is off: our units are written in [brackets]."""
    out = Console(markup=False, highlight=False)
    # Wide enough for the tables when output goes to a file or a pipe (rich assumes 80 there).
    return out if out.is_terminal else Console(markup=False, highlight=False, width=140)
