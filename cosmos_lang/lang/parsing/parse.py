"""Source text to syntax tree, with syntax errors as `CompileError`s (location, expected words)."""

from __future__ import annotations

from functools import lru_cache

from lark import Lark, UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.exceptions import VisitError

from cosmos_lang.lang import ast
from cosmos_lang.lang.parsing.transform import ToAst
from cosmos_lang.lang.source import CompileError, Sources, Span
from cosmos_lang.resources import data_dir

MAX_SOURCE_BYTES = 1_000_000  # a task program is a page or ten, not a megabyte

# How the parser's terminals read in an error message.
WORDS = {
    "NAME": "a name",
    "NUMBER": "a number",
    "UNIT": "a unit (mm, deg, N, s, ...)",
    "STRING": 'a string ("...")',
    "COMPARE": "a comparison (<, >, ...)",
    "ADD_OP": "+ or -",
    "MUL_OP": "* or /",
    "$END": "the end of the file",
}


@lru_cache(maxsize=1)
def _parser() -> Lark:
    grammar = (data_dir("grammar") / "cosmos.lark").read_text(encoding="utf-8")
    return Lark(grammar, parser="lalr", lexer="contextual", propagate_positions=True, maybe_placeholders=False)


def _word(terminal: str) -> str:
    if terminal in WORDS:
        return WORDS[terminal]
    try:
        pattern = _parser().get_terminal(terminal).pattern
    except KeyError:
        return terminal.lower()
    return f"'{pattern.value}'" if pattern.type == "str" else terminal.lower()


def _expected(names) -> str:
    words = sorted({_word(n) for n in names if not n.startswith("__")})
    if not words:
        return ""
    if len(words) > 8:
        return "expected " + ", ".join(words[:8]) + " or more"
    return "expected " + (words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1])


def _syntax_error(exc: UnexpectedInput, filename: str, sources: Sources) -> CompileError:
    line, column = max(exc.line, 1) if exc.line else 1, max(exc.column, 1) if exc.column else 1
    if isinstance(exc, UnexpectedToken) and exc.token.type == "$END":
        token, width = "the end of the file", 1
    elif isinstance(exc, UnexpectedToken):
        token, width = f"'{exc.token}'", max(1, len(str(exc.token)))
    elif isinstance(exc, UnexpectedCharacters):
        token, width = f"'{exc.char}'", 1
    else:
        token, width = "the end of the file", 1
    span = Span(filename, line, column, line, column + width)
    expected = getattr(exc, "expected", None) or getattr(exc, "allowed", None) or set()
    hint = _expected(expected) or None
    if isinstance(exc, UnexpectedToken) and exc.token.type == "NUMBER" and "UNIT" in expected:
        hint = "numbers that stand for physical values carry a unit, e.g. 20 mm, 90 deg, 10 N"
    return sources.error(f"unexpected {token}", span, hint)


def parse(text: str | bytes, filename: str = "<input>", sources: Sources | None = None) -> ast.Program:
    """Parse a program; every problem is a `CompileError` located in `filename`."""
    sources = sources if sources is not None else Sources()
    if isinstance(text, bytes):
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise CompileError(f"the file is not UTF-8 text (byte {exc.start})", Span(filename, 1, 1, 1, 2)) from None
    sources.add(filename, text)
    if len(text.encode("utf-8", "surrogatepass")) > MAX_SOURCE_BYTES:
        raise sources.error(f"the program is larger than {MAX_SOURCE_BYTES // 1000} kB", Span(filename, 1, 1, 1, 2))
    if "\x00" in text:
        line = text[: text.index("\x00")].count("\n") + 1
        raise sources.error("the file contains a NUL byte: it is not a program", Span(filename, line, 1, line, 2))
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as exc:
        raise _syntax_error(exc, filename, sources) from None
    try:
        return ast.Program(filename, ToAst(filename).transform(tree))
    except RecursionError:
        raise sources.error("the program is nested too deeply", Span(filename, 1, 1, 1, 2)) from None
    except VisitError as exc:  # a CompileError raised while building the tree
        if isinstance(exc.orig_exc, CompileError):
            error = exc.orig_exc
            raise sources.error(error.message, error.span, error.hint) from None
        if isinstance(exc.orig_exc, RecursionError):
            raise sources.error("the program is nested too deeply", Span(filename, 1, 1, 1, 2)) from None
        raise
