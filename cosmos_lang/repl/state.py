"""`ReplSession`: the REPL's program and arm together; one input at a time, compiled then run.

It keeps the history that `save` writes as a program (declarations and the
statements that ran, in order; failed ones as comments) and the runs that
`record` writes as one recording.
"""

from __future__ import annotations

import re

import time
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

import numpy as np

from cosmos_lang.errors import CosmosError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang.api import compile_file
from cosmos_lang.lang.parsing import parse
from cosmos_lang.lang.session import (
    DECLARATIONS,
    SETTINGS,
    Compiled,
    Declared,
    SessionProgram,
    blanked,
    frame_literal,
    joints_literal,
    kind_and_name,
    slice_text,
)
from cosmos_lang.lang.source import Sources
from cosmos_lang.plant.plant_spec import IDEAL, PlantSpec
from cosmos_lang.robot.choice import DEFAULT_ROBOT, RobotChoice, RobotSource
from cosmos_lang.recording.recording import Recording
from cosmos_lang.repl.lines import LineMap, Origin, line_map, origins_of
from cosmos_lang.runtime.outcome import RunResult, RunStatus
from cosmos_lang.runtime.session import ArmSession, Piece, concatenate
from cosmos_lang.wording import counted


class EntryStatus(StrEnum):
    """What became of an entry of the session."""

    DECLARED = "declared"  # a declaration, or a statement that has not run
    RAN = "ran"  # it ran and succeeded
    FAILED = "failed"  # it ran and failed: the saved program leaves it out (as a comment)


@dataclass
class Entry:
    """One line (or block) of the saved program: its text, and the run it made (if any)."""

    text: str
    status: EntryStatus = EntryStatus.DECLARED
    recording: Recording | None = None
    input_line: int = 0


@dataclass
class Outcome:
    """What an input did: the run's result (None if nothing ran), the lines its `print`s wrote,
    and where the lines its messages count were written."""

    result: RunResult | None
    printed: list[str] = field(default_factory=list)
    lines: LineMap = field(default_factory=lambda: LineMap(1))


