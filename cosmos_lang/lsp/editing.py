"""What the editor asks at a cursor, answered from an `Analysis`: completion, hover, definition, references,
the outline and renaming. Positions here are the language's (1-based line and column, `Span`s); the server
converts them to the protocol's.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, fields, is_dataclass

from cosmos_lang.lang.builtins import BUILTINS
from cosmos_lang.lang.parsing import keywords
from cosmos_lang.lang.parsing.expected import expected_after
from cosmos_lang.lang.session import describe
from cosmos_lang.lang.source import Span, code_of
from cosmos_lang.lang.units import UNITS
from cosmos_lang.lsp.analysis import Analysis
from cosmos_lang.lsp.reference import keyword_entry
from cosmos_lang.lsp.symbols import Occurrence, Symbol, SymbolKind

_WORD_BEFORE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*$")
_NUMBER_BEFORE = re.compile(r"(?<![A-Za-z0-9_.])(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?[ \t]+$")
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


class CompletionKind:
    KEYWORD, NAME, FUNCTION, UNIT = "keyword", "name", "function", "unit"


@dataclass(frozen=True)
class Completion:
    label: str
    kind: str  # CompletionKind
    detail: str = ""


def _prefix(text: str, line: int, column: int) -> str:
    """The text before (line, column), 1-based."""
    lines = text.split("\n")
    before = lines[: line - 1] + [lines[line - 1][: column - 1] if line - 1 < len(lines) else ""]
    return "\n".join(before)


def completions(analysis: Analysis, line: int, column: int) -> list[Completion]:
    """What may be written at (line, column): the grammar's words there, the names in scope, units after a number."""
    prefix = _prefix(analysis.text, line, column)
    typed = _WORD_BEFORE.search(prefix)
    start = prefix[: typed.start()] if typed else prefix
    if _NUMBER_BEFORE.search(start.split("\n")[-1]):
        return [Completion(unit, CompletionKind.UNIT) for unit in UNITS]
    if re.search(r"(^|\n)[ \t]*tool[ \t]+$", start):
        return [Completion(name, CompletionKind.NAME, "tool") for name in analysis.tools]
    expected = expected_after(start)
    if expected is None:  # an error before the cursor: what may follow on this line alone
        expected = expected_after(code_of(start.split("\n")[-1]) + " " if start.split("\n")[-1].strip() else "")
    if expected is None:
        return []
    items = [Completion(word, CompletionKind.KEYWORD) for word in sorted(expected.words) if word.isidentifier()]
    if expected.name:
        seen = {item.label for item in items}
        for symbol in _visible(analysis, line):
            if symbol.name not in seen:
                seen.add(symbol.name)
                items.append(Completion(symbol.name, CompletionKind.NAME, str(symbol.kind)))
        for name in analysis.builtin_names():
            if name not in seen:
                seen.add(name)
                items.append(Completion(name, CompletionKind.NAME, "predefined"))
        for name, (arity, _, _) in sorted(BUILTINS.items()):
            if name not in seen:
                items.append(Completion(name, CompletionKind.FUNCTION, f"{name}({arity} argument{'s' if arity != 1 else ''})"))
    return items


def _visible(analysis: Analysis, line: int) -> list[Symbol]:
    """The program's top-level names, and the names declared in a block of this file that encloses `line`."""
    table = analysis.table
    if table is None:
        return []
    out = []
    for symbol in table.symbols:
        if symbol.top_level:
            out.append(symbol)
        elif symbol.name_span.filename == analysis.filename and symbol.statement_span.line <= line:
            out.append(symbol)
    return out


# ---------------------------------------------------------------- hover
def hover(analysis: Analysis, line: int, column: int) -> str | None:
    """Markdown for the name or word at (line, column)."""
    occurrence = occurrence_at(analysis, line, column)
    if occurrence is not None and occurrence.symbol is not None:
        return _symbol_text(analysis, occurrence.symbol)
    word = _word_at(analysis.text, line, column)
    if word is None:
        return None
    binding = analysis.bindings.get(word)
    if binding is not None and binding.kind.value == "builtin":
        value = describe(binding.value)
        return f"**{word}** (predefined){': ' + value if value else ''}"
    if word in keywords() or word in BUILTINS or word in UNITS:
        return keyword_entry(word)
    return None


