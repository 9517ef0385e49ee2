"""Running trials: in this process (one job), or in a pool of local worker processes.

Each worker compiles the program and loads the controller's kernels once, then runs trial after
trial. Workers ignore SIGINT: Ctrl-C on a terminal reaches the whole process group, and the sweep,
not each worker, decides what stopping means. On a stop the workers are ended at once; the trials
they were running are not recorded, so `--resume` runs them again, whole.
"""

from __future__ import annotations

import multiprocessing
import signal
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Iterable, Iterator

from cosmos_lang.sweeps.prepared import Prepared, prepare, trial_inputs
from cosmos_lang.sweeps.store import FAILURES, SweepSettings
from cosmos_lang.sweeps.trial import TrialOutcome, TrialRow, compile_failure_row, run_trial, trial_seed

WORKER_DIED = "the worker process died running it (a crash in the simulation or the interpreter)"


def pending_recording(folder: Path, index: int) -> Path:
    """Where a worker leaves a failed trial's recording until the sweep keeps or drops it."""
    return folder / FAILURES / f".pending-{index:05d}.npz"


def one_trial(prepared: Prepared, settings: SweepSettings, folder: Path, index: int,
              full_modes: frozenset = frozenset()) -> tuple[TrialRow, Path | None]:
    """Trial `index`: its row, and the recording it left if it did not succeed (not for a mode in `full_modes`,
    whose recordings the sweep has kept enough of: writing one costs a good part of a second)."""
    seed = trial_seed(settings.seed, index)
    inputs = trial_inputs(prepared, index)
    if inputs.compile_error is not None:
        return compile_failure_row(index, seed, inputs.compile_error, inputs.values), None
    row, recording = run_trial(inputs.plan, prepared.plant_spec, index, seed, as_built=inputs.as_built,
                               values=inputs.values)
    if row.succeeded or recording is None or row.mode in full_modes or settings.keep_failures == 0:
        return row, None
    return row, recording.save(pending_recording(folder, index))


def run_here(settings: SweepSettings, folder: Path, indices: Iterable[int], full_modes: set) -> Iterator[tuple[TrialRow, Path | None]]:
    """The trials one after the other in this process (`full_modes`: as the sweep fills them)."""
    prepared = prepare(settings)
    for index in indices:
        yield one_trial(prepared, settings, folder, index, frozenset(full_modes))


_WORKER: tuple[Prepared, SweepSettings, Path] | None = None


def _start_worker(settings: SweepSettings, folder: str) -> None:
    global _WORKER
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _WORKER = (prepare(settings), settings, Path(folder))


def _work(index: int, full_modes: frozenset) -> tuple[dict, str | None]:
    prepared, settings, folder = _WORKER
    row, left = one_trial(prepared, settings, folder, index, full_modes)
    return row.to_json(), None if left is None else str(left)


def run_pool(settings: SweepSettings, folder: Path, indices: Iterable[int], jobs: int,
             full_modes: set) -> Iterator[tuple[TrialRow, Path | None]]:
    """The trials in `jobs` worker processes, in the order they finish (`full_modes`: as the sweep fills them).

    At most 2 x `jobs` trials are handed out ahead, so a stop loses little work. A worker that dies
    (the pool breaks) takes its trials with it: the pool is started again and they are run again;
    a trial that was running at two breaks is recorded as a fault (WORKER_DIED).
    """
    todo = list(indices)[::-1]
    breaks: dict[int, int] = {}
    while todo:
        pool = _pool(settings, folder, jobs)
        running: dict[Future, int] = {}
        try:
            while todo or running:
                while todo and len(running) < 2 * jobs:
                    index = todo.pop()
                    running[pool.submit(_work, index, frozenset(full_modes))] = index
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in done:
                    index = running.pop(future)
                    data, left = future.result()
                    yield TrialRow.from_json(data), (None if left is None else Path(left))
        except BrokenProcessPool:
            for index in running.values():
                breaks[index] = breaks.get(index, 0) + 1
                if breaks[index] >= 2:
                    yield TrialRow(index, trial_seed(settings.seed, index), TrialOutcome.FAULT, None, "worker died", WORKER_DIED), None
                else:
                    todo.append(index)
            todo.sort(reverse=True)
        finally:
            _stop(pool)


def _pool(settings: SweepSettings, folder: Path, jobs: int) -> ProcessPoolExecutor:
    # spawn, not fork: the parent may run threads (the progress display), and a forked MuJoCo or numba is unsafe
    context = multiprocessing.get_context("spawn")
    return ProcessPoolExecutor(max_workers=jobs, mp_context=context, initializer=_start_worker, initargs=(settings, str(folder)))


def _stop(pool: ProcessPoolExecutor) -> None:
    """End the pool now: pending trials cancelled, running workers terminated (not waited for)."""
    processes = list(getattr(pool, "_processes", {}).values())  # no public way to end running workers before 3.14
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=10)
