"""No input, however malformed, makes the compiler crash: it returns a plan or raises a located `CosmosError`.

The property, for every input text (`check_no_crash`):

* `compile_source(text, "fuzz.cos")` returns a `Plan` or raises a `CosmosError`;
  any other exception (a Python traceback) fails;
* a `CompileError` (and each error of a `CompileErrors`) is located in the file:
  its filename is "fuzz.cos", 1 <= line <= lines of the text + 1, 1 <= column,
  its message is a non-empty string, and `str()`, `format()`, `to_dict()` work;
* it stays within a bound on its work, counted, not timed (`WORK_BUDGET`:
  statements compiled, expressions evaluated, characters parsed, IK searches),
  so a compile-time loop that does not end, or a blow-up, fails the same way on
  a quiet and on a busy machine; the size families also scale linearly in it
  (`test_work_grows_linearly_with_the_input`). A very generous watchdog
  (`HANG_GUARD_S`) only stops a compile stuck where nothing is counted: it is a
  hang guard, not a timing assertion.

The inputs: mutations of valid seed programs, grammar-shaped random programs,
random token sequences, random text and bytes, and pathological inputs (deep
nesting, huge files, loop and recursion bombs). The default run takes a few
hundred derandomized examples; `--runslow` (or CI=true) runs 11,000, also derandomized
unless COSMOS_FUZZ_RANDOM=1 (then Hypothesis draws new ones each run: fuzzing proper).
"""

from __future__ import annotations

import importlib
import os
import re
import signal
import threading
import warnings
from contextlib import contextmanager
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cosmos_lang import CosmosError, compile_source
from cosmos_lang.lang.check import Checker
from cosmos_lang.lang.compile import Compiler
from cosmos_lang.lang.context import MAX_PASSES, MAX_UNROLLED
from cosmos_lang.lang.physical import World
from cosmos_lang.lang.source import CompileError, CompileErrors

_PARSE_MODULE = importlib.import_module("cosmos_lang.lang.parsing.parse")  # (the package's `parse` is the function)
MAX_SOURCE_BYTES, MAX_RECOVERY_CHARS = _PARSE_MODULE.MAX_SOURCE_BYTES, _PARSE_MODULE.MAX_RECOVERY_CHARS

# The grammar-shaped strategies are deep trees of strategies: Hypothesis warns that their repr is long.
pytestmark = pytest.mark.filterwarnings("ignore:Generating overly large repr")

FILENAME = "fuzz.cos"
HANG_GUARD_S = 300.0  # [s] a compile stuck where nothing is counted; not a timing assertion (a compile takes < 1 s)

# The compiler's work on one input, counted; each bound is one the compiler itself keeps (or far above it).
WORK_BUDGET = {
    # every statement compiled, with loops unrolled and calls expanded: the compiler stops at MAX_UNROLLED
    # instructions and MAX_PASSES loop passes; a pass of a body with no instructions costs its statements
    "statements": 20 * MAX_PASSES,
    "evaluations": 50 * MAX_PASSES,  # expressions evaluated (a long `print` evaluates each item)
    "parsed_chars": MAX_SOURCE_BYTES + MAX_RECOVERY_CHARS,  # the first parse, then the syntax-error recovery's budget
    "ik_searches": MAX_UNROLLED + 1_000,  # one per target known at compile time (at most one per instruction)
}

# ====================================================================== the property


class _CompileTimeout(BaseException):
    """Raised in the compiler by the watchdog: a BaseException, so no `except Exception` in it can swallow it."""


class _WorkExceeded(BaseException):
    """Raised in the compiler when it does more work than `WORK_BUDGET` allows (a BaseException, for the same reason)."""


@contextmanager
def _watchdog(seconds: float):
    """Interrupt the block after `seconds` (SIGALRM; on platforms or threads without it, no limit)."""
    if not hasattr(signal, "setitimer") or threading.current_thread() is not threading.main_thread():
        yield
        return
    armed = True

    def on_alarm(signum, frame):
        if armed:
            raise _CompileTimeout()

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds, 0.25)  # and again every 0.25 s, should a callback swallow it
    try:
        yield
    finally:
        armed = False
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


class _CountingParser:
    """The LALR parser, counting the characters it is given."""

    def __init__(self, lark, meter: "WorkMeter"):
        self._lark, self._meter = lark, meter

    def parse(self, text, *args, **kwargs):
        self._meter.add("parsed_chars", len(text))
        return self._lark.parse(text, *args, **kwargs)

    def __getattr__(self, name):
        return getattr(self._lark, name)


class WorkMeter:
    """Counts the compiler's work while active (`with WorkMeter() as work:`); past `budget`, it stops the compile."""

    def __init__(self, budget: dict[str, int] | None = None):
        self.budget = WORK_BUDGET if budget is None else budget
        self.counts = dict.fromkeys(WORK_BUDGET, 0)

    def add(self, what: str, n: int = 1) -> None:
        self.counts[what] += n
        if self.counts[what] > self.budget[what]:
            raise _WorkExceeded(f"{what}: more than {self.budget[what]}")

    def __enter__(self) -> "WorkMeter":
        meter, lark = self, _PARSE_MODULE._parser()
        statement, evaluate, reach = Compiler.statement, Checker.eval, World.reach

        def counted_statement(compiler, *args, **kwargs):
            meter.add("statements")
            return statement(compiler, *args, **kwargs)

        def counted_eval(checker, *args, **kwargs):
            meter.add("evaluations")
            return evaluate(checker, *args, **kwargs)

        def counted_reach(world, *args, **kwargs):
            meter.add("ik_searches")
            return reach(world, *args, **kwargs)

        self._saved = (statement, evaluate, reach, _PARSE_MODULE._parser)
        Compiler.statement, Checker.eval, World.reach = counted_statement, counted_eval, counted_reach
        _PARSE_MODULE._parser = lambda: _CountingParser(lark, meter)
        return self

    def __exit__(self, *exc) -> None:
        Compiler.statement, Checker.eval, World.reach, _PARSE_MODULE._parser = self._saved


def _line_count(text: str) -> int:
    return len(text.splitlines())


