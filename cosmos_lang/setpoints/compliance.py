"""Compliance frames and per-axis force/position selection (Khatib 1987, section 9), as values.

A `Compliance` names a frame, fixed in the world or attached to the tool,
and for each of its axes (x, y, z, rx, ry, rz) whether it is position- or
force-controlled:

- position axes keep the motion command, with a per-axis stiffness and damping
  of the unit-mass end effector (stiffness 0 = pure compliance, "setting the
  end-effector stiffness in that direction to zero") and a maximum deviation;
- force axes apply a desired force (or moment) plus a saturated PI loop on the
  force error, with damping and a velocity limit so that the arm does not run
  away when contact is lost.

Sign: forces and moments are those the robot applies to the environment,
in the compliance frame's axes, moments about its origin. Pressing down on a
table with a frame whose z points down is a positive z force.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cosmos_lang.geometry.pose import Pose

AXES = ("x", "y", "z", "rx", "ry", "rz")
INF = float("inf")


def _six(name: str, values, *, nonnegative: bool = True, allow_inf: bool = False) -> tuple[float, ...]:
    array = np.broadcast_to(np.asarray(values, dtype=float), (6,))
    bad = np.isnan(array) | (np.isinf(array) if not allow_inf else np.zeros(6, dtype=bool))
    if nonnegative:
        bad |= array < 0
    if bad.any():
        raise ValueError(f"{name} must be 6 {'non-negative ' if nonnegative else ''}numbers, got {values!r}")
    return tuple(float(v) for v in array)


@dataclass(frozen=True)
class ForceGains:
    """The force loop along force axes (the same for every force axis)."""

    kp: float = 1.0  # proportional gain on the force error [-]
    ki_1_s: float = 30.0  # integral gain [1/s]
    kv_1_s: float = 20.0  # damping per unit mass along force axes [1/s] (section 9: "maintaining the damping")
    pi_limit_N: float = 50.0  # saturation of the PI correction [N, N m]

    def __post_init__(self) -> None:
        for name in ("kp", "ki_1_s", "kv_1_s", "pi_limit_N"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0")


@dataclass(frozen=True)
class Compliance:
    """The selection and its parameters, per axis of the compliance frame."""

    frame: Pose = Pose()  # T_world_frame, or T_tool_frame if attached_to_tool
    attached_to_tool: bool = False
    force_axes: tuple[bool, ...] = (False,) * 6
    wrench_N: tuple[float, ...] = (0.0,) * 6  # desired force [N] / moment [N m] on the force axes
    stiffness_1_s2: tuple[float, ...] | None = None  # per position axis; None: the controller's task gains
    damping_1_s: tuple[float, ...] | None = None  # per position axis; None: the controller's task gains
    max_deviation: tuple[float, ...] = (INF,) * 6  # [m, rad] per position axis
    velocity_limit: tuple[float, ...] = (0.05, 0.05, 0.05, 0.5, 0.5, 0.5)  # [m/s, rad/s] along force axes
    force_gains: ForceGains | None = None  # None: the arm's own ([force_loop] in its file; else ForceGains())
    switch_time_s: float = 0.05  # a changed selection blends over this long (bumpless)
    # Sensed external forces on position axes act on each axis alone (no inertial cross-coupling:
    # a push along x does not move z). Off for plain motion, where nothing external is expected.
    decouple_external: bool = True

    def __post_init__(self) -> None:
        axes = tuple(bool(v) for v in self.force_axes)
        if len(axes) != 6:
            raise ValueError("force_axes needs 6 flags (x y z rx ry rz)")
        object.__setattr__(self, "force_axes", axes)
        object.__setattr__(self, "wrench_N", _six("wrench_N", self.wrench_N, nonnegative=False))
        if self.stiffness_1_s2 is not None:
            object.__setattr__(self, "stiffness_1_s2", _six("stiffness_1_s2", self.stiffness_1_s2))
        if self.damping_1_s is not None:
            object.__setattr__(self, "damping_1_s", _six("damping_1_s", self.damping_1_s))
        object.__setattr__(self, "max_deviation", _six("max_deviation", self.max_deviation, allow_inf=True))
        limits = _six("velocity_limit", self.velocity_limit)
        if any(axis and v <= 0 for axis, v in zip(axes, limits)):
            raise ValueError("every force axis needs a velocity limit > 0")
        object.__setattr__(self, "velocity_limit", limits)
        if not self.switch_time_s > 0:
            raise ValueError("switch_time_s must be > 0")

    @classmethod
    def position(cls) -> Compliance:
        """No force axis: plain motion control in the world frame."""
        return cls(decouple_external=False)

    def describe(self) -> str:
        return " ".join(f"{a}:{'force' if f else 'pos'}" for a, f in zip(AXES, self.force_axes))
