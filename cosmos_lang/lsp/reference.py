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


def keyword_entry(word: str) -> str | None:
    """Markdown: what the reference says of `word` (a keyword, a builtin function, a unit); None if nothing."""
    lines, section, header, rows, in_code = _lines(), "", [], [], False
    for k, line in enumerate(lines):
        if line.startswith("```"):
            in_code = not in_code
        if in_code:
            continue
        if line.startswith("## "):
            if rows:
                break
            section = line[3:].strip()
        elif line.startswith("|---") and k > 0:
            header = _cells(lines[k - 1])
        elif line.startswith("| `"):
            cells = _cells(line)
            first = _FIRST_WORD.match(cells[0])
            if first is not None and first.group(1) == word:
                described = "; ".join(f"{h}: {c}" for h, c in zip(header[1:], cells[1:]) if c)
                rows.append(f"- {cells[0]}" + (f" ({described})" if described else ""))
                if len(rows) == MAX_ROWS:
                    break
    if rows:
        return f"**{word}** (language reference: {section})\n\n" + "\n".join(rows)
    # where the reference defines it (**`expect COND`**), else a construct written out (`comply in FRAME ...`);
    # a paragraph that only mentions the bare word is not its entry
    return (_first_paragraph(rf"^(- )?\*\*`{re.escape(word)}(?![A-Za-z0-9_])[^`]*`", word)
            or _first_paragraph(rf"^(- )?`{re.escape(word)} [^`]*`", word)
            or _synopsis(word))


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
                paragraph = []
                while after < len(lines) and lines[after].strip() and not lines[after].startswith(("#", "|", "```")):
                    paragraph.append(lines[after].strip())
                    after += 1
                block = "\n".join(forms)
                return f"**{word}** (language reference: {section})\n\n```\n{block}\n```\n\n" + " ".join(paragraph)
            continue
        if fence is None and line.startswith("## "):
            section = line[3:].strip()
        elif fence == "" and starts.match(line.strip()):
            forms.append(line.strip())
    return None


def _first_paragraph(pattern: str, word: str) -> str | None:
    quoted = re.compile(pattern)
    lines, section, in_code = _lines(), "", False
    for k, line in enumerate(lines):
        if line.startswith("```"):
            in_code = not in_code
        if in_code:
            continue
        if line.startswith("## "):
            section = line[3:].strip()
        elif quoted.search(line) and not line.startswith(("|", "#")):
            start = k
            while start > 0 and lines[start - 1].strip() and not lines[start - 1].startswith(("#", "|", "```")):
                start -= 1
            end = k
            while end + 1 < len(lines) and lines[end + 1].strip() and not lines[end + 1].startswith(("#", "|", "```")):
                end += 1
            paragraph = " ".join(text.strip() for text in lines[start : end + 1])
            return f"**{word}** (language reference: {section})\n\n{paragraph}"
    return None
