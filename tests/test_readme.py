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
