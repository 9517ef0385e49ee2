"""Typed reads from a parsed TOML table, with errors that name the file and key."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

from cosmos_lang.errors import ModelError


def load_toml(path: Path) -> dict[str, Any]:
    """Parse a TOML file; a missing or malformed file is a `ModelError`."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ModelError(f"cannot read the file ({exc.strerror})", path=path) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(f"not valid TOML: {exc}", path=path) from None


class Table:
    """A TOML table and the dotted key that led to it, for error messages."""

    def __init__(self, data: Any, path: Path, key: str = ""):
        if not isinstance(data, dict):
            raise ModelError(f"expected a table, got {_describe(data)}", path=path, element=key or None)
        self.data, self.path, self.key = data, path, key

    def error(self, message: str, key: str | None = None, hint: str | None = None) -> ModelError:
        return ModelError(message, path=self.path, element=self._child(key) if key else self.key or None, hint=hint)

    def _child(self, key: str) -> str:
        return f"{self.key}.{key}" if self.key else key

    def _get(self, key: str, default: Any = ...) -> Any:
        if key in self.data:
            return self.data[key]
        if default is ...:
            raise self.error(f"missing key {key!r}", hint=f"add `{key} = ...` to [{self.key or 'top level'}]")
        return default

    def table(self, key: str, default: Any = ...) -> Table:
        return Table(self._get(key, default), self.path, self._child(key))

    def tables(self, key: str) -> list[Table]:
        value = self._get(key, [])
        if not isinstance(value, list):
            raise self.error(f"expected a list of tables, got {_describe(value)}", key)
        return [Table(item, self.path, f"{self._child(key)}[{i + 1}]") for i, item in enumerate(value)]

    def string(self, key: str, default: Any = ...) -> str:
        value = self._get(key, default)
        if not isinstance(value, str):
            raise self.error(f"expected a string, got {_describe(value)}", key)
        return value

    def boolean(self, key: str, default: Any = ...) -> bool:
        value = self._get(key, default)
        if not isinstance(value, bool):
            raise self.error(f"expected true or false, got {_describe(value)}", key)
        return value

    def number(self, key: str, default: Any = ..., *, positive: bool = False, nonnegative: bool = False) -> float:
        value = self._get(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.error(f"expected a finite number, got {_describe(value)}", key)
        if positive and value <= 0:
            raise self.error(f"must be > 0, got {value}", key)
        if nonnegative and value < 0:
            raise self.error(f"must be >= 0, got {value}", key)
        return float(value)

    def vector(self, key: str, length: int, default: Any = ...) -> tuple[float, ...]:
        value = self._get(key, default)
        ok = isinstance(value, list) and len(value) == length
        ok = ok and all(not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v) for v in value)
        if not ok:
            raise self.error(f"expected a list of {length} finite numbers, got {_describe(value)}", key)
        return tuple(float(v) for v in value)

    def keys(self) -> list[str]:
        return list(self.data)


def _describe(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
