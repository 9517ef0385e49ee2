"""Values shared by every stage: rigid transforms, poses and shape primitives."""

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.shapes import Box, Capsule, Cone, Cylinder, PlacedShape, Shape, Sphere

__all__ = ["Pose", "Box", "Capsule", "Cone", "Cylinder", "PlacedShape", "Shape", "Sphere"]
