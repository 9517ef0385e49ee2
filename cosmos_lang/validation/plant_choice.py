"""Which plant the validation experiments run on, and what the controller adds there.

`cosmos validate --plant realistic --seed N` runs every experiment on that plant: each experiment
builds its arm with `plant_of(scene)` instead of `Plant(scene)`, its controller's model with
`controller_arm(tool)` and its configuration with `controller_config(...)`, and the choice is set
around the whole suite with `on_plant(spec, seed, observer_rad_s, identify)`: the disturbance
observer at that bandwidth (None: off) and the model identified on the arm (else the parameter
file) in every experiment; with encoder-estimated rates the velocity limits' filter too (a sensor
property, runtime/controller_choice.py). The simulated arm and what its sensors give differ
between plants (docs/plant.md); the controller knows only its model and its sensors.
"""

from __future__ import annotations

from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, replace
from typing import Iterator

from cosmos_lang.plant.plant import Plant
from cosmos_lang.plant.plant_draw import realise
from cosmos_lang.plant.plant_spec import IDEAL, PlantSpec
from cosmos_lang.plant.scene import Scene
from cosmos_lang.robot.params import load_arm_params
from cosmos_lang.robot.arm import Arm
from cosmos_lang.runtime.controller_choice import limit_filter_for
from cosmos_lang.runtime.identification import identified
from cosmos_lang.setpoints import ControllerConfig


@dataclass(frozen=True)
class Choice:
    spec: PlantSpec = IDEAL
    seed: int = 0
    observer_rad_s: float | None = None
    identify_model: bool = False
    velocity_limit_filter_hz: float | None = None


_CHOICE: ContextVar[Choice] = ContextVar("plant_choice", default=Choice())


@contextmanager
def on_plant(spec: PlantSpec, seed: int = 0, observer_rad_s: float | None = None, identify: bool = False) -> Iterator[None]:
    """Within the block, experiments run on `spec`'s plant drawn from `seed`, with the controller's disturbance
    observer at `observer_rad_s` (None: off) and, with `identify`, the model identified on that arm."""
    token = _CHOICE.set(Choice(spec, int(seed), observer_rad_s, bool(identify), limit_filter_for(spec)))
    try:
        yield
    finally:
        _CHOICE.reset(token)


def choice() -> Choice:
    return _CHOICE.get()


def observer_choice() -> float | None:
    return _CHOICE.get().observer_rad_s


def controller_config(**options) -> ControllerConfig:
    """`ControllerConfig(**options)` with the chosen observer, model and limit filter (unless `options` sets them)."""
    c = _CHOICE.get()
    options.setdefault("disturbance_observer_rad_s", c.observer_rad_s)
    options.setdefault("identify_model", c.identify_model)
    options.setdefault("velocity_limit_filter_hz", c.velocity_limit_filter_hz)
    return ControllerConfig(**options)


def plan_controller(config: ControllerConfig) -> ControllerConfig:
    """A plan's controller configuration with the choice applied (for experiments that run plans)."""
    c = _CHOICE.get()
    return replace(config, disturbance_observer_rad_s=c.observer_rad_s, identify_model=c.identify_model,
                   velocity_limit_filter_hz=c.velocity_limit_filter_hz)


def controller_arm(tool: str) -> Arm:
    """The controller's model of the arm carrying `tool`: the parameter file, or its identification on the chosen arm."""
    params = load_arm_params()
    c = _CHOICE.get()
    if c.identify_model:
        params = identified(params, params.tool(tool), c.spec, c.seed).params(params)
    return Arm(tool, params)


def current() -> tuple[PlantSpec, int]:
    c = _CHOICE.get()
    return c.spec, c.seed


def plant_of(scene: Scene) -> Plant:
    """The simulated arm of `scene` (the model's parameters) on the chosen plant."""
    c = _CHOICE.get()
    return Plant(realise(scene, c.spec, c.seed)[0])
