"""The read-execute-print loop: a monitor command or the task language, one input at a time.

At a prompt the session goes on after any mistake or failure, and ends with exit code 0.
From a pipe (`cosmos repl < steps.txt`) it is a script: the lines count through the input,
and the first bad statement (exit 2) or failed task (exit 1) ends it, as `set -e` ends a shell
script: the steps after it were written for an arm where that step would have left it.
`keep_going` runs the rest anyway, and the exit code is still the worst one met.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, replace
from typing import Callable

from cosmos_lang.errors import CosmosError
from cosmos_lang.lang.session import INPUT
from cosmos_lang.lang.source import CompileError, CompileErrors
from cosmos_lang.repl.commands import Quit, command_of, run_command
from cosmos_lang.repl.lines import LineMap
from cosmos_lang.repl.state import Outcome, ReplSession, where_text
from cosmos_lang.runtime.outcome import ExpectationResult, RunStatus, SegmentOutcome, describe_internal_error, outcome_line
from cosmos_lang.wording import counted

BANNER = "COSMOS REPL: the simulated {arm} is at its start. `help` lists the monitor commands; Ctrl-D ends."
EXIT_OK, EXIT_TASK_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130
HOLDS = "the arm holds where it is; the session goes on"


def result_line(item, lines: LineMap | None = None) -> str:
    """A motion segment's or an expectation's result, as one line."""
    if isinstance(item, ExpectationResult):
        return f"  {item.text}: {'ok' if item.passed else 'FAILED'} ({item.observed})"
    label = f" ({item.label})" if item.label else ""
    if item.outcome == SegmentOutcome.INTERRUPTED:
        how = f"{item.outcome} ({item.detail})" if item.detail else item.outcome  # "interrupted (Ctrl-C)"
    else:
        detail = item.detail if lines is None else lines.relocate(item.detail)
        how = f"{item.outcome}{label}" + (f": {detail}" if item.detail and item.failed else "")
    return (f"  {item.statement}: {how}  [{item.duration_s:.2f} s, max error {item.max_error_mm:.1f} mm, "
            f"max force {item.max_force_N:.1f} N]")


@dataclass
class Failure:
    """Why an input did not succeed: its exit code and where, in the input's lines."""

    code: int
    line: int
    what: str


def report(outcome: Outcome, write: Callable[[str], None], goes_on: bool = True, debug: bool = False) -> Failure | None:
    """What an input's failure means, said once (its segments and expectations were reported as they
    ended); returns the failure, or None if the input succeeded."""
    result, lines = outcome.result, outcome.lines
    if result is None or result.ok:
        return None
    failed_segment = result.segments[-1] if result.segments and result.segments[-1].failed else None
    failed_expect = next((e for e in result.expectations if not e.passed), None)
    code = EXIT_INTERRUPTED if result.status == RunStatus.INTERRUPTED else EXIT_TASK_FAILED
    if failed_segment is not None:  # its line said how it ended
        where, what = failed_segment.line, "interrupted" if code == EXIT_INTERRUPTED else "the task failed"
        if goes_on:
            write(HOLDS)
    elif failed_expect is not None:  # its line said FAILED, and the arm did not stop
        where, what = failed_expect.line, "an expectation failed"
    else:  # `stop`, a fault between motions, Ctrl-C between motions: not said yet
        where, what = lines.input_line, lines.relocate(outcome_line(result, debug, write))
        said = what if what.startswith(result.status) else f"{result.status}: {what}"  # not "interrupted: interrupted ..."
        write(said + ("; the session goes on" if goes_on else ""))
    return Failure(code, _input_line(lines, where), what)


def _input_line(lines: LineMap, line: int) -> int:
    """The line of the input for a line of the compiled program (the input's first line if it is not in it)."""
    return max(line, lines.input_line) - lines.input_line + lines.first_line


def _on_input_lines(error: CompileError, first_line: int) -> CompileError:
    """`error` with its lines counted from the input's first line (from a pipe: the stream's lines)."""
    errors = error.errors if isinstance(error, CompileErrors) else [error]
    shifted = []
    for e in errors:
        if e.span.filename == INPUT and first_line != 1:
            span = replace(e.span, line=e.span.line + first_line - 1, end_line=e.span.end_line + first_line - 1)
            e = CompileError(e.message, span, e.hint, e.source_line)
        shifted.append(e)
    return CompileErrors(shifted) if isinstance(error, CompileErrors) else shifted[0]


