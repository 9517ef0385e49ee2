"""A contact task among obstacles, for `cosmos bench`: pressing and sliding with N obstacles about."""

from __future__ import annotations

import statistics
import time

import mujoco
import numpy as np

from cosmos_lang.control.avoidance import Avoidance
from cosmos_lang.control.osc import OperationalSpaceController
from cosmos_lang.geometry import Box, Cone, Cylinder, PlacedShape, Pose, Sphere
from cosmos_lang.plant import Plant, Scene, SceneObject
from cosmos_lang.robot.puma560 import Puma560
from cosmos_lang.runtime.obstacle_scene import scene_objects
from cosmos_lang.runtime.two_rate import run_two_rate
from cosmos_lang.setpoints import ControllerConfig, MotionLimits, StraightLine
from cosmos_lang.setpoints.compliance import Compliance
from cosmos_lang.setpoints.obstacles import Obstacle

Q_DOWN = np.radians([0, 45, -180, 0, -45, 0])
TOOL = "probe"
DURATION_S = 2.0


def ring_of_obstacles(centre: np.ndarray, n: int) -> list[Obstacle]:
    """n primitives of every kind on a ring 28 cm around the tool, at heights up the arm."""
    shapes = (Box((0.03, 0.03, 0.03)), Cylinder(0.03, 0.04), Cone(0.04, 0.08), Sphere(0.035))
    obstacles = []
    for k in range(n):
        angle = 2.0 * np.pi * k / n + 0.3
        height = 0.05 + 0.25 * ((k * 7) % 10) / 10.0
        position = centre + np.array([0.28 * np.cos(angle), 0.28 * np.sin(angle), height])
        obstacles.append(Obstacle(f"o{k}", (PlacedShape(shapes[k % 4]),), Pose(tuple(position))))
    return obstacles


def contact_task_ms(n_obstacles: int, repeats: int) -> tuple[float, float]:
    """(us per simulated ms of the whole loop, us of one bare mj_step of the same model), medians."""
    arm = Puma560(TOOL)
    tip = arm.tool_pose(Q_DOWN)[:3, 3]
    obstacles = ring_of_obstacles(tip, n_obstacles)
    table = SceneObject("table", (PlacedShape(Box((0.4, 0.4, 0.05))),), Pose((tip[0], tip[1], tip[2] - 0.05)))
    plant = Plant(Scene(tool=TOOL, objects=(table,) + scene_objects(obstacles)))
    controller = OperationalSpaceController(arm, ControllerConfig())
    avoidance = Avoidance(arm, obstacles, controller.config)
    press = Compliance(frame=Pose(tuple(tip), (0.0, 1.0, 0.0, 0.0)), force_axes=(False, False, True, False, False, False), wrench_N=(0, 0, 10, 0, 0, 0))
    start = Pose.from_matrix(arm.tool_pose(Q_DOWN))
    move = StraightLine(start, Pose((tip[0] + 0.1, tip[1], tip[2]), start.quat_wxyz), MotionLimits(0.05, 0.5))
    table_sp = move.tabulate(np.arange(0.0, move.duration_s, 0.001))
    plant.reset(Q_DOWN)
    run_two_rate(plant, controller, table_sp, 0.05, compliance=press, avoidance=avoidance)  # warm up
    samples = []
    for _ in range(repeats):
        plant.reset(Q_DOWN)
        begin = time.perf_counter()
        run_two_rate(plant, controller, table_sp, DURATION_S, compliance=press, avoidance=avoidance)
        samples.append((time.perf_counter() - begin) / (DURATION_S * 1000) * 1e6)
    model, scratch = plant.model, mujoco.MjData(plant.model)
    mujoco.mj_copyData(scratch, model, plant.mujoco_data)
    steps = []
    for _ in range(repeats):
        begin = time.perf_counter()
        for _ in range(1000):
            mujoco.mj_step(model, scratch)
        steps.append((time.perf_counter() - begin) / 1000 * 1e6)
    return statistics.median(samples), statistics.median(steps)
