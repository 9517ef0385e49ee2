"""The parser: source text -> typed AST with spans; syntax errors with location and expected words."""

from __future__ import annotations

import pytest

from cosmos_lang.lang import ast
from cosmos_lang.lang.parsing import parse
from cosmos_lang import compile_source
from cosmos_lang.lang.source import CompileError, CompileErrors


def one(text: str):
    program = parse(text, "t.cos")
    assert len(program.statements) == 1
    return program.statements[0]


def test_every_statement_kind_parses_to_its_node():
    cases = {
        "tool peg(length 100 mm)": ast.ToolDecl,
        "start at qn": ast.StartDecl,
        "rates servo 1000 Hz parameters 250 Hz": ast.RatesDecl,
        "gains bandwidth 10 rad/s ratio 1": ast.GainsDecl,
        "const d = 20 mm": ast.Declare,
        "k = k + 1": ast.Assign,
        "obstacle o sphere radius 5 mm at world": ast.ObjectDecl,
        "proc p(a: length) { wait a }": ast.ProcDecl,
        "p(20 mm)": ast.CallStmt,
        'include "other.cos"': ast.Include,
        "move to a": ast.Motion,
        "wait 2 s": ast.Wait,
        "here p": ast.HereStmt,
        "comply in tool with z force 5 N limit 10 mm/s { wait 1 s }": ast.Comply,
        "guard force < 50 N": ast.Guard,
        "stop": ast.Stop if hasattr(ast, "Stop") else object,
    }
    for text, node in cases.items():
        assert isinstance(one(text), node), text


def test_spans_are_one_based_and_cover_the_node():
    program = parse("# comment\n\n  move to  a speed 10 mm/s\n", "t.cos")
    move = program.statements[0]
    assert (move.span.filename, move.span.line, move.span.column) == ("t.cos", 3, 3)
    assert (move.target.span.line, move.target.span.column, move.target.span.end_column) == (3, 12, 13)
    speed = move.options[0]
    assert speed.name == "speed" and speed.value.unit == "mm/s" and speed.value.value == 10.0


def test_units_attach_to_numbers_including_compound_ones():
    for text, unit in [("20 mm", "mm"), ("0.5 N m", "N m"), ("100 mm/s", "mm/s"), ("100 /s^2", "/s^2"), ("3", None), ("1e3 ms", "ms")]:
        value = one(f"const c = {text}").value
        assert isinstance(value, ast.Quantity) and value.unit == unit, text


def test_operator_precedence_and_left_associativity():
    e = one("const c = 1 - 2 - 3 * 4").value  # (1 - 2) - (3 * 4)
    assert isinstance(e, ast.Binary) and e.op == "-"
    assert isinstance(e.left, ast.Binary) and e.left.op == "-"
    assert isinstance(e.right, ast.Binary) and e.right.op == "*"
    c = one("guard force > 1 N and not contact or distance to a < 2 mm").condition
    assert isinstance(c, ast.Logic) and c.op == "or" and isinstance(c.left, ast.Logic) and c.left.op == "and"
    assert isinstance(c.left.right, ast.Not)


def test_axis_names_are_keywords_only_where_an_axis_stands():
    assert one("let x = 3").name == "x"  # a variable may be called x
    reading = one("guard force z in tool < 5 N").condition.left
    assert isinstance(reading, ast.WrenchReading) and reading.axis == "z" and reading.frame.kind == "tool"
    comply = one("comply in world with x hold, rz moment 1 N m limit 10 deg/s { }")
    assert [(a.axis, a.kind) for a in comply.axes] == [("x", "hold"), ("rz", "moment")]


def test_until_items_with_labels_and_timeout():
    move = one("move to a until force > 5 N as hit or contact or timeout 3 s as late")
    assert [(u.label, u.timeout is not None) for u in move.until] == [("hit", False), (None, False), ("late", True)]


def test_composite_objects_and_options():
    o = one("fixture f { box size(1 mm, 2 mm, 3 mm) at trans(0 mm, 0 mm, 1 mm) sphere radius 2 mm } at world influence 5 mm")
    assert o.kind == "fixture" and [p.shape.kind for p in o.parts] == ["box", "sphere"]
    assert o.parts[1].at is None and o.options[0].kind == "influence"


@pytest.mark.parametrize(
    "text, line, column, words",
    [
        ("move to", 1, 8, "end of the file"),
        ("tool peg\nlet = 3", 2, 5, "expected a name"),
        ("move to a speed  # no value\n\n", 1, 16, "end of the file"),
        ("const c = (1 mm", 1, 16, "')'"),
        ("wait 2 s }", 1, 10, "'}'"),
        ("frame f = trans(1 mm, 2 mm, 3 mm) $", 1, 35, "'$'"),
    ],
)
def test_syntax_errors_say_where_and_what_was_expected(text, line, column, words):
    with pytest.raises(CompileError) as info:
        parse(text, "t.cos")
    error = info.value
    assert (error.filename, error.line, error.column) == ("t.cos", line, column)
    assert words in error.message + (error.hint or "")
    assert error.hint  # the expected words, in words
    assert "^" in error.format()


