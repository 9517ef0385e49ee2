"""`--debug`, what a bug in COSMOS shows, and `cosmos traceback RECORDING`.

A mistake of the user's is a `CosmosError`, printed without a traceback. Any other
exception is a bug of ours: the user gets one line that says so (which exception, and
where its traceback is) and the exit code of a failure; with `--debug` the traceback is
printed too. A run keeps its own bug's traceback (`RunResult.traceback`, the recording's
`meta["traceback"]`); `cosmos traceback RECORDING` prints it from the file.

The lines themselves are written in `runtime.outcome` (the REPL uses them too); here:
- `add_debug_option(parser)` on the top-level parser and on each subcommand's (either place works);
- `report_internal_error(exc, debug_requested(args), args.command)` for an exception that
  escapes a subcommand (cli/main.py).
"""

from __future__ import annotations

import argparse
import sys

from cosmos_lang.runtime.outcome import SHOW_TRACEBACK, describe_internal_error

EXIT_INTERNAL_ERROR = 1  # a failure: the exit codes are 0 ok, 1 failed, 2 bad input or misuse, 130 interrupted
EXIT_USAGE = 2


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
    prog = command if command and command.startswith("cosmos") else f"cosmos {command}" if command else "cosmos"
    line = describe_internal_error(exc, debug, lambda text: print(text, file=file))
    print(f"{prog}: {line}", file=file)
    return EXIT_INTERNAL_ERROR


def add_parser(commands) -> None:
    parser = commands.add_parser(
        "traceback",
        help="print the Python traceback a bug in COSMOS left in a run's recording",
        description="Print the Python traceback that a bug in COSMOS (an internal error, not a mistake in the "
        "program) left in a run's recording (meta['traceback']): what to attach to a bug report.",
        epilog="exit codes: 0 printed, 1 the run ended without an internal error, 2 not a readable recording.",
    )
    parser.add_argument("recording", metavar="RECORDING", help="a recording (.npz) of a run that ended on an internal error")
    parser.set_defaults(run=lambda args: show_recorded_traceback(args.recording))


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