def _symbol_text(analysis: Analysis, symbol: Symbol) -> str:
    table = analysis.table
    lines = table.file_lines(symbol.statement_span.filename) if table is not None else []
    s = symbol.statement_span
    statement = "\n".join(lines[s.line - 1 : max(s.line, s.end_line)]) if lines else ""
    where = "this file" if s.filename == analysis.filename else s.filename
    text = f"**{symbol.kind}** `{symbol.name}` (line {s.line} of {where})"
    binding = analysis.bindings.get(symbol.name) if symbol.top_level else None
    if binding is not None:
        value = describe(binding.value) or _object_text(binding.value)
        if value:
            text += f"\n\n{value}"
    if statement:
        text += f"\n\n```cosmos\n{statement.strip()}\n```"
    return text


def _object_text(value) -> str:
    """An obstacle's or a fixture's parts (shape and size in mm, as the program writes them), where it is."""
    parts = getattr(value, "parts", None)
    if not parts:
        return ""
    described = []
    for placed in parts:
        shape, sizes = placed.shape, []
        for f in fields(shape) if is_dataclass(shape) else ():
            v, name = getattr(shape, f.name), f.name.removesuffix("_m")
            scale = 2e3 if name.startswith("half_") else 1e3  # the program gives the whole length, the model half
            name = name.removeprefix("half_")
            if isinstance(v, float):
                sizes.append(f"{name} {v * scale:g} mm")
            elif isinstance(v, tuple) and all(isinstance(x, float) for x in v):
                sizes.append(f"{name} ({', '.join(f'{x * scale:g}' for x in v)}) mm")
        described.append(f"{type(shape).__name__.lower()} {', '.join(sizes)}".strip())
    where = " at (" + ", ".join(f"{1e3 * v:.1f}" for v in value.pose.position_m) + ") mm" if getattr(value, "pose", None) else ""
    influence = f"; influence {value.rho0_m * 1e3:g} mm" if getattr(value, "rho0_m", None) else ""
    return "; ".join(described) + where + influence


def _word_at(text: str, line: int, column: int) -> str | None:
    lines = text.split("\n")
    if not 1 <= line <= len(lines):
        return None
    row = lines[line - 1]
    for match in re.finditer(r"[A-Za-z_][A-Za-z0-9_]*", row):
        if match.start() + 1 <= column <= match.end():
            return match.group(0)
    return None


# ---------------------------------------------------------------- names
def occurrence_at(analysis: Analysis, line: int, column: int, filename: str | None = None) -> Occurrence | None:
    if analysis.table is None:
        return None
    return analysis.table.at(filename or analysis.filename, line, column)


def definition(analysis: Analysis, line: int, column: int) -> Span | None:
    """Where the name at (line, column) is declared (in this file or an included one)."""
    occurrence = occurrence_at(analysis, line, column)
    return occurrence.symbol.name_span if occurrence is not None and occurrence.symbol is not None else None


def references(analysis: Analysis, line: int, column: int, include_declaration: bool = True) -> list[Span]:
    occurrence = occurrence_at(analysis, line, column)
    if occurrence is None or occurrence.symbol is None:
        return []
    return [o.span for o in analysis.table.uses_of(occurrence.symbol) if include_declaration or not o.declaration]


class RenameError(ValueError):
    """A rename that cannot be made (the message says why)."""


def rename(analysis: Analysis, line: int, column: int, new_name: str) -> list[Span]:
    """The spans to replace by `new_name` to rename the name at (line, column) everywhere it is used."""
    occurrence = occurrence_at(analysis, line, column)
    if occurrence is None or occurrence.symbol is None:
        raise RenameError("no name declared by the program here")
    if not _IDENTIFIER.match(new_name):
        raise RenameError(f"'{new_name}' is not a name (a letter or _, then letters, digits or _)")
    if new_name in keywords() or new_name in BUILTINS:
        raise RenameError(f"'{new_name}' is a word of the language or a built-in function")
    symbol = occurrence.symbol
    # any declaration of the name, in any scope: a use renamed inside a procedure with a parameter of that
    # name would mean the parameter (conservative: a name declared anywhere is refused)
    taken = {s.name for s in analysis.table.symbols} | set(analysis.bindings)
    if new_name != symbol.name and new_name in taken:
        raise RenameError(f"'{new_name}' is already declared")
    return [o.span for o in analysis.table.uses_of(symbol)]


def outline(analysis: Analysis) -> list[Symbol]:
    """The names declared at the top of this file (frames, objects, procedures, constants, variables)."""
    if analysis.table is None:
        return []
    return [s for s in analysis.table.symbols if s.top_level and s.name_span.filename == analysis.filename
            and s.kind is not SymbolKind.FLAG]
