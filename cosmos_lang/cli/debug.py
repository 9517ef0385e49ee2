"""`--debug`, and what a bug in COSMOS shows: one line for the user, the traceback behind the flag.

A mistake of the user's is a `CosmosError`, printed without a traceback. Any other
exception is a bug of ours: the user gets one line that says so (which exception, and
where its traceback is) and the exit code of a failure; with `--debug` the traceback is
printed too. A run keeps its own bug's traceback (`RunResult.traceback`, the recording's
`meta["traceback"]`); `python -m cosmos_lang.cli.debug RECORDING` prints it from the file.

The commands use it so:
- `add_debug_option(parser)` on the top-level parser and on a subcommand's (either place works);
- `report_internal_error(exc, debug_requested(args), args.command)` for an exception that
  escapes a subcommand (cli/main.py); `describe_internal_error` for one a loop catches and
  goes on from (the REPL's input);
- `run_outcome(result, debug)` for the message of a run's outcome line (cosmos run, the REPL).
"""

from __future__ import annotations

import argparse
import shlex
import sys
import traceback
from typing import Callable

from cosmos_lang.runtime.outcome import RunResult, internal_error

EXIT_INTERNAL_ERROR = 1  # a failure: the exit codes are 0 ok, 1 failed, 2 bad input or misuse, 130 interrupted
EXIT_USAGE = 2
SHOW_TRACEBACK = "python -m cosmos_lang.cli.debug"  # the command that prints a recording's traceback


def add_debug_option(parser: argparse.ArgumentParser) -> None:
    """`--debug`. Its default is left unset, so that `cosmos --debug run ...` is not undone by the subcommand's
    parser: read it with `debug_requested(args)`."""
    parser.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="on an internal error (a bug in COSMOS), also print its Python traceback (for a bug report)")


def debug_requested(args: argparse.Namespace) -> bool:
    return bool(getattr(args, "debug", False))


def report_internal_error(exc: BaseException, debug: bool, command: str | None, file=None) -> int:
    """Say that `exc` is a bug in COSMOS, in one line (after its traceback, with `debug`); the exit code."""
    file = sys.stderr if file is None else file
    prog = f"cosmos {command}" if command else "cosmos"
    line = describe_internal_error(exc, debug, lambda text: print(text, file=file))
    print(f"{prog}: {line}", file=file)
    return EXIT_INTERNAL_ERROR


def describe_internal_error(exc: BaseException, debug: bool, show: Callable[[str], None]) -> str:
    """The user's line for the bug `exc`; with `debug` its traceback is shown first (`show`: print-like)."""
    if debug:
        show("".join(traceback.format_exception(exc)).rstrip("\n"))
    return f"{internal_error(exc)}; {'the traceback is above' if debug else 'rerun with --debug to see the traceback'}"


def traceback_advice(recording_path: str | None, debug: bool) -> str:
    """Where the traceback of a run's internal error is, for the user's line."""
    if debug:
        return "the traceback is above" + (" and in the recording's meta" if recording_path else "")
    if recording_path:
        return (f"the traceback is in the recording's meta ({SHOW_TRACEBACK} {shlex.quote(recording_path)} prints it), "
                "or rerun with --debug")
    return "rerun with --debug to see the traceback"


def run_outcome(result: RunResult, debug: bool, show: Callable[[str], None] | None = None) -> str:
    """`result.message`, and after an internal error where its traceback is; with `debug` it is shown first
    (through `show`, print-like; default: standard error)."""
    if result.traceback is None:
        return result.message
    if debug:
        (show or (lambda text: print(text, file=sys.stderr)))(result.traceback.rstrip("\n"))
    return f"{result.message}; {traceback_advice(result.recording_path, debug)}"


def show_recorded_traceback(path: str, file=None) -> int:
    """Print the traceback a bug in COSMOS left in the recording at `path`; the exit code."""
    from cosmos_lang.errors import RecordingError
    from cosmos_lang.recording.recording import load_recording

    try:
        recording = load_recording(path)
    except RecordingError as exc:
        print(f"{SHOW_TRACEBACK}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    text = recording.meta.get("traceback")
    if not text:
        meta = recording.meta
        print(f"{path}: no internal error ended this run ({meta.get('status', '?')}: {meta.get('message', '')})", file=sys.stderr)
        return 1
    print(text, end="", file=sys.stdout if file is None else file)
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog=SHOW_TRACEBACK,
        description="Print the Python traceback that a bug in COSMOS left in a run's recording (meta['traceback']): "
        "what to attach to a bug report.",
        epilog="exit codes: 0 printed, 1 the run ended without an internal error, 2 not a readable recording.",
    )
    parser.add_argument("recording", metavar="RECORDING", help="a recording (.npz) of a run that ended on an internal error")
    return show_recorded_traceback(parser.parse_args(argv).recording)


if __name__ == "__main__":
    sys.exit(main())
