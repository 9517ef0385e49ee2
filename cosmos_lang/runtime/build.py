"""A plan's world made real: the plant (arm, tool, obstacles, fixtures), the controller and its avoidance."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosmos_lang.control.avoidance import Avoidance
from cosmos_lang.control.disturbance_observer import DisturbanceObserver
from cosmos_lang.control.osc import OperationalSpaceController
from cosmos_lang.lang.plan import Plan
from cosmos_lang.plant.plant import Plant
from cosmos_lang.plant.plant_draw import PlantDraw, realise
from cosmos_lang.plant.plant_spec import IDEAL, PlantSpec
from cosmos_lang.plant.scene import FIXTURE_RGBA, Scene, SceneObject
from cosmos_lang.robot.params import ArmParams, load_arm_params
from cosmos_lang.robot.puma560 import Puma560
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
    arm: Puma560
    controller: OperationalSpaceController
    avoidance: Avoidance
    plant_spec: PlantSpec = IDEAL
    seed: int = 0
    draw: PlantDraw | None = None  # the plant's drawn parameters (None: the ideal plant, the model's own)
    interface: PlantInterface | None = None  # the run's, once a servo loop has made it (carried across executors)
    observer: DisturbanceObserver | None = None  # and the controller's, if it has one
    identification: Identification | None = None  # what a calibration measured (plan.controller.identify_model)


def build(plan: Plan, params: ArmParams | None = None, plant_spec: PlantSpec = IDEAL, seed: int = 0) -> Setup:
    """The simulated PUMA with the program's tool, obstacles (repulsive) and fixtures (touchable), at its start.

    The controller's model is `params` (default: the parameter file), or, with the plan's controller
    `identify_model`, `params` with the friction and weight a calibration measured on the arm
    (runtime/identification.py); the simulated arm is `plant_spec`'s plant drawn from `seed`
    (default: the ideal plant, the model itself).
    """
    params = params if params is not None else load_arm_params()
    tool = sized_tool(params, plan.tool.name, **dict(plan.tool.options))
    fixtures = tuple(SceneObject(f.name, f.parts, f.pose, rgba=FIXTURE_RGBA) for f in plan.fixtures)
    scene, draw = realise(Scene(params=params, tool=tool, objects=scene_objects(plan.obstacles) + fixtures), plant_spec, seed)
    plant = Plant(scene)
    plant.reset(q=np.array(plan.start_q_rad))
    move_obstacles(plant, plan.obstacles, 0.0)  # where the moving ones are at the start
    calibration = identified(params, tool, plant_spec, seed) if plan.controller.identify_model else None
    arm = Puma560(tool, params if calibration is None else calibration.params(params))
    controller = OperationalSpaceController(arm, plan.controller)
    avoidance = Avoidance(arm, plan.obstacles, plan.controller)
    return Setup(plan, params, scene, plant, arm, controller, avoidance, plant_spec, int(seed), draw, identification=calibration)
