"""A sweep from start to end: the trials still to run, where each result goes, the reports.

Whatever stops it (the last trial, a signal, an error), the trials finished are in `trials.jsonl`
and the reports are written for them; `resume` runs exactly the missing ones.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from cosmos_lang.sweeps.local import run_here, run_pool
from cosmos_lang.sweeps.prepared import prepare
from cosmos_lang.sweeps.report import write_reports
from cosmos_lang.sweeps.stats import Rate, wilson
from cosmos_lang.sweeps.store import SweepError, SweepFolder, SweepSettings, program_digest
from cosmos_lang.sweeps.trial import TrialRow

KEEP_FAILURES = 3  # recordings kept per failure mode, by default


@dataclass
class SweepResult:
    """A sweep's trials (by index) and what they add up to; the files are in `folder`."""

    folder: Path
    settings: SweepSettings
    rows: dict[int, TrialRow]
    summary: dict = field(default_factory=dict)
    interrupted: bool = False

    @property
    def success(self) -> Rate:
        return wilson(sum(r.succeeded for r in self.rows.values()), len(self.rows))

    @property
    def complete(self) -> bool:
        return len(self.rows) == self.settings.n and not self.interrupted


def new_settings(program: str | Path, n: int, *, seed: int = 0, plant: str = "realistic", model: str = "auto",
                 observer: str = "auto", keep_failures: int = KEEP_FAILURES) -> SweepSettings:
    """A sweep's settings, checked: the program compiles, the plant loads, the controller's options are valid."""
    from cosmos_lang.lang.api import compile_file
    from cosmos_lang.plant.plant_spec import load_plant_spec
    from cosmos_lang.runtime.controller_choice import model_source, observer_bandwidth

    if n < 1:
        raise SweepError(f"a sweep needs at least one trial, got -n {n}")
    if seed < 0:
        raise SweepError(f"the sweep's seed must be >= 0, got {seed}")
    if keep_failures < 0:
        raise SweepError(f"the recordings kept per failure mode must be >= 0, got {keep_failures}")
    plan = compile_file(program)
    if load_plant_spec(plant).is_ideal and not plan.tolerances:
        raise SweepError("on the ideal plant a program without tolerances is the same run every trial: nothing varies",
                         hint="--plant realistic (the default), or declare what varies with `vary` (docs/sweeps.md)")
    plant_name = str(Path(plant).resolve()) if Path(plant).suffix == ".toml" else plant
    model = str(getattr(model_source(model), "value", model))
    observer_bandwidth(observer)
    return SweepSettings(str(Path(program).resolve()), program_digest(plan), int(n), int(seed), plant_name, model,
                         str(observer), int(keep_failures))


def run_sweep(folder: SweepFolder, *, jobs: int = 1, on_row: Callable[[TrialRow, dict[int, TrialRow]], None] | None = None,
              backend: str = "local", ray_address: str | None = None, on_start=None) -> SweepResult:
    """Run the trials of `folder` not finished yet, with `jobs` workers (1: in this process) or on Ray
    (`backend` "ray": `ray_address`, or RAY_ADDRESS, or a local Ray started for the sweep; `jobs` actors,
    0: one per CPU of the cluster; `on_start(session)` once Ray is up).

    `on_row(row, rows)` is called after each trial is on disk. A KeyboardInterrupt (a signal) stops the
    sweep: the result says `interrupted`, and the reports cover the trials finished.
    """
    settings = folder.settings
    prepare(settings)  # the program compiles and is the sweep's own, here and now, before any worker starts
    rows = folder.rows()
    todo = [i for i in range(settings.n) if i not in rows]
    kept = _kept_per_mode(folder, rows)
    full = {mode for mode, count in kept.items() if count >= settings.keep_failures}  # workers need not record these
    started = time.perf_counter()
    result = SweepResult(folder.path, settings, rows)
    if backend == "ray":
        from cosmos_lang.sweeps.ray_backend import run_ray

        trials = run_ray(settings, folder.path, todo, ray_address, jobs=None if jobs <= 0 else jobs, on_start=on_start,
                         full_modes=full)
    elif jobs <= 1:
        trials = run_here(settings, folder.path, todo, full)
    else:
        trials = run_pool(settings, folder.path, todo, jobs, full)
    try:
        for row, left in trials:
            folder.append(row)
            rows[row.index] = row
            _keep_or_drop(folder, row, left, kept)
            if not row.succeeded and kept.get(row.mode, 0) >= settings.keep_failures:
                full.add(row.mode)
            if on_row is not None:
                on_row(row, rows)
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        close = getattr(trials, "close", None)
        if close is not None:
            close()  # the workers end now, whatever stopped the loop
        _drop_pending(folder)
        result.summary = write_reports(folder, list(rows.values()), wall_s=time.perf_counter() - started,
                                       interrupted=result.interrupted)
    return result


def _kept_per_mode(folder: SweepFolder, rows: dict[int, TrialRow]) -> dict:
    kept: dict = {}
    for index in folder.kept_recordings():
        if index in rows:
            kept[rows[index].mode] = kept.get(rows[index].mode, 0) + 1
    return kept


def _keep_or_drop(folder: SweepFolder, row: TrialRow, left: Path | None, kept: dict) -> None:
    """Keep a failed trial's recording if its mode has fewer than `keep_failures` kept; else delete it."""
    if left is None:
        return
    if not row.succeeded and kept.get(row.mode, 0) < folder.settings.keep_failures:
        os.replace(left, folder.failure_recording(row.index))
        kept[row.mode] = kept.get(row.mode, 0) + 1
    else:
        left.unlink(missing_ok=True)


def _drop_pending(folder: SweepFolder) -> None:
    """Recordings of trials that did not finish (a stop in mid-trial) are not kept."""
    from cosmos_lang.sweeps.store import FAILURES

    for path in (folder.path / FAILURES).glob(".pending-*.npz*"):
        path.unlink(missing_ok=True)
    for path in (folder.path / FAILURES).glob(".*.part"):
        path.unlink(missing_ok=True)


def rerun(folder: SweepFolder, index: int, record: Path | None = None) -> tuple[TrialRow, TrialRow | None]:
    """Trial `index` of the sweep in `folder` run again alone: (its row now, its row in the sweep, if it ran)."""
    from cosmos_lang.sweeps.prepared import trial_inputs
    from cosmos_lang.sweeps.trial import compile_failure_row, run_trial, trial_seed

    settings = folder.settings
    if not 0 <= index < settings.n:
        raise SweepError(f"the sweep has trials 0 to {settings.n - 1}; there is no trial {index}", where=str(folder.path))
    prepared = prepare(settings)
    seed = trial_seed(settings.seed, index)
    inputs = trial_inputs(prepared, index)
    if inputs.compile_error is not None:
        return compile_failure_row(index, seed, inputs.compile_error, inputs.values), folder.rows().get(index)
    row, recording = run_trial(inputs.plan, prepared.plant_spec, index, seed, as_built=inputs.as_built,
                               values=inputs.values)
    if record is not None and recording is not None:
        from cosmos_lang.recording.files import Existing

        recording.save(record, existing=Existing.NEXT_FREE)
    return row, folder.rows().get(index)