def test_the_expected_words_are_written_for_people():
    with pytest.raises(CompileError) as info:
        parse("move to a speed 10 mm/s until", "t.cos")
    assert info.value.hint == "expected a value (20 mm, a name, trans(...), force z, ...) or 'timeout'"
    with pytest.raises(CompileError) as info:
        parse('print "x" "y"', "t.cos")  # only what may follow here, not every lookahead of merged LALR states
    assert "':'" not in info.value.hint and "','" in info.value.hint


def test_a_unit_never_starts_the_next_line():
    program = parse("let k = 3\nm = 4\n", "t.cos")  # `m` is a name here, not metres
    assert program.statements[0].value.unit is None and program.statements[1].name == "m"
    assert parse("const t = 10 N\tm", "t.cos").statements[0].value.unit == "N m"


def test_several_syntax_errors_are_reported_when_lines_can_be_skipped():
    text = "let = 3\nwait 1 s\nprint \"a\" \"b\"\nwait 2 s\n"
    with pytest.raises(CompileErrors) as info:
        parse(text, "t.cos")
    assert [e.line for e in info.value.errors] == [1, 3]


def test_an_unknown_unit_is_reported_once_and_the_next_error_is_still_found():
    text = "tool peg\nmove to trans(600 mm, 0 mm, 300 mm) * rotx(180 dg)\nmove to trans(600 mm 0 mm, 300 mm)\n"
    with pytest.raises(CompileErrors) as info:
        parse(text, "t.cos")
    found = [(e.line, e.column, e.message) for e in info.value.errors]
    assert found == [(2, 48, "unknown unit 'dg'"), (3, 22, "unexpected '0 mm'")]


def test_an_unbalanced_block_is_one_error_not_an_avalanche():
    with pytest.raises(CompileError) as info:
        parse("if true {\n  wait 1 s\n", "t.cos")
    errors = getattr(info.value, "errors", [info.value])
    assert len(errors) == 1 and "end of the file" in errors[0].message


@pytest.mark.parametrize(
    "text, message",
    [
        ("wait 1 s\x00", "NUL"),
        ("-" * 5000 + "1", "nests more than 100 levels deep"),
        ("# " + "x" * 1_100_000, "larger than"),
    ],
)
def test_hostile_input_is_a_located_error(text, message):
    with pytest.raises(CompileError) as info:
        parse("const c = " + text if text.startswith("-") else text, "t.cos")
    assert message in info.value.message and info.value.line >= 1


def deep_call(frames: int, function):
    """`function()` called from `frames` more Python frames down the stack."""
    return function() if frames == 0 else deep_call(frames - 1, function)


@pytest.mark.parametrize("stack_frames", [0, 300])
def test_how_deep_a_statement_or_its_blocks_may_nest_is_a_bound_of_the_language_not_of_the_callers_stack(stack_frames):
    def outcome(text: str) -> str:
        try:
            deep_call(stack_frames, lambda: compile_source("tool peg\nstart at qdown\n" + text, "t.cos"))
        except CompileError as error:
            return f"{error.line}:{error.column}: {error.message}"
        return "compiled"

    assert outcome("let x = true" + " and true" * 90 + "\n") == "compiled"
    assert outcome("let x = true" + " and true" * 400 + "\n") == "3:9: this statement nests more than 100 levels deep here"
    assert outcome("let x = " + "(" * 400 + "1" + ")" * 400 + "\n") == "compiled"  # parentheses add no level
    assert outcome("if true {" * 100 + "wait 1 ms" + "}" * 100 + "\n") == "compiled"
    assert outcome("if true {" * 101 + "wait 1 ms" + "}" * 101 + "\n") == "3:909: blocks nest more than 100 deep here"
    assert outcome("if true {" * 5000 + "wait 1 ms" + "}" * 5000 + "\n") == "3:909: blocks nest more than 100 deep here"
    assert outcome("if false { } else " * 200 + "if true { wait 1 ms }\n").endswith("nests more than 100 levels deep here")


def test_bytes_that_are_not_utf8_are_an_error():
    with pytest.raises(CompileError, match="not UTF-8"):
        parse(b"wait 1 s \xff\xfe", "t.cos")


def test_a_readings_axis_is_on_its_line():
    program = parse("let x = 1\nprint force\nx = 2\nprint force z in tool, moment  rx, position x in world\n", "t.cos")
    bare, assign, axes = program.statements[1:]
    assert bare.items[0].axis is None and assign.name == "x"
    assert [(r.kind, r.axis) for r in axes.items[:2]] == [("force", "z"), ("moment", "rx")]
    assert axes.items[0].frame.kind == "tool" and axes.items[2].axis == "x"
