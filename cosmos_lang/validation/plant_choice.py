"""Which plant the validation experiments run on: the ideal one, or a plant description and seed.

`cosmos validate --plant realistic --seed N` runs every experiment on that plant: each experiment
builds its arm with `plant_of(scene)` instead of `Plant(scene)`, and the choice is set around the
whole suite with `on_plant(spec, seed)`. The controller is the same in both worlds; only the
simulated arm and what its sensors give differ (docs/plant.md). `on_plant(..., observer_rad_s=W)`
also switches the controller's disturbance observer on in every experiment (`controller_config`).
"""

from __future__ import annotations

from contextlib import contextmanager
from contextvars import ContextVar
from typing import Iterator

from cosmos_lang.plant.plant import Plant
from cosmos_lang.plant.plant_draw import realise
from cosmos_lang.plant.plant_spec import IDEAL, PlantSpec
from cosmos_lang.plant.scene import Scene
from cosmos_lang.setpoints import ControllerConfig

_CHOICE: ContextVar[tuple[PlantSpec, int]] = ContextVar("plant_choice", default=(IDEAL, 0))
_OBSERVER: ContextVar[float | None] = ContextVar("observer_choice", default=None)


@contextmanager
def on_plant(spec: PlantSpec, seed: int = 0, observer_rad_s: float | None = None) -> Iterator[None]:
    """Within the block, experiments run on `spec`'s plant drawn from `seed` (and, with `observer_rad_s`, with
    the controller's disturbance observer at that bandwidth)."""
    token, observer = _CHOICE.set((spec, int(seed))), _OBSERVER.set(observer_rad_s)
    try:
        yield
    finally:
        _CHOICE.reset(token)
        _OBSERVER.reset(observer)


def observer_choice() -> float | None:
    return _OBSERVER.get()


def controller_config(**options) -> ControllerConfig:
    """`ControllerConfig(**options)` with the chosen observer (unless `options` sets one)."""
    options.setdefault("disturbance_observer_rad_s", _OBSERVER.get())
    return ControllerConfig(**options)


def current() -> tuple[PlantSpec, int]:
    return _CHOICE.get()


def plant_of(scene: Scene) -> Plant:
    """The simulated arm of `scene` (the model's parameters) on the chosen plant."""
    spec, seed = _CHOICE.get()
    return Plant(realise(scene, spec, seed)[0])
