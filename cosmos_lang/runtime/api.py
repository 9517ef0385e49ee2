"""`run_file` / `run_plan`: a program run on the simulated PUMA, its result and its recording."""

from __future__ import annotations

import os
import signal
import socket
import threading
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path

from cosmos_lang.lang.api import compile_file
from cosmos_lang.lang.plan import Plan
from cosmos_lang.plant.plant_spec import IDEAL, PlantSpec
from cosmos_lang.recording.files import Existing
from cosmos_lang.recording.meta import RunStamp
from cosmos_lang.recording.recording import Recording
from cosmos_lang.runtime.executor import DEFAULT_DURATION_LIMIT_S, Executor
from cosmos_lang.runtime.outcome import RunResult


def run_plan(plan: Plan, *, record: str | Path | None = None, existing: Existing = Existing.REPLACE,
             duration_limit_s: float = DEFAULT_DURATION_LIMIT_S, realtime: bool = False, speed: float | None = None,
             on_tick=None, on_print=None, observers=(), plant_spec: PlantSpec = IDEAL,
             seed: int = 0, as_built=None) -> tuple[RunResult, Recording]:
    """Execute `plan`; the recording is written to `record` (if given) whatever the outcome.

    The file is written atomically (whole or not at all). `existing` says what to do if `record` exists:
    replace it (the default, as `np.save` would: the caller named the file), refuse, or write to the first
    free `name-2.npz`, `name-3.npz`, ... beside it (what `cosmos run` does, so that no run replaces another's).
    `result.recording_path` is where it went.
    `speed`: simulated seconds per wall-clock second (None: as fast as it goes; `realtime` is 1.0).
    `observers`: objects with `tick(t_s, recorder)`, called every servo tick (a live view).
    `plant_spec`, `seed`: the simulated arm (docs/plant.md; default: the ideal plant) and its random effects.
    `as_built`: a `lang.plan.AsBuilt`, the cell where it differs from the program's declarations (a sweep's trial).
    """
    # which run this is: two runs of one program differ here, whatever their files are called
    stamp = RunStamp(datetime.now(timezone.utc).isoformat(timespec="milliseconds"), os.getpid(), socket.gethostname())
    executor = Executor(plan, duration_limit_s=duration_limit_s, realtime=realtime, speed=speed, on_tick=on_tick,
                        on_print=on_print, observers=observers, stamp=stamp, plant_spec=plant_spec, seed=seed,
                        as_built=as_built)
    result, recording = executor.run()
    if record is not None:
        with _signals_held():
            result.recording_path = str(recording.save(record, existing=existing))
        recording.meta["summary"]["recording_path"] = result.recording_path
    return result, recording



@contextmanager
def _signals_held():
    """The stopping signals (SIGINT, SIGTERM, SIGHUP) wait until the block ends, then act as they would have.

    Around the write of a recording: a run that has ended is written whole, though Ctrl-C or a SIGTERM comes
    while it is written (a second or two for a long run). Only there: a process must stay stoppable. (Python
    runs signal handlers in the main thread only; elsewhere nothing is held.)
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    came: list[int] = []
    previous = {}
    for name in ("SIGINT", "SIGTERM", "SIGHUP"):
        signum = getattr(signal, name, None)
        handler = None if signum is None else signal.getsignal(signum)
        if handler is None or handler is signal.SIG_IGN:
            continue
        previous[signum] = signal.signal(signum, lambda number, _frame: came.append(number))
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if came:
            handler = previous[came[0]]
            if callable(handler):
                handler(came[0], None)  # Python's KeyboardInterrupt, or cli/interrupts.py's Interrupted
            else:
                os.kill(os.getpid(), came[0])  # SIG_DFL: the default action, now
