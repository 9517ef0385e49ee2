"""`PlantDraw`: one plant drawn from a `PlantSpec` and a seed, and the parameters it gives the simulator.

All random effects of a run come from one seed through numpy's `SeedSequence`:
one child stream for the model's parameters (drawn here, once), and one each
for the wrist sensor, the obstacle tracker and the actuators (`plant/sensors.py`),
so that changing one effect's settings does not change another's draws.
The same (spec, seed) gives the same draw and the same run, bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from cosmos_lang.errors import ModelError
from cosmos_lang.robot.params import ArmParams, Link, Tool
from cosmos_lang.plant.plant_spec import PlantSpec

STREAMS = ("model", "wrist_sensor", "tracker", "actuators")  # the seed's child streams, in this order


def streams(seed: int) -> dict[str, np.random.Generator]:
    """One independent generator per random effect of a run, from `seed`."""
    children = np.random.SeedSequence(int(seed)).spawn(len(STREAMS))
    return {name: np.random.default_rng(child) for name, child in zip(STREAMS, children)}


@dataclass(frozen=True)
class Payload:
    """An unmodelled point mass carried by the tool."""

    mass_kg: float
    position_m: tuple[float, float, float]  # in the flange frame


@dataclass(frozen=True)
class PlantDraw:
    """The plant's parameters as drawn: factors and offsets per link (joint order)."""

    seed: int
    mass_factor: tuple[float, ...]
    inertia_factor: tuple[float, ...]
    com_offset_m: tuple[tuple[float, float, float], ...]
    viscous_factor: tuple[float, ...]
    coulomb_factor: tuple[float, ...]
    armature_factor: tuple[float, ...]
    payload: Payload | None
    gravity_m_s2: tuple[float, float, float]

    def to_dict(self) -> dict:
        """Plain values for a recording's meta."""
        return {
            "seed": self.seed, "mass_factor": list(self.mass_factor), "inertia_factor": list(self.inertia_factor),
            "com_offset_m": [list(c) for c in self.com_offset_m], "viscous_factor": list(self.viscous_factor),
            "coulomb_factor": list(self.coulomb_factor), "armature_factor": list(self.armature_factor),
            "payload": None if self.payload is None else {"mass_kg": self.payload.mass_kg, "position_m": list(self.payload.position_m)},
            "gravity_m_s2": list(self.gravity_m_s2),
        }  # fmt: skip


def _factors(rng: np.random.Generator, fraction: float, n: int) -> tuple[float, ...]:
    return tuple(float(v) for v in 1.0 + fraction * rng.uniform(-1.0, 1.0, n))


def _in_ball(rng: np.random.Generator, radius_m: float) -> np.ndarray:
    """A point uniform in a ball (a direction, and a radius with density ~ r^2)."""
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    return radius_m * rng.uniform() ** (1.0 / 3.0) * direction


def draw_plant(spec: PlantSpec, params: ArmParams, tool: Tool, seed: int) -> PlantDraw:
    """Draw the plant's parameters for `seed` (the model stream; every draw is made, zero ranges too)."""
    rng = streams(seed)["model"]
    v, n = spec.variation, params.dof
    mass, inertia = _factors(rng, v.mass_fraction, n), _factors(rng, v.inertia_fraction, n)
    com = tuple(tuple(float(c) for c in _in_ball(rng, v.com_offset_m)) for _ in range(n))
    viscous, coulomb, armature = (_factors(rng, f, n) for f in (v.viscous_fraction, v.coulomb_fraction, v.armature_fraction))
    payload_kg = float(v.payload_kg * rng.uniform())
    tool_mass, tool_com, _ = tool.mass_properties()
    centre = np.asarray(tool_com) if tool_mass > 0 else np.zeros(3)
    payload_at = centre + _in_ball(rng, v.payload_offset_m)
    gravity = np.array(spec.gravity_m_s2 if spec.gravity_m_s2 is not None else params.gravity_m_s2)
    tilt = np.radians(v.gravity_tilt_deg) * rng.uniform()
    axis_angle = rng.uniform(0.0, 2 * np.pi)
    gravity = _tilted(gravity, np.array([np.cos(axis_angle), np.sin(axis_angle), 0.0]), tilt)
    payload = Payload(payload_kg, tuple(float(c) for c in payload_at)) if payload_kg > 0 else None
    return PlantDraw(int(seed), mass, inertia, com, viscous, coulomb, armature, payload, tuple(float(g) for g in gravity))