class ReplSession:
    """The session: `execute(text)` compiles and runs an input; the monitor commands act on it."""

    def __init__(self, file: str | Path | None = None, *, observers=(), speed: float | None = None,
                 plant_spec: PlantSpec = IDEAL, seed: int = 0, model="auto", observer_rad_s="auto",
                 robot: RobotChoice | None = None):
        """`robot`: the session's arm (default: the file's `robot`, else the PUMA); a file for another arm is refused."""
        self.program = SessionProgram()
        self.started = time.strftime("%Y-%m-%d %H:%M:%S")  # names the session in what it saves
        self.entries: list[Entry] = []
        self.tool_changes: list[tuple[str, str]] = []  # (old, new) tool settings changed after a motion had run
        self.observers, self.speed = tuple(observers), speed
        self.on_print = None
        self.on_result = None  # called with each segment's and expectation's result as it comes
        self.view = None  # a live view (cosmos_lang.viz.live.LiveView), if asked for
        self.origins: list[Origin | None] = []  # where each of self.program.declarations was written
        self.lines = LineMap(1)  # where the lines of the input being run were written (for its messages)
        self.written: set[Path] = set()  # files `save` and `record` wrote: they may write them again, no others
        start_q = None
        if file is not None:
            loaded = compile_file(file)  # also: the whole file must compile
            if robot is not None and loaded.robot != robot:
                raise CosmosError(f"{file} is a program for {loaded.robot.describe()}, not {robot.describe()}",
                                  hint="leave out --robot: the session takes the file's arm")
            robot, start_q = loaded.robot, loaded.start_q_rad
            self._take_declarations(Path(file))
        self.program.robot = robot if robot is not None else DEFAULT_ROBOT
        q = start_q if start_q is not None else _default_start(self.program.robot)
        compiled = self.program.compile("", q)
        self._keep(compiled, None)
        self.arm = ArmSession(compiled.plan, plant_spec=plant_spec, seed=seed, model=model, observer_rad_s=observer_rad_s)
        self._plan = compiled.plan

    def refresh_view(self, plan=None) -> None:
        """Bring the live view up to date: the plan's scene and goals, the arm where it is."""
        if self.view is None:
            return
        try:
            if plan is not None:
                self.view.show_plan(plan)
            self.view.show_q(self.arm.q_rad)
        except CosmosError:
            pass  # a lost view never stops the session
    @property
    def plan(self):
        """The plan of the last input compiled (its scene is the arm's)."""
        return self._plan

    # ------------------------------------------------------------ inputs
    def compile(self, text: str) -> Compiled:
        return self.program.compile(text, self.arm.q_rad)

    def _keep(self, compiled: Compiled, first_line: int | None) -> None:
        """Keep what `compiled` declared, and where (`first_line`: the input's first line, None if not numbered)."""
        self.program.keep(compiled)
        self.origins += origins_of(compiled, first_line)
        self.origins += [None] * (len(self.program.declarations) - len(self.origins))
        del self.origins[len(self.program.declarations):]

    def execute(self, text: str, first_line: int | None = None) -> Outcome:
        """Compile `text` (CompileError on a mistake: nothing changes) and run it on the arm.

        `first_line`: the line of the input `text` starts on, when the input's lines are numbered
        (a pipe); messages then name those lines. None: each input counts from 1 (a prompt).
        """
        compiled = self.compile(text)
        lines = line_map(compiled, self.program.declarations, self.origins, first_line or 1)
        self.lines = lines
        self._plan = compiled.plan
        old_tool, new_tool = self.program.settings.get("tool", "tool none"), compiled.settings.get("tool", "tool none")
        if new_tool != old_tool and any(e.recording is not None for e in self.entries):
            self.tool_changes.append((old_tool, new_tool))  # a program has one tool: `save` will say so
        body = _without_settings(compiled.text)  # a value declared again is an assignment now
        if compiled.redefined:  # ... and its first declaration, in the saved program too, a `let`
            self.entries = [Entry(_as_variables(e.text, compiled.redefined), e.status, e.recording, e.input_line) for e in self.entries]
        if not compiled.has_statements:
            self.arm.use_scene(compiled.plan)  # a new tool or obstacle is there at once
            self.refresh_view(compiled.plan)
            self._keep(compiled, first_line)
            if body.strip():
                self.entries.append(Entry(body))
            return Outcome(None, lines=lines)
        printed: list[str] = []

        def on_print(line: str) -> None:
            printed.append(line)
            if self.on_print is not None:
                self.on_print(line)

        self.refresh_view(compiled.plan)
        observers = (*self.observers, self.view) if self.view is not None else self.observers
        result, recording = self.arm.run(compiled.plan, on_print=on_print, on_result=self.on_result, observers=observers,
                                         speed=self.speed)
        self._keep(compiled, first_line)  # what it declared stays, even if a motion failed
        self.entries.append(Entry(body, EntryStatus.RAN if result.ok else EntryStatus.FAILED, recording, compiled.input_line))
        return Outcome(result, printed, lines)

    # ------------------------------------------------------------ monitor commands
    def tool_pose(self) -> Pose:
        return Pose.from_matrix(self.arm.tool_pose())

    def here(self, name: str, first_line: int | None = None) -> str:
        """Declare frame `name` at the tool's current pose; returns the declaration."""
        pose = self.tool_pose()
        text = f"frame {name} = {frame_literal(pose.position_m, pose.quat_wxyz)}"
        self.execute(text, first_line)
        return text

    def reset(self) -> None:
        """The arm back at the session's start configuration, at rest."""
        self.arm.reset(self._plan)
        self.refresh_view()
        self.entries.append(Entry(f"move joints to {joints_literal(self.arm.start_q_rad)}   # reset"))

    def load(self, path: str | Path) -> int:
        """Add a file's settings and declarations (not its motions); returns how many were added."""
        loaded = compile_file(path)  # every error of the file, with its own lines
        if loaded.robot != self.program.robot:
            raise CosmosError(f"{path} is a program for {loaded.robot.describe()}; this session's arm is "
                              f"{self.program.robot.describe()}", hint=f"start a session for it: cosmos repl {path}")
        before = dict(self.program.settings), list(self.program.declarations)
        n_entries = len(self.entries)
        added = self._take_declarations(Path(path))
        try:
            compiled = self.program.compile("", self.arm.q_rad)
        except CosmosError:
            self.program.settings, self.program.declarations = before
            del self.entries[n_entries:], self.origins[len(before[1]):]
            raise
        if compiled.plan.instructions:
            self.program.settings, self.program.declarations = before
            del self.entries[n_entries:], self.origins[len(before[1]):]
            raise CosmosError(f"{path}: its included files have motions; the REPL loads declarations only")
        self._keep(compiled, None)
        self.arm.use_scene(compiled.plan)
        self._plan = compiled.plan
        return added

    def _take_declarations(self, path: Path) -> int:
        text = path.read_text(encoding="utf-8")
        if self.program.root is None:
            self.program.root = path.resolve().parent
        added = 0
        for s in parse(text, str(path), Sources()).statements:
            if type(s) in SETTINGS:
                self.program.settings[SETTINGS[type(s)]] = slice_text(text, s.span)
            elif isinstance(s, DECLARATIONS):
                decl = Declared(*kind_and_name(s), slice_text(text, s.span))
                self.program.declarations.append(decl)
                self.origins.append(Origin(s.span.line, str(path)))
                self.entries.append(Entry(decl.text))
                added += 1
        return added

    def program_text(self) -> tuple[str, list[int]]:
        """The session as a program, and the line each entry starts on."""
        lines = [f"# COSMOS REPL session of {self.started}"]
        robot = self.program.robot
        if robot != DEFAULT_ROBOT:  # a file's arm is named as the file named it (relative to its folder)
            lines.append(f"robot {robot.name}" if robot.source is RobotSource.BUILT_IN else f'robot "{robot.name}"')
        lines += [self.program.settings[k] for k in ("tool", "rates", "gains") if k in self.program.settings]
        lines.append(f"start at {joints_literal(self.arm.start_q_rad)}")
        starts = []
        for entry in self.entries:
            starts.append(len(lines) + 1)
            text = entry.text.strip("\n")
            if entry.status is EntryStatus.FAILED:
                lines.append("# failed in the session (left out):")
                starts[-1] += 1
                text = "\n".join("# " + line for line in text.splitlines())
            lines += text.splitlines()
        return "\n".join(lines) + "\n", starts

    def save_warnings(self) -> list[str]:
        """What the saved program cannot say as the session did it."""
        return [f"the session changed `{old}` to `{new}` after motions had run; the saved program has one tool, "
                f"`{self.program.settings.get('tool', 'tool none')}`, for all of them" for old, new in self.tool_changes[-1:]]

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        text, _ = self.program_text()
        try:
            path.write_text(text, encoding="utf-8")
        except OSError as exc:
            raise CosmosError(f"cannot write {path}: {exc.strerror}") from None
        return path

    def recording(self) -> Recording | None:
        """Every run of the session so far, as one recording; None if nothing ran."""
        text, starts = self.program_text()
        pieces = [Piece(e.recording, e.input_line, start) for e, start in zip(self.entries, starts) if e.recording is not None]
        if not pieces:
            return None
        failed = sum(e.status is EntryStatus.FAILED for e in self.entries)
        return concatenate(pieces, program="repl-session.cos", source=text, start_q_rad=self.arm.start_q_rad,
                           status=RunStatus.FAILED if failed else RunStatus.SUCCESS,
                           message=f"REPL session: {counted(len(pieces), 'run')}, {failed} failed")

    def names(self) -> dict[str, list[str]]:
        return self.program.names()

    def show(self, name: str) -> str | None:
        return self.program.show(name)