def _check_located(error: CompileError, text: str) -> None:
    where = f"{error.filename}:{error.line}:{error.column}"
    assert error.filename == FILENAME, f"error located outside the file: {where} ({error.message!r})"
    lines = _line_count(text)
    assert isinstance(error.line, int) and 1 <= error.line <= lines + 1, f"line out of range (the text has {lines} lines): {where} ({error.message!r})"
    assert isinstance(error.column, int) and error.column >= 1, f"column out of range: {where} ({error.message!r})"
    assert isinstance(error.message, str) and error.message.strip(), f"empty message at {where}"
    assert isinstance(error.format(), str)
    assert isinstance(str(error), str)
    assert isinstance(error.to_dict(), dict)


def check_no_crash(text: str, meter: WorkMeter | None = None):
    """Compile `text`: a plan, or a located `CosmosError` (returned); anything else fails the test.

    The compile's work is counted in `meter` (a new one if not given) and must stay within its
    budget. A non-`CosmosError` exception propagates with its own traceback, so that
    Hypothesis tells distinct bugs apart by where they are raised.
    """
    meter = WorkMeter() if meter is None else meter
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # inf/nan arithmetic warns; only the outcome matters
            with _watchdog(HANG_GUARD_S), meter:
                try:
                    return compile_source(text, FILENAME)
                except _WorkExceeded as too_much:
                    raise AssertionError(
                        f"the compiler did more work than its bounds allow ({too_much}; input of {len(text)} characters, "
                        f"starting {text[:120]!r})"
                    ) from None
                except _CompileTimeout:
                    raise AssertionError(
                        f"the compiler hung: it had not finished after {HANG_GUARD_S:g} s, with {meter.counts} "
                        f"(input of {len(text)} characters, starting {text[:120]!r})"
                    ) from None
    except CompileError as error:
        errors = error.errors if isinstance(error, CompileErrors) else [error]
        assert errors, "CompileErrors without errors"
        _check_located(error, text)
        for each in errors:
            _check_located(each, text)
        return error
    except CosmosError as error:  # not a CompileError: it has no line, but must still print
        assert isinstance(str(error), str) and str(error).strip()
        return error


def expect_error(text: str, line: int | None = None) -> CompileError:
    """The input must be rejected with a located CompileError (at `line`, if given)."""
    outcome = check_no_crash(text)
    assert isinstance(outcome, CompileError), f"expected a CompileError, got {type(outcome).__name__}"
    if line is not None:
        assert outcome.line == line, f"error at line {outcome.line}, expected {line}: {outcome.message}"
    return outcome


# ====================================================================== seeds (each compiles, but the include one)

SEEDS = {
    "first_program": (Path(__file__).parent / "samples" / "every_construct.cos").read_text(encoding="utf-8"),
    "probe_and_compliance": """\
# probe, direct gains, captured frames, moments
tool probe(length 120 mm, radius 5 mm, tip 10 mm, mass 0.1 kg)
start at qn
gains stiffness 100 /s^2 damping 20 /s
frame goal = trans(550 mm, 100 mm, 300 mm) * rot((0, 0, 1), 90 deg) * rpy(180 deg, 0 deg, 0 deg)
frame q = trans(500 mm, 0 mm, 300 mm) * quat(0, 1, 0, 0)
go to goal speed 150 mm/s
here p
move to p * trans(0 mm, 0 mm, 10 mm) speed 20 mm/s
move by trans(10 mm, 0 mm, -5 mm) in world speed 50 mm/s accel 500 mm/s^2
comply in world with z force 5 N limit 10 mm/s, rz moment 0.2 N m limit 10 deg/s, x hold, y force 2 N limit 5 mm/s {
  move by trans(0 mm, 0 mm, 5 mm) in tool speed 5 mm/s
}
comply in goal with x deviation 5 mm, x stiffness 50 /s^2, ry stiffness 10 /s^2 damping 4 /s {
  wait 100 ms
}
wait until force > 5 N or timeout 2 s as late
if late { print "late" } else if contact { print "contact" } else { stop }
move to q turn 30 deg/s profile smooth
""",
    "obstacles_and_logic": """\
# moving obstacles and shapes
tool none
frame base = trans(600 mm, 0 mm, 300 mm) * rpy(180 deg, 0 deg, 0 deg)
obstacle drone sphere radius 30 mm at trans(300 mm, -400 mm, 600 mm) moving path (0 s: trans(300 mm, -400 mm, 600 mm), 2 s: trans(300 mm, -300 mm, 600 mm))
obstacle spike cone radius 20 mm height 80 mm at trans(-400 mm, 400 mm, 100 mm) influence 60 mm
fixture shelf { box size(100 mm, 100 mm, 20 mm) cylinder radius 10 mm length 50 mm at trans(0 mm, 0 mm, 30 mm) } at trans(-500 mm, -500 mm, 0 mm)
const n = 2
let ok = not false and (true or false)
let t = 1 s + 500 ms
if ok and n >= 2 {
  repeat n { go to base * trans(0 mm, 0 mm, 10 mm) }
} else if not ok {
  stop
} else {
  print "never"
}
move to base until distance to base < 1 mm or contact as hit
if hit or not contact { print "hit" }
expect force z in tool < 20 N and moment < 2 N m
guard moment rz in world < 3 N m
wait t
print "done", n, t, base
""",
    "procedures_and_arithmetic": """\
# procedures and arithmetic
tool peg(length 100 mm, radius 6 mm, mass 0.2 kg)
start at qdown
rates servo 500 Hz parameters 100 Hz
gains bandwidth 2 Hz ratio 0.8 rotation bandwidth 8 rad/s
const up = trans(0 mm, 0 mm, -30 mm)
const speed0 = 2 * 50 mm/s
frame f0 = trans(500 mm, 150 mm, 350 mm) * rotx(180 deg)
frame f1 = f0 * rotz(45 deg) * roty(0 deg) * inverse(up)
proc touch(goal: frame, push: force, s: speed) {
  move to goal speed s
  move by up in tool until force z in tool > push as felt or timeout 2 s
  if felt { print "felt", push } else { depart 10 mm }
}
proc twice(goal: frame) {
  touch(goal, 4 N, speed0)
  touch(goal, 6 N, speed0 / 2)
}
twice(f1)
let i = 0
while i < 4 { i = i + 1 }
print "i", i, sqrt(4 m * 1 m), abs(-3 mm), min(2 N, 3 N), max(1 s, 2 s), pi * 1 rad
move joints to qz speed 30 deg/s accel 90 deg/s^2
""",
    # `include` cannot resolve without a folder (compile_source has no root): an error, then the rest is checked.
    "include_and_strings": """\
# includes (not resolvable without a root), misc statements
include "other.cos"
let x = 3 mm
x = x * 2
let name = "a" + "b"
if name == "ab" { print name }
depart 20 mm speed 10 mm/s
stop
""",
}
SEED_TEXTS = tuple(SEEDS.values())

