"""`PlantSpec`: how the simulated arm differs from the controller's model, and what its sensors give.

The controller's model is the parameter file (sim/puma560.toml). The plant is
that file with a plant description's overrides applied, then varied at random
within its ranges (`PlantDraw`, drawn from one seed), seen through sensors with
resolution, noise, bias, drift and latency, and driven through actuators with
a delay. The ideal plant (`IDEAL`) is the parameter file itself, sensed exactly.

Descriptions are TOML files: the presets `sim/plants/ideal.toml` and
`sim/plants/realistic.toml`, or a user's file in the same format
(docs/plant.md). A file's `[[link]]` and `[world]` tables override the
parameter file's values for the plant only, in the parameter file's keys.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from enum import StrEnum
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

from cosmos_lang.errors import ModelError
from cosmos_lang.resources import data_dir
from cosmos_lang.robot.toml_reader import Table, load_toml

PRESETS = ("ideal", "realistic")
# The parameter-file keys a plant description may override, per link.
LINK_OVERRIDES = {
    "mass_kg": 1, "com_m": 3, "inertia_kgm2": 3, "rotor_inertia_kgm2": 1,
    "viscous_motor_Nms": 1, "coulomb_motor_Nm": 2,
}  # fmt: skip


class RateSource(StrEnum):
    """Where the controller's joint rates come from."""

    MEASURED = "measured"  # read from the simulator (a tachometer with no error)
    ENCODERS = "encoders"  # estimated by the controller from successive encoder angles


@dataclass(frozen=True)
class ModelVariation:
    """Ranges of the plant's parameters about the model's; each value drawn per run, per link or axis."""

    mass_fraction: float = 0.0  # each link's mass x U(1 - f, 1 + f)
    inertia_fraction: float = 0.0  # each link's inertia tensor x U(1 - f, 1 + f)
    com_offset_m: float = 0.0  # [m] each centre of mass moved uniformly within a ball of this radius
    viscous_fraction: float = 0.0  # each joint's viscous friction x U(1 - f, 1 + f)
    coulomb_fraction: float = 0.0  # each joint's Coulomb friction (both directions) x U(1 - f, 1 + f)
    armature_fraction: float = 0.0  # each rotor inertia x U(1 - f, 1 + f)
    payload_kg: float = 0.0  # [kg] an unmodelled point mass on the tool, U(0, m)
    payload_offset_m: float = 0.0  # [m] its place: the tool's centre of mass moved within a ball of this radius
    gravity_tilt_deg: float = 0.0  # [deg] the mount tilted by U(0, a) about a random horizontal axis


@dataclass(frozen=True)
class SensorSpec:
    """The sensors the controller reads. Zeros: exact."""

    encoder_resolution_rad: float = 0.0  # [rad] joint angles are whole multiples of this
    joint_rates: RateSource = RateSource.MEASURED
    ft_noise_N: float = 0.0  # [N] white noise on each force axis, 1 sigma
    ft_noise_Nm: float = 0.0  # [N m] on each torque axis
    ft_bias_N: float = 0.0  # [N] a constant offset per force axis, U(-b, b)
    ft_bias_Nm: float = 0.0  # [N m]
    ft_drift_N_per_min: float = 0.0  # [N/min] the offset grows at this rate, in a random direction
    ft_drift_Nm_per_min: float = 0.0  # [N m/min]
    ft_rate_hz: float = 0.0  # [Hz] the sensor's sample rate (0: a sample every servo tick)
    ft_lowpass_hz: float = 0.0  # [Hz] the sensor's own first-order filter (0: none)

    @property
    def wrist_exact(self) -> bool:
        """The wrist sensor reads the simulator's wrench as it is (no noise, bias, drift, sampling, filter)."""
        return all(getattr(self, f.name) == 0.0 for f in fields(self) if f.name.startswith("ft_"))


@dataclass(frozen=True)
class ActuationSpec:
    """Between the controller's command and the motors."""

    delay_ticks: int = 0  # the command of tick k acts during tick k + delay
    torque_ripple_fraction: float = 0.0  # motor torque x (1 + r sin(6 G q)): six cycles per motor turn


@dataclass(frozen=True)
class TrackerSpec:
    """How the controller sees a moving obstacle. rate 0: its scripted trajectory, exactly and ahead of time."""

    rate_hz: float = 0.0  # [Hz] pose samples
    latency_s: float = 0.0  # [s] from a sample's capture to its arrival
    noise_m: float = 0.0  # [m] white noise on each position coordinate, 1 sigma


