"""The names of a program: where each is declared and every place it is used, across its `include`s.

A walk over the syntax trees (the program's, then each included file's where its `include` stands, in the
including scope, as `lang.flow.include` compiles it) with the language's scoping: a procedure's parameters
and a block's declarations are seen inside it only; a flag (`until ... as NAME`) is program-wide.
A use resolves to the innermost declaration of its name seen so far, else to one declared later at the top
level (a procedure may be called above its declaration). The syntax trees carry each statement's span; a
declared name's own span is found in its statement's text (after the statement's first word).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, fields, is_dataclass
from enum import StrEnum
from pathlib import Path

from cosmos_lang.lang import ast
from cosmos_lang.lang.source import Span


class SymbolKind(StrEnum):
    CONST = "const"
    LET = "let"
    FRAME = "frame"
    OBSTACLE = "obstacle"
    FIXTURE = "fixture"
    PROC = "proc"
    PARAM = "param"
    CAPTURED = "captured"  # here NAME
    FLAG = "flag"  # until ... as NAME


@dataclass(frozen=True)
class Symbol:
    name: str
    kind: SymbolKind
    name_span: Span  # the name where it is declared (filename: the file's absolute path)
    statement_span: Span  # the declaring statement
    top_level: bool


@dataclass(frozen=True)
class Occurrence:
    """A name in the text: its declaration or a use (symbol None: not declared by the program)."""

    name: str
    span: Span
    symbol: Symbol | None
    declaration: bool


_DECLARE_KINDS = {ast.DeclareKind.CONST: SymbolKind.CONST, ast.DeclareKind.LET: SymbolKind.LET, ast.DeclareKind.FRAME: SymbolKind.FRAME}
_OBJECT_KINDS = {ast.ObjectKind.OBSTACLE: SymbolKind.OBSTACLE, ast.ObjectKind.FIXTURE: SymbolKind.FIXTURE}


class _Files:
    """The text of each file walked, by absolute path (for the declared names' spans)."""

    def __init__(self) -> None:
        self.lines: dict[str, list[str]] = {}

    def name_span(self, span: Span, name: str, after: str | None = None) -> Span:
        """`name` as a whole word in the statement at `span`, past its first word (or past the word `after`)."""
        lines = self.lines.get(span.filename, [])
        word = re.compile(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])")
        skip = re.compile(rf"\b{after}\b" if after else r"[A-Za-z_][A-Za-z0-9_]*")
        for number in range(span.line, min(span.end_line, len(lines)) + 1):
            text = lines[number - 1]
            start = span.column - 1 if number == span.line else 0
            if number == span.line:
                first = skip.search(text, start)
                start = first.end() if first is not None else start
            found = word.search(text, start)
            if found is not None:
                return Span(span.filename, number, found.start() + 1, number, found.end() + 1)
        return Span(span.filename, span.line, span.column, span.line, span.column + len(name))


def at_start(span: Span, name: str) -> Span:
    return Span(span.filename, span.line, span.column, span.line, span.column + len(name))


