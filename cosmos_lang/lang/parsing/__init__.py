"""Parsing: source text to the typed syntax tree (`cosmos_lang.lang.ast`). The only lark user."""

from cosmos_lang.lang.parsing.parse import keywords, parse

__all__ = ["keywords", "parse"]
