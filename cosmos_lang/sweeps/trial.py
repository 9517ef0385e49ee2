"""One trial of a sweep: its seed, its run, and the row it leaves in `trials.jsonl`."""

from __future__ import annotations

import math
import re
import time
import traceback
from dataclasses import asdict, dataclass, field, replace
from enum import StrEnum

import numpy as np


def trial_seed(sweep_seed: int, index: int) -> int:
    """Trial `index`'s seed, from the sweep's: numpy's SeedSequence of (sweep seed, index), as one 32-bit word.

    Independent of how many trials there are, of the order they run in and of the backend, so trial i
    of a sweep is the same run wherever and whenever it runs.
    """
    if sweep_seed < 0 or index < 0:
        raise ValueError("seeds and indices are >= 0")
    return int(np.random.SeedSequence([int(sweep_seed), int(index)]).generate_state(1, dtype=np.uint32)[0])


class TrialOutcome(StrEnum):
    SUCCESS = "success"  # every segment ended as the program allows, every `expect` held
    FAILED = "failed"  # the task failed: a segment, an `expect`, `stop`, a guard
    FAULT = "fault"  # the trial could not run to its end (a bug in COSMOS, the simulation failed)


@dataclass(frozen=True)
class TrialRow:
    """One line of `trials.jsonl` (docs/sweeps.md). Everything but `wall_s` is the same wherever the trial runs."""

    index: int
    seed: int  # the plant's seed (`trial_seed`)
    outcome: TrialOutcome
    line: int | None = None  # the source line the trial failed at (None: it did not, or no line is known)
    reason: str = ""  # what failed there, without figures: "expect", "guard", "timeout", "not reached", "stop", ...
    detail: str = ""  # the run's own words: which condition, how far off
    expects: tuple[dict, ...] = ()  # every `expect` met: {"line", "text", "passed", "observed"}
    values: dict = field(default_factory=dict)  # every varied quantity's sampled value, by name
    simulated_s: float = 0.0  # the run's simulated time [s]
    wall_s: float = 0.0  # the trial's wall-clock time, its calibration included [s]

    @property
    def succeeded(self) -> bool:
        return self.outcome == TrialOutcome.SUCCESS

    @property
    def mode(self) -> tuple[int | None, str]:
        """The failure mode a failed trial counts in."""
        return self.line, self.reason

    def to_json(self) -> dict:
        data = asdict(self)
        data["outcome"] = self.outcome.value
        data["expects"] = list(self.expects)
        return data

    @classmethod
    def from_json(cls, data: dict) -> TrialRow:
        known = {name: data[name] for name in cls.__dataclass_fields__ if name in data}
        known["outcome"] = TrialOutcome(known["outcome"])
        known["expects"] = tuple(known.get("expects", ()))
        return cls(**known)

    def same_run(self, other: TrialRow) -> bool:
        """Whether two rows record the same run (all but the wall-clock time)."""
        return {**self.to_json(), "wall_s": 0} == {**other.to_json(), "wall_s": 0}


_LINE = re.compile(r"^line (\d+): ")


def row_of(index: int, seed: int, result, meta: dict, wall_s: float, values: dict | None = None) -> TrialRow:
    """The row of a finished run: `result` a `RunResult`, `meta` its recording's meta, `values` the tolerances' draw."""
    from cosmos_lang.runtime.outcome import RunStatus

    expects = tuple({"line": e.line, "text": e.text, "passed": bool(e.passed), "observed": e.observed}
                    for e in result.expectations)
    values = {**(values or {}), **plant_values(meta.get("plant", {}).get("draw"))}
    common = dict(expects=expects, values=values, simulated_s=float(result.simulated_s), wall_s=float(wall_s))
    if result.status == RunStatus.SUCCESS:
        return TrialRow(index, seed, TrialOutcome.SUCCESS, **common)
    if result.traceback is not None:
        return TrialRow(index, seed, TrialOutcome.FAULT, None, "internal error", result.message, **common)
    failed = next((s for s in result.segments if s.failed), None)
    if failed is not None:
        reason = failed.outcome.value + (f" {failed.label}" if failed.label else "")
        outcome = TrialOutcome.FAULT if failed.outcome.value == "fault" else TrialOutcome.FAILED
        return TrialRow(index, seed, outcome, failed.line, reason, failed.detail, **common)
    missed = next((e for e in result.expectations if not e.passed), None)
    if missed is not None:
        return TrialRow(index, seed, TrialOutcome.FAILED, missed.line, "expect", f"{missed.text}: {missed.observed}", **common)
    found = _LINE.match(result.message)
    reason = "stop" if "`stop`" in result.message else "failed"
    return TrialRow(index, seed, TrialOutcome.FAILED, int(found.group(1)) if found else None, reason, result.message, **common)


def fault_row(index: int, seed: int, error: BaseException, wall_s: float) -> TrialRow:
    """The row of a trial that raised: a failed trial, not a crashed sweep."""
    last = traceback.format_exception_only(type(error), error)[-1].strip()
    return TrialRow(index, seed, TrialOutcome.FAULT, None, "internal error", f"internal error (a bug in COSMOS): {last}",
                    wall_s=float(wall_s))


def plant_values(draw: dict | None) -> dict:
    """The plant's drawn parameters as named scalars (joints numbered from 1), for the effects of the summary."""
    if not draw:
        return {}
    values = {}
    for key in ("mass_factor", "inertia_factor", "viscous_factor", "coulomb_factor", "armature_factor"):
        for j, v in enumerate(draw.get(key, ()), start=1):
            values[f"plant.{key}.{j}"] = float(v)
    for j, c in enumerate(draw.get("com_offset_m", ()), start=1):
        values[f"plant.com_offset_mm.{j}"] = 1e3 * math.hypot(*c)
    payload = draw.get("payload")
    values["plant.payload_kg"] = float(payload["mass_kg"]) if payload else 0.0
    g = draw.get("gravity_m_s2")
    if g:
        values["plant.gravity_tilt_deg"] = math.degrees(math.acos(max(-1.0, min(1.0, -g[2] / math.hypot(*g)))))
    return values


def compile_failure_row(index: int, seed: int, error, values: dict) -> TrialRow:
    """The row of a trial whose draw the program does not compile with (a varied frame out of reach, ...)."""
    return TrialRow(index, seed, TrialOutcome.FAILED, error.span.line, "does not compile", error.message, values=values)


def run_trial(plan, plant_spec, index: int, seed: int, *, as_built=None, values=None):
    """Run trial `index` of `plan` on `plant_spec` drawn from `seed`: (its row, its recording or None), whatever
    happens in it. The row's `wall_s` is the run's own time (building the arm, calibrating it, the task).

    `as_built`, `values`: the tolerances' draw, applied (a `lang.plan.AsBuilt`) and as the row shows it.
    A KeyboardInterrupt (a signal) is not a trial's outcome: it propagates, and the trial is not recorded.
    """
    from cosmos_lang.runtime.api import run_plan
    from cosmos_lang.runtime.outcome import RunStatus

    started = time.perf_counter()
    try:
        result, recording = run_plan(plan, plant_spec=plant_spec, seed=seed, as_built=as_built)
    except KeyboardInterrupt:
        raise
    except Exception as error:  # noqa: BLE001 - one trial's bug must not end the sweep
        return replace(fault_row(index, seed, error, time.perf_counter() - started), values=dict(values or {})), None
    wall_s = time.perf_counter() - started
    if result.status == RunStatus.INTERRUPTED:
        raise KeyboardInterrupt(result.message)
    return row_of(index, seed, result, recording.meta, wall_s, values), recording
