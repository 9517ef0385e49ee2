"""The parser's LALR tables: built from `grammar/cosmos.lark`, shipped beside it as JSON, loaded in milliseconds.

Lark's LALR analysis of the grammar takes about 0.6 s, more than everything else `cosmos check` does for a
short program. The analysis depends only on the grammar, the parser options and the lark version, so it is
done once, when the grammar changes, and written to `grammar/cosmos.tables.json` with those three recorded;
loading that file and rebuilding the parser from it (Lark's own serialisation, the one its standalone
generator uses) takes about 40 ms. When the file is missing or was built from another grammar, other options
or another lark, the parser is built from the grammar as before: slower, never wrong. The file is data (JSON,
no pickle, no code), so reading it cannot run anything.

Regenerate after editing the grammar (a test fails until you do):

    python -m cosmos_lang.lang.parsing
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import lark
from lark import Lark
from lark.grammar import Rule
from lark.lexer import TerminalDef

from cosmos_lang.resources import data_dir

GRAMMAR_FILE = "cosmos.lark"
TABLES_FILE = "cosmos.tables.json"
OPTIONS = {"parser": "lalr", "lexer": "contextual", "propagate_positions": True, "maybe_placeholders": False}
FORMAT = 1  # of the file's own envelope, bumped when it changes


def grammar_text() -> str:
    return (data_dir("grammar") / GRAMMAR_FILE).read_text(encoding="utf-8")


def fingerprint(grammar: str) -> dict:
    """What the tables depend on: the grammar's text, the parser options, the lark version."""
    return {
        "format": FORMAT,
        "grammar_sha256": hashlib.sha256(grammar.encode("utf-8")).hexdigest(),
        "options": OPTIONS,
        "lark": lark.__version__,
    }


def build(grammar: str | None = None) -> Lark:
    """The parser by Lark's analysis of the grammar (the slow way, and the reference)."""
    return Lark(grammar if grammar is not None else grammar_text(), **OPTIONS)


def bare_lalr(grammar: str | None = None) -> Lark:
    """Lark's LALR parser of the grammar without positions or our tree: the floor `cosmos bench` divides a check by."""
    return Lark(grammar if grammar is not None else grammar_text(), parser="lalr", lexer="contextual")


def _int_keys(table: dict) -> dict:
    return {int(key): value for key, value in table.items()}


def _restore_int_keys(envelope: dict) -> dict:
    """JSON made strings of the integer keys of Lark's serialisation: the memo's ids, the LALR table's states
    and tokens (the places `memo_serialize` puts ints as keys, in lark 1.x; another layout fails to load and
    the fingerprint's lark version makes that a rebuild, not an error)."""
    table = envelope["data"]["parser"]["parser"]
    table["tokens"] = _int_keys(table["tokens"])
    table["states"] = {int(state): _int_keys(actions) for state, actions in table["states"].items()}
    envelope["memo"] = _int_keys(envelope["memo"])
    return envelope


def load(path: Path | None = None, grammar: str | None = None) -> Lark | None:
    """The parser from the shipped tables, or None when they are missing or stale for this grammar and lark."""
    path = path if path is not None else data_dir("grammar") / TABLES_FILE
    try:
        envelope = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(envelope, dict) or envelope.get("fingerprint") != fingerprint(grammar if grammar is not None else grammar_text()):
        return None
    envelope = _restore_int_keys(envelope)
    return Lark._load_from_dict(envelope["data"], envelope["memo"])


def parser() -> Lark:
    """The parser: from the shipped tables when they are current, else built from the grammar."""
    grammar = grammar_text()
    return load(grammar=grammar) or build(grammar)


def tables_json(parser_: Lark, grammar: str) -> str:
    data, memo = parser_.memo_serialize([TerminalDef, Rule])
    return json.dumps({"fingerprint": fingerprint(grammar), "data": data, "memo": memo}, separators=(",", ":"), sort_keys=True)


def write(path: Path | None = None) -> Path:
    """Analyse the grammar and write the tables file (`python -m cosmos_lang.lang.parsing`)."""
    path = path if path is not None else data_dir("grammar") / TABLES_FILE
    grammar = grammar_text()
    path.write_text(tables_json(build(grammar), grammar) + "\n", encoding="utf-8")
    return path