# ====================================================================== vocabulary

KEYWORDS = (
    "tool start at rates servo parameters gains bandwidth ratio stiffness damping rotation const let frame "
    "obstacle fixture box size cylinder radius length cone height sphere influence repel moving velocity path "
    "proc include move to by in through arc via joints go approach depart wait here speed accel jerk turn profile blend defaults until or as "
    "timeout world comply on with force limit moment hold deviation x y z rx ry rz guard expect if else "
    "while repeat break continue print stop and not true false distance angle contact position clearance"
).split()
UNITS = (
    "mm cm m deg rad kg N ms s Hz /s /s^2 mm/s cm/s m/s deg/s rad/s mm/s^2 cm/s^2 m/s^2 deg/s^2 rad/s^2 "
    "mm/s^3 cm/s^3 m/s^3 deg/s^3 rad/s^3"
).split() + ["N m"]
BAD_UNITS = ["mms", "km", "in", "ft", "degree", "N*m", "m/s^3", "s^2", "/", "^2", "Nm", "MM", "Deg"]
NAMES = (
    "qn qz qr qs qdown world pi peg probe none trans rotx roty rotz rpy rot quat joints inverse min max abs sqrt "
    "p k h d n t i x0 above hole base goal late touched hit trapezoidal smooth minimum_jerk "
    "frame number string bool length angle force moment time speed mass tip a b c"
).split()
FUNCTIONS = ("trans", "rotx", "roty", "rotz", "rpy", "rot", "quat", "joints", "inverse", "min", "max", "abs", "sqrt", "sin", "cos", "tan", "atan2", "nosuch")
PUNCTUATION = ["(", ")", "{", "}", ",", ":", "=", "+", "-", "*", "/", "<", ">", "<=", ">=", "==", "!=", "#", '"', "^", ".", "!", ";", "@"]
PLAIN_NUMBERS = ["0", "1", "2", "3", "5", "10", "20", "45", "90", "100", "180", "300", "500", "600", "0.5", ".5", "1.", "1000"]
WEIRD_NUMBERS = [
    "1e999", "0", "-0", "1e-400", "-1", "1e308", "-1e308", "1e300", "1e-300", "99999999", "100000", "10001", "10000",
    "1e-9", "3.7", "0.0", ".0", "1e+5", "007", "2.", "9" * 400, "0." + "0" * 400 + "1", "1e-320", "1e", "1e+", "nan",
    "inf", "-", "1.2.3", "0x10", "1_000",
    # arithmetic that overflows to inf, to nan, or underflows to 0 once the unit is applied
    "1e300 * 1e300", "1e200 * 1e200", "1e308 * 10", "1e-200 * 1e-200", "(1e300 * 1e300 - 1e300 * 1e300)", "1 / 1e-320",
]
STRINGS = ['"x"', '""', '"other.cos"', '"../../etc/passwd"', '"/dev/zero"', '"unterminated', '"a\tb"', '"é中😀"']
VOCABULARY = KEYWORDS + NAMES + UNITS + PUNCTUATION + PLAIN_NUMBERS + WEIRD_NUMBERS + STRINGS + ["\n", "\n", "\n"]

EXOTIC_CHARACTERS = ["\x00", "\r", "\t", "\x0b", "\x0c", "\x1c", "\x85", "\u2028", "\u2029", "\ufeff", "é", "中", "😀", "\u0301", "\u202e", "\x7f", "\ufffd"]
PROGRAM_CHARACTERS = list("{}()=,:#\"\n\n\n\t -+*/<>!^._0123456789eEamsNdgzxyk")

# ====================================================================== strategies: mutations of seeds

_NUMBER = re.compile(r"(?<![A-Za-z_0-9.])(\d+\.\d*|\.\d+|\d+)([eE][-+]?\d+)?")
_UNIT = re.compile(r"(?<=\d) (N m|mm/s\^2|cm/s\^2|m/s\^2|deg/s\^2|rad/s\^2|mm/s|cm/s|m/s|deg/s|rad/s|/s\^2|/s|mm|cm|m|deg|rad|N|ms|s|Hz|kg)\b")
_TOKEN = re.compile(r'"[^"\n]*"|[A-Za-z_][A-Za-z0-9_]*|\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|<=|>=|==|!=|\S')

token = st.sampled_from(VOCABULARY)
weird_number = st.sampled_from(WEIRD_NUMBERS + PLAIN_NUMBERS)
separator = st.sampled_from([" ", " ", " ", "", "\n", "\t", "  "])


def _lines(text: str) -> list[str]:
    return text.split("\n")


def _replace_match(draw, text: str, pattern: re.Pattern, make) -> str:
    matches = list(pattern.finditer(text))
    if not matches:
        return text
    m = matches[draw(st.integers(0, len(matches) - 1))]
    return text[: m.start()] + make(m) + text[m.end() :]


def m_delete_line(draw, text):
    lines = _lines(text)
    del lines[draw(st.integers(0, len(lines) - 1))]
    return "\n".join(lines)


def m_duplicate_line(draw, text):
    lines = _lines(text)
    i = draw(st.integers(0, len(lines) - 1))
    lines.insert(draw(st.integers(0, len(lines))), lines[i])
    return "\n".join(lines)


def m_swap_lines(draw, text):
    lines = _lines(text)
    i, j = draw(st.integers(0, len(lines) - 1)), draw(st.integers(0, len(lines) - 1))
    lines[i], lines[j] = lines[j], lines[i]
    return "\n".join(lines)


def m_truncate(draw, text):
    return text[: draw(st.integers(0, len(text)))]


