"""Motion setpoints: what the servo tracks, as plain values.

The language compiles motion statements into these; the controller reads
them. Poses are world-frame T_world_tool of the operational point.

- `CartesianSample`: one instant: x_d, R_d, velocity and acceleration [v; w].
- `StraightLine`: a straight path for the position and a constant-axis
  rotation (slerp) for the orientation, under a shared time scaling.
- `CartesianTable`: a sampled trajectory (any reference, e.g. the image of a
  joint path).
- `HoldPose`: stay at a pose.
- `GoalAttraction`: the pose is an attractive pole; the servo computes the
  desired velocity from the current error (Khatib's velocity saturation).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.rotations import exp_so3_many, log_so3
from cosmos_lang.setpoints.profiles import Profile, TimeScaling


@dataclass(frozen=True, eq=False)
class CartesianSample:
    """The desired state of the operational point at one instant (world frame)."""

    position_m: np.ndarray  # (3,) x_d
    rotation: np.ndarray  # (3, 3) R_world_desired
    velocity: np.ndarray  # (6,) [v [m/s]; w [rad/s]]
    acceleration: np.ndarray  # (6,) [a [m/s^2]; alpha [rad/s^2]]

    @classmethod
    def at_rest(cls, pose: Pose) -> CartesianSample:
        return cls(pose.position, pose.rotation, np.zeros(6), np.zeros(6))


@dataclass(frozen=True, eq=False)
class CartesianTable:
    """A sampled trajectory: row k holds the sample at `times_s[k]`; held at the last row afterwards."""

    times_s: np.ndarray  # (n,) increasing
    positions_m: np.ndarray  # (n, 3)
    rotations: np.ndarray  # (n, 3, 3)
    velocities: np.ndarray  # (n, 6)
    accelerations: np.ndarray  # (n, 6)

    @property
    def duration_s(self) -> float:
        return float(self.times_s[-1] - self.times_s[0])

    def index(self, t_s: float) -> int:
        """Row in effect at time `t_s` (the last one at or before it)."""
        k = int(np.searchsorted(self.times_s, t_s, side="right")) - 1
        return min(max(k, 0), len(self.times_s) - 1)

    def sample(self, t_s: float) -> CartesianSample:
        k = self.index(t_s)
        at_end = t_s > self.times_s[-1]
        zero = np.zeros(6)
        return CartesianSample(
            self.positions_m[k],
            self.rotations[k],
            zero if at_end else self.velocities[k],
            zero if at_end else self.accelerations[k],
        )


@dataclass(frozen=True)
class MotionLimits:
    """Limits of a Cartesian move: linear [m/s, m/s^2, m/s^3] and angular [rad/s, rad/s^2, rad/s^3].

    A joint move reads the angular ones per joint. The jerk limits bound the
    rate of change of the acceleration (profile "jerk_limited" and paths).
    Their defaults reach the acceleration limit in 25 ms (linear) and 50 ms
    (angular): on the PUMA at qn the feedforward torque of 1 m/s^2 at the
    tool is up to 6.3 % of a joint's limit (joint 1) and that of 1 rad/s^2 of
    every joint 4.4 %, so the torque changes per 1 ms tick by at most 0.25 %
    (40 m/s^3) and 0.35 % (80 rad/s^3, joint move) of the limit: a quarter
    to a third of the 1 % per tick that is the mark of a smooth setpoint.
    """

    v_max_m_s: float = 0.25
    a_max_m_s2: float = 1.0
    w_max_rad_s: float = 1.0
    alpha_max_rad_s2: float = 4.0
    j_max_m_s3: float = 40.0
    j_max_rad_s3: float = 80.0

    def __post_init__(self) -> None:
        for name in ("v_max_m_s", "a_max_m_s2", "w_max_rad_s", "alpha_max_rad_s2", "j_max_m_s3", "j_max_rad_s3"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")


@dataclass(frozen=True)
class StraightLine:
    """Move from `start` to `goal`: straight line in position, one fixed axis in orientation."""

    start: Pose
    goal: Pose
    limits: MotionLimits = MotionLimits()
    profile: Profile = Profile.TRAPEZOIDAL
    timing: TimeScaling = field(init=False, repr=False)

    def __post_init__(self) -> None:
        distance_m, angle_rad = self._extent()
        # One scaling s(t) for both: the slower of the two parts sets the pace.
        candidates_sd = [np.inf]
        candidates_sdd = [np.inf]
        candidates_sddd = [np.inf]
        if distance_m > 0:
            candidates_sd.append(self.limits.v_max_m_s / distance_m)
            candidates_sdd.append(self.limits.a_max_m_s2 / distance_m)
            candidates_sddd.append(self.limits.j_max_m_s3 / distance_m)
        if angle_rad > 0:
            candidates_sd.append(self.limits.w_max_rad_s / angle_rad)
            candidates_sdd.append(self.limits.alpha_max_rad_s2 / angle_rad)
            candidates_sddd.append(self.limits.j_max_rad_s3 / angle_rad)
        sd_max, sdd_max, sddd_max = min(candidates_sd), min(candidates_sdd), min(candidates_sddd)
        if not np.isfinite(sd_max):  # start == goal: a zero-length move
            timing = TimeScaling(self.profile, 0.0, 1.0, 1.0)
        else:
            timing = TimeScaling.fit(self.profile, sd_max, sdd_max, sddd_max)
        object.__setattr__(self, "timing", timing)

    def _extent(self) -> tuple[float, float]:
        return float(np.linalg.norm(self.goal.position - self.start.position)), float(np.linalg.norm(self._rotvec()))

    def _rotvec(self) -> np.ndarray:
        """The rotation from start to goal as a world-frame rotation vector (shortest way)."""
        return log_so3(self.goal.rotation @ self.start.rotation.T)

    @property
    def duration_s(self) -> float:
        return self.timing.duration_s

    def tabulate(self, times_s: np.ndarray) -> CartesianTable:
        """Samples at `times_s` (relative to the start of the move)."""
        times = np.asarray(times_s, dtype=float)
        if self.duration_s == 0.0:
            s = np.ones_like(times)
            sd = sdd = np.zeros_like(times)
        else:
            s, sd, sdd = self.timing.evaluate(times)
        return self.along(times, s, sd, sdd)

    def jerk_limit(self) -> float:
        """The bound on the third derivative of s [1/s^3]: the slower of the position's and the rotation's."""
        distance_m, angle_rad = self._extent()
        return min(self.limits.j_max_m_s3 / distance_m if distance_m > 0 else np.inf,
                   self.limits.j_max_rad_s3 / angle_rad if angle_rad > 0 else np.inf)

    def along(self, times, s, sd, sdd) -> CartesianTable:
        """The line's samples for a path parameter s(t) and its rates (any timing of this line)."""
        dp = self.goal.position - self.start.position
        w = self._rotvec()
        rotations = exp_so3_many(np.outer(s, w)) @ self.start.rotation
        return CartesianTable(
            times_s=times,
            positions_m=self.start.position + np.outer(s, dp),
            rotations=rotations,
            velocities=np.hstack([np.outer(sd, dp), np.outer(sd, w)]),
            accelerations=np.hstack([np.outer(sdd, dp), np.outer(sdd, w)]),
        )

    def sample(self, t_s: float) -> CartesianSample:
        table = self.tabulate(np.array([t_s]))
        return CartesianSample(table.positions_m[0], table.rotations[0], table.velocities[0], table.accelerations[0])


@dataclass(frozen=True)
class HoldPose:
    pose: Pose

    def sample(self, t_s: float) -> CartesianSample:
        return CartesianSample.at_rest(self.pose)


@dataclass(frozen=True)
class GoalAttraction:
    """The goal is an attractive pole: x_d_d = (kp/kv)(x_goal - x), its norm clipped at v_max.

    Khatib's velocity saturation: far from the goal the end effector moves at
    most at `v_max_m_s` (and `w_max_rad_s`), near it the motion is the
    critically damped approach of the gains.
    """

    goal: Pose
    v_max_m_s: float = 0.25
    w_max_rad_s: float = 1.0

    def __post_init__(self) -> None:
        if not (self.v_max_m_s > 0 and self.w_max_rad_s > 0):
            raise ValueError("goal attraction needs v_max > 0 and w_max > 0")

    def sample(self, t_s: float) -> CartesianSample:
        return CartesianSample.at_rest(self.goal)
