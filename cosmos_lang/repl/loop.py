"""The read-execute-print loop: a monitor command or the task language, one input at a time."""

from __future__ import annotations

from typing import Callable

from cosmos_lang.errors import CosmosError
from cosmos_lang.lang.source import CompileError
from cosmos_lang.repl.commands import Quit, command_of, run_command
from cosmos_lang.repl.state import Outcome, ReplSession, where_text

BANNER = "COSMOS REPL: the simulated PUMA 560 is at its start. `help` lists the monitor commands; Ctrl-D ends."


def report(outcome: Outcome, write: Callable[[str], None]) -> None:
    """One line per motion segment, then how the input ended if it did not succeed."""
    result = outcome.result
    if result is None:
        return
    for s in result.segments:
        label = f" ({s.label})" if s.label else ""
        detail = f": {s.detail}" if s.detail and s.failed else ""
        write(f"  {s.statement}: {s.outcome}{label}{detail}  [{s.duration_s:.2f} s, max error {s.max_error_mm:.1f} mm, "
              f"max force {s.max_force_N:.1f} N]")
    for e in result.expectations:
        write(f"  expect {e.text}: {'ok' if e.passed else 'FAILED'} ({e.observed})")
    if not result.ok:
        write(f"{result.status}: {result.message}; the arm holds where it is, the session goes on")


def handle(session: ReplSession, text: str, write: Callable[[str], None]) -> None:
    """One input; user mistakes are shown (caret messages) and the session goes on. Quit ends it."""
    if not text.strip():
        return
    command = command_of(text)
    try:
        if command is not None:
            run_command(session, command, write)
        else:
            report(session.execute(text), write)
    except CompileError as error:
        write(error.format())
    except CosmosError as error:
        write(f"error: {error}")


def repl(session: ReplSession, reader, write: Callable[[str], None] = print) -> int:
    """Read and run inputs until Ctrl-D, `quit` or the end of the input; returns the exit code (0)."""
    session.on_print = write
    write(BANNER)
    write(where_text(session))
    while True:
        try:
            text = reader.read()
        except KeyboardInterrupt:  # Ctrl-C at the prompt: the line is dropped
            continue
        except EOFError:
            write("")
            return 0
        try:
            handle(session, text, write)
        except Quit:
            return 0
        except KeyboardInterrupt:  # Ctrl-C outside a motion (which the executor turns into a result)
            write("interrupted")