def m_insert_characters(draw, text):
    i = draw(st.integers(0, len(text)))
    alphabet = st.one_of(st.sampled_from(PROGRAM_CHARACTERS + EXOTIC_CHARACTERS), st.characters(codec="utf-8"))
    return text[:i] + draw(st.text(alphabet, min_size=1, max_size=6)) + text[i:]


def m_insert_token(draw, text):
    i = draw(st.integers(0, len(text)))
    return text[:i] + draw(separator) + draw(token) + draw(separator) + text[i:]


def m_replace_token(draw, text):
    return _replace_match(draw, text, _TOKEN, lambda m: draw(token))


def m_delete_token(draw, text):
    return _replace_match(draw, text, _TOKEN, lambda m: "")


def m_replace_number(draw, text):
    return _replace_match(draw, text, _NUMBER, lambda m: draw(weird_number))


def m_strip_unit(draw, text):
    return _replace_match(draw, text, _UNIT, lambda m: "")


def m_wrong_unit(draw, text):
    return _replace_match(draw, text, _UNIT, lambda m: " " + draw(st.sampled_from(UNITS + BAD_UNITS)))


def m_duplicate_span(draw, text):
    i = draw(st.integers(0, len(text)))
    j = draw(st.integers(i, min(len(text), i + 200)))
    k = draw(st.integers(0, len(text)))
    return text[:k] + text[i:j] * draw(st.integers(1, 3)) + text[k:]


def m_wrap_lines(draw, text):
    lines = _lines(text)
    i = draw(st.integers(0, len(lines)))
    j = draw(st.integers(i, len(lines)))
    header = draw(
        st.sampled_from(
            [
                "repeat 2 {",
                "repeat 0 {",
                "if true {",
                "if false {",
                "if contact {",
                "while false {",
                "while contact {",
                "proc wrapped() {",
                "comply in tool with z force 1 N limit 1 mm/s {",
                "if 1 mm {",
                "{",
            ]
        )
    )
    return "\n".join(lines[:i] + [header] + lines[i:j] + ["}"] + lines[j:])


def m_break_brace(draw, text):
    return _replace_match(draw, text, re.compile(r"[{}()]"), lambda m: draw(st.sampled_from(["", "{", "}", "(", ")", "{}", "}{"])))


def m_swap_words(draw, text):
    return _replace_match(draw, text, re.compile(r"[A-Za-z_][A-Za-z0-9_]*"), lambda m: draw(st.sampled_from(KEYWORDS + NAMES)))


MUTATIONS = (
    m_delete_line, m_duplicate_line, m_swap_lines, m_truncate, m_insert_characters, m_insert_token, m_replace_token,
    m_delete_token, m_replace_number, m_replace_number, m_strip_unit, m_wrong_unit, m_duplicate_span, m_wrap_lines,
    m_break_brace, m_swap_words,
)  # fmt: skip


@st.composite
def mutated_programs(draw):
    text = draw(st.sampled_from(SEED_TEXTS))
    for _ in range(draw(st.integers(1, 5))):
        text = draw(st.sampled_from(MUTATIONS))(draw, text)
    return text


# ====================================================================== strategies: grammar-shaped programs

number_text = st.one_of(st.sampled_from(PLAIN_NUMBERS), st.sampled_from(PLAIN_NUMBERS), weird_number)


def _quantity(unit: str | None = None):
    units = st.just(unit) if unit else st.one_of(st.none(), st.sampled_from(UNITS))
    return st.builds(lambda n, u: f"{n} {u}" if u else n, number_text, units)


length_text = st.one_of(_quantity("mm"), _quantity("m"), _quantity())
angle_text = st.one_of(_quantity("deg"), _quantity("rad"), _quantity())
frame_ref = st.sampled_from(["tool", "world", "base", "p", "nosuch", "k"])
axis = st.sampled_from(["x", "y", "z", "rx", "ry", "rz"])
names = st.sampled_from(["a", "b", "k", "p", "f", "base", "o", "felt", "pi", "qn", "world", "trans"])

reading = st.one_of(
    st.builds(lambda kind, ax, fr: " ".join(filter(None, [kind, ax, fr and f"in {fr}"])), st.sampled_from(["force", "moment"]), st.none() | axis, st.none() | frame_ref),
    st.builds(lambda ax, fr: f"position {ax}" + (f" in {fr}" if fr else ""), axis, st.none() | frame_ref),
    st.builds(lambda n: f"distance to {n}", names),
    st.builds(lambda ax, n: "angle" + (f" {ax}" if ax else "") + f" to {n}", st.none() | st.sampled_from(["x", "y", "z", "rz"]), names),
    st.sampled_from(["contact", "clearance"]),
)
atom = st.one_of(
    _quantity(),
    names,
    st.sampled_from(STRINGS[:3] + ["true", "false", "here"]),
    reading,
    st.builds(lambda x, y, z: f"trans({x}, {y}, {z})", length_text, length_text, length_text),
    st.builds(lambda r, p, y: f"rpy({r}, {p}, {y})", angle_text, angle_text, angle_text),
    st.builds(lambda q: "joints(" + ", ".join(q) + ")", st.lists(angle_text, min_size=6, max_size=6)),
)


def _extend(inner):
    return st.one_of(
        st.builds(lambda a, op, b: f"{a} {op} {b}", inner, st.sampled_from(["+", "-", "*", "/", "<", ">", "<=", ">=", "==", "!=", "and", "or"]), inner),
        st.builds(lambda a: f"-{a}", inner),
        st.builds(lambda a: f"not {a}", inner),
        st.builds(lambda a: f"({a})", inner),
        st.builds(lambda f, args: f"{f}({', '.join(args)})", st.sampled_from(FUNCTIONS), st.lists(inner, max_size=6)),
        st.builds(lambda items: "(" + ", ".join(items) + ")", st.lists(inner, min_size=2, max_size=4)),
    )


expr = st.recursive(atom, _extend, max_leaves=8)
frame_expr = st.one_of(
    expr,
    st.builds(lambda t, r: f"{t} * {r}", atom, atom),
    st.builds(lambda x, y, z: f"trans({x}, {y}, {z}) * rpy(180 deg, 0 deg, 0 deg)", length_text, length_text, length_text),
)

