"""A path motion: a `Path` and one jerk-limited time scaling s(t) along it; the setpoint the servo tracks.

    motion = PathMotion.plan(path_through(start, corners, blend_m=0.005), MotionLimits(v_max_m_s=0.1))
    sample = motion.sample(t)                      # CartesianSample, world frame, like StraightLine's
    table = motion.tabulate(np.arange(0, motion.duration_s, 1e-3))
    stop = motion.stop_at(t)                       # decelerate to rest along the path from where it is at t
    stop.motion.sample(t + ...), stop.distance_m

The velocity and acceleration are the chain rule of the path's arclength
derivatives and s(t) (`setpoints.path_timing`): v = X' s_dot and
a = X'' s_dot^2 + X' s_ddot, linear and angular alike.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from cosmos_lang.setpoints.jerk_limited import AxisState, JerkProfile, stop_from
from cosmos_lang.setpoints.motion import CartesianSample, CartesianTable, MotionLimits
from cosmos_lang.setpoints.path import Path
from cosmos_lang.setpoints.path_timing import PathTerms, plan_timing

_TOL = 1e-6  # relative slack of the limit check of a stop
_STOP_SHARES = (1.0, 0.7, 0.5, 0.35, 0.25, 0.18, 0.12, 0.08)  # of a_max and j_max, tried in turn for a stop
_STOP_BEGINS = 40  # later phases of the planned timing a stop may begin at, when none can begin at once


@dataclass(frozen=True)
class Peaks:
    """The largest norms of a motion's setpoint: linear [m/s, m/s^2, m/s^3] and angular [rad/s, rad/s^2, rad/s^3]."""

    speed_m_s: float
    accel_m_s2: float
    jerk_m_s3: float
    rate_rad_s: float
    alpha_rad_s2: float
    jerk_rad_s3: float

    def within(self, limits: MotionLimits, rel: float = _TOL) -> bool:
        bounds = (limits.v_max_m_s, limits.a_max_m_s2, limits.j_max_m_s3, limits.w_max_rad_s, limits.alpha_max_rad_s2, limits.j_max_rad_s3)
        values = (self.speed_m_s, self.accel_m_s2, self.jerk_m_s3, self.rate_rad_s, self.alpha_rad_s2, self.jerk_rad_s3)
        return all(v <= b * (1.0 + rel) + 1e-12 for v, b in zip(values, bounds))


