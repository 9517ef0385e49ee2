"""`parse_in_pieces`: the syntax tree of a program, reusing the trees of its unchanged top-level statements.

An editor parses a program again at every keystroke, and Lark's LALR parse is most of the time an analysis
of a long program takes (a 2,000-line program: about 0.6 s). The text is cut into pieces at the lines where
a top-level statement starts (outside `{ }`, the line's first word one that starts a statement), each piece
is parsed alone, placed at its own line (blank lines before it), and its statements are remembered by
(file, first line, text). A keystroke then parses the piece it changed; a line added or removed parses the
pieces after it again, once.

Cutting can only go wrong where a statement runs on over lines and a continuation line starts with a word
that also starts a statement; the piece before it then ends mid-statement and does not parse. Any piece
that does not parse makes the whole text parse as `parse` does, so the errors, their order and their
messages are always `parse`'s own, and a tree made of pieces is one the whole text's parse gives.
"""

from __future__ import annotations

import re
from collections import OrderedDict

from cosmos_lang.lang import ast
from cosmos_lang.lang.parsing.parse import MAX_SOURCE_BYTES, STATEMENT_STARTS, keywords, parse
from cosmos_lang.lang.source import CompileError, Sources

PIECES_KEPT = 50_000  # pieces remembered (a statement's tree each): a few long programs
_PIECES: OrderedDict[tuple[str, int, str], tuple] = OrderedDict()
_FIRST_WORD = re.compile(r"[ \t]*([A-Za-z_][A-Za-z0-9_]*)")
_STARTING_WORDS = frozenset(w.strip("'") for w in STATEMENT_STARTS if w.startswith("'"))


def _depth_change(line: str) -> int:
    """How many `{` the line opens net, outside strings and its comment."""
    change, quoted = 0, False
    for char in line:
        if char == '"':
            quoted = not quoted
        elif not quoted:
            if char == "#":
                break
            change += (char == "{") - (char == "}")
    return change


def pieces(text: str) -> list[tuple[int, str]]:
    """(first line, text) of each piece: cut before each line at depth 0 that starts with a statement's first word."""
    lines = text.split("\n")
    cuts, depth = [0], 0
    words = keywords()
    for k, line in enumerate(lines):
        if k and depth == 0:
            first = _FIRST_WORD.match(line)
            if first is not None and (first.group(1) in _STARTING_WORDS or first.group(1) not in words):
                cuts.append(k)
        depth = max(0, depth + _depth_change(line))
    cuts.append(len(lines))
    return [(start + 1, "\n".join(lines[start:end])) for start, end in zip(cuts, cuts[1:]) if start < end]


def parse_in_pieces(text: str, filename: str = "<input>", sources: Sources | None = None) -> ast.Program:
    """As `parse(text, filename, sources)`, with the pieces' trees remembered between calls."""
    sources = sources if sources is not None else Sources()
    if len(text) * 4 > MAX_SOURCE_BYTES or "\x00" in text or "\r" in text:
        return parse(text, filename, sources)  # the whole text's checks and errors (and no cut in a CR LF pair)
    statements = []
    for first_line, piece in pieces(text):
        key = (filename, first_line, piece)
        found = _PIECES.get(key)
        if found is None:
            try:
                found = parse("\n" * (first_line - 1) + piece, filename, Sources()).statements
            except CompileError:
                return parse(text, filename, sources)
            _PIECES[key] = found
            while len(_PIECES) > PIECES_KEPT:
                _PIECES.popitem(last=False)
        else:
            try:
                _PIECES.move_to_end(key)
            except KeyError:  # dropped meanwhile by another thread (the language server parses on two)
                pass
        statements.extend(found)
    sources.add(filename, text)
    return ast.Program(filename, tuple(statements))