motion_option = st.one_of(
    st.builds(lambda e: f"speed {e}", st.one_of(_quantity("mm/s"), _quantity("deg/s"), expr)),
    st.builds(lambda e: f"accel {e}", st.one_of(_quantity("mm/s^2"), _quantity("deg/s^2"), expr)),
    st.builds(lambda e: f"turn {e}", st.one_of(_quantity("deg/s"), expr)),
    st.builds(lambda n: f"profile {n}", st.sampled_from(["trapezoidal", "smooth", "jerk_limited", "minimum_jerk", "jerky"])),
    st.builds(lambda e: f"jerk {e}", st.one_of(_quantity("m/s^3"), _quantity("deg/s^3"), expr)),
    st.builds(lambda e: f"blend {e}", st.one_of(length_text, expr)),
)
until_item = st.one_of(
    st.builds(lambda c, lab: c + (f" as {lab}" if lab else ""), st.one_of(st.builds(lambda r, op, q: f"{r} {op} {q}", reading, st.sampled_from(["<", ">"]), _quantity()), expr), st.none() | names),
    st.builds(lambda t, lab: f"timeout {t}" + (f" as {lab}" if lab else ""), st.one_of(_quantity("s"), _quantity("ms"), expr), st.none() | names),
)
until_clause = st.one_of(st.just(""), st.builds(lambda items: " until " + " or ".join(items), st.lists(until_item, min_size=1, max_size=3)))


def _options(options):
    return st.builds(lambda o: "".join(" " + x for x in o), st.lists(options, max_size=3))


shape = st.one_of(
    st.builds(lambda a, b, c: f"box size({a}, {b}, {c})", length_text, length_text, length_text),
    st.builds(lambda r, l: f"cylinder radius {r} length {l}", length_text, length_text),
    st.builds(lambda r, h: f"cone radius {r} height {h}", length_text, length_text),
    st.builds(lambda r: f"sphere radius {r}", length_text),
)
shapes = st.one_of(
    shape,
    st.builds(lambda parts: "{ " + " ".join(parts) + " }", st.lists(st.builds(lambda s, at: s + (f" at {at}" if at else ""), shape, st.none() | frame_expr), min_size=1, max_size=3)),
)
object_option = st.one_of(
    st.builds(lambda e: f"influence {e}", length_text),
    st.builds(lambda f, d: f"repel {f} at {d}", _quantity("N"), length_text),
    st.builds(lambda a, b, c: f"moving velocity ({a}, {b}, {c})", _quantity("mm/s"), _quantity("mm/s"), _quantity("mm/s")),
    st.builds(lambda wps: "moving path (" + ", ".join(f"{t}: {f}" for t, f in wps) + ")", st.lists(st.tuples(_quantity("s"), frame_expr), min_size=1, max_size=3)),
)
axis_spec = st.one_of(
    st.builds(lambda a, f, l: f"{a} force {f} limit {l}", axis, _quantity("N"), _quantity("mm/s")),
    st.builds(lambda a, f, l: f"{a} moment {f} limit {l}", axis, _quantity("N m"), _quantity("deg/s")),
    st.builds(lambda a, k, d: f"{a} stiffness {k}" + (f" damping {d}" if d else ""), axis, _quantity("/s^2"), st.none() | _quantity("/s")),
    st.builds(lambda a: f"{a} hold", axis),
    st.builds(lambda a, d: f"{a} deviation {d}", axis, st.one_of(_quantity("mm"), _quantity("deg"))),
)
gain_option = st.one_of(
    st.builds(lambda e: f"bandwidth {e}", st.one_of(_quantity("rad/s"), _quantity("Hz"), expr)),
    st.builds(lambda e: f"ratio {e}", st.one_of(_quantity(), expr)),
    st.builds(lambda e: f"stiffness {e}", st.one_of(_quantity("/s^2"), expr)),
    st.builds(lambda e: f"damping {e}", st.one_of(_quantity("/s"), expr)),
    st.builds(lambda e: f"rotation bandwidth {e}", _quantity("rad/s")),
)
tool_option = st.builds(lambda n, e: f"{n} {e}", st.sampled_from(["length", "radius", "tip", "mass", "colour"]), st.one_of(_quantity("mm"), _quantity("kg"), expr))
param = st.builds(lambda n, t: f"{n}: {t}", names, st.sampled_from(["frame", "joints", "bool", "string", "number", "length", "angle", "force", "moment", "time", "speed", "mass", "colour"]))

simple_statement = st.one_of(
    st.builds(lambda n, o: f"tool {n}" + (f"({', '.join(o)})" if o else ""), st.sampled_from(["peg", "probe", "none", "gripper"]), st.lists(tool_option, max_size=3)),
    st.builds(lambda e: f"start at {e}", st.one_of(st.sampled_from(["qn", "qz", "qr", "qs", "qdown"]), expr)),
    st.builds(lambda a, b: f"rates servo {a} parameters {b}", st.one_of(_quantity("Hz"), expr), st.one_of(_quantity("Hz"), expr)),
    st.builds(lambda o: "gains " + " ".join(o), st.lists(gain_option, min_size=1, max_size=3)),
    st.builds(lambda k, n, e: f"{k} {n} = {e}", st.sampled_from(["const", "let", "frame"]), names, frame_expr),
    st.builds(lambda n, e: f"{n} = {e}", names, expr),
    st.builds(lambda k, n, s, at, o: f"{k} {n} {s} at {at}{o}", st.sampled_from(["obstacle", "fixture"]), names, shapes, frame_expr, _options(object_option)),
    st.builds(lambda n, args: f"{n}({', '.join(args)})", names, st.lists(expr, max_size=3)),
    st.builds(lambda s: f"include {s}", st.sampled_from(STRINGS)),
    st.builds(lambda t, o, u: f"move to {t}{o}{u}", frame_expr, _options(motion_option), until_clause),
    st.builds(lambda t, fr, o, u: f"move by {t}" + (f" in {fr}" if fr else "") + o + u, frame_expr, st.none() | frame_ref, _options(motion_option), until_clause),
    st.builds(lambda t, o, u: f"move joints to {t}{o}{u}", st.one_of(st.sampled_from(["qn", "qz", "qr", "qs", "qdown"]), expr), _options(motion_option), until_clause),
    st.builds(lambda t, o, u: f"go to {t}{o}{u}", frame_expr, _options(motion_option), until_clause),
    st.builds(lambda t, d, o, u: f"approach {t} by {d}{o}{u}", frame_expr, length_text, _options(motion_option), until_clause),
    st.builds(lambda d, o, u: f"depart {d}{o}{u}", length_text, _options(motion_option), until_clause),
    st.builds(lambda fs, o, u: f"move through ({', '.join(fs)}){o}{u}", st.lists(frame_expr, min_size=1, max_size=4), _options(motion_option), until_clause),
    st.builds(lambda a, b, o, u: f"move arc via {a} to {b}{o}{u}", frame_expr, frame_expr, _options(motion_option), until_clause),
    st.builds(lambda o: "defaults " + " ".join(o), st.lists(motion_option, min_size=1, max_size=3)),
    st.builds(lambda e: f"wait {e}", st.one_of(_quantity("s"), _quantity("ms"), expr)),
    st.builds(lambda u: f"wait{u}", until_clause.filter(bool)),
    st.builds(lambda n: f"here {n}", names),
    st.builds(lambda e: f"guard {e}", expr),
    st.builds(lambda e: f"expect {e}", expr),
    st.builds(lambda items: "print " + ", ".join(items), st.lists(expr, min_size=1, max_size=3)),
    st.just("stop"),
    st.sampled_from(["break", "continue"]),
)