def _default_start(robot: RobotChoice):
    """Where a session without a file starts: the arm's `qn` (the PUMA's VAL `READY`-like pose), else `qdown`."""
    params = robot.model()
    return tuple(params.configuration("qn" if "qn" in params.configurations_rad else "qdown"))


def _as_variables(text: str, names: tuple[str, ...]) -> str:
    """`frame NAME = ...` / `const NAME = ...` lines of `text` as `let NAME = ...`, for each of `names`."""
    for name in names:
        text = re.sub(rf"^(\s*)(frame|const)(\s+{re.escape(name)}\s*=)", r"\1let\3", text, flags=re.M)
    return text


def _without_settings(text: str) -> str:
    """The input without its tool / rates / gains lines (the saved program has them at its top)."""
    program = parse(text, "<input>", Sources())
    text_ = blanked(text, [s.span for s in program.statements if type(s) in SETTINGS])
    return "\n".join(line for line in text_.splitlines() if line.strip())


def where_text(session: ReplSession) -> str:
    """The tool pose (mm, deg), the joints (deg) and the sensed wrench (N, N m)."""
    T = session.arm.tool_pose()
    R = T[:3, :3]
    rpy = np.degrees([np.arctan2(R[2, 1], R[2, 2]), np.arcsin(-np.clip(R[2, 0], -1, 1)), np.arctan2(R[1, 0], R[0, 0])])
    f = session.arm.wrench_world
    return "\n".join((
        "tool   (" + ", ".join(f"{1e3 * v:.1f}" for v in T[:3, 3]) + ") mm  rpy(" + ", ".join(f"{v:.1f}" for v in rpy) + ") deg",
        "joints (" + ", ".join(f"{np.degrees(v):.2f}" for v in session.arm.q_rad) + ") deg",
        "force  (" + ", ".join(f"{v:.2f}" for v in f[:3]) + f") N  |f| = {np.linalg.norm(f[:3]):.2f} N   "
        "moment (" + ", ".join(f"{v:.3f}" for v in f[3:]) + ") N m   (world axes)",
    ))
