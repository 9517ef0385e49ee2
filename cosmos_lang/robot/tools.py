"""Tools of the parameter file, resized: a peg or probe of the user's dimensions.

The parameter file defines each tool at one size; a program may ask for
another (`tool peg(length 120 mm, radius 8 mm)`). The resized tool keeps the
original's design (a cylinder; a rod with a sphere tip), its density unless a
mass is given, and puts the tool point at the new tip.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from cosmos_lang.errors import ModelError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.shapes import Cylinder, PlacedShape, Sphere
from cosmos_lang.robot.params import ArmParams, Tool

SIZABLE = {"peg": ("length", "radius", "mass"), "probe": ("length", "radius", "tip", "mass")}


def _volume(shape) -> float:
    if isinstance(shape, Cylinder):
        return np.pi * shape.radius_m**2 * 2.0 * shape.half_length_m
    return 4.0 / 3.0 * np.pi * shape.radius_m**3


def sized_tool(params: ArmParams, name: str, **options: float) -> Tool:
    """The tool `name` with `options` (length, radius, tip [m]; mass [kg]) changed."""
    base = params.tool(name)
    if not options:
        return base
    unknown = set(options) - set(SIZABLE.get(name, ()))
    if unknown:
        raise ModelError(f"the {name} tool has no option {', '.join(sorted(unknown))}")
    rod = next(p for p in base.parts if isinstance(p.shape, Cylinder))
    length = options.get("length", base.T_flange_tool_point.position_m[2])
    radius = options.get("radius", rod.shape.radius_m)
    tip = options.get("tip", next((p.shape.radius_m for p in base.parts if isinstance(p.shape, Sphere)), 0.0))
    rod_length = length - 2.0 * tip
    if rod_length <= 0.0:
        raise ModelError(f"a {name} {length * 1e3:.0f} mm long cannot have a tip radius of {tip * 1e3:.0f} mm")
    shapes = [PlacedShape(Cylinder(radius, 0.5 * rod_length), Pose((0.0, 0.0, 0.5 * rod_length)))]
    if name == "probe":
        shapes.append(PlacedShape(Sphere(tip), Pose((0.0, 0.0, length - tip))))
    density = sum(p.mass_kg for p in base.parts) / sum(_volume(p.shape) for p in base.parts)
    volumes = [_volume(s.shape) for s in shapes]
    mass = options.get("mass", density * sum(volumes))
    parts = tuple(replace(s, mass_kg=mass * v / sum(volumes)) for s, v in zip(shapes, volumes))
    dims = ", ".join(f"{key} {value * (1 if key == 'mass' else 1e3):g} {'kg' if key == 'mass' else 'mm'}" for key, value in sorted(options.items()))
    return Tool(name, f"{base.description} resized ({dims})", parts, Pose((0.0, 0.0, length)))
