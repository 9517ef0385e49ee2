"""`cosmos`: the command line. Each subcommand lives in its own module."""

from __future__ import annotations

import argparse
import os
import signal
import sys

from cosmos_lang import __version__
from cosmos_lang.cli.interrupts import SIGNALS, interrupts
from cosmos_lang.errors import CosmosError

EXIT_OK, EXIT_TASK_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130
# The REPL's loop takes a KeyboardInterrupt as "drop the line" or "stop the motion, the session goes on": a
# SIGTERM or SIGHUP there must end the process (their default), not be taken for a Ctrl-C and dropped.
ENDS_AT_ONCE = {"repl"}
EXIT_PIPE_CLOSED = 141  # 128 + SIGPIPE, what a shell reports for any tool whose reader went away

DESCRIPTION = """\
COSMOS: Control in Operational Space of a Manipulator-with-Obstacles System.
A task language and operational-space controller (Khatib 1987) driving a
simulated arm: a PUMA 560, a Franka Panda or your own (MuJoCo plant, pinocchio model)."""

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
  cosmos sweep prog.cos -n 200     its success rate over 200 trials on varied plants
  cosmos bench                     time the controller against a bare mj_step
  cosmos lsp                       the language server an editor starts (pip install 'cosmos-lang[lsp]')
  cosmos traceback run.npz         the traceback a bug in COSMOS left in a recording (for a bug report)

exit codes: 0 success, 1 the task failed (or a bug in COSMOS: one line; --debug shows its traceback), 2 bad input or misuse, 130 interrupted (Ctrl-C, SIGTERM,
SIGHUP: a run still writes its recording), 141 the output pipe closed early (e.g. `| head`)."""


def build_parser() -> argparse.ArgumentParser:
    from cosmos_lang.cli import bench, check, debug, hold, info, lsp, plot, repl, replay, run, sweep, validate

    parser = argparse.ArgumentParser(
        prog="cosmos", description=DESCRIPTION, epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--version", action="version", version=f"cosmos {__version__}")
    debug.add_debug_option(parser)
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in (run, check, plot, replay, repl, info, hold, validate, sweep, bench, lsp, debug):
        module.add_parser(commands)
    for sub in commands.choices.values():
        debug.add_debug_option(sub)
    return parser


def parse(parser: argparse.ArgumentParser, argv: list[str] | None) -> argparse.Namespace:
    """`parser.parse_args`, except that a subcommand's stray arguments are shown with that subcommand's usage.

    (argparse hands what a subcommand did not take back to the top-level parser, whose error shows the
    top-level usage: `cosmos plot a.npz b.npz` would say `usage: cosmos [-h] ...`, which does not help.)
    """
    args, extras = parser.parse_known_args(argv)
    if extras:
        words = sys.argv[1:] if argv is None else list(argv)
        commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        sub = commands.choices.get(args.command)
        after_command = args.command in words and extras[0] in words[words.index(args.command) + 1:]
        (sub if sub is not None and after_command else parser).error(f"unrecognized arguments: {' '.join(extras)}")
    return args


def main(argv: list[str] | None = None) -> int:
    with interrupts() as received:
        command, args = "cosmos", None
        try:
            parser = build_parser()
            args = parse(parser, argv)
            if args.command is None:
                parser.print_help()
                return EXIT_USAGE
            command = f"cosmos {args.command}"
            if args.command in ENDS_AT_ONCE:
                received.release(*(s for s in SIGNALS if s != signal.SIGINT))
            code = args.run(args)
            sys.stdout.flush()  # a reader that went away (`| head`) shows here, not as a traceback at exit
            return code
        except BrokenPipeError:
            return _pipe_closed()
        except CosmosError as exc:
            if received.signum is not None:  # e.g. a file half-read when the signal came
                return _interrupted(command, received.name)
            _say(f"{command}: error: {exc}")
            return EXIT_USAGE
        except KeyboardInterrupt as exc:
            return _interrupted(command, str(exc) or received.name)
        except Exception as exc:
            if received.signum is None:  # a bug of ours: one line, the traceback behind --debug
                from cosmos_lang.cli.debug import debug_requested, report_internal_error

                return report_internal_error(exc, args is not None and debug_requested(args), command)
            # a signal during start-up surfaces as whatever the code it hit makes of it (a C extension's
            # import turns it into ImportError): it is still the interruption
            return _interrupted(command, received.name)


def _interrupted(command: str, name: str) -> int:
    _say(f"{command}: interrupted ({name})")
    return EXIT_INTERRUPTED


def _pipe_closed() -> int:
    """The reader of our output went away (`cosmos check ... | head`): stop quietly, as the Python docs advise.

    Standard output is pointed at /dev/null so that Python's final flush at exit does not fail again.
    """
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # stdout is not a file descriptor (a test's capture): nothing will flush it
        pass
    return EXIT_PIPE_CLOSED


def _say(message: str) -> None:
    """A last word on stderr, unless stderr is gone too (a closed terminal, a closed pipe)."""
    try:
        print(message, file=sys.stderr, flush=True)
    except OSError:
        pass


if __name__ == "__main__":
    sys.exit(main())
