"""Shape primitives as MuJoCo geoms, and the collision classes of the scene."""

from __future__ import annotations

import mujoco
import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.shapes import Box, Capsule, Cone, Cylinder, PlacedShape, Sphere

# contype/conaffinity bits: the arm touches the environment, neither touches itself (sim/world.xml).
ENVIRONMENT_BIT = 1
ARM_BIT = 2

ARM_RGBA = (0.93, 0.55, 0.14, 1.0)  # PUMA orange
TOOL_RGBA = (0.55, 0.57, 0.60, 1.0)
BASE_RGBA = (0.25, 0.27, 0.30, 1.0)


def add_geom(
    spec: mujoco.MjSpec,
    body: mujoco.MjsBody,
    name: str,
    placed: PlacedShape,
    T_body_shape: np.ndarray,
    *,
    arm: bool,
    rgba=ARM_RGBA,
) -> mujoco.MjsGeom:
    """Add `placed.shape` to `body` at `T_body_shape` (4, 4); the placed pose is already in it."""
    pose = Pose.from_matrix(T_body_shape)
    geom = body.add_geom(name=name, pos=list(pose.position_m), quat=list(pose.quat_wxyz), rgba=list(rgba))
    shape = placed.shape
    if isinstance(shape, Box):
        geom.type, geom.size = mujoco.mjtGeom.mjGEOM_BOX, list(shape.half_extents_m)
    elif isinstance(shape, Cylinder):
        geom.type, geom.size = mujoco.mjtGeom.mjGEOM_CYLINDER, [shape.radius_m, shape.half_length_m, 0.0]
    elif isinstance(shape, Capsule):
        if shape.half_length_m == 0.0:
            geom.type, geom.size = mujoco.mjtGeom.mjGEOM_SPHERE, [shape.radius_m, 0.0, 0.0]
        else:
            geom.type, geom.size = mujoco.mjtGeom.mjGEOM_CAPSULE, [shape.radius_m, shape.half_length_m, 0.0]
    elif isinstance(shape, Sphere):
        geom.type, geom.size = mujoco.mjtGeom.mjGEOM_SPHERE, [shape.radius_m, 0.0, 0.0]
    elif isinstance(shape, Cone):
        # MuJoCo has no cone: a convex mesh of it (the compiler re-centres meshes, keeping them in place).
        mesh_name = f"{name}_mesh"
        spec.add_mesh(name=mesh_name, uservert=shape.mesh_vertices().ravel().tolist())
        geom.type, geom.meshname = mujoco.mjtGeom.mjGEOM_MESH, mesh_name
    else:
        raise TypeError(f"no MuJoCo geom for {type(shape).__name__}")
    geom.contype = ARM_BIT if arm else ENVIRONMENT_BIT
    geom.conaffinity = ENVIRONMENT_BIT if arm else ARM_BIT
    return geom
