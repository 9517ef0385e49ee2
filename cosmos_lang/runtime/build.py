"""A plan's world made real: the plant (arm, tool, obstacles, fixtures), the controller and its avoidance."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from cosmos_lang.control.avoidance import Avoidance
from cosmos_lang.control.disturbance_observer import DisturbanceObserver
from cosmos_lang.control.osc import OperationalSpaceController
from cosmos_lang.control.precompile import compile_ahead
from cosmos_lang.lang.plan import AsBuilt, Plan
from cosmos_lang.plant.parity import parity_of, require_parity
from cosmos_lang.plant.plant import Plant
from cosmos_lang.plant.plant_draw import PlantDraw, realise
from cosmos_lang.plant.plant_spec import IDEAL, PlantSpec
from cosmos_lang.plant.scene import FIXTURE_RGBA, Scene, SceneObject
from cosmos_lang.robot.params import ArmParams
from cosmos_lang.robot.arm import Arm
from cosmos_lang.robot.tools import sized_tool
from cosmos_lang.runtime.identification import Identification, identified
from cosmos_lang.runtime.obstacle_scene import move_obstacles, scene_objects
from cosmos_lang.runtime.plant_interface import PlantInterface


@dataclass(eq=False)
class Setup:
    plan: Plan
    params: ArmParams
    scene: Scene
    plant: Plant
    arm: Arm
    controller: OperationalSpaceController
    avoidance: Avoidance
    plant_spec: PlantSpec = IDEAL
    seed: int = 0
    draw: PlantDraw | None = None  # the plant's drawn parameters (None: the ideal plant, the model's own)
    interface: PlantInterface | None = None  # the run's, once a servo loop has made it (carried across executors)
    observer: DisturbanceObserver | None = None  # and the controller's, if it has one
    identification: Identification | None = None  # what a calibration measured (plan.controller.identify_model)
    as_built: AsBuilt = field(default_factory=AsBuilt)  # the cell where it differs from the declarations (a sweep's trial)


def build(plan: Plan, params: ArmParams | None = None, plant_spec: PlantSpec = IDEAL, seed: int = 0,
          as_built: AsBuilt | None = None) -> Setup:
    """The simulated arm with the program's tool, obstacles (repulsive) and fixtures (touchable), at its start.

    `as_built`: the cell where it is not as the program declares it (a sweep's trial of a program with
    tolerances, lang/tolerances.py): still objects placed elsewhere, fixtures of another friction. The
    simulation is built so; the controller's avoidance keeps the declared poses (what the program knows).

    The controller's model is `params` (default: the plan's robot's model, robot/choice.py; the plant
    is then its other reading, which must agree with it, plant/parity.py), or, with the plan's controller
    `identify_model`, `params` with the friction and weight a calibration measured on the arm
    (runtime/identification.py); the simulated arm is `plant_spec`'s plant drawn from `seed`
    (default: the ideal plant, the model itself).
    """
    if params is not None:
        plant_params = params
    else:
        params, plant_params = plan.robot.models()
    tool = sized_tool(params, plan.tool.name, **dict(plan.tool.options))
    as_built = as_built if as_built is not None else AsBuilt()
    poses, friction = as_built.poses, as_built.friction
    fixtures = tuple(SceneObject(f.name, f.parts, f.pose, rgba=FIXTURE_RGBA, friction=friction.get(f.name, f.friction))
                     for f in plan.fixtures)
    objects = tuple(replace(o, pose=poses[o.name]) if o.name in poses else o for o in scene_objects(plan.obstacles) + fixtures)
    unknown = (set(poses) - {o.name for o in objects if not o.moving}) | (set(friction) - {f.name for f in plan.fixtures})
    if unknown:
        raise ValueError(f"no still object or fixture named {', '.join(sorted(unknown))} to build")
    if plant_params is not params:  # two readings of one description (robot/choice.py): refused unless they agree
        require_parity(parity_of(Scene(params=plant_params, tool=tool), Arm(tool, params)))
    scene, draw = realise(Scene(params=plant_params, tool=tool, objects=objects), plant_spec, seed)
    compile_ahead(params, plan.robot, bool(plan.obstacles))  # on a cold cache, the kernels on two cores first
    plant = Plant(scene)
    plant.reset(q=np.array(plan.start_q_rad))
    move_obstacles(plant, plan.obstacles, 0.0)  # where the moving ones are at the start
    calibration = identified(params, tool, plant_spec, seed) if plan.controller.identify_model else None
    arm = Arm(tool, params if calibration is None else calibration.params(params))
    controller = OperationalSpaceController(arm, plan.controller)
    avoidance = Avoidance(arm, plan.obstacles, plan.controller)
    return Setup(plan, params, scene, plant, arm, controller, avoidance, plant_spec, int(seed), draw, identification=calibration,
                 as_built=as_built)
