"""`cosmos replay`: placeholder while issue 7 is built (the helper writing it replaces this file)."""

from __future__ import annotations

import sys


def add_parser(commands) -> None:
    parser = commands.add_parser("replay", help="(being built: issue 7)")
    parser.set_defaults(run=run)


def run(args) -> int:
    print("cosmos replay: not built yet", file=sys.stderr)
    return 2
