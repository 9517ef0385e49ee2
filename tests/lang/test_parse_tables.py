"""The shipped parser tables (lang/parsing/tables.py): current for the grammar, and the same parser as Lark's analysis."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from lark import UnexpectedInput

from cosmos_lang.lang.parsing import tables
from cosmos_lang.resources import data_dir

ROOT = Path(__file__).resolve().parents[2]
SOURCES = sorted((ROOT / "programs").glob("*.cos")) + sorted((ROOT / "tests" / "lang" / "samples").rglob("*.cos"))
BROKEN = ["move to", "tool peg\nmove to a speed 10 mm/s\n}", "frame f = trans(1 mm, 2 mm\nmove to f", "if x > { }", "@"]


@pytest.fixture(scope="module")
def shipped():
    loaded = tables.load()
    assert loaded is not None, "grammar/cosmos.tables.json is stale or missing: run `python -m cosmos_lang.lang.parsing`"
    return loaded


@pytest.fixture(scope="module")
def analysed():
    return tables.build()


def test_the_shipped_tables_are_current_for_the_grammar(shipped):
    envelope = json.loads((data_dir("grammar") / tables.TABLES_FILE).read_text(encoding="utf-8"))
    assert envelope["fingerprint"] == tables.fingerprint(tables.grammar_text())


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: p.name)
def test_the_shipped_parser_builds_the_same_tree(shipped, analysed, path):
    text = path.read_text(encoding="utf-8")
    try:
        expected = analysed.parse(text)
    except UnexpectedInput as exc:
        with pytest.raises(type(exc)) as caught:
            shipped.parse(text)
        assert (caught.value.line, caught.value.column) == (exc.line, exc.column)
        return
    assert shipped.parse(text) == expected


@pytest.mark.parametrize("text", BROKEN)
def test_the_shipped_parser_fails_where_and_as_the_analysed_one_does(shipped, analysed, text):
    with pytest.raises(UnexpectedInput) as want:
        analysed.parse(text)
    with pytest.raises(UnexpectedInput) as got:
        shipped.parse(text)
    assert type(got.value) is type(want.value)
    assert (got.value.line, got.value.column) == (want.value.line, want.value.column)
    assert getattr(got.value, "expected", None) == getattr(want.value, "expected", None)
    if hasattr(want.value, "interactive_parser"):  # what the error messages list as expected
        assert got.value.interactive_parser.accepts() == want.value.interactive_parser.accepts()


def test_the_written_tables_load(tmp_path, analysed):
    """`python -m cosmos_lang.lang.parsing` writes a file that loads (Lark's serialisation is not byte-stable
    across processes: sets are ordered by hash, so the test compares parsers, not bytes)."""
    loaded = tables.load(tables.write(tmp_path / tables.TABLES_FILE))
    assert loaded is not None and loaded.parse("tool peg\n") == analysed.parse("tool peg\n")


def test_stale_tables_are_not_used(tmp_path):
    stale = tmp_path / tables.TABLES_FILE
    stale.write_text((data_dir("grammar") / tables.TABLES_FILE).read_text(encoding="utf-8"), encoding="utf-8")
    assert tables.load(stale, grammar=tables.grammar_text() + "\n// edited\n") is None
    assert tables.load(tmp_path / "missing.json") is None
    (tmp_path / "bad.json").write_text("{not json", encoding="utf-8")
    assert tables.load(tmp_path / "bad.json") is None
