"""The distance functions of obstacle avoidance against an independent oracle, the coal library.

Random capsules (link shapes) against random primitives of every kind, poses
and sizes from 1 cm to 50 cm. For separated pairs coal's GJK distance is the
oracle; for penetrating ones coal.collide must agree that they touch. coal
inflates boxes, cylinders and cones by 1 + 1e-10 in its support functions, so
its own distances are good to about 1e-10 m: the tolerance of the comparison
(tests/geometry/test_distance.py compares to 1e-13 against brute force).
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np

from cosmos_lang.geometry.distance import BOX, CAPSULE, CONE, CYLINDER, SPHERE
from cosmos_lang.geometry.distance_kernel import capsule_distance
from cosmos_lang.geometry.rotations import exp_so3
from cosmos_lang.geometry.transforms import rotation_aligning_z

KINDS = {"box": BOX, "cylinder": CYLINDER, "cone": CONE, "sphere": SPHERE, "capsule": CAPSULE}
COAL_GJK_TOLERANCE = 1e-9  # tighter (1e-12) and coal's GJK sometimes stops far from the answer (seen: 0.17 m off)
COAL_TOLERANCE_M = 5e-9  # coal's own accuracy at that setting (ours matches brute force to 1e-15)


def coal_shape(kind: int, dims: np.ndarray):
    """coal takes full lengths; its cone's apex is at +length/2, like ours."""
    if kind == BOX:
        return coal.Box(*(2.0 * dims))
    if kind == CYLINDER:
        return coal.Cylinder(dims[0], 2.0 * dims[1])
    if kind == CONE:
        return coal.Cone(dims[0], dims[1])
    if kind == SPHERE:
        return coal.Sphere(dims[0])
    return coal.Capsule(dims[0], 2.0 * dims[1])


def _random_dims(kind: int, rng) -> np.ndarray:
    d = rng.uniform(0.01, 0.5, 3)
    if kind in (SPHERE,):
        d[1:] = 0.0
    elif kind != BOX:
        d[2] = 0.0
    return d


@dataclass(frozen=True)
class DistanceCheck:
    kind: str
    cases: int
    separated: int
    max_error_m: float  # against coal, separated cases
    sign_agreements: int  # penetrating or not, as coal.collide says (cases farther than 1 um from contact)
    sign_cases: int


def check(kind_name: str, cases: int, seed: int = 0) -> DistanceCheck:
    kind = KINDS[kind_name]
    rng = np.random.default_rng(seed + kind)
    request = coal.DistanceRequest()
    request.gjk_tolerance, request.gjk_max_iterations = COAL_GJK_TOLERANCE, 1000
    errors, agree, signed = [], 0, 0
    for _ in range(cases):
        dims = _random_dims(kind, rng)
        R, p = exp_so3(rng.normal(size=3)), rng.uniform(-0.3, 0.3, 3)
        a, b = rng.uniform(-0.8, 0.8, 3), rng.uniform(-0.8, 0.8, 3)
        radius = float(rng.uniform(0.01, 0.1))
        rho = capsule_distance(a, b, radius, kind, dims, R, p)[0]
        length = float(np.linalg.norm(b - a))
        T_capsule = coal.Transform3s(rotation_aligning_z(b - a), 0.5 * (a + b))
        T_shape = coal.Transform3s(R, p)
        if rho > 1e-6:
            distance = coal.distance(coal_shape(kind, dims), T_shape, coal.Capsule(radius, length), T_capsule, request, coal.DistanceResult())
            errors.append(abs(rho - distance))
        if abs(rho) > 1e-6:  # within GJK's reach of contact, the sign is not coal's to decide
            collision = coal.CollisionResult()
            coal.collide(coal_shape(kind, dims), T_shape, coal.Capsule(radius, length), T_capsule, coal.CollisionRequest(), collision)
            signed += 1
            agree += int(collision.isCollision() == (rho < 0))
    return DistanceCheck(kind_name, cases, len(errors), float(max(errors, default=0.0)), agree, signed)
