"""Plain typed values the plan hands to the runtime: motion setpoints and controller settings."""

from cosmos_lang.setpoints.jerk_limited import AxisState, JerkProfile, rest_to_rest, state_to_state, stop_from
from cosmos_lang.setpoints.motion import (
    CartesianSample,
    CartesianTable,
    GoalAttraction,
    HoldPose,
    MotionLimits,
    StraightLine,
)
from cosmos_lang.setpoints.path import ArcTo, LineTo, Path, build_path, path_arc, path_through
from cosmos_lang.setpoints.path_motion import PathMotion, PathStop, Peaks
from cosmos_lang.setpoints.profiles import TimeScaling
from cosmos_lang.setpoints.task import ControllerConfig, NullSpaceGains, TaskGains, TaskSpace

__all__ = [
    "ArcTo",
    "AxisState",
    "CartesianSample",
    "CartesianTable",
    "ControllerConfig",
    "GoalAttraction",
    "HoldPose",
    "JerkProfile",
    "LineTo",
    "MotionLimits",
    "NullSpaceGains",
    "Path",
    "PathMotion",
    "PathStop",
    "Peaks",
    "StraightLine",
    "TaskGains",
    "TaskSpace",
    "TimeScaling",
    "build_path",
    "path_arc",
    "path_through",
    "rest_to_rest",
    "state_to_state",
    "stop_from",
]
