"""Reading inputs (cosmos_lang/repl/input.py): when a block is complete, plain line input, the history file."""

from __future__ import annotations

import io

import pytest

from cosmos_lang.repl.input import PlainReader, history_path, is_complete, open_braces


@pytest.mark.parametrize("text, depth", [
    ("move to a", 0),
    ("repeat 2 {", 1),
    ("comply in tool with z force 5 N limit 20 mm/s {\n  if touched {\n    wait 1 s\n  }", 1),
    ('print "{"', 0),
    ("wait 1 s  # {", 0),
    ("repeat 2 { wait 1 s }", 0),
])
def test_open_braces_ignore_strings_and_comments(text, depth):
    assert open_braces(text) == depth
    assert is_complete(text) == (depth <= 0)


def test_plain_reader_reads_a_block_as_one_input_then_ends():
    reader = PlainReader(io.StringIO("where\nrepeat 2 {\n  wait 0.1 s\n}\nlist"))
    assert reader.read() == "where"
    assert reader.read() == "repeat 2 {\n  wait 0.1 s\n}"
    assert reader.read() == "list"  # the last line needs no newline
    with pytest.raises(EOFError):
        reader.read()


def test_the_history_file_is_cosmos_history_unless_set(monkeypatch, tmp_path):
    monkeypatch.delenv("COSMOS_HISTORY", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    assert history_path() == tmp_path / ".cosmos_history"
    monkeypatch.setenv("COSMOS_HISTORY", str(tmp_path / "h"))
    assert history_path() == tmp_path / "h"