class SymbolTable:
    """Every declaration and use of a name in a program and its includes."""

    def __init__(self, program: ast.Program, text: str, path: Path):
        self.path = path.resolve()
        self.symbols: list[Symbol] = []
        self.occurrences: list[Occurrence] = []
        self._files = _Files()
        self._files.lines[program.filename] = text.splitlines()
        self._unresolved: list[tuple[str, Span]] = []  # uses not seen declared yet: resolved at the end
        self._seen_files: set[Path] = {self.path}
        self._top: dict[str, Symbol] = {}
        self._walk(program.statements, [self._top], self.path.parent, top=True)
        for name, span in self._unresolved:
            self.occurrences.append(Occurrence(name, span, self._top.get(name), False))
        self.occurrences.sort(key=lambda o: (o.span.filename, o.span.line, o.span.column))

    # ------------------------------------------------------------ queries
    def at(self, filename: str, line: int, column: int) -> Occurrence | None:
        """The name at 1-based (line, column) of `filename`, if any."""
        for o in self.occurrences:
            s = o.span
            if s.filename == filename and s.line == line and s.column <= column <= s.end_column:
                return o
        return None

    def uses_of(self, symbol: Symbol) -> list[Occurrence]:
        """The declaration of `symbol` and its uses."""
        return [o for o in self.occurrences if o.symbol == symbol]

    def file_lines(self, filename: str) -> list[str]:
        return self._files.lines.get(filename, [])

    # ------------------------------------------------------------ the walk
    def _declare(self, scopes: list[dict], name: str, kind: SymbolKind, span: Span, statement: Span, program_wide=False) -> None:
        top = program_wide or len(scopes) == 1
        if kind is SymbolKind.FLAG and name in self._top and self._top[name].kind is SymbolKind.FLAG:
            self.occurrences.append(Occurrence(name, span, self._top[name], False))  # a flag set again: a use of it
            return
        symbol = Symbol(name, kind, span, statement, top)
        (scopes[0] if program_wide else scopes[-1])[name] = symbol
        self.symbols.append(symbol)
        self.occurrences.append(Occurrence(name, span, symbol, True))

    def _use(self, scopes: list[dict], name: str, span: Span) -> None:
        for scope in reversed(scopes):
            if name in scope:
                self.occurrences.append(Occurrence(name, span, scope[name], False))
                return
        self._unresolved.append((name, span))

    def _walk(self, statements, scopes: list[dict], folder: Path, top: bool) -> None:
        for s in statements:
            self._statement(s, scopes, folder, top)

    def _statement(self, s, scopes: list[dict], folder: Path, top: bool) -> None:
        files = self._files
        match s:
            case ast.Declare():
                self._expressions(s.value, scopes)
                if s.vary is not None:
                    self._expressions(s.vary, scopes)
                self._declare(scopes, s.name, _DECLARE_KINDS[s.kind], files.name_span(s.span, s.name), s.span)
            case ast.Assign():
                self._expressions(s.value, scopes)
                self._use(scopes, s.name, at_start(s.span, s.name))
            case ast.ObjectDecl():
                for child in (s.parts, s.at, s.options, s.vary):
                    self._expressions(child, scopes)
                self._declare(scopes, s.name, _OBJECT_KINDS[s.kind], files.name_span(s.span, s.name), s.span)
            case ast.ProcDecl():
                self._declare(scopes, s.name, SymbolKind.PROC, files.name_span(s.span, s.name), s.span)
                inner: dict = {}
                for p in s.params:
                    symbol = Symbol(p.name, SymbolKind.PARAM, at_start(p.span, p.name), p.span, False)
                    inner[p.name] = symbol
                    self.symbols.append(symbol)
                    self.occurrences.append(Occurrence(p.name, symbol.name_span, symbol, True))
                self._walk(s.body, [*scopes, inner], folder, False)
            case ast.CallStmt():
                self._use(scopes, s.name, at_start(s.span, s.name))
                self._expressions(s.args, scopes)
            case ast.HereStmt():
                self._declare(scopes, s.name, SymbolKind.CAPTURED, files.name_span(s.span, s.name), s.span)
            case ast.Include():
                self._include(s, scopes, folder)
            case ast.If():
                self._expressions(s.condition, scopes)
                self._walk(s.then, [*scopes, {}], folder, False)
                self._walk(s.otherwise, [*scopes, {}], folder, False)
            case ast.While() | ast.Repeat():
                self._expressions(s.condition if isinstance(s, ast.While) else s.count, scopes)
                self._walk(s.body, [*scopes, {}], folder, False)
            case ast.Comply():
                self._expressions((s.frame, s.axes), scopes)
                self._walk(s.body, [*scopes, {}], folder, False)
            case ast.Motion() | ast.Wait():
                items = s.until
                self._expressions(tuple(getattr(s, f.name) for f in fields(s) if f.name not in ("until", "span")), scopes)
                for item in items:
                    self._expressions((item.condition, item.timeout), scopes)
                    if item.label is not None:
                        span = files.name_span(item.span, item.label, after="as")
                        self._declare(scopes, item.label, SymbolKind.FLAG, span, item.span, program_wide=True)
            case _:
                self._expressions(tuple(getattr(s, f.name) for f in fields(s) if f.name != "span"), scopes)

    def _include(self, s: ast.Include, scopes: list[dict], folder: Path) -> None:
        from cosmos_lang.lang.parsing import parse  # (the compiler reads it the same way: lang.flow.include)

        path = (folder / s.path).resolve()
        if path in self._seen_files or not path.is_relative_to(self.path.parent) or not path.is_file():
            return
        self._seen_files.add(path)
        try:
            text = path.read_text(encoding="utf-8")
            program = parse(text, str(path))
        except Exception:  # noqa: BLE001 - an include that does not read or parse: the compiler's diagnostics say why
            return
        self._files.lines[str(path)] = text.splitlines()
        self._walk(program.statements, scopes, path.parent, True)

    def _expressions(self, node, scopes: list[dict]) -> None:
        """The uses of names within `node` (an expression, a statement part, or a tuple of them)."""
        stack = [node]
        while stack:
            n = stack.pop()
            if n is None or isinstance(n, (str, int, float, bool)):
                continue
            if isinstance(n, tuple):
                stack.extend(reversed(n))
                continue
            if isinstance(n, ast.Name):
                self._use(scopes, n.name, n.span)
            elif isinstance(n, ast.FrameRef):
                if n.kind is ast.FrameRefKind.NAMED and n.name is not None:
                    self._use(scopes, n.name, _frame_name_span(self._files, n))
            elif isinstance(n, ast.Call):
                if any(n.name in scope for scope in scopes):
                    self._use(scopes, n.name, at_start(n.span, n.name))
                stack.extend(reversed(n.args))
            elif is_dataclass(n):
                stack.extend(getattr(n, f.name) for f in reversed(fields(n)) if f.name != "span")


def _frame_name_span(files: _Files, ref: ast.FrameRef) -> Span:
    lines = files.lines.get(ref.span.filename, [])
    if 1 <= ref.span.line <= len(lines) and lines[ref.span.line - 1][ref.span.column - 1:].startswith(ref.name):
        return at_start(ref.span, ref.name)
    return files.name_span(Span(ref.span.filename, ref.span.line, ref.span.column, ref.span.end_line, ref.span.end_column), ref.name, after="in")
