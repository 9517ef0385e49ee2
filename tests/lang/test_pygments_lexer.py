"""The Pygments lexer: found through its entry point, no errors on valid programs, the grammar's tokens."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from lark import Lark
from pygments.lexers import get_lexer_by_name, get_lexer_for_filename
from pygments.token import Comment, Error, Keyword, Name, Number, Operator, Punctuation, String, Whitespace

from cosmos_lang.pygments_lexer import CosmosLexer

ROOT = Path(__file__).parents[2]
GRAMMAR = (ROOT / "grammar" / "cosmos.lark").read_text(encoding="utf-8")

SAMPLE = (Path(__file__).parent / "samples" / "every_construct.cos").read_text(encoding="utf-8")  # every construct

# Where units and keywords meet names: each must split exactly as the parser splits it.
EDGE_CASES = [
    "print 1e3mm, .5 N m, 2 mm/s^2, 3 deg/s",
    "let x = 6 /s",
    "let frame = 3",
    "let mx = 2 * pi\nlet k = 3\nmx = 4",
    "move to world * rotz(90 deg) accel 500 mm/s^2 profile smooth",
    "obstacle cart cone radius 5 cm height 1 m at world moving path(trans(0 m, 0 m, 0 m) : 0 s)",
    "proc # a comment before the name\n  lift() { stop }",
]


def lex(text: str) -> list[tuple]:
    """All tokens of `text`, with no newline added or stripped."""
    return list(CosmosLexer(stripnl=False, ensurenl=False).get_tokens(text))


def significant(text: str) -> list[tuple]:
    """The tokens of `text` without whitespace and comments: those the parser sees."""
    return [(kind, value) for kind, value in lex(text) if kind not in (Whitespace, Comment.Single)]


def quantities_joined(text: str) -> list[tuple]:
    """Significant tokens, a number and its unit joined into one, as the grammar's QUANTITY token."""
    out, tokens = [], lex(text)
    k = 0
    while k < len(tokens):
        kind, value = tokens[k]
        if kind in Number:
            j = k + 1
            if j < len(tokens) and tokens[j][0] is Whitespace and j + 1 < len(tokens) and tokens[j + 1][0] is Keyword.Type:
                j += 1
            if j < len(tokens) and tokens[j][0] is Keyword.Type:
                value = "".join(v for _, v in tokens[k : j + 1])
                k = j
            out.append(("QUANTITY", value))
        elif kind not in (Whitespace, Comment.Single):
            out.append((kind, value))
        k += 1
    return out


def assert_lexes_cleanly(text: str) -> None:
    tokens = lex(text)
    assert [value for kind, value in tokens if kind in Error] == []
    assert "".join(value for _, value in tokens) == text


def test_the_entry_point_registers_the_lexer() -> None:
    assert isinstance(get_lexer_by_name("cosmos"), CosmosLexer)
    assert isinstance(get_lexer_by_name("cos"), CosmosLexer)
    assert isinstance(get_lexer_for_filename("x.cos"), CosmosLexer)


def test_the_sample_lexes_without_errors() -> None:
    assert_lexes_cleanly(SAMPLE)


def test_every_example_program_lexes_without_errors() -> None:
    programs = sorted((ROOT / "programs").glob("*.cos"))
    if not programs:
        pytest.skip("no programs/*.cos yet")
    for program in programs:
        assert_lexes_cleanly(program.read_text(encoding="utf-8"))


@pytest.mark.parametrize("text", [SAMPLE, *EDGE_CASES])
def test_tokens_are_the_grammars_tokens(text: str) -> None:
    interactive = Lark(GRAMMAR, parser="lalr", lexer="contextual").parse_interactive(text)
    grammar_tokens = list(interactive.iter_parse())
    interactive.resume_parse()  # raises unless the text is a valid program
    tokens = quantities_joined(text)
    assert_lexes_cleanly(text)
    # the grammar reads `force z` and `angle z` as one token (an axis on the reading's line); the lexer colours its two words
    words = [(token.type, word) for token in grammar_tokens
             for word in (token.value.split() if token.type in ("READING_AXIS", "ANGLE_AXIS") else [token.value])]
    assert [value for _, value in tokens] == [word for _, word in words]
    assert [kind == "QUANTITY" for kind, _ in tokens] == [kind == "QUANTITY" for kind, _ in words]


def test_every_word_of_the_grammar_is_highlighted() -> None:
    axes = {"x", "y", "z", "rx", "ry", "rz"}  # names that the grammar reads as axes only in places
    for word in sorted(set(re.findall(r'"([A-Za-z]+)"', GRAMMAR)) - axes):
        [(kind, value)] = significant(word)
        assert value == word and kind is not Name, word


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("20 mm", [(Number, "20"), (Keyword.Type, "mm")]),
        ("0.5 N m", [(Number, "0.5"), (Keyword.Type, "N m")]),
        ("move", [(Keyword, "move")]),
        ("trans(", [(Name.Builtin, "trans"), (Punctuation, "(")]),
        ("# hi", [(Comment.Single, "# hi")]),
        ('"text"', [(String, '"text"')]),
        ("qn", [(Name.Builtin.Pseudo, "qn")]),
        ("joints to joints(", [(Keyword, "joints"), (Keyword, "to"), (Name.Builtin, "joints"), (Punctuation, "(")]),
        ("proc lift(", [(Keyword.Declaration, "proc"), (Name.Function, "lift"), (Punctuation, "(")]),
        ("box", [(Name.Class, "box")]),
        ("k <= 3", [(Name, "k"), (Operator, "<="), (Number, "3")]),
    ],
)
def test_specific_tokens(text: str, expected: list[tuple]) -> None:
    assert [token for token in lex(text) if token[0] is not Whitespace] == expected


def test_pygmentize_writes_html_with_keyword_spans() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "pygments", "-l", "cosmos", "-f", "html"],
        input=SAMPLE,
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert '<span class="k">move</span>' in result.stdout
