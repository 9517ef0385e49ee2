"""Source positions and the errors a program can have, with file:line:col, caret and hint."""

from __future__ import annotations

from dataclasses import dataclass

from cosmos_lang.errors import CosmosError


@dataclass(frozen=True)
class Span:
    """Where a piece of a program is: 1-based line and column, end exclusive."""

    filename: str
    line: int
    column: int
    end_line: int
    end_column: int

    def __str__(self) -> str:
        return f"{self.filename}:{self.line}:{self.column}"


NO_SPAN = Span("<builtin>", 1, 1, 1, 1)


def statement_code(lines: list[str]) -> str:
    """A statement written over `lines` as one line of code: each without its comment, joined by a space."""
    return " ".join(code for code in map(code_of, lines) if code)


def code_of(line: str) -> str:
    """A source line without its comment (a # outside a string starts one) and surrounding blanks."""
    quoted = False
    for i, char in enumerate(line):
        if char == '"':
            quoted = not quoted
        elif char == "#" and not quoted:
            return line[:i].strip()
    return line.strip()


class CompileError(CosmosError):
    """One error in a program: `.filename`, `.line`, `.column` (1-based), `.message`, `.hint`."""

    def __init__(self, message: str, span: Span, hint: str | None = None, source_line: str | None = None,
                 notes: tuple[str, ...] = ()):
        super().__init__(message, where=str(span), hint=hint)
        self.span = span
        self.filename, self.line, self.column = span.filename, span.line, span.column
        self.source_line = source_line
        self.notes = tuple(notes)  # more context: where a procedure with this error was called, ...
        self.calls: tuple[tuple[tuple[str, Span], ...], ...] = ()  # in a procedure: the calls it fails in (with_calls)

    def with_calls(self, chains) -> "CompileError":
        """The same error found in a procedure's body, noting the calls it fails in (a new error).

        `chains`: for each call the statement fails in, the calls being expanded, (name, call
        site), outermost first.
        """
        error = CompileError(self.message, self.span, self.hint, self.source_line, self.notes + call_notes(chains, self.filename))
        error.calls = tuple(chains)
        return error

    def format(self) -> str:
        """`file:line:col: error: message`, the line, a caret under the spot, the hint and the notes."""
        text = f"{self.span}: error: {self.message}"
        if self.source_line is not None:
            line = self.source_line.rstrip("\n").expandtabs(1)
            width = 1
            if self.span.end_line == self.span.line and self.span.end_column > self.span.column:
                width = self.span.end_column - self.span.column
            width = max(1, min(width, len(line) - self.span.column + 1))
            text += f"\n    {line}\n    {' ' * (self.span.column - 1)}^{'~' * (width - 1)}"
        if self.hint:
            text += f"\n  hint: {self.hint}"
        for note in self.notes:
            text += f"\n  note: {note}"
        return text

    def __str__(self) -> str:
        return self.format()

    def to_dict(self) -> dict:
        return {
            "file": self.filename,
            "line": self.line,
            "column": self.column,
            "end_line": self.span.end_line,
            "end_column": self.span.end_column,
            "message": self.message,
            "hint": self.hint,
            "notes": list(self.notes),
        }


def call_notes(chains, filename: str) -> tuple[str, ...]:
    """'called from line 12' (and the other calls the same statement fails in), for an error in a procedure."""

    def where(span: Span) -> str:
        return f"line {span.line}" if span.filename == filename else f"{span.filename}:{span.line}"

    def chain_text(chain) -> str:
        *outer, (_, site) = chain  # the innermost call is the one whose body has the error
        text = where(site)
        if outer:
            text += f" (in '{outer[-1][0]}', called from " + ", from ".join(where(s) for _, s in reversed(outer)) + ")"
        return text

    notes = [f"called from {chain_text(chains[0])}"]
    others = [chain_text(c) for c in chains[1:]]
    if others:
        plain = all(text.startswith("line ") and text[5:].isdigit() for text in others)
        shown = [text[5:] for text in others] if plain and len(others) > 1 else others
        shown = shown[:8] + ([f"{len(shown) - 8} more"] if len(shown) > 8 else [])
        listed = shown[0] if len(shown) == 1 else ", ".join(shown[:-1]) + " and " + shown[-1]
        notes.append(f"the same statement fails when called from {'lines ' if plain and len(others) > 1 else ''}{listed}")
    return tuple(notes)


class Reported(CompileError):
    """An expression used a name whose declaration already failed: its error is reported, not this one."""

    def __init__(self, span: Span):
        super().__init__("(a name whose declaration failed)", span)


class CompileErrors(CompileError):
    """Several errors at once; it reads as its first one (`.filename`, `.line`, ...), all are in `.errors`."""

    def __init__(self, errors: list[CompileError]):
        if not errors:
            raise ValueError("CompileErrors needs at least one error")
        first = errors[0]
        super().__init__(first.message, first.span, first.hint, first.source_line, first.notes)
        self.calls = first.calls
        self.errors = list(errors)

    def format(self) -> str:
        return "\n".join(e.format() for e in self.errors)


class Sources:
    """The text of every file of a program, to quote a line under an error."""

    def __init__(self) -> None:
        self._lines: dict[str, list[str]] = {}

    def add(self, filename: str, text: str) -> None:
        self._lines[filename] = text.splitlines()

    def line(self, span: Span) -> str | None:
        lines = self._lines.get(span.filename)
        if lines is None or not 1 <= span.line <= len(lines):
            return None
        return lines[span.line - 1]

    def statement(self, span: Span) -> str | None:
        """The code of the statement at `span`: its lines without comments, joined by a space."""
        lines = self._lines.get(span.filename)
        if lines is None or not 1 <= span.line <= len(lines):
            return None
        return statement_code(lines[span.line - 1 : max(span.line, span.end_line)])

    def error(self, message: str, span: Span, hint: str | None = None) -> CompileError:
        return CompileError(message, span, hint, self.line(span))
