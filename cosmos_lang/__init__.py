"""COSMOS: Control in Operational Space of a Manipulator-with-Obstacles System.

A task-programming language and its interpreter, rebuilt after Khatib (1987),
driving a simulated PUMA 560 (MuJoCo plant, pinocchio model).

Importing this package is cheap: the heavy stages (pinocchio, MuJoCo) load
only when their modules are imported.
"""

__version__ = "0.1.0"

from cosmos_lang.errors import CosmosError, ModelError

__all__ = ["__version__", "CosmosError", "ModelError", "compile_file", "compile_source", "load_recording", "run_file", "sweep"]


def compile_source(text: str, filename: str = "<input>", **options):
    """A program's text to its plan (`cosmos_lang.lang.plan.Plan`); see `cosmos_lang.lang.api`."""
    from cosmos_lang.lang.api import compile_source as compile_

    return compile_(text, filename, **options)


def compile_file(path):
    """A `.cos` file to its plan; includes are read from the file's folder."""
    from cosmos_lang.lang.api import compile_file as compile_

    return compile_(path)


def run_file(path, **options):
    """Compile and run a `.cos` file on the simulated PUMA; returns its `Recording`.

    Options: `record` (a path: the recording is also written there), `duration_limit_s`,
    `realtime`, `plant` ("ideal", "realistic", a plant file's path, or a `PlantSpec`; docs/plant.md),
    `seed` (of the plant's random effects), `model` ("nominal", "identified": the arm's friction and
    weight measured before the task; by default ("auto") off the ideal plant, not on it) and
    `observer_rad_s` (the controller's disturbance observer at that bandwidth; None: off, the default;
    docs/plant.md). The run's outcome is in
    `recording.meta["status"]` ("success", "failed", "interrupted") and `recording.meta["summary"]`. A
    program that does not compile raises `CompileError`, a bad option `ModelError`; what happens on the
    robot never raises.
    """
    from dataclasses import replace

    from cosmos_lang.lang.api import compile_file as compile_
    from cosmos_lang.plant.plant_spec import IDEAL, PlantSpec, load_plant_spec
    from cosmos_lang.runtime.api import run_plan
    from cosmos_lang.runtime.controller_choice import AUTO, choose

    plant = options.pop("plant", None)
    spec = IDEAL if plant is None else plant if isinstance(plant, PlantSpec) else load_plant_spec(plant)
    options["plant_spec"] = spec
    model, observer = options.pop("model", AUTO), options.pop("observer_rad_s", AUTO)
    plan = compile_(path)
    plan = replace(plan, controller=choose(plan.controller, spec, model=model, observer_rad_s=observer))
    return run_plan(plan, **options)[1]


def load_recording(path):
    """A recording written by a run (`cosmos_lang.recording.Recording`); never unpickles."""
    from cosmos_lang.recording.recording import load_recording as load

    return load(path)


def sweep(path=None, *, n: int = 100, jobs: int = 1, seed: int = 0, plant: str = "realistic", model: str = "auto",
          observer: str = "auto", out=None, keep_failures: int = 3, resume=None, on_row=None, ray=None):
    """Run a program `n` times, trial i on the plant drawn from (`seed`, i) with its tolerances (`vary`) drawn too;
    returns a `cosmos_lang.sweeps.runner.SweepResult` (its rows, `success` with the 95 % Wilson interval, `summary`).

    The files go to `out` (a new or empty folder; default: sweeps/<program>-<date>-<time>): trials.jsonl,
    trials.csv, summary.json, report.png, failures/ (docs/sweeps.md). `jobs` worker processes (1: in this
    process). `resume` (a sweep's folder, instead of `path`) runs the trials it has not finished. `on_row(row,
    rows)` is called after each trial is on disk. `ray`: run the trials on Ray instead (an address, or "" for
    RAY_ADDRESS or a local Ray started for the sweep; `jobs` actors, 0 for one per CPU). A bad program raises
    `CompileError`, bad options `CosmosError`.
    """
    from cosmos_lang.sweeps.runner import new_settings, run_sweep
    from cosmos_lang.sweeps.store import SweepError, SweepFolder, default_folder

    if resume is not None:
        if path is not None or out is not None:
            raise SweepError("resume= continues the sweep in its folder as it was started: give no program and no out=")
        folder = SweepFolder.open(resume)
    else:
        if path is None:
            raise SweepError("give a program to sweep (or resume= a sweep's folder)")
        settings = new_settings(path, n, seed=seed, plant=plant, model=model, observer=observer, keep_failures=keep_failures)
        folder = SweepFolder.create(out if out is not None else default_folder(path), settings)
    if jobs < (0 if ray is not None else 1):
        raise SweepError(f"jobs must be >= 1, got {jobs}")
    return run_sweep(folder, jobs=jobs, on_row=on_row, backend="local" if ray is None else "ray", ray_address=ray or None)
