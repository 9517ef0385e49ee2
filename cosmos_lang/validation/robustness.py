"""Robustness margins: how wrong the controller's model may be before the press and the decoupling fail.

Issue 13 asks for the largest error of the model, all links together, for which the 10 N press and
the decoupling steps still meet the realistic plant's bounds, found by bisection. A plant here is the
parameter file with one error only, sensed and actuated exactly (`PlantSpec.link_overrides`):

- masses: every link's mass and inertia times `1 + e` (a heavier arm of the same shapes; `e < 0`
  lighter); the rotor inertias, centres of mass and friction as in the model;
- friction: every joint's viscous and Coulomb friction times `1 + e`.

The controller is the one chosen (`cosmos validate --observer`, `--model`): with `--model identified`
it measures each erroneous arm before the rows run, as it would a real one. A row holds at an error when the
press (`force.press`, peg) and the decoupling steps with friction (`decoupling.osc_steps` on the
given configurations) meet `Bounds`. The bisection assumes a single boundary on [0, `LIMIT`]: it
brackets the largest error that holds to within `tolerance`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import Iterable

from cosmos_lang.plant.plant_spec import PlantSpec
from cosmos_lang.robot.arm import Arm
from cosmos_lang.validation import decoupling as D
from cosmos_lang.validation import force as F
from cosmos_lang.validation.plant_choice import choice, on_plant

LIMIT = 0.5  # the largest error searched (50 %)


@dataclass(frozen=True)
class Bounds:
    """The realistic plant's bounds of issue 13 for the two rows."""

    axis: float = 0.03  # decoupling, commanded axis, fraction of the step
    cross: float = 0.02
    press_mean_N: float = 0.3  # |mean - 10 N|
    press_settling_s: float = 0.6
    press_overshoot: float = 0.25


def plant_with_error(kind: str, error: float) -> PlantSpec:
    """The parameter file with every link's masses ("masses") or friction ("friction") times 1 + error."""
    if kind not in ("masses", "friction"):
        raise ValueError(f"kind must be 'masses' or 'friction', got {kind!r}")
    factor = 1.0 + error
    overrides = {}
    for link in Arm(D.TOOL).params.links:
        if kind == "masses":
            overrides[link.name] = {"mass_kg": link.mass_kg * factor,
                                    "inertia_kgm2": tuple(I * factor for I in link.inertia_kgm2)}
        else:
            overrides[link.name] = {"viscous_motor_Nms": link.viscous_motor_Nms * factor,
                                    "coulomb_motor_Nm": tuple(t * factor for t in link.coulomb_motor_Nm)}
    return PlantSpec(name=f"{kind} x{factor:.4g}", link_overrides=MappingProxyType(overrides))


@dataclass(frozen=True)
class Check:
    """Both rows at one error: the figures and whether they hold."""

    error: float
    axis: float
    cross: float
    press: F.PressResult
    holds: bool


def check(kind: str, error: float, configurations: Iterable, bounds: Bounds = Bounds()) -> Check:
    chosen = choice()
    with on_plant(plant_with_error(kind, error), 0, chosen.observer_rad_s, chosen.identify_model):  # the controller as chosen
        steps = D.osc_steps(configurations, friction=True)
        press = F.press("peg")
    holds = (steps.main <= bounds.axis and steps.cross <= bounds.cross and steps.saturated == 0
             and press.steady_error_N <= bounds.press_mean_N and press.settling_s <= bounds.press_settling_s
             and press.overshoot <= bounds.press_overshoot)
    return Check(error, steps.main, steps.cross, press, holds)


@dataclass(frozen=True)
class Margin:
    """The largest error found to hold (`held`) and the smallest found to fail (`failed`, None: none up to LIMIT)."""

    kind: str
    sign: int  # +1: more (heavier, more friction), -1: less
    held: Check | None  # None: none of the errors tried holds (the bisection's lower end, 0, is not run)
    failed: Check | None
    evaluations: int


def margin(kind: str, sign: int, configurations, tolerance: float, bounds: Bounds = Bounds()) -> Margin:
    """Bisection on the size of the error in the direction `sign`, from 0 to LIMIT."""
    configurations = tuple(configurations)
    runs = 0

    def at(size: float) -> Check:
        nonlocal runs
        runs += 1
        return check(kind, sign * size, configurations, bounds)

    top = at(LIMIT)
    if top.holds:
        return Margin(kind, sign, top, None, runs)
    low: Check | None = None  # error 0 is the ideal plant, whose rows `cosmos validate` measures itself
    low_size, high, high_size = 0.0, top, LIMIT
    while high_size - low_size > tolerance:
        middle = 0.5 * (low_size + high_size)
        c = at(middle)
        if c.holds:
            low, low_size = c, middle
        else:
            high, high_size = c, middle
    return Margin(kind, sign, low, high, runs)

