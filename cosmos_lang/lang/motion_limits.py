"""A motion's options (speed, accel, jerk, turn, profile, blend) and the program's `defaults` for them.

A `defaults` statement sets the options of the Cartesian motions after it (to the end of its
block); a motion's own option overrides the default. Joint moves take their own `speed`, `accel`
and `jerk` (angular) and no Cartesian default.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from cosmos_lang.lang import ast
from cosmos_lang.lang import units as U
from cosmos_lang.lang.check import Checker
from cosmos_lang.lang.scope import Scope
from cosmos_lang.setpoints.motion import MotionLimits

PROFILES = {"trapezoidal": "trapezoidal", "smooth": "minimum_jerk", "jerk_limited": "jerk_limited"}
DEFAULT_PROFILE = "jerk_limited"  # every trajectory is jerk-limited unless a motion asks otherwise
BLENDABLE = (ast.MotionKind.MOVE_TO, ast.MotionKind.MOVE_BY, ast.MotionKind.APPROACH, ast.MotionKind.DEPART,
             ast.MotionKind.MOVE_THROUGH, ast.MotionKind.MOVE_ARC)


@dataclass(frozen=True)
class MotionDefaults:
    """What `defaults` set for the Cartesian motions: the limits, the profile and the blend radius [m]."""

    limits: MotionLimits = MotionLimits()
    profile: str = DEFAULT_PROFILE
    blend_m: float = 0.0


def defaults_statement(options, checker: Checker, scope: Scope, current: MotionDefaults) -> MotionDefaults:
    """The defaults after `defaults OPTIONS`: those given replace the current ones."""
    limits, profile, blend, given = _read(options, checker, scope, ast.MotionKind.MOVE_TO, current)
    return MotionDefaults(limits, profile, blend)


def motion_options(options, checker: Checker, scope: Scope, kind: ast.MotionKind,
                   defaults: MotionDefaults) -> tuple[MotionLimits, str, float]:
    """(limits, profile, blend radius [m]) of a motion with `options`, over the program's defaults."""
    if kind is ast.MotionKind.JOINTS:
        defaults = MotionDefaults(profile=defaults.profile)  # the Cartesian limits are not a joint move's
    limits, profile, blend, _ = _read(options, checker, scope, kind, defaults)
    if kind not in BLENDABLE:
        blend = 0.0  # a goal or a joint move ends where it ends: the default blend is not theirs
    return limits, profile, blend


def _read(options, checker: Checker, scope: Scope, kind: ast.MotionKind, defaults: MotionDefaults):
    values: dict[str, float] = {}
    profile, blend, seen = defaults.profile, defaults.blend_m, set()
    joints, goal = kind is ast.MotionKind.JOINTS, kind is ast.MotionKind.GO_TO
    for option in options:
        if option.name in seen:
            raise checker.error(f"`{option.name}` is given twice", option.span)
        seen.add(option.name)
        if option.name == "profile":
            if option.value not in PROFILES:
                raise checker.error(f"unknown profile '{option.value}'", option.span, "use jerk_limited (the default), trapezoidal or smooth")
            if goal:
                raise checker.error("a goal has no profile: it is approached as an attractive pole", option.span)
            profile = PROFILES[option.value]
            continue
        value = checker.eval(option.value, scope)
        match option.name:
            case "speed" if joints:
                values["w_max_rad_s"] = checker.expect_positive(value, U.ANGULAR_SPEED, "a joint move's speed", option.span)
            case "speed":
                values["v_max_m_s"] = checker.expect_positive(value, U.SPEED, "the speed", option.span)
            case "accel" | "jerk" if goal:
                raise checker.error(f"a goal has no {'acceleration' if option.name == 'accel' else 'jerk'} limit: it is approached "
                                    "as an attractive pole", option.span, "limit its speed instead")
            case "turn" if joints:
                raise checker.error("a joint move has one speed, for every joint: `speed`", option.span, "move joints to qn speed 30 deg/s")
            case "accel" if joints:
                values["alpha_max_rad_s2"] = checker.expect_positive(value, U.ANGULAR_ACCELERATION, "the acceleration", option.span)
            case "accel":
                values["a_max_m_s2"] = checker.expect_positive(value, U.ACCELERATION, "the acceleration", option.span)
            case "jerk" if joints:
                values["j_max_rad_s3"] = checker.expect_positive(value, U.ANGULAR_JERK, "a joint move's jerk", option.span)
            case "jerk":
                values["j_max_m_s3"] = checker.expect_positive(value, U.JERK, "the jerk", option.span)
            case "turn":
                values["w_max_rad_s"] = checker.expect_positive(value, U.ANGULAR_SPEED, "the turning speed", option.span)
            case "blend":
                if goal or joints:
                    what = "a goal is approached as an attractive pole, with no path" if goal else "a joint move"
                    raise checker.error(f"`blend` hands a path over to the next motion: {what} has none to round",
                                        option.span, "blend the Cartesian motions: move, move through, move arc, approach, depart")
                blend = checker.expect_dim(value, U.LENGTH, "`blend`", option.span)
                if blend < 0:
                    raise checker.error("`blend` must not be negative", option.span, "blend 0 mm: stop at the end, as without blend")
    return replace(defaults.limits, **values), profile, blend, seen
