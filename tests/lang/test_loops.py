"""break, continue, and run-time variables (lang/loops.py; docs/language.md sections 6 and 11)."""

import pytest

from cosmos_lang.lang import plan

DOWN = "tool peg\nstart at qdown\n"
PROBE = "move by trans(0 mm, 0 mm, 1 mm) in tool until contact as touching\n"


def kinds(p):
    return [type(i).__name__ for i in p.instructions]


def test_a_break_known_at_compile_time_stops_the_unrolling(compile_ok):
    p = compile_ok(DOWN + "let k = 0\nrepeat 10 {\n" + PROBE + "k = k + 1\nif k == 3 { break }\n}\nprint k\n")
    assert kinds(p).count("Segment") == 3
    assert p.instructions[-1].items == ("3",)  # k stays a compile-time value: no break at run time


def test_a_continue_known_at_compile_time_ends_the_pass(compile_ok):
    p = compile_ok(DOWN + "let k = 0\nrepeat 4 {\nk = k + 1\nif k == 2 { continue }\n" + PROBE + "}\n")
    assert kinds(p).count("Segment") == 3


def test_a_break_on_the_robot_jumps_to_the_loops_end_with_the_variables_as_they_were(compile_ok):
    p = compile_ok(DOWN + "let k = 0\nrepeat 3 {\n" + PROBE + "k = k + 1\nif touching { break }\n}\nprint \"steps\", k\n")
    ins = p.instructions
    end = len(ins) - 1  # the print
    jumps = [i for i in ins if isinstance(i, plan.Jump)]
    assert [j.target for j in jumps] == [end] * 3
    sets = [(i.name, i.value) for i in ins if isinstance(i, plan.SetVariable)]
    assert sets == [("k", 1.0), ("k", 2.0), ("k", 3.0), ("k", 3.0)]  # at each break, then at the normal end
    value = ins[-1].items[1]
    assert isinstance(value, plan.PrintValue) and value.value == plan.VariableValue("k", "")


def test_after_such_a_loop_the_variable_is_known_only_at_run_time(error_of):
    error = error_of(DOWN + "let k = 0\nrepeat 3 {\n" + PROBE + "k = k + 1\nif touching { break }\n}\n"
                     "move by trans(k * 1 mm, 0 mm, 0 mm)\n")
    assert "trans()" in error.message and "'k'" in error.message and "run time" in error.message


def test_a_run_time_while_counts_at_run_time(compile_ok):
    p = compile_ok(DOWN + "let n = 0\nwhile not contact {\nwait 10 ms\nn = n + 1\nif n > 3 { break }\n}\nexpect n < 5\n")
    sets = [i for i in p.instructions if isinstance(i, plan.SetVariable)]
    assert sets[0].value == 0.0  # its value before the loop, then computed each pass
    assert sets[1].value == plan.Apply("+", (plan.VariableValue("n", ""), 1.0), "")
    branch_on_n = [i for i in p.instructions if isinstance(i, plan.Branch)][1]
    assert branch_on_n.condition == plan.Compare(">", plan.VariableValue("n", ""), 3.0)
    assert isinstance(p.instructions[-1], plan.Expect)


def test_a_run_time_continue_may_not_be_followed_by_a_change_of_an_outer_variable(error_of):
    error = error_of(DOWN + "let k = 0\nrepeat 3 {\n" + PROBE + "if touching { continue }\nk = k + 1\n}\n")
    assert "after a `continue`" in error.message and error.span.line == 7


@pytest.mark.parametrize("word", ["break", "continue"])
def test_break_and_continue_outside_a_loop_are_errors(error_of, word):
    assert f"`{word}` is outside a loop" in error_of(f"{word}\n").message
    error = error_of(f"proc p() {{ {word} }}\nrepeat 2 {{ p() }}\n")
    assert "outside a loop" in error.message and "procedure" in error.hint


def test_a_guard_ends_with_the_block_a_break_leaves(compile_ok):
    p = compile_ok(DOWN + "repeat 3 {\nguard force > 50 N\nbreak\n}\n" + PROBE)
    assert p.instructions[-1].guards == ()


def test_a_let_from_run_time_values_is_a_run_time_variable(compile_ok):
    p = compile_ok(DOWN + "let n = 0\nif contact { n = 1 }\nlet twice = n * 2\nprint twice\n")
    assert p.instructions[-2] == plan.SetVariable("twice", plan.Apply("*", (plan.VariableValue("n", ""), 2.0), ""),
                                                  p.instructions[-2].span)
