"""The language server's answers without the protocol: names and their scopes, hover, completion."""

from __future__ import annotations

from cosmos_lang.lsp.analysis import analyse
from cosmos_lang.lsp import editing
from cosmos_lang.lsp.symbols import SymbolKind

PROGRAM = """\
tool peg
start at qdown
const depth = 20 mm
frame spot = trans(500 mm, 0 mm, 300 mm) * rotx(180 deg)
obstacle post cylinder radius 30 mm length 300 mm at trans(450 mm, 250 mm, 300 mm)
proc visit(target: frame) {
    let spot = 2
    move to target speed 100 mm/s until force > 3 N as touched
}
visit(spot * trans(0 mm, 0 mm, depth))
if touched { print "touched" }
"""


def at(text: str, needle: str, occurrence: int = 0) -> tuple[int, int]:
    """1-based (line, column) of the `occurrence`-th `needle`."""
    start = -1
    for _ in range(occurrence + 1):
        start = text.index(needle, start + 1)
    return text.count("\n", 0, start) + 1, start - (text.rfind("\n", 0, start) + 1) + 1


def test_every_use_resolves_to_its_declaration_in_scope(tmp_path):
    a = analyse(PROGRAM, tmp_path / "p.cos")
    assert a.errors == []
    table = a.table
    kinds = {(s.name, s.kind, s.top_level) for s in table.symbols}
    assert {("depth", SymbolKind.CONST, True), ("spot", SymbolKind.FRAME, True), ("post", SymbolKind.OBSTACLE, True),
            ("visit", SymbolKind.PROC, True), ("target", SymbolKind.PARAM, False), ("spot", SymbolKind.LET, False),
            ("touched", SymbolKind.FLAG, True)} <= kinds
    frame = next(s for s in table.symbols if s.name == "spot" and s.kind is SymbolKind.FRAME)
    uses = [(o.span.line, o.span.column) for o in table.uses_of(frame)]
    assert uses == [at(PROGRAM, "spot"), at(PROGRAM, "spot", 2)]  # not the procedure's own `let spot`
    flag = next(s for s in table.symbols if s.name == "touched")
    assert [o.span.line for o in table.uses_of(flag)] == [8, 11]  # declared by `as`, read by `if`
    line, column = at(PROGRAM, "target", 1)
    assert editing.definition(a, line, column + 2) == next(s for s in table.symbols if s.name == "target").name_span


def test_hover_gives_values_and_shapes(tmp_path):
    a = analyse(PROGRAM, tmp_path / "p.cos")
    text = editing.hover(a, *at(PROGRAM, "depth", 1))
    assert "const" in text and "20 mm" in text
    text = editing.hover(a, *at(PROGRAM, "post"))
    assert "cylinder" in text and "radius 30 mm" in text and "(450.0, 250.0, 300.0) mm" in text
    assert "move to FRAME" in editing.hover(a, *at(PROGRAM, "move"))
    assert editing.hover(a, *at(PROGRAM, "# ")) is None if "# " in PROGRAM else True


def test_completion_offers_units_after_a_number_and_words_after_a_target(tmp_path):
    text = PROGRAM + "move to spot speed 20 "
    a = analyse(text, tmp_path / "p.cos")
    line = text.count("\n") + 1
    units = {c.label for c in editing.completions(a, line, len("move to spot speed 20 ") + 1)}
    assert {"mm/s", "mm", "deg"} <= units
    text = PROGRAM + "move to spot "
    a = analyse(text, tmp_path / "p.cos")
    words = {c.label for c in editing.completions(a, line, len("move to spot ") + 1)}
    assert {"speed", "until", "blend"} <= words  # (and a new statement: the motion is complete as it stands)


def test_rename_refuses_words_and_taken_names(tmp_path):
    a = analyse(PROGRAM, tmp_path / "p.cos")
    line, column = at(PROGRAM, "depth")
    assert len(editing.rename(a, line, column, "depth_mm")) == 2
    for name, why in (("move", "word of the language"), ("trans", "built-in"), ("2x", "not a name"), ("post", "already declared")):
        try:
            editing.rename(a, line, column, name)
        except editing.RenameError as error:
            assert why in str(error)
        else:
            raise AssertionError(f"renaming to {name!r} was accepted")


def test_completion_after_tool_offers_the_arms_tools(tmp_path):
    text = "tool "
    a = analyse("tool peg\n", tmp_path / "p.cos")
    a.text = text
    assert {"peg", "probe"} <= {c.label for c in editing.completions(a, 1, len(text) + 1)}


def test_a_keywords_entry_is_where_the_reference_defines_it():
    from cosmos_lang.lsp.reference import keyword_entry

    expected = {"move": "8. Motion", "speed": "8. Motion", "expect": "9. Conditions", "guard": "9. Conditions",
                "comply": "10. Compliance", "repeat": "11. Control flow", "include": "11. Control flow",
                "trans": "4. Frames", "mm": "3. Units", "fixture": "7. Objects"}
    for word, section in expected.items():
        entry = keyword_entry(word)
        assert entry is not None and f"language reference: {section}" in entry, (word, entry)
    assert keyword_entry("xyzzy") is None
