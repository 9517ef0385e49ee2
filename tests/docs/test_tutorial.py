"""docs/tutorial.md: its programs compile and do what the text says; its error example is the real one."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from cosmos_lang import compile_source
from cosmos_lang.lang.source import CompileError, CompileErrors
from cosmos_lang.runtime.api import run_plan

DOC = (Path(__file__).resolve().parents[2] / "docs" / "tutorial.md").read_text()
PROGRAMS = re.findall(r"```cos\n(.*?)```", DOC, re.S)


def test_the_tutorial_has_its_programs():
    assert len(PROGRAMS) >= 4


@pytest.mark.parametrize("index", range(len(PROGRAMS)))
def test_each_program_compiles(index):
    compile_source(PROGRAMS[index], "mine.cos")


@pytest.mark.slow
@pytest.mark.parametrize("index", range(len(PROGRAMS)))
def test_each_program_runs_to_success(index):
    result, _ = run_plan(compile_source(PROGRAMS[index], "mine.cos"))
    assert result.ok, result.message


def test_the_error_shown_is_the_one_cosmos_check_gives():
    first = PROGRAMS[0].replace("trans(550 mm, -250 mm, 350 mm)", "trans(550 mm, -250 mm, 350)")
    with pytest.raises(CompileError) as info:
        compile_source(first, "mine.cos")
    error = info.value.errors[0] if isinstance(info.value, CompileErrors) else info.value
    shown = re.search(r"```text\n(mine\.cos:.*?)```", DOC, re.S).group(1).rstrip("\n")
    assert error.format() == shown
