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
from cosmos_lang.robot.arm import Arm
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


class ContactTask:
    """The arm pressing 10 N on a table and sliding 10 cm, with n obstacles about; FIRAS on."""

    def __init__(self, n_obstacles: int):
        arm = Arm(TOOL)
        tip = arm.tool_pose(Q_DOWN)[:3, 3]
        obstacles = ring_of_obstacles(tip, n_obstacles)
        table = SceneObject("table", (PlacedShape(Box((0.4, 0.4, 0.05))),), Pose((tip[0], tip[1], tip[2] - 0.05)))
        self.plant = Plant(Scene(tool=TOOL, objects=(table,) + scene_objects(obstacles)))
        self.controller = OperationalSpaceController(arm, ControllerConfig())
        self.avoidance = Avoidance(arm, obstacles, self.controller.config)
        self.press = Compliance(
            frame=Pose(tuple(tip), (0.0, 1.0, 0.0, 0.0)), force_axes=(False, False, True, False, False, False), wrench_N=(0, 0, 10, 0, 0, 0)
        )
        start = Pose.from_matrix(arm.tool_pose(Q_DOWN))
        move = StraightLine(start, Pose((tip[0] + 0.1, tip[1], tip[2]), start.quat_wxyz), MotionLimits(0.05, 0.5))
        self.setpoints = move.tabulate(np.arange(0.0, move.duration_s, 0.001))
        self.run(0.05)  # compile and warm up

    def run(self, duration_s: float) -> float:
        """Wall time [s] of `duration_s` of the task from its start."""
        self.plant.reset(Q_DOWN)
        begin = time.perf_counter()
        run_two_rate(self.plant, self.controller, self.setpoints, duration_s, compliance=self.press, avoidance=self.avoidance)
        return time.perf_counter() - begin

    def bare_step_us(self) -> float:
        model, scratch = self.plant.model, mujoco.MjData(self.plant.model)
        self.plant.reset(Q_DOWN)
        mujoco.mj_copyData(scratch, model, self.plant.mujoco_data)
        begin = time.perf_counter()
        for _ in range(1000):
            mujoco.mj_step(model, scratch)
        return (time.perf_counter() - begin) / 1000 * 1e6


def contact_task_costs(counts=(1, 3, 10, 30), repeats: int = 5) -> dict[int, tuple[float, float]]:
    """{n: (us per simulated ms, us per bare mj_step of that model)}, medians.

    The scenes take turns, round after round, so that a slow spell of a shared machine falls on
    all of them alike rather than on one.
    """
    tasks = {n: ContactTask(n) for n in counts}
    per_ms = {n: [] for n in counts}
    steps = {n: [] for n in counts}
    for _ in range(repeats):
        for n, task in tasks.items():
            per_ms[n].append(task.run(DURATION_S) / (DURATION_S * 1000) * 1e6)
            steps[n].append(task.bare_step_us())
    return {n: (statistics.median(per_ms[n]), statistics.median(steps[n])) for n in counts}
