"""Incremental compilation for the REPL: the session's declarations kept as text, one input compiled at a time.

Each input is compiled as a whole program: the session's settings (tool,
rates, gains), `start at joints(<where the arm is>)`, the declarations typed
so far (frames, constants, obstacles, fixtures, procedures, guards), then the
input. What the input declares is kept for the next one; its motions are the
plan's instructions. Errors are reported against the input's own lines.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cosmos_lang.lang import ast
from cosmos_lang.lang import units as U
from cosmos_lang.lang.scope import Binding, BindingKind
from cosmos_lang.lang.compile import Compiler
from cosmos_lang.lang.listing import pose_text
from cosmos_lang.lang.parsing import parse
from cosmos_lang.lang.plan import Plan
from cosmos_lang.lang.source import CompileError, CompileErrors, Sources, Span
from cosmos_lang.lang.values import Frame, Joints, Quantity, RuntimeVariable
from cosmos_lang.robot.choice import DEFAULT_ROBOT, RobotChoice
from cosmos_lang.robot.params import ArmParams

INPUT = "<input>"  # the file name errors in a typed input carry
SESSION = "<session>"  # ... and errors in the session's declarations (a redefinition broke them)
SETTINGS = {ast.ToolDecl: "tool", ast.RatesDecl: "rates", ast.GainsDecl: "gains"}
DECLARATIONS = (ast.Declare, ast.Assign, ast.ObjectDecl, ast.ProcDecl, ast.Guard, ast.Include)
SCENE_KINDS = ("tool", "rates", "gains")


@dataclass(frozen=True)
class Declared:
    """One kept declaration: its kind ("frame", "obstacle", "guard", ...), its name ('' if none), its text."""

    kind: str
    name: str
    text: str


@dataclass(frozen=True)
class Compiled:
    """An input compiled in the session: the plan to run, and what it adds to the session if it runs."""

    plan: Plan
    text: str
    settings: dict  # kind -> text, the session's settings after this input
    declarations: tuple[Declared, ...]  # the input's declarations, to keep
    has_statements: bool  # it has something to run (motions, prints, expectations, ...)
    bindings: dict  # name -> Binding, every name declared after this input
    input_line: int  # the line of the compiled text the input starts on
    redefined: tuple[str, ...] = ()  # values declared again: the input assigns them, the first declaration becomes a `let`


def joints_literal(q_rad) -> str:
    return "joints(" + ", ".join(f"{np.degrees(v):.6f} deg" for v in q_rad) + ")"


def frame_literal(position_m, quat_wxyz) -> str:
    """A frame expression of the language for a pose (exact to well below a micrometre)."""
    x, y, z = (1e3 * v for v in position_m)
    w, qx, qy, qz = quat_wxyz
    return f"trans({x:.4f} mm, {y:.4f} mm, {z:.4f} mm) * quat({w:.9f}, {qx:.9f}, {qy:.9f}, {qz:.9f})"


def slice_text(text: str, span: Span) -> str:
    lines = text.splitlines()
    if span.line == span.end_line:
        return lines[span.line - 1][span.column - 1 : span.end_column - 1]
    body = [lines[span.line - 1][span.column - 1 :], *lines[span.line : span.end_line - 1], lines[span.end_line - 1][: span.end_column - 1]]
    return "\n".join(body)


VALUE_KINDS = ("frame", "const", "let")  # what a later input may declare again (objects and procs it may not)
_VALUE_KEYWORD = re.compile(r"^(\s*)(frame|const|let)\b")


def as_let(text: str) -> str:
    """A value's declaration made a variable: `frame a = ...` -> `let a = ...` (so that it may be assigned)."""
    return _VALUE_KEYWORD.sub(r"\1let", text, count=1)


def redefinitions(text: str, program: ast.Program, declared: set[str]) -> tuple[str, tuple[str, ...]]:
    """`text` with each declaration of an already declared value turned into an assignment (`NAME = ...`)."""
    lines, names = text.split("\n"), []
    targets = [s for s in program.statements if isinstance(s, ast.Declare) and s.kind in VALUE_KINDS and s.name in declared]
    for s in sorted(targets, key=lambda s: (s.span.line, s.span.column), reverse=True):
        start, value = s.span, s.value.span
        head = lines[start.line - 1][: start.column - 1]
        tail = lines[value.line - 1][value.column - 1 :]
        lines[start.line - 1 : value.line] = [f"{head}{s.name} = {tail}"]
        names.append(s.name)
    return "\n".join(lines), tuple(reversed(names))


