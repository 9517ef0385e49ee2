"""`cosmos repl [FILE]`: an interactive session on a persistent simulated PUMA (VAL's monitor, with COSMOS)."""

from __future__ import annotations

import argparse
import sys

from cosmos_lang.cli.common import (CALIBRATING, add_controller_options, add_plant_options, add_robot_option, robot_from_args, controller_from_args, plant_from_args,
                                   say_if_compiling)
from cosmos_lang.cli.debug import debug_requested
from cosmos_lang.errors import CosmosError

DESCRIPTION = """\
An interactive session on a simulated arm (--robot; the PUMA 560 by default) that stays where it is between inputs.
Declarations (tool, frame, const, let, obstacle, fixture, proc, guard) and statements
(move, go, approach, depart, wait, comply, if, repeat, print, expect) typed at the prompt
are compiled and run at once; a line with an unclosed { continues on the next.
Mistakes are shown as `cosmos check` shows them, and the session goes on; a motion that
fails (a guard, a timeout, a fault, Ctrl-C) stops safely and the arm stays where it is.

monitor commands (a line starting with one of these words):
{commands}

History is kept in ~/.cosmos_history (or $COSMOS_HISTORY); Tab completes words and names.

When stdin is not a terminal (cosmos repl < steps.txt), the input is a script: it is read line
by line, errors name the line of the input (<input>:LINE:COL), and the first bad statement or
failed task ends the session, as `set -e` ends a shell script (the steps after it were written
for an arm where that step would have left it). --keep-going runs the rest anyway."""

EPILOG = """\
examples:
  cosmos repl                              start at qn with no tool
  cosmos repl programs/05_peg_in_hole.cos  start from the program's tool, frames, fixtures (not its motions)
  cosmos repl --viz                        ... with the live Meshcat view (127.0.0.1)
  cosmos repl < steps.txt                  run a script of inputs; stop at the first error

exit codes: at a terminal 0 (mistakes and failures are shown and the session goes on);
from a pipe 0 every input succeeded, 1 a task failed (a guard, a timeout, not reached, a fault,
a failed expect or a stop), 2 a bad statement or monitor command (or a bad FILE), 130 interrupted.
With --keep-going the exit code is the worst met: 130, then 2, then 1."""


def add_parser(commands) -> None:
    from cosmos_lang.repl.help import command_lines

    description = DESCRIPTION.replace("{commands}", "\n".join(command_lines()))
    parser = commands.add_parser("repl", help="an interactive session on the simulated arm", description=description,
                                 epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("file", metavar="FILE", nargs="?", help=".cos program whose declarations the session starts from")
    parser.add_argument("--viz", action="store_true", help="show the arm in a live Meshcat view (served on 127.0.0.1)")
    parser.add_argument("--speed", type=float, default=None, metavar="X",
                        help="simulated seconds per wall-clock second (default: as fast as it goes; 1 with --viz)")
    parser.add_argument("--keep-going", action="store_true",
                        help="when stdin is not a terminal: run every input even after an error (the exit code still says)")
    add_robot_option(parser, "of the session (a FILE's own `robot` otherwise)")
    add_plant_options(parser)
    add_controller_options(parser)
    parser.set_defaults(run=run)


def _start_view(session) -> object | None:
    try:
        from cosmos_lang.viz.live import LiveView
    except ImportError as exc:
        print(f"cosmos repl: the live view is not available ({exc}); going on without it", file=sys.stderr)
        return None
    try:
        view = LiveView.start()
    except CosmosError as exc:
        print(f"cosmos repl: the live view did not start: {exc}; going on without it", file=sys.stderr)
        return None
    print(f"live view: {view.url}")
    session.view = view
    session.refresh_view(session.plan)
    return view


def run(args) -> int:
    from cosmos_lang.lang.source import CompileError
    from cosmos_lang.repl.input import make_reader
    from cosmos_lang.repl.loop import repl
    from cosmos_lang.repl.state import ReplSession

    speed = args.speed if args.speed is not None else (1.0 if args.viz else None)
    if speed is not None and not speed > 0:
        print(f"cosmos repl: error: the speed must be > 0, got {speed}", file=sys.stderr)
        return 2
    try:
        plant_spec, seed = plant_from_args(args)
        model, observer_rad_s = controller_from_args(args)
        robot = robot_from_args(args)
    except CosmosError as error:
        print(f"cosmos repl: error: {error}", file=sys.stderr)
        return 2
    say_if_compiling("repl", robot.model().dof if robot is not None else 6, obstacles=False)  # obstacles compile when declared
    from cosmos_lang.runtime.controller_choice import identifies

    if identifies(plant_spec, model):
        print(f"cosmos repl: {CALIBRATING}...", file=sys.stderr, flush=True)
    try:
        session = ReplSession(args.file, speed=speed, plant_spec=plant_spec, seed=seed, model=model, observer_rad_s=observer_rad_s,
                              robot=robot)
    except CompileError as error:
        print(error.format(), file=sys.stderr)
        return 2
    view = _start_view(session) if args.viz else None
    try:
        return repl(session, make_reader(session), keep_going=args.keep_going, debug=debug_requested(args))
    finally:
        if view is not None:
            view.close()
