"""`parse_in_pieces` is `parse`: the same tree for every program, the same errors for every broken one."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmos_lang.lang.parsing import parse
from cosmos_lang.lang.parsing.pieces import parse_in_pieces, pieces
from cosmos_lang.lang.source import CompileError

ROOT = Path(__file__).resolve().parents[2]
PROGRAMS = sorted(ROOT.glob("programs/**/*.cos")) + sorted((ROOT / "tests").glob("**/*.cos"))


def outcome(parser, text: str):
    """The tree, or the formatted errors."""
    try:
        return parser(text, "p.cos")
    except CompileError as error:
        return error.format()


@pytest.mark.parametrize("path", PROGRAMS, ids=lambda p: p.name)
def test_each_program_parses_to_the_same_tree(path):
    text = path.read_text(encoding="utf-8")
    assert len(pieces(text)) > 1 or text.count("\n") < 3
    assert outcome(parse_in_pieces, text) == outcome(parse, text)


@settings(max_examples=120, deadline=None)
@given(st.sampled_from(PROGRAMS), st.data())
def test_an_edited_program_parses_as_parse_has_it(path, data):
    """Lines deleted, duplicated, cut in two or joined (statements broken across lines, blocks unbalanced)."""
    original = path.read_text(encoding="utf-8")
    outcome(parse_in_pieces, original)  # its pieces remembered: the edited text reuses those it kept
    lines = original.split("\n")
    for _ in range(data.draw(st.integers(1, 3))):
        k = data.draw(st.integers(0, len(lines) - 1))
        edit = data.draw(st.sampled_from(["delete", "duplicate", "split", "join"]))
        if edit == "delete":
            del lines[k]
        elif edit == "duplicate":
            lines.insert(k, lines[k])
        elif edit == "split" and lines[k]:
            cut = data.draw(st.integers(0, len(lines[k])))
            lines[k : k + 1] = [lines[k][:cut], lines[k][cut:]]
        elif edit == "join" and k + 1 < len(lines):
            lines[k : k + 2] = [lines[k] + " " + lines[k + 1]]
        if not lines:
            lines = [""]
    text = "\n".join(lines)
    assert outcome(parse_in_pieces, text) == outcome(parse, text)