def _compound(inner):
    body = st.builds(lambda ss: "{\n" + "\n".join(ss) + "\n}", st.lists(inner, max_size=3))
    return st.one_of(
        st.builds(lambda c, b, e: f"if {c} {b}" + (f" else {e}" if e else ""), expr, body, st.none() | body),
        st.builds(lambda c, b: f"while {c} {b}", st.one_of(expr, st.just("false"), st.just("contact")), body),
        st.builds(lambda n, b: f"repeat {n} {b}", number_text, body),
        st.builds(lambda n, ps, b: f"proc {n}({', '.join(ps)}) {b}", names, st.lists(param, max_size=3), body),
        st.builds(
            lambda fr, on, specs, b: f"comply in {fr}{' on tool' if on else ''} with {', '.join(specs)} {b}",
            frame_ref, st.booleans(), st.lists(axis_spec, min_size=1, max_size=3), body,
        ),
    )  # fmt: skip


statement = st.recursive(simple_statement, _compound, max_leaves=6)
generated_programs = st.builds(lambda ss: "\n".join(ss) + "\n", st.lists(statement, min_size=1, max_size=8))

# ====================================================================== strategies: tokens, text, bytes

token_sequences = st.builds(lambda parts: "".join(t + s for t, s in parts), st.lists(st.tuples(token, separator), max_size=60))
program_alphabet = st.one_of(st.sampled_from(PROGRAM_CHARACTERS), st.sampled_from(EXOTIC_CHARACTERS), st.characters(codec="utf-8"))
random_texts = st.one_of(
    st.text(st.characters(codec="utf-8"), max_size=300),
    st.text(program_alphabet, max_size=300),
    st.binary(max_size=300).map(lambda b: b.decode("utf-8", errors="replace")),
    st.binary(max_size=300).map(lambda b: b.decode("latin-1")),
)

# ====================================================================== strategies: pathological shapes

NESTINGS = {
    "parens": ("let x = " + "(", "1", ")"),
    "parens_unclosed": ("let x = " + "(", "1", ""),
    "negation": ("let x = " + "-", "1", ""),
    "not": ("let x = " + "not ", "true", ""),
    "call": ("let x = " + "abs(", "1 mm", ")"),
    "vector": ("let x = " + "(1, ", "1", ")"),
    "if": ("if true {", "wait 1 ms", "}"),
    "if_unclosed": ("if true {", "wait 1 ms", ""),
    "if_measured": ("if contact {", "wait 1 ms", "}"),
    "else_if": ("if false { } else ", "if true { wait 1 ms }", ""),
    "repeat": ("repeat 2 {", "", "}"),
    "while_false": ("while false {", "", "}"),
    "comply": ("comply in tool with z force 1 N limit 1 mm/s {", "wait 1 ms", "}"),
    "proc": ("proc a() {", "wait 1 ms", "}"),
    "braces": ("{", "", "}"),
}
SUMS = {
    "sum": ("let x = 1", " + 1"),
    "product": ("let x = 1", " * 1"),
    "and": ("let x = true", " and true"),
    "or": ("let x = false", " or false"),
    "print": ('print "a"', ', "a"'),
    "lines": ("", "wait 1 ms\n"),
    "comments": ("", "# comment\n"),
    "blank": ("", "\n"),
}


@st.composite
def pathological_programs(draw):
    kind = draw(st.sampled_from(["nesting", "long", "chain", "loop"]))
    if kind == "nesting":
        opening, middle, closing = NESTINGS[draw(st.sampled_from(sorted(NESTINGS)))]
        depth = draw(st.one_of(st.integers(1, 400), st.integers(400, 5000)))
        return opening * depth + middle + closing * depth
    if kind == "long":
        head, item = SUMS[draw(st.sampled_from(sorted(SUMS)))]
        return head + item * draw(st.one_of(st.integers(1, 300), st.integers(300, 5000)))
    if kind == "chain":  # procedures calling each other, possibly in a cycle
        n = draw(st.integers(1, 600))
        last = draw(st.sampled_from(["wait 1 ms", "a0()", f"a{n // 2}()", ""]))
        return "".join(f"proc a{i}() {{ a{i + 1}() }}\n" for i in range(n)) + f"proc a{n}() {{ {last} }}\na0()\n"
    # loops whose count or condition is known at compile time
    count = draw(st.sampled_from(["0", "1", "10", "10001", "100000", "1e6", "1e300", "1e999", "-1", "0.5"]))
    body = draw(st.sampled_from(["", "wait 1 ms", "let y = 1", "nosuch()", "k = k + 1", "print k", "move to trans(5 m, 0 mm, 0 mm)"]))
    outer = draw(st.sampled_from(["", "repeat 3 {", "while k < 1 {", "if true {"]))
    loop = draw(st.sampled_from([f"repeat {count} {{ {body} }}", f"while k < {count} {{ {body} }}", f"while true {{ {body} }}"]))
    return "let k = 0\n" + outer + "\n" + loop + ("\n}" if outer else "") + "\n"


# ====================================================================== the fuzz tests


