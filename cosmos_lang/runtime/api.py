"""`run_file` / `run_plan`: a program run on the simulated PUMA, its result and its recording."""

from __future__ import annotations

from pathlib import Path

from cosmos_lang.lang.api import compile_file
from cosmos_lang.lang.plan import Plan
from cosmos_lang.recording.recording import Recording
from cosmos_lang.runtime.executor import DEFAULT_DURATION_LIMIT_S, Executor
from cosmos_lang.runtime.outcome import RunResult


def run_plan(plan: Plan, *, record: str | Path | None = None, duration_limit_s: float = DEFAULT_DURATION_LIMIT_S,
             realtime: bool = False, speed: float | None = None, on_tick=None, on_print=None,
             observers=()) -> tuple[RunResult, Recording]:
    """Execute `plan`; the recording is written to `record` (if given) whatever the outcome.

    `speed`: simulated seconds per wall-clock second (None: as fast as it goes; `realtime` is 1.0).
    `observers`: objects with `tick(t_s, recorder)`, called every servo tick (a live view).
    """
    executor = Executor(plan, duration_limit_s=duration_limit_s, realtime=realtime, speed=speed, on_tick=on_tick,
                        on_print=on_print, observers=observers)
    result, recording = executor.run()
    if record is not None:
        result.recording_path = str(recording.save(record))
        recording.meta["summary"]["recording_path"] = result.recording_path
    return result, recording
