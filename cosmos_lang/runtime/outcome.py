"""What a run did: per segment, per expectation, and as a whole. Plain values, for the summary and JSON."""

from __future__ import annotations

import shlex
import traceback as tb
from dataclasses import asdict, dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING, Callable

if TYPE_CHECKING:  # (not imported at run time: `cosmos` imports this module for every command)
    from cosmos_lang.lang.plan import SegmentKind


class SegmentOutcome(StrEnum):
    """How a segment ended (equal to the word the summary, `--json` and the recording's events show)."""

    REACHED = "reached"  # the motion arrived (or a dwell's time ran out)
    STOPPED = "stopped"  # an `until` condition fired
    TIMEOUT = "timeout"  # its timeout: handled by the program if labelled, else the run fails
    NOT_REACHED = "not reached"  # the motion did not arrive in time
    GUARD = "guard"  # a guard did not hold: the task stopped safely
    FAULT = "fault"  # the simulation or the runtime failed
    INTERRUPTED = "interrupted"  # Ctrl-C, SIGTERM, SIGHUP


FAILURES = frozenset({SegmentOutcome.NOT_REACHED, SegmentOutcome.GUARD, SegmentOutcome.FAULT, SegmentOutcome.INTERRUPTED})


class RunStatus(StrEnum):
    """How the whole run ended (`RunResult.status`, the recording's `meta["status"]`)."""

    SUCCESS = "success"
    FAILED = "failed"  # the task failed: a segment, an expectation, `stop`, a fault, a bug of ours
    INTERRUPTED = "interrupted"  # a signal (Ctrl-C, SIGTERM, SIGHUP)


@dataclass
class SegmentResult:
    instruction: int
    line: int
    statement: str  # the source line, as written
    kind: SegmentKind
    outcome: SegmentOutcome
    detail: str = ""  # which condition, how far off, what went wrong
    label: str | None = None  # the flag it set, if any
    start_s: float = 0.0
    end_s: float = 0.0
    max_error_mm: float = 0.0  # largest position error on the position-controlled axes
    max_force_N: float = 0.0  # largest sensed force magnitude
    min_clearance_mm: float = float("inf")  # smallest distance between the arm and any obstacle
    stop_distance_mm: float | None = None  # a stopped motion (`until`, a guard): how far its setpoint went on, braking
    path_length_mm: float | None = None  # a line or path: how far its setpoint travelled along the path
    max_deviation_mm: float | None = None  # ... the measured tool point's largest distance from the nominal path
    min_speed_mm_s: float | None = None  # ... the lowest measured tool speed, away from the path's ends (PATH_END_M)

    @property
    def duration_s(self) -> float:
        return self.end_s - self.start_s

    @property
    def failed(self) -> bool:
        return self.outcome in FAILURES or (self.outcome == SegmentOutcome.TIMEOUT and self.label is None)


@dataclass
class ExpectationResult:
    line: int
    text: str
    passed: bool
    observed: str
    time_s: float


@dataclass
class RunResult:
    """The whole run."""

    program: str
    status: RunStatus
    message: str
    segments: list[SegmentResult] = field(default_factory=list)
    expectations: list[ExpectationResult] = field(default_factory=list)
    printed: list[str] = field(default_factory=list)
    simulated_s: float = 0.0
    wall_s: float = 0.0
    recording_path: str | None = None
    traceback: str | None = None  # the Python traceback of an internal error (a bug in COSMOS), if one ended the run

    @property
    def ok(self) -> bool:
        return self.status == RunStatus.SUCCESS

    @property
    def realtime_factor(self) -> float:
        return self.simulated_s / self.wall_s if self.wall_s > 0 else float("inf")

    def to_dict(self) -> dict:
        data = asdict(self)
        data["realtime_factor"] = self.realtime_factor
        for s, d in zip(self.segments, data["segments"]):
            d["duration_s"] = s.duration_s
        return data


def internal_error(error: BaseException) -> str:
    """The one line a user gets for an exception COSMOS did not mean to raise (a bug of ours, not theirs)."""
    text = str(error)
    return f"internal error (a bug in COSMOS): {type(error).__name__}" + (f": {text}" if text else "")


SHOW_TRACEBACK = "cosmos traceback"  # the command that prints the traceback a recording kept


def describe_internal_error(error: BaseException, debug: bool, show: Callable[[str], None]) -> str:
    """The user's line for the bug `error`; with `debug` its traceback is shown first (`show`: print-like)."""
    if debug:
        show("".join(tb.format_exception(error)).rstrip("\n"))
    return f"{internal_error(error)}; {'the traceback is above' if debug else 'rerun with --debug to see the traceback'}"


def traceback_advice(recording_path: str | None, debug: bool) -> str:
    """Where the traceback of a run's internal error is, for the user's line."""
    if debug:
        return "the traceback is above" + (" and in the recording" if recording_path else "")
    if recording_path:
        return (f"the traceback is in the recording ({SHOW_TRACEBACK} {shlex.quote(recording_path)} prints it), "
                "or rerun with --debug")
    return "rerun with --debug to see the traceback"


def outcome_line(result: RunResult, debug: bool, show: Callable[[str], None]) -> str:
    """`result.message`, and after an internal error where its traceback is; with `debug` it is shown
    first (through `show`, print-like)."""
    if result.traceback is None:
        return result.message
    if debug:
        show(result.traceback.rstrip("\n"))
    return f"{result.message}; {traceback_advice(result.recording_path, debug)}"