@dataclass(frozen=True, eq=False)
class PathMotion:
    path: Path
    limits: MotionLimits
    timing: JerkProfile  # s(t) [m]
    terms: PathTerms = field(repr=False)

    @classmethod
    def plan(
        cls, path: Path, limits: MotionLimits = MotionLimits(), start_speed_m_s: float = 0.0, start_accel_m_s2: float = 0.0,
        leg_speeds_m_s: Sequence[float] | None = None,
    ) -> PathMotion:
        """The fastest motion along `path` within `limits`, from the given speed along the path (default rest) to rest.

        `leg_speeds_m_s`: a speed limit per leg (at most `limits.v_max_m_s`), for a chain of motions
        at different speeds; the speed changes before a slower leg's corner and after a faster one's.
        """
        terms = PathTerms.of(path, leg_speeds_m_s)
        return cls(path, limits, plan_timing(path, limits, AxisState(0.0, start_speed_m_s, start_accel_m_s2), terms), terms)

    @property
    def duration_s(self) -> float:
        return self.timing.duration_s

    @property
    def length_m(self) -> float:
        return self.path.length_m

    def progress(self, t_s: float) -> AxisState:
        """(s, s_dot, s_ddot) along the path at time `t_s`."""
        return self.timing.state(t_s)

    def _kinematics(self, times_s: np.ndarray):
        s, sd, sdd, sddd = self.timing.evaluate(times_s)
        g = self.path.geometry(s)
        sd2 = (sd * sd)[:, None]
        velocity = np.hstack([g.tangent * sd[:, None], g.omega * sd[:, None]])
        acceleration = np.hstack([g.curvature * sd2 + g.tangent * sdd[:, None], g.omega_rate * sd2 + g.omega * sdd[:, None]])
        return g, velocity, acceleration

    def tabulate(self, times_s) -> CartesianTable:
        """Samples at `times_s` (from the start of the motion); at rest at the end afterwards."""
        times = np.asarray(times_s, dtype=float)
        g, velocity, acceleration = self._kinematics(times)
        return CartesianTable(times, g.position, g.rotation, velocity, acceleration)

    def sample(self, t_s: float) -> CartesianSample:
        """The setpoint at time `t_s`: the same as a row of `tabulate`, in plain floats (a few microseconds)."""
        s, sd, sdd, _ = self.timing.at(float(t_s))
        (x0, x1, x2), (t0, t1, t2), (k0, k1, k2), R, (w0, w1, w2), (r0, r1, r2) = self.path.frame(s)
        q = sd * sd
        row = np.array(
            (
                x0, x1, x2,
                t0 * sd, t1 * sd, t2 * sd, w0 * sd, w1 * sd, w2 * sd,
                k0 * q + t0 * sdd, k1 * q + t1 * sdd, k2 * q + t2 * sdd, r0 * q + w0 * sdd, r1 * q + w1 * sdd, r2 * q + w2 * sdd,
            )
        )  # fmt: skip
        return CartesianSample(row[0:3], R, row[3:9], row[9:15])

    def nearest(self, position_m) -> tuple[float, float]:
        """(s, distance [m]) of the nominal path point nearest `position_m`: the deviation from the path."""
        return self.path.nearest(position_m)

    def peaks(self, t0_s: float = 0.0, t1_s: float | None = None, step_s: float = 2.5e-4) -> Peaks:
        """The largest setpoint norms over [t0, t1], from the chain rule (jerk included) on a fine time grid."""
        t1 = self.duration_s if t1_s is None else t1_s
        times = np.linspace(t0_s, t1, max(int(np.ceil((t1 - t0_s) / step_s)), 1) + 1)
        s, sd, sdd, sddd = self.timing.evaluate(times)
        g = self.path.geometry(s)
        h = 1e-6  # [m] the angular third derivative by central difference in s
        w3 = (self.path.geometry(s + h).omega_rate - self.path.geometry(s - h).omega_rate) / (2.0 * h)
        c = lambda x: x[:, None]  # noqa: E731
        lin_a = g.curvature * c(sd**2) + g.tangent * c(sdd)
        lin_j = g.curvature_rate * c(sd**3) + 3.0 * g.curvature * c(sd * sdd) + g.tangent * c(sddd)
        ang_a = g.omega_rate * c(sd**2) + g.omega * c(sdd)
        ang_j = w3 * c(sd**3) + 3.0 * g.omega_rate * c(sd * sdd) + g.omega * c(sddd)
        n = lambda x: float(np.linalg.norm(x, axis=1).max())  # noqa: E731
        return Peaks(float(np.abs(sd).max()), n(lin_a), n(lin_j), n(g.omega * c(sd)), n(ang_a), n(ang_j))

    def stop_at(self, t_s: float) -> PathStop:
        """Decelerate to rest along the path from the state at `t_s`, within the limits.

        The brake is ruckig's quickest stop (velocity interface) from the state
        at t_s with the acceleration and jerk limits, or, where the path's own
        terms already take part of them (a curve crossed at its highest speed),
        with a smaller share of them: each candidate is checked on the whole
        6-D setpoint (`peaks`) and the first within the limits is taken. If no
        share works from t_s, the brake begins at the next phase of the planned
        timing (the end of the curve); if none does, the planned motion to the
        path's end is the stop.
        """
        t_s = min(max(float(t_s), 0.0), self.duration_s)
        s_then = self.timing.state(t_s).position
        L, A, J = self.path.length_m, self.limits.a_max_m_s2, self.limits.j_max_m_s3
        begins = [t_s] + [t for t in self.timing.t0_s if t > t_s][:_STOP_BEGINS]
        for t_begin in begins:
            here = self.timing.state(t_begin)
            if here.velocity <= 1e-12 and abs(here.acceleration) <= 1e-12:
                return PathStop(self._with(self.timing.until(t_begin)), t_s, here.position - s_then, t_begin - t_s)
            for share in _STOP_SHARES:
                # never below the deceleration already under way: ruckig would first ease it to the limit
                brake = stop_from(here, max(share * A, min(A, abs(here.acceleration) * (1.0 + 1e-9))), share * J)
                if brake.final.position > L + 1e-9:
                    break
                stopped = self._with(self.timing.until(t_begin).then(brake))
                if stopped.peaks(t_begin, stopped.duration_s).within(self.limits):
                    return PathStop(stopped, t_s, brake.final.position - s_then, stopped.duration_s - t_s)
        return PathStop(self, t_s, L - s_then, self.duration_s - t_s)

    def _with(self, timing: JerkProfile) -> PathMotion:
        return PathMotion(self.path, self.limits, timing, self.terms)


@dataclass(frozen=True, eq=False)
class PathStop:
    """A stop along the path: the stopped motion (same start, same path, at rest after `duration_s` more)."""

    motion: PathMotion
    at_s: float  # [s] when the stop began (motion time)
    distance_m: float  # [m] along the path from there to rest
    duration_s: float  # [s] from there to rest
