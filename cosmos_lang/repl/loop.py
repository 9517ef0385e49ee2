"""The read-execute-print loop: a monitor command or the task language, one input at a time."""

from __future__ import annotations

from typing import Callable

from cosmos_lang.errors import CosmosError
from cosmos_lang.lang.source import CompileError
from cosmos_lang.repl.commands import Quit, command_of, run_command
from cosmos_lang.repl.state import Outcome, ReplSession, where_text
from cosmos_lang.runtime.outcome import ExpectationResult

BANNER = "COSMOS REPL: the simulated PUMA 560 is at its start. `help` lists the monitor commands; Ctrl-D ends."


def result_line(item) -> str:
    """A motion segment's or an expectation's result, as one line."""
    if isinstance(item, ExpectationResult):
        return f"  {item.text}: {'ok' if item.passed else 'FAILED'} ({item.observed})"
    label = f" ({item.label})" if item.label else ""
    detail = f": {item.detail}" if item.detail and item.failed else ""
    return (f"  {item.statement}: {item.outcome}{label}{detail}  [{item.duration_s:.2f} s, max error {item.max_error_mm:.1f} mm, "
            f"max force {item.max_force_N:.1f} N]")


def report(outcome: Outcome, write: Callable[[str], None]) -> None:
    """How the input ended, if it did not succeed (its segments were reported as they ended)."""
    result = outcome.result
    if result is not None and not result.ok:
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
    session.on_result = lambda item: write(result_line(item))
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
