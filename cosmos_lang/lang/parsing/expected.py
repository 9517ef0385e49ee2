"""What the grammar accepts next after a piece of text: the words an editor offers at its cursor.

Lark's interactive parser is fed the text before the cursor; the terminals it then accepts are read back as
the language's words (`move`, `speed`, `(`) and as kinds of token (a name, a quantity, a string).
"""

from __future__ import annotations

from dataclasses import dataclass

from lark.exceptions import UnexpectedInput

from cosmos_lang.lang.parsing.parse import _parser


@dataclass(frozen=True)
class Expected:
    """The tokens that may come next."""

    words: frozenset[str]  # keywords and punctuation, as written ("move", "speed", "(")
    name: bool  # a name may come (a declared frame, a constant, ...)
    quantity: bool  # a number (with its unit)
    string: bool


def expected_after(prefix: str) -> Expected | None:
    """What may follow `prefix` (a program's text up to the cursor, without the word being typed);
    None if `prefix` itself has a syntax error."""
    parser = _parser()
    try:
        interactive = parser.parse_interactive(prefix)
        interactive.exhaust_lexer()
        accepted = interactive.accepts()
    except UnexpectedInput:
        return None
    words, kinds = set(), set()
    for terminal in accepted:
        try:
            pattern = parser.get_terminal(terminal).pattern
        except KeyError:  # $END
            continue
        if pattern.type == "str":
            words.add(pattern.value)
        else:
            kinds.add(terminal)
    return Expected(frozenset(words), "NAME" in kinds, "QUANTITY" in kinds, "STRING" in kinds)
