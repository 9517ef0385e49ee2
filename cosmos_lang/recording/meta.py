"""`RecordingMeta`: a recording's `meta` object (docs/recording.md, "meta") as one value.

It is made in one place, `RecordingMeta.of`, from the plan that ran and how the run ended: by the
executor for a run, by `runtime.session.concatenate` for a REPL session's runs joined. `to_dict()`
is the JSON object the file holds, key for key and in that order; `from_dict()` reads one back (the
plan through `Plan.from_dict`). `Recording.meta` stays that dict: the public API reads it by key.
"""

from __future__ import annotations

from dataclasses import dataclass

from cosmos_lang.errors import RecordingError
from cosmos_lang.lang.plan import Plan


@dataclass(frozen=True)
class RunStamp:
    """Which run wrote the recording: two runs of one program differ here."""

    started_utc: str  # ISO 8601, milliseconds
    pid: int
    host: str


@dataclass(frozen=True)
class RecordingMeta:
    """What a recording says about its run, besides the ticks and the events."""

    cosmos_version: str  # the version that wrote it
    program: str  # the program's file name
    source: str  # its text
    include_sources: tuple[tuple[str, str], ...]  # (file, text) of every included file
    plan: Plan  # the compiled plan that ran
    obstacle_names: tuple[str, ...]  # the scene's obstacles, in the order of the obstacle channels
    fixture_names: tuple[str, ...]
    servo_rate_hz: float
    parameter_rate_hz: float
    status: str  # a `runtime.outcome.RunStatus`: success, failed, interrupted
    message: str  # why
    traceback: str | None  # the Python traceback of the bug in COSMOS that ended the run, if one did
    summary: dict  # `RunResult.to_dict()`: what `cosmos run --json` writes
    run: RunStamp | None = None  # set by `runtime.api.run_plan`; None for a REPL session's recording
    plant: dict | None = None  # which plant ran: {"name", "seed", "spec", "draw"} (docs/plant.md); None: older files

    @classmethod
    def of(cls, plan: Plan, *, cosmos_version: str, status: str, message: str, traceback: str | None, summary: dict,
           program: str | None = None, source: str | None = None,
           include_sources: tuple[tuple[str, str], ...] | None = None, run: RunStamp | None = None,
           plant: dict | None = None) -> RecordingMeta:
        """The meta of a run of `plan`: its program, source and includes unless given, the scene and rates from it."""
        return cls(
            cosmos_version=cosmos_version,
            program=plan.filename if program is None else program,
            source=plan.source if source is None else source,
            include_sources=tuple(plan.include_sources if include_sources is None else include_sources),
            plan=plan,
            obstacle_names=tuple(o.name for o in plan.obstacles),
            fixture_names=tuple(f.name for f in plan.fixtures),
            servo_rate_hz=plan.controller.servo_rate_hz,
            parameter_rate_hz=plan.controller.parameter_rate_hz,
            status=status,
            message=message,
            traceback=traceback,
            summary=summary,
            run=run,
            plant=plant,
        )

    def to_dict(self) -> dict:
        """The `meta` object of the file (JSON values; `summary` is the dict itself, not a copy)."""
        data = {
            "cosmos_version": self.cosmos_version,
            "program": self.program,
            "source": self.source,
            "include_sources": [list(pair) for pair in self.include_sources],
            "plan": self.plan.to_dict(),
            "obstacle_names": list(self.obstacle_names),
            "fixture_names": list(self.fixture_names),
            "servo_rate_hz": self.servo_rate_hz,
            "parameter_rate_hz": self.parameter_rate_hz,
            "status": self.status,
            "message": self.message,
            "traceback": self.traceback,
            "summary": self.summary,
        }
        if self.run is not None:
            data["run"] = {"started_utc": self.run.started_utc, "pid": self.run.pid, "host": self.run.host}
        if self.plant is not None:
            data["plant"] = self.plant
        return data

    @classmethod
    def from_dict(cls, data: dict) -> RecordingMeta:
        """The meta `to_dict` gave `data` (a loaded recording's `meta`).

        A key missing is a `RecordingError` (`traceback` and `run` may be absent); a plan that is no plan,
        a `PlanFormatError`."""
        missing = [key for key in _REQUIRED if key not in data]
        if missing:
            raise RecordingError(f"the recording's meta lacks {', '.join(missing)}",
                                 hint="it was not written by `cosmos run` or a REPL session's `record`")
        run = data.get("run")
        return cls(
            cosmos_version=data["cosmos_version"],
            program=data["program"],
            source=data["source"],
            include_sources=tuple((name, text) for name, text in data["include_sources"]),
            plan=Plan.from_dict(data["plan"]),
            obstacle_names=tuple(data["obstacle_names"]),
            fixture_names=tuple(data["fixture_names"]),
            servo_rate_hz=data["servo_rate_hz"],
            parameter_rate_hz=data["parameter_rate_hz"],
            status=data["status"],
            message=data["message"],
            traceback=data.get("traceback"),
            summary=data["summary"],
            run=None if run is None else RunStamp(run["started_utc"], run["pid"], run["host"]),
            plant=data.get("plant"),
        )


_REQUIRED = ("cosmos_version", "program", "source", "include_sources", "plan", "obstacle_names", "fixture_names",
             "servo_rate_hz", "parameter_rate_hz", "status", "message", "summary")
