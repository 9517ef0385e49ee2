"""Scene description and its compilation to a MuJoCo model (MjSpec).

A `Scene` is a value: the arm's parameters, the tool, the plant's options and
the objects in the world. `compile_scene` turns it into an `MjModel`. Objects
are boxes, cylinders, spheres, cones (convex meshes) and compositions of
them; a fixed object is a static body the arm can touch, a moving one is a
mocap body whose pose the plant sets while running.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import mujoco

from cosmos_lang.errors import ModelError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.shapes import PlacedShape
from cosmos_lang.plant.arm_spec import add_arm
from cosmos_lang.plant.geoms import ARM_BIT, ENVIRONMENT_BIT, add_geom
from cosmos_lang.plant.plant_draw import Payload
from cosmos_lang.plant.plant_spec import IDEAL, PlantSpec
from cosmos_lang.resources import sim_file
from cosmos_lang.robot.params import INTEGRATORS, ArmParams, Tool, load_arm_params

OBSTACLE_RGBA = (0.80, 0.20, 0.20, 0.55)
FIXTURE_RGBA = (0.45, 0.50, 0.58, 1.0)
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@dataclass(frozen=True)
class SceneObject:
    """An object made of primitives (`parts`, in the object's frame) at `pose` in the world.

    `moving` makes it a mocap body: the plant moves it, physics does not.
    """

    name: str
    parts: tuple[PlacedShape, ...]
    pose: Pose = Pose()
    moving: bool = False
    rgba: tuple[float, float, float, float] = OBSTACLE_RGBA
    friction: float | None = None  # its geoms' sliding friction, which then decides every contact with them (None: 1)

    def __post_init__(self) -> None:
        if not _NAME.match(self.name):
            raise ModelError(f"object name {self.name!r} is not an identifier", element="scene")
        if not self.parts:
            raise ModelError(f"object {self.name!r} has no parts", element="scene", hint="give it at least one primitive")


def default_arm_params() -> ArmParams:
    return load_arm_params()


@dataclass(frozen=True)
class Scene:
    """Everything the plant is built from. None means the parameter file's value."""

    params: ArmParams = field(default_factory=default_arm_params)
    tool: str | Tool = "none"  # a tool of the parameter file, or a sized one (robot.tools)
    objects: tuple[SceneObject, ...] = ()
    friction: bool = True
    timestep_s: float | None = None
    integrator: str | None = None
    world_file: Path | None = None
    payload: Payload | None = None  # an unmodelled mass on the tool (a realistic plant's, plant_draw.py)
    # How the controller senses and drives this arm (docs/plant.md), and the seed of those effects.
    # `params` are already the plant's own (plant_draw.realise makes a scene of a plant description).
    plant_spec: PlantSpec = IDEAL
    seed: int = 0

    def with_objects(self, *objects: SceneObject) -> Scene:
        """This scene with `objects` added."""
        return Scene(**{**self.__dict__, "objects": self.objects + tuple(objects)})


def compile_scene(scene: Scene) -> mujoco.MjModel:
    """Build the MuJoCo model of `scene`; a broken world file or scene is a `ModelError`."""
    params = scene.params
    tool = params.tool(scene.tool)
    world_path = Path(scene.world_file) if scene.world_file else sim_file("world.xml")
    try:
        spec = mujoco.MjSpec.from_file(str(world_path))
    except Exception as exc:  # MuJoCo raises ValueError with the parser's message
        raise ModelError(f"cannot load the world model: {_one_line(exc)}", path=world_path) from None
    for geom in spec.geoms:  # everything of the world file is environment
        geom.contype, geom.conaffinity = ENVIRONMENT_BIT, ARM_BIT

    timestep = params.timestep_s if scene.timestep_s is None else scene.timestep_s
    integrator = scene.integrator or params.integrator
    if not timestep > 0:
        raise ModelError(f"timestep must be > 0 s, got {timestep}", element="scene")
    if integrator not in INTEGRATORS:
        raise ModelError(f"unknown integrator {integrator!r}", element="scene", hint=f"use one of {', '.join(INTEGRATORS)}")
    spec.option.timestep = timestep
    spec.option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}")
    spec.option.gravity = list(params.gravity_m_s2)
    spec.option.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    if not params.collision_midphase:
        spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_MIDPHASE

    add_arm(spec, params, tool, friction=scene.friction, payload=scene.payload)
    seen: set[str] = set()
    for obj in scene.objects:
        if obj.name in seen:
            raise ModelError(f"two objects are called {obj.name!r}", element="scene", hint="give each object its own name")
        seen.add(obj.name)
        _add_object(spec, obj)
    for geom in spec.geoms:  # one contact law for the whole scene (sim/puma560.toml, [plant])
        geom.solimp = list(params.contact_solimp)
    try:
        return spec.compile()
    except Exception as exc:
        raise ModelError(f"the scene does not compile: {_one_line(exc)}", path=world_path) from None


def _add_object(spec: mujoco.MjSpec, obj: SceneObject) -> None:
    body = spec.worldbody.add_body(
        name=f"obj_{obj.name}", pos=list(obj.pose.position_m), quat=list(obj.pose.quat_wxyz), mocap=obj.moving
    )
    for k, placed in enumerate(obj.parts):
        geom = add_geom(spec, body, f"obj_{obj.name}_{k}", placed, placed.pose.matrix(), arm=False, rgba=obj.rgba)
        if obj.friction is not None:
            # MuJoCo mixes two geoms' friction by the larger, unless one has the higher priority: then its own
            geom.friction = [obj.friction, geom.friction[1], geom.friction[2]]
            geom.priority = 1


def _one_line(exc: Exception) -> str:
    text = str(exc).strip()
    return " ".join(line.strip() for line in text.splitlines() if line.strip()) or type(exc).__name__
