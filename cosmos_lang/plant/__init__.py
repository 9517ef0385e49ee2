"""The simulated PUMA 560 (MuJoCo): scene building and the plant that steps it."""

from cosmos_lang.plant.plant import Plant
from cosmos_lang.plant.scene import Scene, SceneObject, compile_scene

__all__ = ["Plant", "Scene", "SceneObject", "compile_scene"]
