"""Time scalings s(t) from 0 to 1 under velocity, acceleration (and jerk) limits.

A straight-line move runs its path parameter s through one of these, so the
whole move shares one timing: x(t) = x0 + s(t) (x1 - x0).

- trapezoidal: phases of constant acceleration; the acceleration steps.
- minimum_jerk: the quintic 10 u^3 - 15 u^4 + 6 u^5; smooth, not time-optimal.
- jerk_limited: the time-optimal profile that also keeps the jerk within
  sddd_max (ruckig, `setpoints.jerk_limited`): the acceleration is
  continuous and ramps at most at the jerk limit.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from cosmos_lang.setpoints.jerk_limited import JerkProfile, rest_to_rest


class Profile(StrEnum):
    """The shape of a time scaling (equal to its name, as plans and recordings write it)."""

    TRAPEZOIDAL = "trapezoidal"  # constant acceleration, cruise, constant deceleration
    MINIMUM_JERK = "minimum_jerk"  # the quintic 10 u^3 - 15 u^4 + 6 u^5: zero acceleration at both ends
    JERK_LIMITED = "jerk_limited"  # the fastest within velocity, acceleration and jerk limits (ruckig)


PROFILES = tuple(p.value for p in Profile)


@dataclass(frozen=True)
class TimeScaling:
    """s(t) on [0, duration_s]; `sd_max` [1/s] and `sdd_max` [1/s^2] are the limits it was built for."""

    kind: Profile
    duration_s: float
    sd_max: float
    sdd_max: float
    t_accel_s: float = 0.0  # trapezoidal: length of the acceleration (and deceleration) phase
    sddd_max: float = np.inf  # [1/s^3] jerk_limited: the jerk limit it was built for
    jerk: JerkProfile | None = None  # jerk_limited: the profile itself

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", Profile(self.kind))

    @classmethod
    def fit(cls, kind: str, sd_max: float, sdd_max: float, sddd_max: float | None = None) -> TimeScaling:
        """The fastest scaling of `kind` within the limits of s', s'' (and s''' for jerk_limited)."""
        if kind not in PROFILES:
            raise ValueError(f"unknown profile {kind!r}; use one of {', '.join(PROFILES)}")
        if not (sd_max > 0 and sdd_max > 0):
            raise ValueError("velocity and acceleration limits must be > 0")
        if kind == Profile.JERK_LIMITED:
            if sddd_max is None or not sddd_max > 0:
                raise ValueError("a jerk-limited profile needs a jerk limit > 0")
            profile = rest_to_rest(1.0, sd_max, sdd_max, sddd_max)
            return cls(kind, profile.duration_s, sd_max, sdd_max, sddd_max=sddd_max, jerk=profile)
        if kind == Profile.MINIMUM_JERK:
            # s = 10 u^3 - 15 u^4 + 6 u^5: peak s' = 15 / (8 T), peak s'' = 10 / (sqrt(3) T^2).
            T = max(15.0 / (8.0 * sd_max), np.sqrt(10.0 / (np.sqrt(3.0) * sdd_max)))
            return cls(kind, float(T), sd_max, sdd_max)
        t_a = sd_max / sdd_max
        if sdd_max * t_a * t_a >= 1.0:  # triangle: the cruise speed is never reached
            t_a = float(np.sqrt(1.0 / sdd_max))
            return cls(kind, 2.0 * t_a, sdd_max * t_a, sdd_max, t_a)
        return cls(kind, t_a + 1.0 / sd_max, sd_max, sdd_max, t_a)

    def evaluate(self, t_s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, s', s'') at times `t_s` (scalar or array); held at the ends outside [0, duration]."""
        t = np.clip(np.asarray(t_s, dtype=float), 0.0, self.duration_s)
        if self.kind is Profile.JERK_LIMITED:
            if self.jerk is None:  # a zero-length move
                return np.ones_like(t), np.zeros_like(t), np.zeros_like(t)
            s, sd, sdd, _ = self.jerk.evaluate(t)
            return np.where(t >= self.duration_s, 1.0, s), sd, sdd  # exactly 1 at the end, not 1 - 1e-16
        if self.kind is Profile.MINIMUM_JERK:
            T = self.duration_s
            u = t / T
            s = u**3 * (10.0 - 15.0 * u + 6.0 * u * u)
            sd = 30.0 * u * u * (1.0 - u) ** 2 / T
            sdd = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / T**2
            return s, sd, sdd
        a, t_a, T = self.sdd_max, self.t_accel_s, self.duration_s
        v = a * t_a  # cruise rate
        t_dec = T - t_a
        accel, decel = t < t_a, t > t_dec
        s = np.where(accel, 0.5 * a * t * t, np.where(decel, 1.0 - 0.5 * a * (T - t) ** 2, 0.5 * a * t_a * t_a + v * (t - t_a)))
        sd = np.where(accel, a * t, np.where(decel, a * (T - t), v))
        sdd = np.where(accel, a, np.where(decel, -a, 0.0))
        # Outside the move nothing moves, even at the clipped end points.
        outside = (np.asarray(t_s) < 0.0) | (np.asarray(t_s) > T)
        return s, np.where(outside, 0.0, sd), np.where(outside, 0.0, sdd)