@pytest.fixture(scope="module", autouse=True)
def _warm_compiler():
    """The first compile loads the arm model (seconds): done once, before the examples."""
    try:
        compile_source(SEEDS["first_program"], FILENAME)
    except CosmosError:
        pass


FAST = settings(
    max_examples=100,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
)


def _slow(examples: int):
    """The same cases every run (CI stays reproducible); COSMOS_FUZZ_RANDOM=1 draws new ones."""
    return settings(
        max_examples=examples,
        deadline=None,
        derandomize=os.environ.get("COSMOS_FUZZ_RANDOM") != "1",
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
    )


@settings(FAST, max_examples=150)
@given(mutated_programs())
def test_mutated_seeds_never_crash(text):
    check_no_crash(text)


@settings(FAST, max_examples=120)
@given(generated_programs)
def test_generated_programs_never_crash(text):
    check_no_crash(text)


@settings(FAST, max_examples=60)
@given(token_sequences)
def test_token_sequences_never_crash(text):
    check_no_crash(text)


@settings(FAST, max_examples=80)
@given(random_texts)
def test_random_text_never_crashes(text):
    check_no_crash(text)


@settings(FAST, max_examples=40)
@given(pathological_programs())
def test_pathological_shapes_never_crash(text):
    check_no_crash(text)


@pytest.mark.slow
@_slow(3500)
@given(mutated_programs())
def test_mutated_seeds_never_crash_slow(text):
    check_no_crash(text)


@pytest.mark.slow
@_slow(3000)
@given(generated_programs)
def test_generated_programs_never_crash_slow(text):
    check_no_crash(text)


@pytest.mark.slow
@_slow(2000)
@given(token_sequences)
def test_token_sequences_never_crash_slow(text):
    check_no_crash(text)


@pytest.mark.slow
@_slow(2000)
@given(random_texts)
def test_random_text_never_crashes_slow(text):
    check_no_crash(text)


@pytest.mark.slow
@_slow(500)
@given(pathological_programs())
def test_pathological_shapes_never_crash_slow(text):
    check_no_crash(text)


# ====================================================================== seeds and pathological inputs, one by one


@pytest.mark.parametrize("name", sorted(SEEDS))
def test_seeds_compile(name):
    """The mutations start from programs that compile (but for the one that includes a file)."""
    outcome = check_no_crash(SEEDS[name])
    if name == "include_and_strings":
        assert isinstance(outcome, CompileError) and outcome.line == 2 and "include" in outcome.message
    else:
        assert not isinstance(outcome, CosmosError), str(outcome)


def test_deep_parentheses():
    check_no_crash("let x = " + "(" * 5000 + "1" + ")" * 5000)
    expect_error("let x = " + "(" * 5000 + "1", line=1)
    expect_error("let x = " + "(" * 5000, line=1)


def test_deep_blocks():
    expect_error("if true {" * 2000, line=1)
    check_no_crash("if true {" * 2000 + "wait 1 ms" + "}" * 2000)
    check_no_crash("if true {\n" * 2000 + "wait 1 ms\n" + "}\n" * 2000)


def test_deep_expressions():
    expect_error("let x = " + "-" * 10000 + "1", line=1)
    expect_error("let x = " + "not " * 5000 + "true", line=1)
    check_no_crash("let x = " + " + ".join(["1 mm"] * 5000))
    check_no_crash("let x = " + " * ".join(["1 mm"] * 300))


def test_huge_files():
    expect_error("# " + "x" * 3_000_000 + "\nwait 1 ms\n", line=1)  # over the size guard
    expect_error("wait 1 ms\n" * 300_000, line=1)
    check_no_crash("#" * 999_000 + "\nwait 1 ms\n")  # just under it
    check_no_crash("wait 1 ms\n" * 20_000)  # more instructions than the unrolling guard
    check_no_crash("print " + ", ".join(['"a"'] * 20_000))  # one long line
    check_no_crash("let x = 1 mm\n" + "x @\n" * 20_000)  # thousands of syntax errors
    expect_error("wait 1 ms\n" * 30_000 + "@\n" * 30, line=30_001)  # a long valid part, then many syntax errors


def _work(text: str) -> dict[str, int]:
    meter = WorkMeter()
    check_no_crash(text, meter)
    return meter.counts