@dataclass(frozen=True)
class PlantSpec:
    """A plant description: overrides, ranges, sensors, actuators, tracker."""

    name: str = "ideal"
    source: Path | None = None
    link_overrides: Mapping[str, Mapping[str, Any]] = field(default_factory=lambda: MappingProxyType({}))
    gravity_m_s2: tuple[float, float, float] | None = None  # None: the parameter file's
    variation: ModelVariation = ModelVariation()
    sensors: SensorSpec = SensorSpec()
    actuation: ActuationSpec = ActuationSpec()
    tracker: TrackerSpec = TrackerSpec()

    @property
    def is_ideal(self) -> bool:
        """The parameter file itself, sensed and actuated exactly: today's plant, bit for bit."""
        return (not self.link_overrides and self.gravity_m_s2 is None and self.variation == ModelVariation()
                and self.sensors == SensorSpec() and self.actuation == ActuationSpec() and self.tracker == TrackerSpec())

    def to_dict(self) -> dict:
        """Plain values for a recording's meta and JSON."""
        return {
            "name": self.name, "source": None if self.source is None else str(self.source),
            "link_overrides": {k: dict(v) for k, v in self.link_overrides.items()},
            "gravity_m_s2": None if self.gravity_m_s2 is None else list(self.gravity_m_s2),
            **{part: {f.name: _plain(getattr(getattr(self, part), f.name)) for f in fields(getattr(self, part))}
               for part in ("variation", "sensors", "actuation", "tracker")},
        }  # fmt: skip


IDEAL = PlantSpec()


def _plain(value: Any) -> Any:
    return str(value) if isinstance(value, StrEnum) else value


def preset_path(name: str) -> Path:
    return data_dir("sim") / "plants" / f"{name}.toml"


def load_plant_spec(name_or_path: str | Path) -> PlantSpec:
    """A preset by name (`ideal`, `realistic`) or a plant description file."""
    text = str(name_or_path)
    if text in PRESETS:
        return _parse(Table(load_toml(preset_path(text)), preset_path(text)), text)
    path = Path(text)
    if path.suffix != ".toml" and not path.exists():
        raise ModelError(f"unknown plant {text!r}", hint=f"use a preset ({', '.join(PRESETS)}) or the path of a plant file (.toml)")
    return _parse(Table(load_toml(path), path.resolve()), path.stem)


def _parse(top: Table, default_name: str) -> PlantSpec:
    known = {"name", "description", "based_on", "link", "world", "variation", "sensors", "actuation", "tracker"}
    for key in top.keys():
        if key not in known:
            raise top.error(f"unknown table or key {key!r}", hint=f"a plant file has: {', '.join(sorted(known))}")
    base = IDEAL
    if "based_on" in top.data:
        preset = top.string("based_on")
        if preset not in PRESETS:
            raise top.error(f"unknown preset {preset!r}", "based_on", hint=f"use one of {', '.join(PRESETS)}")
        base = load_plant_spec(preset)
    overrides = dict(base.link_overrides)
    for t in top.tables("link"):
        name = t.string("name")
        values = dict(overrides.get(name, {}))
        for key in t.keys():
            if key == "name":
                continue
            if key not in LINK_OVERRIDES:
                raise t.error(f"a plant file cannot override {key!r}", key, hint=f"it can override {', '.join(LINK_OVERRIDES)}")
            n = LINK_OVERRIDES[key]
            values[key] = t.number(key, nonnegative=key != "com_m") if n == 1 else t.vector(key, n)
        overrides[name] = MappingProxyType(values)
    gravity = base.gravity_m_s2
    if "world" in top.data:
        world = top.table("world")
        gravity = world.vector("gravity_m_s2", 3, gravity) if "gravity_m_s2" in world.data else gravity
    return PlantSpec(
        name=top.string("name", default_name),
        source=top.path,
        link_overrides=MappingProxyType(overrides),
        gravity_m_s2=gravity,
        variation=_section(top, "variation", base.variation),
        sensors=_section(top, "sensors", base.sensors),
        actuation=_section(top, "actuation", base.actuation),
        tracker=_section(top, "tracker", base.tracker),
    )


def _section(top: Table, key: str, base: Any) -> Any:
    """A table of numbers (and enums) over the base's values; unknown keys are errors."""
    if key not in top.data:
        return base
    t = top.table(key)
    names = {f.name: f for f in fields(base)}
    values = {}
    for name in t.keys():
        if name not in names:
            raise t.error(f"unknown key {name!r}", name, hint=f"[{key}] has: {', '.join(names)}")
        current = getattr(base, name)
        if isinstance(current, StrEnum):
            choice = t.string(name)
            try:
                values[name] = type(current)(choice)
            except ValueError:
                raise t.error(f"unknown value {choice!r}", name, hint=f"use one of {', '.join(type(current))}") from None
        elif isinstance(current, int) and not isinstance(current, bool):
            number = t.number(name, nonnegative=True)
            if number != int(number):
                raise t.error(f"expected a whole number, got {number}", name)
            values[name] = int(number)
        else:
            values[name] = t.number(name, nonnegative=True)
    for name in ("mass_fraction", "inertia_fraction", "viscous_fraction", "coulomb_fraction", "armature_fraction"):
        if values.get(name, 0.0) >= 1.0:
            raise t.error(f"{name} must be below 1 (a parameter cannot reach zero), got {values[name]}", name)
    return type(base)(**{**{n: getattr(base, n) for n in names}, **values})
