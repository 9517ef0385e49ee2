"""One look at a program as an editor has it: its errors (as `cosmos check` gives them), its names, its values.

`analyse` parses the text once, compiles it from that tree (every error of the parser and the checker:
units, reach, joint limits along paths, obstacles) and walks the tree for the names (`symbols.py`). Nothing
here speaks the protocol: `server.py` turns an `Analysis` into LSP messages.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from cosmos_lang.lang.compile import Compiler
from cosmos_lang.lang.parsing.pieces import parse_in_pieces
from cosmos_lang.lang.scope import Binding, BindingKind
from cosmos_lang.lang.source import CompileError, CompileErrors
from cosmos_lang.lsp.symbols import SymbolTable


@dataclass
class Analysis:
    """A program's text, its errors, its names and (where they compiled) their values."""

    path: Path  # absolute: the spans' filename for this file, an included file's its own absolute path
    text: str
    errors: list[CompileError] = field(default_factory=list)
    table: SymbolTable | None = None  # None when the text does not parse
    bindings: dict[str, Binding] = field(default_factory=dict)  # the top-level names the compiler bound
    tools: tuple[str, ...] = ()  # the arm's tools (`tool NAME`)

    @property
    def filename(self) -> str:
        return str(self.path)

    def builtin_names(self) -> list[str]:
        return sorted(n for n, b in self.bindings.items() if b.kind is BindingKind.BUILTIN)


def _errors_of(error: CompileError) -> list[CompileError]:
    return list(error.errors) if isinstance(error, CompileErrors) else [error]


def analyse(text: str, path: str | Path) -> Analysis:
    """The analysis of `text`, the content of the file at `path` (its `include`s are read from its folder)."""
    path = Path(path).resolve()
    analysis = Analysis(path, text)
    try:
        program = parse_in_pieces(text, str(path))  # an editor sends the text again at every keystroke
    except CompileError as error:
        analysis.errors = _errors_of(error)
        return analysis
    analysis.table = SymbolTable(program, text, path)
    compiler = Compiler(str(path), text, path.parent)
    try:
        compiler.compile(program)
    except CompileError as error:
        analysis.errors = _errors_of(error)
    analysis.bindings = dict(compiler.globals.names)
    analysis.tools = tuple(sorted(compiler.ctx.params.tools))
    return analysis

