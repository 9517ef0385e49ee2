"""Plain typed values the plan hands to the runtime: motion setpoints and controller settings."""

from cosmos_lang.setpoints.motion import (
    CartesianSample,
    CartesianTable,
    GoalAttraction,
    HoldPose,
    MotionLimits,
    StraightLine,
)
from cosmos_lang.setpoints.profiles import TimeScaling
from cosmos_lang.setpoints.task import ControllerConfig, NullSpaceGains, TaskGains, TaskSpace

__all__ = [
    "CartesianSample",
    "CartesianTable",
    "ControllerConfig",
    "GoalAttraction",
    "HoldPose",
    "MotionLimits",
    "NullSpaceGains",
    "StraightLine",
    "TaskGains",
    "TaskSpace",
    "TimeScaling",
]
