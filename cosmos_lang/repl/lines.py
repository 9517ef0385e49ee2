"""Where the lines of an input's compiled program came from, so that messages name the user's lines.

Each input is compiled as a whole program: the session's settings, `start at`, the declarations
kept so far, then the input (lang/session.py). The runtime's messages count lines of that
program ("line 6: guard: guard at line 3 ..."); the REPL says them in the input's lines: at a
prompt each input counts from 1, from a pipe the lines count through the whole stream, and a
declaration loaded from a file is on that file's line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from cosmos_lang.lang.session import SCENE_KINDS, Compiled, Declared

_LINE = re.compile(r"(\bat )?\bline (\d+)\b")


@dataclass(frozen=True)
class Origin:
    """Where a kept declaration was written: `line` of `file` (None: the session's input)."""

    line: int
    file: str | None = None

    def words(self, offset: int = 0) -> str:
        return f"line {self.line + offset}" + (f" of {self.file}" if self.file else "")


@dataclass(frozen=True)
class LineMap:
    """The compiled program's lines: from `input_line` on, the input (its line 1 is `first_line`); before, `prefix`."""

    input_line: int
    first_line: int = 1
    prefix: tuple[str | None, ...] = ()  # for each line before the input: where it was written, if known

    def where(self, line: int) -> str | None:
        """`line N` (of a file) for a line of the compiled program; None for an earlier input's line, not known."""
        if line >= self.input_line:
            return f"line {line - self.input_line + self.first_line}"
        return self.prefix[line - 1] if 1 <= line <= len(self.prefix) else None

    def relocate(self, message: str) -> str:
        """A runtime message with each `line N` of the compiled program said where the user wrote it."""

        def say(match: re.Match) -> str:
            at, where = match.group(1) or "", self.where(int(match.group(2)))
            if where is None:
                return "in an earlier input" if at else "an earlier input"
            return at + where

        return _LINE.sub(say, message)


def line_map(compiled: Compiled, declarations: list[Declared], origins: list[Origin | None], first_line: int) -> LineMap:
    """The map for `compiled`, whose prefix held `declarations` (written at `origins`)."""
    prefix: list[str | None] = []
    for kind in SCENE_KINDS:
        if kind in compiled.settings:
            prefix += [None] * (compiled.settings[kind].count("\n") + 1)
    prefix.append(None)  # start at joints(...)
    for declared, origin in zip(declarations, origins):
        n = declared.text.count("\n") + 1
        prefix += [origin.words(k) if origin is not None else None for k in range(n)]
    if len(prefix) != compiled.input_line - 1:  # the prefix is not laid out as assumed: say nothing rather than wrong
        prefix = []
    return LineMap(compiled.input_line, first_line, tuple(prefix))


def origins_of(compiled: Compiled, first_line: int | None) -> list[Origin | None]:
    """Where each declaration of the input was written (None each if the input's lines are not numbered)."""
    out: list[Origin | None] = []
    position = 0
    for declared in compiled.declarations:
        at = compiled.text.find(declared.text, position)
        if first_line is None or at < 0:
            out.append(None)
            continue
        out.append(Origin(first_line + compiled.text.count("\n", 0, at)))
        position = at + len(declared.text)
    return out
