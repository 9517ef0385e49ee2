"""Fixtures for the language tests: compile a snippet, get its plan or its errors."""

from __future__ import annotations

import pytest

from cosmos_lang import compile_source
from cosmos_lang.lang.source import CompileError, CompileErrors


def _errors(text: str, filename: str = "t.cos") -> list[CompileError]:
    try:
        compile_source(text, filename)
    except CompileErrors as many:
        return many.errors
    except CompileError as one:
        return [one]
    return []


@pytest.fixture
def errors_of():
    """The errors a snippet has (an empty list if it compiles)."""
    return _errors


@pytest.fixture
def error_of():
    """The one error a snippet has."""

    def one(text: str) -> CompileError:
        found = _errors(text)
        assert len(found) == 1, [e.format() for e in found]
        return found[0]

    return one


@pytest.fixture
def compile_ok():
    """The plan of a snippet that must compile."""

    def run(text: str):
        found = _errors(text)
        assert not found, "\n".join(e.format() for e in found)
        return compile_source(text, "t.cos")

    return run
