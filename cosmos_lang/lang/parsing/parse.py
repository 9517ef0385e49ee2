"""Source text to syntax tree, with syntax errors as `CompileError`s (location, expected words)."""

from __future__ import annotations

import re
from functools import lru_cache

from lark import Lark, Tree, UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.exceptions import VisitError

from cosmos_lang.lang import ast
from cosmos_lang.lang.parsing import tables
from cosmos_lang.lang.parsing.transform import ToAst
from cosmos_lang.lang.source import CompileError, CompileErrors, Sources, Span

MAX_SOURCE_BYTES = 1_000_000  # a task program is a page or ten, not a megabyte
MAX_RECOVERY_CHARS = 1_500_000  # text re-parsed in search of further syntax errors (a bound on the time)
MAX_SYNTAX_ERRORS = 20
# Levels of syntax a statement may nest (an operator, a call, a parenthesis, an `else if`), counted anew in each
# `{ }` block: the tree is built and checked by recursion, and a bound here keeps that recursion far from
# Python's limit whatever the caller's stack, so that a program compiles, or not, the same way everywhere.
MAX_STATEMENT_DEPTH = 100
MAX_BLOCK_DEPTH = 100  # `{ }` blocks within blocks (the compiler bounds calls within calls the same)

# How the parser's terminals read in an error message.
WORDS = {
    "NAME": "a name",
    "QUANTITY": "a number (with its unit: 20 mm, 90 deg, 10 N)",
    "STRING": 'a string ("...")',
    "COMPARE": "a comparison (<, >, ...)",
    "ADD_OP": "+ or -",
    "MUL_OP": "* or /",
    "READING_AXIS": "a reading along an axis (force z, moment rx, position x)",
    "ANGLE_AXIS": "an angle reading along an axis (angle z to ...)",
    "$END": "the end of the file",
}


@lru_cache(maxsize=1)
def _parser() -> Lark:
    return tables.parser()


@lru_cache(maxsize=1)
def keywords() -> frozenset[str]:
    """The grammar's words that look like names (move, tool, force, ...)."""
    words = set()
    for terminal in _parser().terminals:
        pattern = terminal.pattern
        if pattern.type == "str" and pattern.value.isidentifier():
            words.add(pattern.value)
    return frozenset(words)


def _word(terminal: str) -> str:
    if terminal in WORDS:
        return WORDS[terminal]
    try:
        pattern = _parser().get_terminal(terminal).pattern
    except KeyError:
        return terminal.lower()
    return f"'{pattern.value}'" if pattern.type == "str" else terminal.lower()


# Words that can start a value and a statement: listed in full they drown the hint, so they are named once.
VALUE_STARTS = {"a name", "a number (with its unit: 20 mm, 90 deg, 10 N)", 'a string ("...")', "'('", "'-'", "'true'",
                "'false'", "'here'", "'force'", "'moment'", "'distance'", "'contact'", "'not'",
                "'clearance'", "'position'", "'angle'", "a reading along an axis (force z, moment rx, position x)",
                "an angle reading along an axis (angle z to ...)"}
STATEMENT_STARTS = {"'tool'", "'start'", "'rates'", "'gains'", "'const'", "'let'", "'frame'", "'obstacle'", "'fixture'",
                    "'proc'", "'include'", "'move'", "'go'", "'approach'", "'depart'", "'wait'", "'here'", "'comply'",
                    "'guard'", "'expect'", "'if'", "'while'", "'repeat'", "'print'", "'stop'", "'break'", "'continue'",
                    "a name"}


def _expected(names) -> str:
    words = {_word(n) for n in names if not n.startswith("__")}
    groups = []
    if len(words & STATEMENT_STARTS) >= 10:
        words -= STATEMENT_STARTS
        groups.append("a statement (move, wait, let, if, ...)")
    if len(words & VALUE_STARTS) >= 4:
        words -= VALUE_STARTS
        groups.append("a value (20 mm, a name, trans(...), force z, ...)")
    words = groups + sorted(words)
    if not words:
        return ""
    if len(words) > 8:
        return "expected " + ", ".join(words[:8]) + " or more"
    return "expected " + (words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1])


def _end_of_text(text: str) -> tuple[int, int]:
    """Line and column just after the last character that is not blank or a comment."""
    lines = text.split("\n")
    for k in range(len(lines) - 1, -1, -1):
        code = lines[k].split("#", 1)[0].rstrip() if '"' not in lines[k] else lines[k].rstrip()
        if code:
            return k + 1, len(code) + 1
    return 1, 1


_NUMBER_THEN_WORD = re.compile(r"(?<![A-Za-z0-9_.])(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?[ \t]*([A-Za-z][A-Za-z0-9_/^]*)")
UNITS_WRITTEN = "mm, cm, m; deg, rad; N, N m; s, ms; mm/s, m/s, deg/s, rad/s; mm/s^2; Hz, /s, /s^2; kg"


def _likely_cause(text: str, line: int, column: int, filename: str, sources: Sources) -> CompileError | None:
    """A clearer error for the usual causes of a syntax error at (line, column): an unknown unit, a stray timeout."""
    lines = text.split("\n")
    quantity = re.compile(_parser().get_terminal("QUANTITY").pattern.to_regexp())
    for k in range(max(0, line - 2), min(line, len(lines))):
        code = lines[k].split("#", 1)[0]
        for match in _NUMBER_THEN_WORD.finditer(code):
            word = match.group(3)
            if k + 1 == line and match.start() + 1 > column:
                break
            if word in keywords() or word.split("/")[0] in keywords():
                continue
            known = quantity.match(code, match.start())
            if known is not None and known.end() > match.start(3):
                continue  # a unit, perhaps with more after it
            start = match.start(3) + 1
            span = Span(filename, k + 1, start, k + 1, start + len(word))
            return sources.error(f"unknown unit '{word}'", span, f"the units: {UNITS_WRITTEN}")
    before = lines[line - 1][: column - 1] if 0 < line <= len(lines) else ""
    if re.search(r"\btimeout\s*$", before) and "until" not in before:
        start = before.rindex("timeout") + 1
        return sources.error(
            "a timeout belongs to an `until`", Span(filename, line, start, line, start + 7), "until contact or timeout 3 s, or until timeout 3 s"
        )
    return None