def kind_and_name(s) -> tuple[str, str]:
    if isinstance(s, ast.Declare):
        return s.kind, s.name
    if isinstance(s, ast.Assign):
        return "assign", s.name
    if isinstance(s, ast.ObjectDecl):
        return s.kind, s.name
    if isinstance(s, ast.ProcDecl):
        return "proc", s.name
    if isinstance(s, ast.Guard):
        return "guard", ""
    return "include", s.path


@dataclass
class SessionProgram:
    """The REPL's program so far: settings and declarations as text."""

    settings: dict = field(default_factory=dict)  # "tool"/"rates"/"gains" -> text
    declarations: list[Declared] = field(default_factory=list)
    bindings: dict = field(default_factory=dict)
    root: Path | None = None  # the folder `include`s of loaded files read from
    robot: RobotChoice = DEFAULT_ROBOT  # the session's arm (`cosmos repl --robot`, or its file's `robot`)

    @property
    def params(self) -> ArmParams:
        return self.robot.model()

    def prefix(self, q_rad, settings: dict | None = None, variables: tuple[str, ...] = ()) -> str:
        settings = self.settings if settings is None else settings
        lines = [settings[k] for k in SCENE_KINDS if k in settings]
        lines.append(f"start at {joints_literal(q_rad)}")
        lines += [as_let(d.text) if d.name in variables and d.kind in VALUE_KINDS else d.text for d in self.declarations]
        return "\n".join(lines) + "\n"

    def compile(self, text: str, q_rad) -> Compiled:
        """Compile `text` as the next input, with the arm at `q_rad`; raises CompileError(s) on its lines."""
        program = parse(text, INPUT, Sources())  # syntax errors, on the input's own lines
        values = {d.name for d in self.declarations if d.kind in VALUE_KINDS}
        text, redefined = redefinitions(text, program, values)
        if redefined:
            program = parse(text, INPUT, Sources())
        settings = dict(self.settings)
        kept: list[Declared] = []
        has_statements = False
        for s in program.statements:
            if isinstance(s, ast.StartDecl):
                raise CompileError("the arm is where it is: `start` belongs in a program, not the REPL", s.span,
                                   "move it: `move joints to qn`, or `reset` to go back to the start", _line(text, s.span))
            if isinstance(s, ast.RobotDecl):
                raise CompileError(f"the session's arm is {self.robot.describe()}: it is chosen when the REPL starts", s.span,
                                   "cosmos repl --robot NAME, or a file whose first statement is `robot ...`", _line(text, s.span))
            if isinstance(s, ast.Include):
                raise CompileError("`include` is not for the prompt", s.span, "use the monitor command `load FILE`",
                                   _line(text, s.span))
            if type(s) in SETTINGS:
                settings[SETTINGS[type(s)]] = slice_text(text, s.span)
            elif isinstance(s, DECLARATIONS):
                kept.append(Declared(*kind_and_name(s), slice_text(text, s.span)))
            else:
                has_statements = True
        # the input's settings replace the session's; the rest of the text follows the declarations
        body = blanked(text, [s.span for s in program.statements if type(s) in SETTINGS])
        # the compiler checks the start against the joint limits; an arm a hair past one (after a
        # fault) must not block every input, and the runtime uses the plant's joints anyway
        lower, upper = ([getattr(link, k) for link in self.params.links] for k in ("q_min_rad", "q_max_rad"))
        prefix = self.prefix(np.clip(np.asarray(q_rad, dtype=float), lower, upper), settings, redefined)
        input_line = prefix.count("\n") + 1
        compiled_text = prefix + body + "\n"
        earlier_flags = tuple(n for n, b in self.bindings.items() if b.kind is BindingKind.FLAG)  # `until ... as NAME` of earlier inputs
        compiler = Compiler(SESSION, compiled_text, self.root, self.robot, flags=earlier_flags)
        try:
            plan = compiler.compile()
        except CompileError as error:
            errors = error.errors if isinstance(error, CompileErrors) else [error]
            raise CompileErrors([_relocated(e, input_line, text) for e in errors]) from None
        bindings = {n: b for n, b in compiler.globals.names.items() if b.kind is not BindingKind.BUILTIN}
        # A run-time variable's value lives in one run: the session keeps values known when compiling.
        runtime = {n: b.value for n, b in bindings.items() if isinstance(b.value, RuntimeVariable)}
        for name, variable in runtime.items():
            if name in self.bindings:
                error = CompileError(
                    f"'{name}' would change at run time here, and the REPL keeps only values known when an input is compiled",
                    variable.since, "type the loop and what uses its result as one input, or write a program", None)
                raise CompileErrors([_relocated(error, input_line, text)]) from None
        kept = [d for d in kept if d.name not in runtime]  # known in this input only
        bindings = {n: b for n, b in bindings.items() if n not in runtime}
        return Compiled(plan, text, settings, tuple(kept), has_statements, bindings, input_line, redefined)

    def keep(self, compiled: Compiled) -> None:
        """The input ran (or had nothing to run): keep what it declared."""
        self.settings = dict(compiled.settings)
        self.declarations = [Declared(d.kind if d.name not in compiled.redefined or d.kind not in VALUE_KINDS else "let",
                                      d.name, as_let(d.text) if d.name in compiled.redefined and d.kind in VALUE_KINDS else d.text)
                             for d in self.declarations]
        self.declarations += list(compiled.declarations)
        self.bindings = dict(compiled.bindings)

    def names(self) -> dict[str, list[str]]:
        """Declared names by kind (frame, const, let, obstacle, fixture, proc, flag)."""
        out: dict[str, list[str]] = {}
        for name, binding in self.bindings.items():
            out.setdefault(binding.kind, []).append(name)
        return out

    def show(self, name: str) -> str | None:
        """A name's value in words, with the declaration that made it; None if it is not declared."""
        binding: Binding | None = self.bindings.get(name)
        if binding is None:
            return None
        text = next((d.text for d in reversed(self.declarations) if d.name == name and d.kind != "assign"), "")
        value = describe(binding.value)
        return "\n".join(part for part in (f"{name} ({binding.kind}){': ' + value if value else ''}", text and f"  {text}") if part)