def handle(session: ReplSession, text: str, write: Callable[[str], None], first_line: int | None = None,
           goes_on: bool = True, debug: bool = False) -> Failure | None:
    """One input; mistakes are shown (caret messages), failures said once. Quit ends the session.

    `first_line`: the input's first line when the lines are numbered through the input (a pipe).
    Returns what went wrong, if anything: a bad statement (exit 2) or a failed task (exit 1; also a bug
    in COSMOS, said in one line, its traceback shown with `debug`).
    """
    if not text.strip():
        return None
    command = command_of(text)
    line = first_line or 1
    try:
        if command is not None:
            run_command(session, command, write, first_line)
            return None
        return report(session.execute(text, first_line), write, goes_on, debug)
    except CompileError as error:
        write(_on_input_lines(error, line).format())
        return Failure(EXIT_BAD_INPUT, line, "a bad statement")
    except CosmosError as error:
        where = f"{INPUT}:{line}: " if first_line is not None else ""
        write(f"{where}error: {error}")
        return Failure(EXIT_BAD_INPUT, line, f"`{command.word}` failed" if command is not None else "a bad input")
    except (Quit, KeyboardInterrupt):
        raise
    except Exception as error:  # a bug of ours: one line, and the session goes on
        write(describe_internal_error(error, debug, write))
        return Failure(EXIT_TASK_FAILED, line, "an internal error")


def repl(session: ReplSession, reader, write: Callable[[str], None] = print, *, script: bool | None = None,
         keep_going: bool = False, warn: Callable[[str], None] | None = None, debug: bool = False) -> int:
    """Read and run inputs until Ctrl-D, `quit` or the end of the input; returns the exit code.

    `script` (default: the reader numbers its lines, i.e. the input is not a terminal): the lines
    count through the input, and the first failure ends the session with its exit code, unless
    `keep_going`. `warn` says why (stderr). Otherwise each input counts from 1 and the exit code is 0.
    """
    script = reader.numbered if script is None else script
    warn = warn or (lambda line: print(line, file=sys.stderr, flush=True))
    goes_on = not script or keep_going
    session.on_print = write
    session.on_result = lambda item: write(result_line(item, session.lines))
    write(BANNER.format(arm=session.program.robot.model().name))
    write(where_text(session))
    worst: Failure | None = None
    failures = 0
    while True:
        try:
            text = reader.read()
        except KeyboardInterrupt:  # Ctrl-C at the prompt: the line is dropped; in a script it ends it
            if script:
                warn(f"cosmos repl: interrupted at line {reader.first_line} of the input")
                return EXIT_INTERRUPTED
            continue
        except EOFError:
            write("")
            break
        first_line = reader.first_line if script else None
        try:
            failure = handle(session, text, write, first_line, goes_on, debug)
        except Quit:
            break
        except KeyboardInterrupt:  # Ctrl-C outside a motion (which the executor turns into a result)
            write("interrupted")
            failure = Failure(EXIT_INTERRUPTED, first_line or 1, "interrupted")
        if failure is None or not script:
            continue
        failures += 1
        worst = failure if worst is None or _severity(failure.code) > _severity(worst.code) else worst
        if failure.code == EXIT_INTERRUPTED or not keep_going:
            rest = "" if failure.code == EXIT_INTERRUPTED else "; the rest of the input is not run (--keep-going runs it)"
            warn(f"cosmos repl: stopped at line {failure.line} of the input ({failure.what}){rest}")
            return failure.code
    if worst is not None:
        warn(f"cosmos repl: {counted(failures, 'input')} failed; the exit code is that of line {worst.line} ({worst.what})")
        return worst.code
    return EXIT_OK


def _severity(code: int) -> int:
    """Which exit code wins when several inputs failed: interrupted, then a bad statement, then a failed task."""
    return {EXIT_INTERRUPTED: 3, EXIT_BAD_INPUT: 2, EXIT_TASK_FAILED: 1}.get(code, 0)
