"""Words for the messages a person reads: counted nouns ("1 segment", "3 segments")."""

from __future__ import annotations


def counted(n: int, noun: str, plural: str | None = None) -> str:
    """`n` and `noun`, in the plural unless `n` is 1: `counted(1, "fixture")` is "1 fixture".

    `plural` for a noun that does not take an "s" (`counted(2, "axis", "axes")`).
    """
    return f"{n} {noun if n == 1 else plural or noun + 's'}"
