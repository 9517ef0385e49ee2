"""cosmos_lang.wording: counted nouns agree with their number."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from cosmos_lang.wording import counted


def test_one_is_singular_every_other_number_plural():
    assert counted(1, "fixture") == "1 fixture"
    assert counted(0, "fixture") == "0 fixtures"
    assert counted(2, "motion segment") == "2 motion segments"
    assert counted(3, "axis", "axes") == "3 axes" and counted(1, "axis", "axes") == "1 axis"


@given(st.integers(min_value=0, max_value=10**6))
def test_the_number_is_written_first_and_the_noun_agrees(n):
    text = counted(n, "obstacle")
    assert text.split()[0] == str(n)
    assert text.endswith("obstacles") == (n != 1)