def _tilted(g: np.ndarray, axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """`g` rotated by `angle_rad` about the unit `axis` (Rodrigues)."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return g * c + np.cross(axis, g) * s + axis * (axis @ g) * (1.0 - c)


def overridden(params: ArmParams, spec: PlantSpec) -> ArmParams:
    """The parameter file with the description's `[[link]]` and `[world]` values (before any variation)."""
    by_name = {link.name: link for link in params.links}
    for name in spec.link_overrides:
        if name not in by_name:
            raise ModelError(f"the plant overrides link {name!r}, which the arm does not have",
                             path=spec.source, hint=f"the links are: {', '.join(by_name)}")
    links = []
    for link in params.links:
        values = dict(spec.link_overrides.get(link.name, {}))
        if "inertia_kgm2" in values:
            _check_inertia(values["inertia_kgm2"], link.name, spec)
        if "mass_kg" in values and not values["mass_kg"] > 0:
            raise ModelError(f"{link.name}: mass_kg must be > 0", path=spec.source)
        links.append(replace(link, **values))
    gravity = params.gravity_m_s2 if spec.gravity_m_s2 is None else spec.gravity_m_s2
    return replace(params, links=tuple(links), gravity_m_s2=gravity)


def _check_inertia(inertia: tuple[float, float, float], name: str, spec: PlantSpec) -> None:
    a, b, c = sorted(inertia)
    if a <= 0 or a + b < c * (1 - 1e-12):
        raise ModelError(f"{name}: principal moments {inertia} are not those of a rigid body (all > 0, a + b >= c)",
                         path=spec.source, element=f"link {name}.inertia_kgm2")


def plant_params(params: ArmParams, spec: PlantSpec, draw: PlantDraw) -> ArmParams:
    """The simulator's parameters: the overrides, then the draw's factors and offsets."""
    base = overridden(params, spec)
    links = tuple(_varied(link, draw, i) for i, link in enumerate(base.links))
    return replace(base, links=links, gravity_m_s2=draw.gravity_m_s2)


def _varied(link: Link, draw: PlantDraw, i: int) -> Link:
    tc_pos, tc_neg = link.coulomb_motor_Nm
    return replace(
        link,
        mass_kg=link.mass_kg * draw.mass_factor[i],
        com_m=tuple(float(c + d) for c, d in zip(link.com_m, draw.com_offset_m[i])),
        inertia_kgm2=tuple(float(I * draw.inertia_factor[i]) for I in link.inertia_kgm2),  # one factor: still a rigid body
        rotor_inertia_kgm2=link.rotor_inertia_kgm2 * draw.armature_factor[i],
        viscous_motor_Nms=link.viscous_motor_Nms * draw.viscous_factor[i],
        coulomb_motor_Nm=(tc_pos * draw.coulomb_factor[i], tc_neg * draw.coulomb_factor[i]),
    )


def realise(scene, spec: PlantSpec, seed: int):
    """(`scene` as the plant `spec` draws it for `seed`, the draw): its params varied, a payload, the sensing.

    The ideal plant gives the scene itself (and no draw). `scene` is a `plant.scene.Scene` of the model's
    parameters and tool.
    """
    if spec.is_ideal:
        return replace(scene, plant_spec=spec, seed=int(seed)), None
    tool = scene.params.tool(scene.tool)
    draw = draw_plant(spec, scene.params, tool, seed)
    varied = replace(scene, params=plant_params(scene.params, spec, draw), payload=draw.payload, plant_spec=spec, seed=int(seed))
    return varied, draw
