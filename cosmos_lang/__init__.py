"""COSMOS: Control in Operational Space of a Manipulator-with-Obstacles System.

A task-programming language and its interpreter, rebuilt after Khatib (1987),
driving a simulated PUMA 560 (MuJoCo plant, pinocchio model).

Importing this package is cheap: the heavy stages (pinocchio, MuJoCo) load
only when their modules are imported.
"""

__version__ = "0.1.0"

from cosmos_lang.errors import CosmosError, ModelError

__all__ = ["__version__", "CosmosError", "ModelError", "compile_file", "compile_source", "load_recording", "run_file"]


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