# Inputs of a size n: each is compiled at n and 2n, and no count of the work may grow faster than the input.
GROWING = {
    "statements": lambda n: "wait 1 ms\n" * n,
    "comment": lambda n: "#" * (100 * n) + "\nwait 1 ms\n",
    "long_line": lambda n: "print " + ", ".join(['"a"'] * n),
    "long_sum": lambda n: "let x = " + " + ".join(["1 mm"] * (n // 50)),  # (a statement nests 100 levels at most)
    "syntax_errors": lambda n: "let x = 1 mm\n" + "x @\n" * n,
    "valid_then_errors": lambda n: "wait 1 ms\n" * n + "@\n" * 30,
    "nesting": lambda n: "if true {\n" * (n // 100) + "wait 1 ms\n" + "}\n" * (n // 100),  # (blocks nest 100 deep at most)
    "loop_passes": lambda n: f"let k = 0\nrepeat {n} {{ k = k + 1 }}\n",
    "call_chain": lambda n: "".join(f"proc a{i}() {{ a{i + 1}() }}\n" for i in range(n // 10)) + f"proc a{n // 10}() {{ wait 1 ms }}\na0()\n",
}


@pytest.mark.parametrize("name", sorted(GROWING))
def test_work_grows_linearly_with_the_input(name):
    """Twice the input, at most about twice the work (quadratic work would be four times): counted, not timed."""
    make = GROWING[name]
    small, large = _work(make(2_000)), _work(make(4_000))
    assert small["statements"] or small["evaluations"] or name in ("syntax_errors", "valid_then_errors"), small  # it compiled
    for what in small:
        assert large[what] <= 2.2 * small[what] + 10, f"{name}: {what} grew from {small[what]} to {large[what]}"


def test_the_work_budget_stops_a_compile_that_does_too_much():
    """The bound is real: a budget below what an input needs fails the check, whatever the machine's speed."""
    tight = dict(WORK_BUDGET, statements=100)
    with pytest.raises(AssertionError, match="more work than its bounds allow"):
        check_no_crash("repeat 1000 { let y = 1 }\n", WorkMeter(tight))
    assert Compiler.statement.__name__ == "statement"  # and the meter has put the compiler back as it was


def test_nul_bytes():
    expect_error("\x00", line=1)
    expect_error("wait 1 ms\nwait 2 ms\nlet x = 1\x00 mm\n", line=3)
    expect_error("wait 1 ms\n" + "\x00" * 100, line=2)


def test_binary_garbage():
    garbage = bytes(range(256)) * 40 + b"\xff\xfe\xfd\x80\xc0\xc1"
    for text in (garbage.decode("utf-8", errors="replace"), garbage.decode("latin-1"), garbage.replace(b"\x00", b"").decode("utf-8", errors="replace")):
        expect_error(text)


def test_exotic_characters():
    for text in ("let é = 1", "let 中 = 1", "let x = 1 😀", "\ufefflet x = 1", "let x = 1\r\rlet y = \r2", "\u2028\u2029let", "let\x0bx = 1", "\t\t@"):
        check_no_crash(text)


def test_loops_that_never_end_at_compile_time():
    expect_error("let k = 0\nwhile k < 1 { }\n", line=2)
    expect_error("while true { }\n", line=1)
    expect_error("let k = 0\nwhile k < 1 { wait 1 ms }\n")
    expect_error("while true { while true { } }\n", line=1)  # the inner loop's error must not let the outer one spin on


def test_loop_unrolling_guard():
    expect_error("repeat 1000000 { wait 1 ms }\n", line=1)
    expect_error("repeat 10 { repeat 100000 { wait 1 ms } }\n", line=1)
    check_no_crash("repeat 1e300 { }\n")  # no instructions, but 1e300 iterations
    check_no_crash("repeat 10000 { repeat 10000 { } }\n")
    check_no_crash("repeat 1e999 { wait 1 ms }\n")


def test_repeated_failing_statements_finish():
    """An error inside a loop is reported, not recomputed for minutes (each unreachable goal costs an IK search)."""
    expect_error("repeat 10000 { move to trans(5 m, 0 mm, 0 mm) }\n", line=1)
    expect_error("repeat 1000000 { nosuch() }\n", line=1)
    expect_error("repeat 1000000 { y = 1 }\n", line=1)


def test_recursive_procedures():
    expect_error("proc a() { a() }\na()\n", line=1)
    expect_error("proc a() { b() }\nproc b() { a() }\na()\n")
    chain = "".join(f"proc a{i}() {{ a{i + 1}() }}\n" for i in range(1000)) + "proc a1000() { wait 1 ms }\na0()\n"
    check_no_crash(chain)  # a deep but finite chain: a plan, or an error, never a RecursionError


@pytest.mark.parametrize(
    "text",
    [
        "let x = 1e999 mm",
        "let x = 1e-400 mm",
        "let x = " + "9" * 500 + " mm",
        "let x = 1e300 mm * 1e300",
        "let x = 1e300 mm * 1e300 - 1e300 mm * 1e300",
        "let x = 1 mm / 1e-320",
        "print 1e300 * 1e300 - 1e300 * 1e300",
        "move to trans(1e300 m * 1e300, 0 mm, 0 mm)",
        "frame f = rot((1e300 * 1e300, 0, 1), 90 deg)",
        "frame f = rotx(1e300 deg * 1e300)",
        "frame f = quat(0, 0, 0, 0)",
        "frame f = quat(1e300 * 1e300, 0, 0, 0)",
        "move joints to joints(1e300 deg * 1e300, 0 deg, 0 deg, 0 deg, 0 deg, 0 deg)",
        "start at joints(1e300 deg * 1e300 - 1e300 deg * 1e300, 0 deg, 0 deg, 0 deg, 0 deg, 0 deg)",
        "obstacle o sphere radius 1e300 m * 1e300 at trans(0 mm, 0 mm, 0 mm)",
        "obstacle o box size(1e300 m, 1e300 m, 1e300 m) at world\nmove to trans(500 mm, 0 mm, 300 mm)",
        "obstacle o sphere radius 1 mm at world influence 1e300 m * 1e300",
        "obstacle o sphere radius 1 mm at world influence 1e300 mm",
        "obstacle o sphere radius 1 mm at world repel 50 N at 1e-300 mm",
        "fixture f { box size(10 mm, 10 mm, 1e200 * 1e200 mm) sphere radius 3 mm } at world",
        "frame f = trans(1e300 mm * 1e300, 0 mm, 0 mm) * rpy(180 deg, 0 deg, 0 deg)",
        "frame f = inverse(trans(1e300 mm * 1e300, 0 mm, 0 mm))",
        "tool probe(length 1e300 m * 1e300)",
        "tool peg(length 10 mm, radius 1e300 m)",
        "tool peg(mass 1e300 kg * 1e300)",
        "rates servo 1e-300 Hz parameters 1e-300 Hz",
        "rates servo 1e-320 Hz parameters 1e-321 Hz",
        "rates servo 1e300 Hz * 1e300 parameters 1 Hz",
        "gains bandwidth 1e300 rad/s * 1e300",
        "gains stiffness 1e300 /s^2 * 1e300 damping 1e300 /s * 1e300",
        "wait 1e300 s * 1e300",
        "move by trans(0 mm, 0 mm, 1 mm) speed 1e300 mm/s * 1e300",
        "comply in tool with z force 1e300 N * 1e300 limit 1e300 mm/s * 1e300 { wait 1 ms }",
        "comply in tool with x deviation 1e300 mm * 1e300 { wait 1 ms }",
        "comply in tool with x stiffness 1e300 /s^2 * 1e300 { wait 1 ms }",
        "comply in world with ry stiffness 1000 /s^2 damping 1e300 * 1e300 /s { wait 1 ms }",
        "gains bandwidth 10 rad/s ratio 1e300 * 1e300",
        "gains bandwidth 1e200 rad/s",
        "obstacle o sphere radius 10 mm at world moving velocity (1e300 mm/s * 1e300, 0 mm/s, 0 mm/s)",
        "obstacle o sphere radius 10 mm at world moving path (0 s: world, 1e300 s * 1e300: world)",
    ],
)
def test_huge_and_degenerate_values(text):
    check_no_crash(text)
