"""Units and dimensions: every physical value of a program carries one; SI inside.

A dimension is the exponents of (length, angle, mass, time). Angles are a
dimension of their own here, so that a length is never taken for an angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Dim:
    length: int = 0
    angle: int = 0
    mass: int = 0
    time: int = 0

    def __mul__(self, other: Dim) -> Dim:
        return Dim(self.length + other.length, self.angle + other.angle, self.mass + other.mass, self.time + other.time)

    def __truediv__(self, other: Dim) -> Dim:
        return Dim(self.length - other.length, self.angle - other.angle, self.mass - other.mass, self.time - other.time)

    def root(self) -> Dim | None:
        """The dimension whose square this is, if there is one."""
        exps = (self.length, self.angle, self.mass, self.time)
        if any(e % 2 for e in exps):
            return None
        return Dim(*(e // 2 for e in exps))


NONE = Dim()
LENGTH = Dim(length=1)
ANGLE = Dim(angle=1)
MASS = Dim(mass=1)
TIME = Dim(time=1)
FREQUENCY = Dim(time=-1)  # Hz; also a damping gain [1/s]
STIFFNESS_GAIN = Dim(time=-2)  # [1/s^2]
SPEED = Dim(length=1, time=-1)
ANGULAR_SPEED = Dim(angle=1, time=-1)
ACCELERATION = Dim(length=1, time=-2)
ANGULAR_ACCELERATION = Dim(angle=1, time=-2)
JERK = Dim(length=1, time=-3)
ANGULAR_JERK = Dim(angle=1, time=-3)
FORCE = Dim(length=1, mass=1, time=-2)
TORQUE = Dim(length=2, mass=1, time=-2)

# unit as written -> (factor to SI, dimension)
UNITS: dict[str, tuple[float, Dim]] = {
    "mm": (1e-3, LENGTH),
    "cm": (1e-2, LENGTH),
    "m": (1.0, LENGTH),
    "deg": (math.pi / 180.0, ANGLE),
    "rad": (1.0, ANGLE),
    "kg": (1.0, MASS),
    "N": (1.0, FORCE),
    "N m": (1.0, TORQUE),
    "s": (1.0, TIME),
    "ms": (1e-3, TIME),
    "Hz": (1.0, FREQUENCY),
    "/s": (1.0, FREQUENCY),
    "/s^2": (1.0, STIFFNESS_GAIN),
    "mm/s": (1e-3, SPEED),
    "cm/s": (1e-2, SPEED),
    "m/s": (1.0, SPEED),
    "deg/s": (math.pi / 180.0, ANGULAR_SPEED),
    "rad/s": (1.0, ANGULAR_SPEED),
    "mm/s^2": (1e-3, ACCELERATION),
    "cm/s^2": (1e-2, ACCELERATION),
    "m/s^2": (1.0, ACCELERATION),
    "deg/s^2": (math.pi / 180.0, ANGULAR_ACCELERATION),
    "rad/s^2": (1.0, ANGULAR_ACCELERATION),
    "mm/s^3": (1e-3, JERK),
    "cm/s^3": (1e-2, JERK),
    "m/s^3": (1.0, JERK),
    "deg/s^3": (math.pi / 180.0, ANGULAR_JERK),
    "rad/s^3": (1.0, ANGULAR_JERK),
}

# how a dimension reads in a message, with an example of its literal
NAMES: dict[Dim, tuple[str, str]] = {
    NONE: ("a plain number", "3"),
    LENGTH: ("a length", "20 mm"),
    ANGLE: ("an angle", "90 deg"),
    MASS: ("a mass", "0.2 kg"),
    TIME: ("a duration", "2 s"),
    FREQUENCY: ("a rate or damping", "250 Hz, 20 /s"),
    STIFFNESS_GAIN: ("a stiffness per unit mass", "100 /s^2"),
    SPEED: ("a speed", "100 mm/s"),
    ANGULAR_SPEED: ("an angular speed", "30 deg/s"),
    ACCELERATION: ("an acceleration", "500 mm/s^2"),
    ANGULAR_ACCELERATION: ("an angular acceleration", "90 deg/s^2"),
    JERK: ("a jerk", "40 m/s^3"),
    ANGULAR_JERK: ("an angular jerk", "4000 deg/s^3"),
    FORCE: ("a force", "10 N"),
    TORQUE: ("a moment", "0.5 N m"),
}


def describe(dim: Dim) -> str:
    """'a length (e.g. 20 mm)', or the exponents for a dimension without a name."""
    if dim in NAMES:
        name, example = NAMES[dim]
        return f"{name} (e.g. {example})" if dim != NONE else name
    parts = [f"{n}^{e}" for n, e in zip(("m", "rad", "kg", "s"), (dim.length, dim.angle, dim.mass, dim.time)) if e]
    return "a quantity in " + " ".join(parts)


def name_of(dim: Dim) -> str:
    return NAMES[dim][0] if dim in NAMES else describe(dim)


# the unit a value is shown in (messages, print): the one programs mostly write
DISPLAY: dict[Dim, str] = {
    LENGTH: "mm", ANGLE: "deg", MASS: "kg", TIME: "s", FREQUENCY: "/s", STIFFNESS_GAIN: "/s^2",
    SPEED: "mm/s", ANGULAR_SPEED: "deg/s", ACCELERATION: "mm/s^2", ANGULAR_ACCELERATION: "deg/s^2",
    JERK: "m/s^3", ANGULAR_JERK: "deg/s^3",
    FORCE: "N", TORQUE: "N m",
}


def display_unit(dim: Dim) -> str:
    """The unit a value of `dim` is shown in: 'mm', 'deg', 'N', ...; '' for a plain number, 'SI' if none is named."""
    if dim == NONE:
        return ""
    return DISPLAY.get(dim, "SI")


def in_unit(value_si: float, unit: str) -> float:
    """`value_si` expressed in `unit` (a display unit: '' and 'SI' leave it as it is)."""
    return value_si / UNITS[unit][0] if unit in UNITS else value_si


def format_quantity(value_si: float, dim: Dim, unit: str | None = None) -> str:
    """`value_si` in `unit`, or in the unit programs usually write it in: '20 mm', '90 deg', '3'."""
    if dim == NONE:
        return f"{value_si:g}"
    unit = unit or DISPLAY.get(dim)
    if unit is None:
        return f"{value_si:g} ({describe(dim)}, SI)"
    return f"{value_si / UNITS[unit][0]:g} {unit}"