def _syntax_error(exc: UnexpectedInput, filename: str, sources: Sources, text: str) -> CompileError:
    line, column = max(exc.line, 1) if exc.line else 1, max(exc.column, 1) if exc.column else 1
    at_end = isinstance(exc, UnexpectedToken) and exc.token.type == "$END" or not isinstance(exc, (UnexpectedToken, UnexpectedCharacters))
    if at_end:
        token, width = "end of the file", 1
        line, column = _end_of_text(text)
    elif isinstance(exc, UnexpectedToken):
        token, width = f"'{exc.token}'", max(1, len(str(exc.token)))
    else:
        token, width = f"'{exc.char}'", 1
    span = Span(filename, line, column, line, column + width)
    expected = getattr(exc, "expected", None) or getattr(exc, "allowed", None) or set()
    parser_state = getattr(exc, "interactive_parser", None)
    if isinstance(exc, UnexpectedToken) and parser_state is not None:
        try:  # what the parser would really accept here (LALR's table lists lookaheads of merged states too)
            expected = parser_state.accepts() or expected
        except UnexpectedInput:
            pass
    hint = _expected(expected) or None
    return _likely_cause(text, line, column, filename, sources) or sources.error(f"unexpected {token}", span, hint)


def _more_syntax_errors(text: str, first: UnexpectedInput, filename: str, sources: Sources) -> list[CompileError]:
    """Syntax errors after the first: blank each bad line and parse again, while that stays meaningful.

    LALR has no error recovery of its own. A line with balanced braces can be
    blanked without unbalancing the program, so the next error found is a
    real one, not an echo of the first; the search stops at the first line
    that cannot be blanked, or at an error at the end of the file, or when the
    parses have read `MAX_RECOVERY_CHARS` (a large file with many errors).
    """
    lines, errors, exc = text.split("\n"), [], first
    for attempt in range(1, MAX_SYNTAX_ERRORS):
        if attempt * len(text) > MAX_RECOVERY_CHARS:
            break
        k = (exc.line or 1) - 1
        if not 0 <= k < len(lines) or lines[k].count("{") != lines[k].count("}") or lines[k].count("(") != lines[k].count(")"):
            break
        lines[k] = " " * len(lines[k])
        blanked = "\n".join(lines)
        try:
            _parser().parse(blanked)
            break
        except UnexpectedInput as again:
            if isinstance(again, UnexpectedToken) and again.token.type == "$END":
                break
            if (again.line or 1) - 1 <= k:
                break
            errors.append(_syntax_error(again, filename, sources, blanked))  # causes looked for in what was parsed
            exc = again
    return errors


def _first_too_deep(tree: Tree) -> tuple[Tree, bool] | None:
    """The first node nested too deeply, found without recursion, and whether it is blocks that nest too deeply
    (more than MAX_BLOCK_DEPTH) rather than one statement (more than MAX_STATEMENT_DEPTH levels below its block)."""
    stack = [(tree, 0, 0)]
    while stack:
        node, depth, blocks = stack.pop()
        if node.data == "block":
            depth, blocks = 0, blocks + 1
            if blocks > MAX_BLOCK_DEPTH and not node.meta.empty:
                return node, True
        elif depth > MAX_STATEMENT_DEPTH and not node.meta.empty:
            return node, False
        stack.extend((child, depth + 1, blocks) for child in reversed(node.children) if isinstance(child, Tree))
    return None


def parse(text: str | bytes, filename: str = "<input>", sources: Sources | None = None) -> ast.Program:
    """Parse a program; every problem is a `CompileError` located in `filename`."""
    sources = sources if sources is not None else Sources()
    if isinstance(text, bytes):
        from cosmos_lang.lang.files import decode

        text = decode(text, filename)
    sources.add(filename, text)
    if len(text.encode("utf-8", "surrogatepass")) > MAX_SOURCE_BYTES:
        raise sources.error(f"the program is larger than {MAX_SOURCE_BYTES // 1000} kB", Span(filename, 1, 1, 1, 2))
    if "\x00" in text:
        line = text[: text.index("\x00")].count("\n") + 1
        raise sources.error("the file contains a NUL byte: it is not a program", Span(filename, line, 1, line, 2))
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as exc:
        errors = [_syntax_error(exc, filename, sources, text)] + _more_syntax_errors(text, exc, filename, sources)
        raise (CompileErrors(errors) if len(errors) > 1 else errors[0]) from None
    too_deep = _first_too_deep(tree)
    if too_deep is not None:
        node, blocks = too_deep
        line, column = node.meta.line, node.meta.column
        span = Span(filename, line, column, line, column + 1)
        if blocks:
            raise sources.error(f"blocks nest more than {MAX_BLOCK_DEPTH} deep here", span)
        raise sources.error(
            f"this statement nests more than {MAX_STATEMENT_DEPTH} levels deep here", span,
            "a chain such as `a + b + c ...` or `x and y and ...` counts a level per operator: split it, naming its "
            "parts with `let`")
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
