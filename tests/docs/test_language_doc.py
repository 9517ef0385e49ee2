"""docs/language.md: every example is what `cosmos check` and `cosmos compile` really say.

* each ```cos block checks clean; a ```text block right after it that starts
  with "prog.cos: " is its `cosmos compile` listing, shown as printed;
* each ```cos-error block fails to check, and the ```text block after it is
  the exact output of `cosmos check prog.cos`;
* every word of the language and every reading appears on the page.

`COSMOS_UPDATE_GOLDEN=1 pytest tests/docs/test_language_doc.py` rewrites the
output blocks from the real outputs (then read the diff before committing).
"""

from __future__ import annotations

import argparse
import os
import re
from pathlib import Path

import pytest

from cosmos_lang.cli.main import main
from cosmos_lang.lang.parsing import keywords

DOC_PATH = Path(__file__).resolve().parents[2] / "docs" / "language.md"
FENCE = re.compile(r"^```([\w-]*)\n(.*?)^```\n", re.S | re.M)
READINGS = ("force", "moment", "position", "distance to", "contact", "clearance")


def blocks(text: str) -> list[re.Match]:
    return list(FENCE.finditer(text))


def cases(text: str) -> list[tuple[int, str, str, re.Match | None]]:
    """(index, kind, program, the output block after it or None) for each example program."""
    found, all_blocks = [], blocks(text)
    for i, block in enumerate(all_blocks):
        kind = block.group(1)
        if kind not in ("cos", "cos-error"):
            continue
        after = all_blocks[i + 1] if i + 1 < len(all_blocks) else None
        between = text[block.end() : after.start()] if after else ""
        if after is None or after.group(1) != "text" or between.strip():
            after = None  # only a text block right after the example is its output
        elif kind == "cos" and not after.group(2).startswith("prog.cos: "):
            after = None
        found.append((i, kind, block.group(2), after))
    return found


def real_output(tmp_path: Path, capsys, kind: str, program: str) -> tuple[int, str]:
    (tmp_path / "prog.cos").write_text(program)
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        code = main(["check" if kind == "cos-error" else "compile", "prog.cos"])
    finally:
        os.chdir(cwd)
    out, err = capsys.readouterr()
    shown = err if kind == "cos-error" else out
    return code, "\n".join(line.rstrip() for line in shown.rstrip("\n").split("\n"))


DOC = DOC_PATH.read_text()
CASES = cases(DOC)


def test_the_page_has_its_examples():
    assert sum(kind == "cos" for _, kind, _, _ in CASES) >= 15
    assert sum(kind == "cos-error" for _, kind, _, _ in CASES) >= 15
    assert all(after is not None for _, kind, _, after in CASES if kind == "cos-error"), "each error example shows its output"


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"block{c[0]}-{c[1]}")
def test_each_example_says_what_the_page_shows(case, tmp_path, capsys):
    index, kind, program, after = case
    code, shown = real_output(tmp_path, capsys, kind, program)
    if kind == "cos":
        assert code == 0, f"this example does not compile:\n{program}\n{capsys.readouterr().err}"
    else:
        assert code == 1, f"this error example compiles (exit {code}):\n{program}"
    if after is None:
        return
    if os.environ.get("COSMOS_UPDATE_GOLDEN") == "1":
        _rewrite(after.group(2), shown)
        return
    assert shown == after.group(2).rstrip("\n"), f"block {index}: the page shows another output than the real one"


def _rewrite(old_body: str, new_body: str) -> None:
    text = DOC_PATH.read_text()
    old = "```text\n" + old_body + "```\n"
    assert text.count(old) >= 1
    DOC_PATH.write_text(text.replace(old, "```text\n" + new_body + "\n```\n", 1))


def test_the_page_names_every_word_of_the_language():
    missing = [word for word in sorted(keywords()) if not re.search(rf"(?<![\w-]){re.escape(word)}(?![\w-])", DOC)]
    assert not missing, f"docs/language.md never mentions: {missing}"


def test_the_pages_list_of_words_is_the_grammars():
    """The sentence that lists the words no name may take lists exactly the grammar's keywords."""
    listed = re.search(r"The language's words are `([^`]*)`", DOC).group(1).split()
    assert listed == sorted(listed), "keep the list sorted"
    assert set(listed) == set(keywords()), (sorted(set(keywords()) - set(listed)), sorted(set(listed) - set(keywords())))


def test_the_page_describes_every_reading():
    for reading in READINGS:
        assert f"`{reading}" in DOC, reading


PROGRAMS_README = DOC_PATH.parents[1] / "programs" / "README.md"
NOT_THERE = re.compile(r"not merged|once `cosmos \w+` lands|not (?:yet )?(?:available|implemented)|coming soon", re.I)


def _commands() -> set[str]:
    from cosmos_lang.cli.main import build_parser

    parser = build_parser()
    [subparsers] = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return set(subparsers.choices)


@pytest.mark.parametrize("path", [DOC_PATH, PROGRAMS_README], ids=lambda p: p.name)
def test_the_commands_a_page_names_exist_and_none_is_said_to_be_missing(path):
    text = path.read_text()
    named = set(re.findall(r"(?:`|^[ \t]+)cosmos (\w+)", text, re.M))  # in code spans and indented command lines
    assert named <= _commands(), f"{path.name} names commands that do not exist: {named - _commands()}"
    assert "run" in named, f"{path.name} does not say how to run a program"
    stale = NOT_THERE.search(text)
    assert stale is None, f"{path.name} says a part is missing: {text[max(0, stale.start() - 60): stale.end() + 20]!r}"
