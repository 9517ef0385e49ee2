"""Plan targets as poses, once the run knows what they depend on (captured poses, the start)."""

from __future__ import annotations

from cosmos_lang.errors import CosmosError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang import plan


def resolve_pose(target, captured: dict[str, Pose], start: Pose | None = None) -> Pose:
    """The world pose of a pose target: absolute, composed with a `here` capture, or relative to `start`."""
    if isinstance(target, plan.PoseTarget):
        return target.pose
    if isinstance(target, plan.CapturedTarget):
        if target.name not in captured:
            raise CosmosError(f"'{target.name}' was not captured before it is used", hint="a `here` must run before the motion")
        return target.left @ captured[target.name] @ target.right
    if isinstance(target, plan.RelativeTarget):
        if start is None:
            raise CosmosError("a relative move needs the pose it starts from")
        return target.apply(start)
    raise CosmosError(f"not a pose target: {type(target).__name__}")
