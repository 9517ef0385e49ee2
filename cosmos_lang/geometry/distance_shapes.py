"""Shape primitives in the distance kernel's terms: kind code, dims, bounding radius."""

from __future__ import annotations

import numpy as np

from cosmos_lang.geometry.distance import BOX, CAPSULE, CONE, CYLINDER, SPHERE
from cosmos_lang.geometry.shapes import Box, Capsule, Cone, Cylinder, Sphere


def kind_and_dims(shape) -> tuple[int, tuple[float, float, float], float]:
    """The distance kernel's kind and dims of a primitive, and its bounding radius [m]."""
    if isinstance(shape, Box):
        h = shape.half_extents_m
        return BOX, tuple(h), float(np.linalg.norm(h))
    if isinstance(shape, Cylinder):
        return CYLINDER, (shape.radius_m, shape.half_length_m, 0.0), float(np.hypot(shape.radius_m, shape.half_length_m))
    if isinstance(shape, Cone):
        return CONE, (shape.radius_m, shape.height_m, 0.0), float(np.hypot(shape.radius_m, 0.5 * shape.height_m))
    if isinstance(shape, Sphere):
        return SPHERE, (shape.radius_m, 0.0, 0.0), shape.radius_m
    if isinstance(shape, Capsule):
        return CAPSULE, (shape.radius_m, shape.half_length_m, 0.0), shape.radius_m + shape.half_length_m
    raise TypeError(f"no distance function for {type(shape).__name__}")
