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
    `seed` (of the plant's random effects) and `observer_rad_s` (the controller's disturbance observer
    at that bandwidth; off by default). The run's outcome is in `recording.meta["status"]` ("success", "failed",
    "interrupted") and `recording.meta["summary"]`. A program that does not compile raises
    `CompileError`; what happens on the robot never raises.
    """
    from cosmos_lang.lang.api import compile_file as compile_
    from cosmos_lang.runtime.api import run_plan

    plant = options.pop("plant", None)
    if plant is not None:
        from cosmos_lang.plant.plant_spec import PlantSpec, load_plant_spec

        options["plant_spec"] = plant if isinstance(plant, PlantSpec) else load_plant_spec(plant)
    plan = compile_(path)
    observer = options.pop("observer_rad_s", None)
    if observer is not None:
        from dataclasses import replace

        if not observer > 0:
            raise ValueError(f"observer_rad_s must be a bandwidth > 0 rad/s, got {observer!r}")
        plan = replace(plan, controller=replace(plan.controller, disturbance_observer_rad_s=float(observer)))
    return run_plan(plan, **options)[1]


def load_recording(path):
    """A recording written by a run (`cosmos_lang.recording.Recording`); never unpickles."""
    from cosmos_lang.recording.recording import load_recording as load

    return load(path)
