"""Obstacles for real-time avoidance (Khatib 1987, section 10), as values.

An obstacle is a composition of primitives (box, cylinder, cone, sphere;
`cosmos_lang.geometry.shapes`) in its own frame, a pose in the world that may
move with time, and the parameters of its FIRAS potential (eq. 47):

    V(rho) = eta (1/rho^2 - 1/rho0^2)^2   for rho < rho0,   0 beyond,

rho the distance from a link's surface to the obstacle's surface [m], rho0 the
influence distance [m], eta the gain [J m^4]. Its force -dV/drho pushes the
link's closest point along the normal away from the obstacle.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.rotations import exp_so3, log_so3
from cosmos_lang.geometry.shapes import PlacedShape


@dataclass(frozen=True)
class ConstantVelocity:
    """Pose(t) = the start pose moved by v t and turned by w t (world axes)."""

    velocity_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    angular_rad_s: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def pose(self, start: Pose, t_s: float) -> tuple[Pose, np.ndarray]:
        """(pose, twist [v; w]) at time `t_s`."""
        twist = np.concatenate([self.velocity_m_s, self.angular_rad_s])
        if not any(self.angular_rad_s):  # a translation only (the usual case, and every tick: keep it cheap)
            p = start.position_m
            v = self.velocity_m_s
            return Pose((p[0] + v[0] * t_s, p[1] + v[1] * t_s, p[2] + v[2] * t_s), start.quat_wxyz), twist
        T = start.matrix()
        T[:3, :3] = exp_so3(np.asarray(self.angular_rad_s) * t_s) @ T[:3, :3]
        T[:3, 3] += np.asarray(self.velocity_m_s) * t_s
        return Pose.from_matrix(T), twist


@dataclass(frozen=True)
class Waypoints:
    """Through `poses` at `times_s` (linear in position, constant-axis in rotation), held after the last."""

    times_s: tuple[float, ...]
    poses: tuple[Pose, ...]

    def __post_init__(self) -> None:
        if len(self.times_s) != len(self.poses) or len(self.times_s) < 2:
            raise ValueError("waypoints need at least two times and as many poses")
        if np.any(np.diff(self.times_s) <= 0):
            raise ValueError("waypoint times must increase")

    def pose(self, start: Pose, t_s: float) -> tuple[Pose, np.ndarray]:
        times = self.times_s
        if t_s <= times[0] or t_s >= times[-1]:
            return (self.poses[0] if t_s <= times[0] else self.poses[-1]), np.zeros(6)
        k = int(np.searchsorted(times, t_s, side="right")) - 1
        a, b, span = self.poses[k], self.poses[k + 1], times[k + 1] - times[k]
        s = (t_s - times[k]) / span
        w = log_so3(b.rotation @ a.rotation.T)
        T = np.eye(4)
        T[:3, :3] = exp_so3(w * s) @ a.rotation
        T[:3, 3] = a.position + s * (b.position - a.position)
        return Pose.from_matrix(T), np.concatenate([(b.position - a.position) / span, w / span])


Motion = ConstantVelocity | Waypoints


@dataclass(frozen=True)
class Obstacle:
    """Primitives (in the obstacle's frame) at `pose`, repelling the arm within `rho0_m`."""

    name: str
    parts: tuple[PlacedShape, ...]
    pose: Pose = field(default_factory=Pose)
    rho0_m: float = 0.1
    eta: float = 4.2e-8  # [J m^4]: 50 N at 2 cm from the surface with rho0 = 0.1 m (eta_for(50, 0.02, 0.1))
    motion: Motion | None = None

    def __post_init__(self) -> None:
        if not self.parts:
            raise ValueError(f"obstacle {self.name!r} has no primitives")
        if not (self.rho0_m > 0 and self.eta >= 0):
            raise ValueError(f"obstacle {self.name!r}: rho0 must be > 0 and eta >= 0")

    @property
    def moving(self) -> bool:
        return self.motion is not None

    def pose_at(self, t_s: float) -> tuple[Pose, np.ndarray]:
        """(pose, twist [v; w] world) of the obstacle's frame at time `t_s`."""
        if self.motion is None:
            return self.pose, np.zeros(6)
        return self.motion.pose(self.pose, t_s)


def firas_force(rho_m: float, rho0_m: float, eta: float) -> float:
    """-dV/drho of eq. (47): 4 eta / rho^3 (1/rho^2 - 1/rho0^2) inside rho0, else 0 [N]."""
    if rho_m >= rho0_m:
        return 0.0
    return 4.0 * eta / rho_m**3 * (1.0 / rho_m**2 - 1.0 / rho0_m**2)


def eta_for(force_N: float, at_m: float, rho0_m: float) -> float:
    """The gain that makes the FIRAS force `force_N` at distance `at_m` (< rho0)."""
    if not 0 < at_m < rho0_m:
        raise ValueError("the reference distance must lie inside the influence distance")
    return force_N / firas_force(at_m, rho0_m, 1.0)
