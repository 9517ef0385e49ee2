"""Shape primitives, each centred on its own frame, dimensions in metres.

Conventions (the same in the plant, the controller and the language):
- Box: half extents along its x, y, z.
- Cylinder and Capsule: axis along z, centred; `half_length_m` is half the
  cylindrical part (a capsule adds a hemisphere of its radius at each end).
- Cone: axis along z, base disc of `radius_m` at z = -height/2, apex at
  z = +height/2 (centred like the others, so resting it on a table at z = 0
  means a pose with z = height/2).
- Sphere: centred.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.transforms import rotation_aligning_z


def _positive(name: str, **values: float) -> None:
    for key, value in values.items():
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name}: {key} must be a positive length, got {value!r}")


@dataclass(frozen=True)
class Box:
    half_extents_m: tuple[float, float, float]

    def __post_init__(self) -> None:
        hx, hy, hz = self.half_extents_m
        _positive("box", hx=hx, hy=hy, hz=hz)

    def inertia_about_centre(self, mass_kg: float) -> np.ndarray:
        """(3,) principal moments [kg m^2] of a solid box."""
        x, y, z = (2.0 * h for h in self.half_extents_m)
        return mass_kg / 12.0 * np.array([y * y + z * z, x * x + z * z, x * x + y * y])


@dataclass(frozen=True)
class Cylinder:
    radius_m: float
    half_length_m: float

    def __post_init__(self) -> None:
        _positive("cylinder", radius=self.radius_m, half_length=self.half_length_m)

    def inertia_about_centre(self, mass_kg: float) -> np.ndarray:
        r, length = self.radius_m, 2.0 * self.half_length_m
        transverse = mass_kg * (3.0 * r * r + length * length) / 12.0
        return np.array([transverse, transverse, 0.5 * mass_kg * r * r])


@dataclass(frozen=True)
class Capsule:
    radius_m: float
    half_length_m: float

    def __post_init__(self) -> None:
        _positive("capsule", radius=self.radius_m)
        if not (np.isfinite(self.half_length_m) and self.half_length_m >= 0):
            raise ValueError(f"capsule: half_length must be >= 0, got {self.half_length_m!r}")


@dataclass(frozen=True)
class Sphere:
    radius_m: float

    def __post_init__(self) -> None:
        _positive("sphere", radius=self.radius_m)

    def inertia_about_centre(self, mass_kg: float) -> np.ndarray:
        return np.full(3, 0.4 * mass_kg * self.radius_m**2)


@dataclass(frozen=True)
class Cone:
    radius_m: float
    height_m: float

    def __post_init__(self) -> None:
        _positive("cone", radius=self.radius_m, height=self.height_m)

    def mesh_vertices(self, segments: int = 32) -> np.ndarray:
        """(segments + 1, 3) apex then base-rim points: a convex hull for the plant."""
        angles = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
        rim = np.column_stack(
            [
                self.radius_m * np.cos(angles),
                self.radius_m * np.sin(angles),
                np.full(segments, -0.5 * self.height_m),
            ]
        )
        return np.vstack([[0.0, 0.0, 0.5 * self.height_m], rim])


Shape = Union[Box, Cylinder, Capsule, Sphere, Cone]


@dataclass(frozen=True)
class PlacedShape:
    """A shape at `pose` in its owner's frame; `mass_kg` only for parts that carry mass."""

    shape: Shape
    pose: Pose = Pose()
    mass_kg: float = 0.0


def capsule_between(p0_m, p1_m, radius_m: float) -> PlacedShape:
    """The capsule whose segment runs from point p0 to point p1."""
    p0, p1 = np.asarray(p0_m, dtype=float), np.asarray(p1_m, dtype=float)
    axis = p1 - p0
    length = float(np.linalg.norm(axis))
    if length < 1e-12:
        return PlacedShape(Capsule(radius_m, 0.0), Pose(tuple(p0)))
    T = np.eye(4)
    T[:3, :3] = rotation_aligning_z(axis)
    T[:3, 3] = 0.5 * (p0 + p1)
    return PlacedShape(Capsule(radius_m, 0.5 * length), Pose.from_matrix(T))


def combined_inertia(parts: tuple[PlacedShape, ...]) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass [kg], centre of mass (3,) [m] and inertia about it (3, 3) [kg m^2] of solid parts.

    Each part's inertia is rotated into the owner's frame and moved to the
    common centre of mass with the parallel-axis theorem.
    """
    mass = sum(p.mass_kg for p in parts)
    if mass <= 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    com = sum(p.mass_kg * p.pose.position for p in parts) / mass
    inertia = np.zeros((3, 3))
    for part in parts:
        if part.mass_kg == 0.0:
            continue
        R = part.pose.rotation
        inertia += R @ np.diag(part.shape.inertia_about_centre(part.mass_kg)) @ R.T
        offset = part.pose.position - com
        inertia += part.mass_kg * (offset @ offset * np.eye(3) - np.outer(offset, offset))
    return mass, com, inertia
