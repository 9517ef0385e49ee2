"""A word's entry in the language reference (docs/language.md), for an editor's hover.

The reference is organised by topic, with tables whose first column is a construct written out (`move to
FRAME`, `speed V`, `trans(x, y, z)`, `mm`): a word's entry is the rows whose construct starts with it, under
their section's title; a word no table starts with gets the paragraph that defines it (**`expect COND`**), else the first that
quotes it written out (`comply in FRAME ...`); a word the reference only mentions gets nothing.
"""

from __future__ import annotations

import re
from functools import lru_cache

from cosmos_lang.resources import data_dir

MAX_ROWS = 6
_FIRST_WORD = re.compile(r"`([A-Za-z_/][A-Za-z0-9_^/]*)")


@lru_cache(maxsize=1)
def _lines() -> tuple[str, ...]:
    try:
        return tuple((data_dir("docs") / "language.md").read_text(encoding="utf-8").splitlines())
    except OSError:
        return ()


def _cells(row: str) -> list[str]:
    return [c.strip() for c in row.strip().strip("|").split("|")]


def _prose():
    """(index, line, its section's title) of each line outside code blocks."""
    section, in_code = "", False
    for k, line in enumerate(_lines()):
        if line.startswith("```"):
            in_code = not in_code
            continue
        if in_code:
            continue
        if line.startswith("## "):
            section = line[3:].strip()
        yield k, line, section


def keyword_entry(word: str) -> str | None:
    """Markdown: what the reference says of `word` (a keyword, a builtin function, a unit); None if nothing."""
    lines, header, rows, found_in = _lines(), [], [], None
    for k, line, section in _prose():
        if found_in is not None and section != found_in:
            break  # the rows of one section
        if line.startswith("|---") and k > 0:
            header = _cells(lines[k - 1])
        elif line.startswith("| `"):
            cells = _cells(line)
            first = _FIRST_WORD.match(cells[0])
            if first is not None and first.group(1) == word:
                described = "; ".join(f"{h}: {c}" for h, c in zip(header[1:], cells[1:]) if c)
                rows.append(f"- {cells[0]}" + (f" ({described})" if described else ""))
                found_in = section
                if len(rows) == MAX_ROWS:
                    break
    if rows:
        return f"**{word}** (language reference: {found_in})\n\n" + "\n".join(rows)
    # where the reference defines it (**`expect COND`**), else a construct written out (`comply in FRAME ...`);
    # a paragraph that only mentions the bare word is not its entry
    return (_first_paragraph(rf"^(- )?\*\*`{re.escape(word)}(?![A-Za-z0-9_])[^`]*`", word)
            or _first_paragraph(rf"^(- )?`{re.escape(word)} [^`]*`", word)
            or _first_paragraph(rf"^\*\*[^*]+\*\*\s+`{re.escape(word)} [^`]*`", word)  # **Includes.** `include "PATH"`
            or _synopsis(word))


def _paragraph_around(k: int) -> str:
    """The paragraph of prose that line k is in, as one line."""
    lines, start, end = _lines(), k, k
    prose = lambda text: text.strip() and not text.startswith(("#", "|", "```"))  # noqa: E731
    while start > 0 and prose(lines[start - 1]):
        start -= 1
    while end + 1 < len(lines) and prose(lines[end + 1]):
        end += 1
    return " ".join(text.strip() for text in lines[start : end + 1])


def _first_paragraph(pattern: str, word: str) -> str | None:
    quoted = re.compile(pattern)
    for k, line, section in _prose():
        if quoted.search(line) and not line.startswith(("|", "#")):
            return f"**{word}** (language reference: {section})\n\n{_paragraph_around(k)}"
    return None


def _synopsis(word: str) -> str | None:
    """The forms a section's synopsis (a plain ``` block of syntax, not a ```cos example) gives that start
    with `word`, and the paragraph after the synopsis."""
    lines, section, fence, forms = _lines(), "", None, []
    starts = re.compile(rf"{re.escape(word)}(?![A-Za-z0-9_])")
    for k, line in enumerate(lines):
        if line.startswith("```"):
            if fence is None:
                fence = line[3:].strip()
                continue
            fence = None
            if forms:
                after = k + 1
                while after < len(lines) and not lines[after].strip():
                    after += 1
                paragraph = _paragraph_around(after) if after < len(lines) and not lines[after].startswith(("#", "|", "```")) else ""
                block = "\n".join(forms)
                return f"**{word}** (language reference: {section})\n\n```\n{block}\n```\n\n" + paragraph
            continue
        if fence is None and line.startswith("## "):
            section = line[3:].strip()
        elif fence == "" and starts.match(line.strip()):
            forms.append(line.strip())
    return None
