"""Obstacles as plant objects, and moving them in the simulation as time goes on."""

from __future__ import annotations

from typing import Sequence

from cosmos_lang.plant.plant import Plant
from cosmos_lang.plant.scene import OBSTACLE_RGBA, SceneObject
from cosmos_lang.setpoints.obstacles import Obstacle


def scene_objects(obstacles: Sequence[Obstacle], rgba=OBSTACLE_RGBA) -> tuple[SceneObject, ...]:
    """The same primitives as physical bodies of the plant; moving obstacles as mocap bodies."""
    return tuple(SceneObject(o.name, o.parts, o.pose, moving=o.moving, rgba=rgba) for o in obstacles)


def move_obstacles(plant: Plant, obstacles: Sequence[Obstacle], t_s: float) -> None:
    """Put every moving obstacle at its pose of time `t_s` (the plant's clock of the task)."""
    for obstacle in obstacles:
        if obstacle.moving:
            plant.set_object_pose(obstacle.name, obstacle.pose_at(t_s)[0])
