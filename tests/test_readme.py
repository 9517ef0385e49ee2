"""The README's Python examples run as written."""

from __future__ import annotations

import re
from pathlib import Path


README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)


def test_the_readme_has_examples():
    assert len(BLOCKS) >= 2


def test_the_readme_examples_run_in_order():
    namespace: dict = {}
    for block in BLOCKS:  # later blocks use names from earlier ones, as a reader would
        exec(compile(block, str(README), "exec"), namespace)  # noqa: S102 - our own documentation


COS_BLOCKS = re.findall(r"```cos\n(.*?)```", README.read_text(), re.S)


def test_the_readme_program_checks_and_does_what_it_says(tmp_path):
    from cosmos_lang import compile_source
    from cosmos_lang.runtime.api import run_plan

    assert COS_BLOCKS
    for block in COS_BLOCKS:
        result, _ = run_plan(compile_source(block, "readme.cos"))
        assert result.ok, result.message