def describe(value) -> str:
    if isinstance(value, Frame):
        return pose_text(value.pose)
    if isinstance(value, Quantity):
        return U.format_quantity(value.value, value.dim)
    if isinstance(value, Joints):
        return "joints(" + ", ".join(f"{np.degrees(v):.2f}" for v in value.q_rad) + ") deg"
    if isinstance(value, (bool, str)):
        return str(value).lower() if isinstance(value, bool) else repr(value)
    return ""


def _line(text: str, span: Span) -> str | None:
    lines = text.splitlines()
    return lines[span.line - 1] if 1 <= span.line <= len(lines) else None


def blanked(text: str, spans: list[Span]) -> str:
    """`text` with the spans blanked out (spaces), so that every other statement keeps its line and column."""
    lines = text.splitlines()
    for span in spans:
        for n in range(span.line, span.end_line + 1):
            line = lines[n - 1]
            start = span.column - 1 if n == span.line else 0
            end = span.end_column - 1 if n == span.end_line else len(line)
            lines[n - 1] = line[:start] + " " * (end - start) + line[end:]
    return "\n".join(lines)


def _relocated(error: CompileError, input_line: int, text: str) -> CompileError:
    """An error of the compiled text, on the input's own lines (or the session's, if it is there)."""
    def moved(s: Span) -> Span:
        if s.filename != SESSION or s.line < input_line:
            return s
        return Span(INPUT, s.line - input_line + 1, s.column, s.end_line - input_line + 1, s.end_column)

    span = moved(error.span)
    if span == error.span and not error.calls:
        return error
    relocated = CompileError(error.message, span, error.hint, _line(text, span) if span != error.span else error.source_line)
    if error.calls:  # the calls it fails in, named on the input's lines too
        relocated = relocated.with_calls(tuple(tuple((name, moved(site)) for name, site in chain) for chain in error.calls))
    return relocated
