"""Jerk-limited 1-D time scaling: s(t) and its three derivatives, from ruckig.

Ruckig (Berscheid and Kroeger, RSS 2021) computes the time-optimal motion of
one coordinate from any state (s, s', s'') to any target state within
|s'| <= v_max, |s''| <= a_max, |s'''| <= j_max, or to a target velocity
(its velocity interface, used for stops). Its answer is a sequence of phases
of constant jerk; `JerkProfile` keeps them as a table, so that a profile can be
evaluated at any time without ruckig, chained with others, and cut short:

    profile = state_to_state(AxisState(0, 0, 0), AxisState(0.3, 0, 0), 0.1, 1.0, 40.0)
    s, sd, sdd, sddd = profile.at(0.5)
    stop = stop_from(profile.state(1.0), 1.0, 40.0)   # rest as soon as the limits allow

Units are those of s: metres for a path's arclength, 1 for a normalized move.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np
import ruckig

_OTG = ruckig.Ruckig(1)  # offline use: no control cycle; one instance serves every call


@dataclass(frozen=True)
class AxisState:
    """The state of one coordinate: position, velocity, acceleration."""

    position: float = 0.0
    velocity: float = 0.0
    acceleration: float = 0.0


@dataclass(frozen=True, eq=False)
class JerkProfile:
    """s(t) on [0, duration_s] as phases of constant jerk: phase k starts at `t0_s[k]` in state (s0, v0, a0).

    Before 0 the profile holds its start state; after `duration_s` it goes on
    at its final velocity with no acceleration (at rest if it ends at rest).
    """

    t0_s: tuple[float, ...]
    s0: tuple[float, ...]
    v0: tuple[float, ...]
    a0: tuple[float, ...]
    jerk: tuple[float, ...]
    duration_s: float
    final: AxisState

    @classmethod
    def constant(cls, state: AxisState, duration_s: float = 0.0) -> JerkProfile:
        """Cruise at the state's velocity (its acceleration is dropped) for `duration_s`."""
        s1 = state.position + state.velocity * duration_s
        return cls((0.0,), (state.position,), (state.velocity,), (0.0,), (0.0,), float(duration_s), AxisState(s1, state.velocity, 0.0))

    def _phase(self, t: float) -> int:
        return max(bisect.bisect_right(self.t0_s, t) - 1, 0)

    def at(self, t_s: float) -> tuple[float, float, float, float]:
        """(s, s', s'', s''') at time `t_s`."""
        if t_s >= self.duration_s:
            f = self.final
            return f.position + f.velocity * (t_s - self.duration_s), f.velocity, 0.0, 0.0
        k = self._phase(t_s)
        dt = max(t_s - self.t0_s[k], 0.0)
        v, a, j = self.v0[k], self.a0[k], self.jerk[k]
        return (
            self.s0[k] + dt * (v + dt * (0.5 * a + dt * j / 6.0)),
            v + dt * (a + 0.5 * dt * j),
            a + dt * j,
            j if t_s >= 0.0 else 0.0,
        )

    def state(self, t_s: float) -> AxisState:
        s, v, a, _ = self.at(t_s)
        return AxisState(s, v, a)

    def evaluate(self, times_s) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(s, s', s'', s''') at each of `times_s` (an array)."""
        t = np.asarray(times_s, dtype=float)
        t0 = np.asarray(self.t0_s)
        k = np.clip(np.searchsorted(t0, t, side="right") - 1, 0, len(t0) - 1)
        dt = np.maximum(t - t0[k], 0.0)
        v, a, j = np.asarray(self.v0)[k], np.asarray(self.a0)[k], np.asarray(self.jerk)[k]
        s = np.asarray(self.s0)[k] + dt * (v + dt * (0.5 * a + dt * j / 6.0))
        sd, sdd, sddd = v + dt * (a + 0.5 * dt * j), a + dt * j, np.where(t >= 0.0, j, 0.0)
        after = t >= self.duration_s
        f = self.final
        s = np.where(after, f.position + f.velocity * (t - self.duration_s), s)
        return s, np.where(after, f.velocity, sd), np.where(after, 0.0, sdd), np.where(after, 0.0, sddd)

    def then(self, other: JerkProfile) -> JerkProfile:
        """This profile followed by `other` (whose time 0 is this one's end)."""
        T = self.duration_s
        keep = [k for k, t in enumerate(self.t0_s) if t < T or k == 0]
        shifted = tuple(T + t for t in other.t0_s)
        if self.duration_s == 0.0:  # nothing of this one is ever in effect
            keep, shifted = [], other.t0_s
        return JerkProfile(
            tuple(self.t0_s[k] for k in keep) + shifted,
            tuple(self.s0[k] for k in keep) + other.s0,
            tuple(self.v0[k] for k in keep) + other.v0,
            tuple(self.a0[k] for k in keep) + other.a0,
            tuple(self.jerk[k] for k in keep) + other.jerk,
            T + other.duration_s,
            other.final,
        )

    def until(self, t_s: float) -> JerkProfile:
        """The profile cut at `t_s`: it ends in the state it has then."""
        t_s = min(max(t_s, 0.0), self.duration_s)
        keep = [k for k, t in enumerate(self.t0_s) if t < t_s or k == 0]
        pick = lambda values: tuple(values[k] for k in keep)  # noqa: E731
        return JerkProfile(pick(self.t0_s), pick(self.s0), pick(self.v0), pick(self.a0), pick(self.jerk), t_s, self.state(t_s))

    def min_velocity(self) -> float:
        """The lowest s' over the profile (at a phase boundary or where s'' crosses 0 inside a phase)."""
        lowest = min(min(self.v0), self.final.velocity)
        ends = self.t0_s[1:] + (self.duration_s,)
        for t0, t1, v, a, j in zip(self.t0_s, ends, self.v0, self.a0, self.jerk):
            if j != 0.0 and 0.0 < -a / j < t1 - t0:
                lowest = min(lowest, v - 0.5 * a * a / j)
        return lowest


def _from_ruckig(start: AxisState, trajectory: ruckig.Trajectory) -> JerkProfile:
    """The phases of a 1-DoF ruckig trajectory: its brake pre-phases, the 7 phases of its profile, its post-phases."""
    profile = trajectory.profiles[0][0]
    durations = list(profile.brake.t) + list(profile.t) + list(profile.accel.t)
    jerks = list(profile.brake.j) + list(profile.j) + list(profile.accel.j)
    t0, s0, v0, a0, jerk = [], [], [], [], []
    t = 0.0
    for dt, j in zip(durations, jerks):
        if dt <= 0.0:
            continue
        s, v, a = (x[0] for x in trajectory.at_time(t)) if t > 0.0 else (start.position, start.velocity, start.acceleration)
        t0.append(t), s0.append(s), v0.append(v), a0.append(a), jerk.append(j)
        t += dt
    T = float(trajectory.duration)
    final = AxisState(*(x[0] for x in trajectory.at_time(T)))
    if not t0:  # already there
        return JerkProfile.constant(start)
    return JerkProfile(tuple(t0), tuple(s0), tuple(v0), tuple(a0), tuple(jerk), T, final)


def _check(name: str, value: float) -> float:
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


def _solve(start: AxisState, target: AxisState, v_max: float, a_max: float, j_max: float, velocity_interface: bool) -> JerkProfile:
    inp = ruckig.InputParameter(1)
    if velocity_interface:
        inp.control_interface = ruckig.ControlInterface.Velocity
    inp.current_position = [start.position]
    inp.current_velocity = [start.velocity]
    inp.current_acceleration = [start.acceleration]
    inp.target_position = [target.position]
    inp.target_velocity = [target.velocity]
    inp.target_acceleration = [target.acceleration]
    inp.max_velocity = [_check("v_max", v_max)]
    inp.max_acceleration = [_check("a_max", a_max)]
    inp.max_jerk = [_check("j_max", j_max)]
    trajectory = ruckig.Trajectory(1)
    try:
        result = _OTG.calculate(inp, trajectory)
    except ruckig.RuckigError as error:  # e.g. a target velocity beyond v_max
        # ruckig 0.19 fails on some exact boundary cases (found by hypothesis: 0 -> 1 at v 1, a 0.5 + 1 ulp,
        # j the same, where the cruise phase has zero length); limits a hair lower (1e-9) solve them
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = ([x * (1.0 - 1e-9)] for x in (v_max, a_max, j_max))
        try:
            result = _OTG.calculate(inp, trajectory)
        except ruckig.RuckigError:
            raise ValueError(f"no jerk-limited trajectory from {start} to {target}: {str(error).strip()}") from None
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise ValueError(f"no jerk-limited trajectory from {start} to {target} ({result})")
    profile = _from_ruckig(start, trajectory)
    # ruckig reaches the target up to rounding (1e-16): end exactly there, so that a profile held after its end is
    # at the target (and at rest, for a stop)
    end = profile.final.position if velocity_interface else target.position
    return JerkProfile(*(getattr(profile, f) for f in ("t0_s", "s0", "v0", "a0", "jerk", "duration_s")), AxisState(end, target.velocity, target.acceleration))


def state_to_state(start: AxisState, target: AxisState, v_max: float, a_max: float, j_max: float) -> JerkProfile:
    """The time-optimal profile from `start` to `target` within the limits (ruckig's position interface)."""
    return _solve(start, target, v_max, a_max, j_max, velocity_interface=False)


def stop_from(start: AxisState, a_max: float, j_max: float) -> JerkProfile:
    """The quickest stop from `start` to rest within the limits; its distance is `final.position - start.position`."""
    v_bound = max(abs(start.velocity), 1e-9)  # unused by the velocity interface, but ruckig wants it > 0
    return _solve(start, AxisState(0.0, 0.0, 0.0), v_bound, a_max, j_max, velocity_interface=True)


def rest_to_rest(distance: float, v_max: float, a_max: float, j_max: float) -> JerkProfile:
    """From rest at 0 to rest at `distance`, time-optimal within the limits."""
    return state_to_state(AxisState(), AxisState(float(distance)), v_max, a_max, j_max)


def speed_change_distance(v_from: float, v_to: float, a_max: float, j_max: float) -> float:
    """The distance the quickest change of speed from `v_from` to `v_to` takes, from and to zero acceleration.

    Its acceleration is a trapezoid (a triangle for small changes), symmetric
    in time, so the mean speed is the mean of the two.
    """
    dv = abs(v_to - v_from)
    duration = dv / a_max + a_max / j_max if dv >= a_max * a_max / j_max else 2.0 * math.sqrt(dv / j_max)
    return 0.5 * (v_from + v_to) * duration
