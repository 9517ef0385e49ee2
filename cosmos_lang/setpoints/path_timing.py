"""One jerk-limited time scaling s(t) along a whole path: constant speed where it can, slower where it must.

With X = (x, R) the path and ' = d/ds, the setpoint's velocity, acceleration
and jerk are (linear and angular alike)

    v = X' s_dot,   a = X'' s_dot^2 + X' s_ddot,   j = X''' s_dot^3 + 3 X'' s_dot s_ddot + X' s_dddot.

At constant speed only the first terms remain, so a curve (or a turn of the
tool) at speed v needs |x''| v^2 <= a_max, |x'''| v^3 <= j_max, |w_s| v <= W
and the same for the angular terms. The planner (a lookahead, as in CNC
controllers) runs in three steps:

1. Zones: the stretches where those terms would take more than half of their
   limit at the speed V are crossed at one constant speed, the highest they
   allow with the whole acceleration limit and CURVE_JERK_SHARE of the jerk
   limit. Corners that are not rounded split the path: it stops there.
2. Outside the zones the speed changes; each change (a ramp) gets the share
   of the limits the path's own terms leave it over its stretch. A backward
   and a forward pass lower the zone speeds until every ramp fits its stretch.
3. Each ramp is one ruckig state-to-state profile (zero acceleration at both
   ends), each zone a cruise: the chain is s(t), continuous in position,
   velocity and acceleration, with the jerk within its limit everywhere.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cosmos_lang.setpoints.jerk_limited import AxisState, JerkProfile, speed_change_distance, state_to_state
from cosmos_lang.setpoints.motion import MotionLimits
from cosmos_lang.setpoints.path import CURVE_JERK_SHARE, Path
from cosmos_lang.setpoints.path_pieces import Blend, Line

RAMP_SHARE = 0.5  # outside the zones the path's own terms take at most this share of a limit at full speed
_EPS = 1e-12


def _bound(f: np.ndarray) -> np.ndarray:
    """An upper bound of a sampled smooth function about each sample: see `PathTerms.of`."""
    second = np.zeros_like(f)  # |f[i+1] - 2 f[i] + f[i-1]| ~ h^2 |f''|
    second[1:-1] = np.abs(f[2:] - 2.0 * f[1:-1] + f[:-2])
    around = lambda g: np.maximum.reduce([np.pad(g, 1, mode="edge")[k : k + len(g)] for k in range(3)])  # noqa: E731
    return around(f) + 0.25 * around(second)


@dataclass(frozen=True, eq=False)
class PathTerms:
    """The norms of the path's arclength derivatives on a grid of samples: what each speed costs there."""

    s_m: np.ndarray  # (n,)
    k2: np.ndarray  # |x''| [1/m]
    k3: np.ndarray  # |x'''| [1/m^2]
    w1: np.ndarray  # |w per unit speed| [rad/m]
    w2: np.ndarray  # its rate [rad/m^2]
    w3: np.ndarray  # the rate of that [rad/m^3]
    v_cap_m_s: np.ndarray  # the speed of the leg each sample is on (inf: only the limits' speed)

    @classmethod
    def of(cls, path: Path, leg_speeds_m_s: Sequence[float] | None = None) -> PathTerms:
        """The terms on a grid of each piece (0.25 mm on curves, 1 mm on lines, both ends included).

        Each value is raised to a bound of the function between its grid
        neighbours (their largest value plus a quarter of the largest second
        difference: the most a smooth function can rise between samples h apart
        is h^2 |f''| / 8), so that the limits hold between the samples too.
        `leg_speeds_m_s` (one per leg: the orientation's knots bound them) caps
        each leg's speed; a rounded corner takes the lower of its two legs'.
        """
        norm = lambda v: np.linalg.norm(v, axis=1)  # noqa: E731
        leg_cap = _leg_caps(path, leg_speeds_m_s)
        columns = []
        for start, piece in zip(path.starts_m, path.pieces):
            if isinstance(piece, Blend):  # its table's nodes: equal steps of its parameter, dense where it turns most
                u = piece.u_nodes
            else:
                spacing = 1e-3 if isinstance(piece, Line) else 2.5e-4  # [m]
                u = np.linspace(0.0, piece.length_m, int(np.clip(np.ceil(piece.length_m / spacing), 8, 4000)) + 1)
            _, _, curvature, curvature_rate = piece.geometry(u)
            _, omega, omega_rate = path.orientation.evaluate(start + u)
            values = [norm(curvature), norm(curvature_rate), norm(omega), norm(omega_rate), norm(np.gradient(omega_rate, u, axis=0))]
            cap = min(leg_cap(start), leg_cap(start + piece.length_m)) if isinstance(piece, Blend) else leg_cap(start + 0.5 * piece.length_m)
            columns.append([start + u, *(_bound(v) for v in values), np.full(len(u), cap)])
        return cls(*(np.concatenate(parts) for parts in zip(*columns)))

    def speed_limit(self, limits: MotionLimits, share: float, legs: bool = True) -> np.ndarray:
        """The highest constant speed at each grid point with `share` of each limit (the turn limit W whole).

        `legs=False`: the path's terms alone, without each leg's own speed.
        """
        inv = lambda x: 1.0 / np.maximum(x, _EPS)  # noqa: E731
        jerk_share = min(share, CURVE_JERK_SHARE)
        return np.minimum.reduce(
            [
                np.minimum(limits.v_max_m_s, self.v_cap_m_s) if legs else np.full(len(self.s_m), limits.v_max_m_s),
                limits.w_max_rad_s * inv(self.w1),
                np.sqrt(share * limits.a_max_m_s2 * inv(self.k2)),
                np.sqrt(share * limits.alpha_max_rad_s2 * inv(self.w2)),
                np.cbrt(jerk_share * limits.j_max_m_s3 * inv(self.k3)),
                np.cbrt(jerk_share * limits.j_max_rad_s3 * inv(self.w3)),
            ]
        )

    def ramp_limits(self, i0: int, i1: int, v_top: float, limits: MotionLimits) -> tuple[float, float]:
        """(a, j) for s_ddot and s_dddot over the samples i0..i1 at speeds up to v_top: what the path's terms leave."""
        k2, k3, w1, w2, w3 = (float(x[i0 : i1 + 1].max()) for x in (self.k2, self.k3, self.w1, self.w2, self.w3))
        A, J, Aw, Jw, v = limits.a_max_m_s2, limits.j_max_m_s3, limits.alpha_max_rad_s2, limits.j_max_rad_s3, v_top
        a = np.sqrt(max(A * A - (k2 * v * v) ** 2, 0.0))  # x'' is perpendicular to x'
        if w1 > _EPS:
            a = min(a, (Aw - w2 * v * v) / w1)
        # jerk: s_dddot plus the cross term 3 X'' s_dot s_ddot; give the cross term at most half of what is left
        left, left_w = J - k3 * v**3, Jw - w3 * v**3
        if k2 > _EPS and v > 0.0:
            a = min(a, 0.5 * left / (3.0 * k2 * v))
        if w2 > _EPS and v > 0.0 and w1 > _EPS:
            a = min(a, 0.5 * left_w / (3.0 * w2 * v))
        j = left - 3.0 * k2 * v * a
        if w1 > _EPS:
            j = min(j, (left_w - 3.0 * w2 * v * a) / w1)
        if not (a > 0.0 and j > 0.0):
            raise ValueError("the path leaves no acceleration to change speed with: lower the speed or the turn rate")
        return float(a), float(j)


def _leg_caps(path: Path, leg_speeds_m_s: Sequence[float] | None):
    """s -> the speed of the leg at arclength s (the legs end at the orientation's knots)."""
    if leg_speeds_m_s is None:
        return lambda s: np.inf
    knots = path.orientation.knots_m
    if len(leg_speeds_m_s) != len(knots) - 1:
        raise ValueError(f"{len(leg_speeds_m_s)} leg speeds for a path of {len(knots) - 1} legs")
    speeds = [float(v) for v in leg_speeds_m_s]
    return lambda s: speeds[int(np.clip(np.searchsorted(knots, s, side="right") - 1, 0, len(speeds) - 1))]


@dataclass
class _Station:
    """Where the speed is set: samples begin..end of the terms crossed at `speed` (a point if begin = end)."""

    begin: int
    end: int
    speed: float
    fixed: bool = False  # the ends of a stretch keep their speed


def _stations(terms: PathTerms, lo: float, hi: float, limits: MotionLimits, v_start: float):
    """The stations of the stretch [lo, hi] (from v_start to rest) and the top speed of each ramp between them.

    Each leg's speed is its own (a chain of motions at different speeds): where the cap changes, a
    station on the slower side or the zone of the rounded corner there, so that every ramp lies
    within one leg speed.
    """
    V = limits.v_max_m_s
    # from the first piece's start to the last one's end (at a stop the pieces on either side are sampled there too)
    i0 = int(np.searchsorted(terms.s_m, lo + 1e-12, side="right")) - 1
    i1 = int(np.searchsorted(terms.s_m, hi - 1e-12, side="left"))
    half, full = terms.speed_limit(limits, RAMP_SHARE), terms.speed_limit(limits, 1.0)
    cap = np.minimum(V, terms.v_cap_m_s)
    slow = terms.speed_limit(limits, RAMP_SHARE, legs=False) < V * (1.0 - 1e-9)  # the path's terms bind (not a leg's speed)
    changes = set((np.flatnonzero(cap[i0 + 1 : i1 + 1] != cap[i0:i1]) + i0 + 1).tolist())  # first sample of a new speed
    stations, caps = [_Station(i0, i0, v_start, fixed=True)], {}
    i = i0
    while i <= i1:
        # a change of leg speed away from any zone: a station on the slower side (a zone next to it,
        # a rounded corner, is crossed at the lower speed already: a corner's samples take the lower cap)
        if i in changes and not (slow[i] or slow[i - 1]):
            k = i if cap[i] < cap[i - 1] else i - 1
            stations.append(_Station(k, k, float(min(cap[k], full[k]))))
        if not slow[i]:
            i += 1
            continue
        j = i
        while j + 1 <= i1 and slow[j + 1]:
            j += 1
        a, b = max(i - 1, i0), min(j + 1, i1)  # the zone takes in its neighbours, where the terms are below half
        at_start, at_end = i == i0, j == i1
        if at_start and at_end:  # the whole stretch is one zone: a single ramp up and down within it
            caps[0] = float(half[i0 : i1 + 1].min())
        elif at_start:  # the ramp from the start runs inside the zone: it keeps the ramp share
            caps[0] = float(half[i0 : b + 1].min())
            stations.append(_Station(b, b, caps[0]))
        elif at_end:  # so does the ramp to rest
            stations.append(_Station(a, a, float(half[a : i1 + 1].min())))
            caps[len(stations) - 1] = stations[-1].speed
        else:
            stations.append(_Station(a, b, float(full[a : b + 1].min())))
        i = j + 1
    stations.append(_Station(i1, i1, 0.0, fixed=True))
    tops = []
    for k, (z, nxt) in enumerate(zip(stations, stations[1:])):
        inner = cap[z.end + 1 : nxt.begin]  # the samples a ramp crosses lie within one leg speed
        tops.append(caps.get(k, float(inner.max()) if inner.size else max(cap[z.end], cap[nxt.begin])))
    return stations, tops


def _reach(v_other: float, distance: float, a: float, j: float, v_max: float) -> float:
    """The highest speed (up to v_max) that can change to `v_other`, or be reached from it, within `distance`.

    A millionth of the distance is kept spare: at exactly the shortest distance ruckig's solution is degenerate
    (rounding may leave it only profiles that go back).
    """
    distance = distance * (1.0 - 1e-6)
    if speed_change_distance(v_max, v_other, a, j) <= distance:
        return v_max
    lo, hi = min(v_other, v_max), v_max
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if speed_change_distance(mid, v_other, a, j) <= distance else (lo, mid)
    return lo


def _plan_stretch(terms: PathTerms, lo: float, hi: float, limits: MotionLimits, start: AxisState) -> JerkProfile:
    stations, caps = _stations(terms, lo, hi, limits, start.velocity)
    s = terms.s_m
    ramps = []  # (v_top, a, j, distance) of the ramp after each station
    if start.velocity > caps[0] * (1.0 + 1e-9):  # in a curve (or on a leg) faster than it allows
        raise ValueError(f"the motion starts too fast ({start.velocity:.4g} m/s) for the path it starts on (at most {caps[0]:.4g} m/s)")
    for k, (z, nxt) in enumerate(zip(stations, stations[1:])):
        v_top = max(caps[k], z.speed, nxt.speed)
        ramps.append((v_top, *terms.ramp_limits(z.end, nxt.begin, v_top, limits), float(s[nxt.begin] - s[z.end])))
    for k in range(len(stations) - 2, -1, -1):  # backward: each station can slow down to the next in time
        z, nxt, (v_top, a, j, distance) = stations[k], stations[k + 1], ramps[k]
        cap = _reach(nxt.speed, distance, a, j, v_top)
        if z.fixed and z.speed > cap * (1.0 + 1e-9) + _EPS:
            raise ValueError(f"the motion starts too fast ({z.speed:.4g} m/s) to slow down for the path ahead (at most {cap:.4g} m/s there)")
        z.speed = min(z.speed, cap)
    for k in range(len(stations) - 1):  # forward: each station can be reached from the one before
        z, nxt, (v_top, a, j, distance) = stations[k], stations[k + 1], ramps[k]
        if not nxt.fixed:
            nxt.speed = min(nxt.speed, _reach(z.speed, distance, a, j, v_top))
    pieces = []
    for k, (z, nxt) in enumerate(zip(stations, stations[1:])):
        begin, end = (lo if z is stations[0] else float(s[z.end])), (hi if nxt is stations[-1] else float(s[nxt.begin]))
        here = AxisState(begin, z.speed, start.acceleration if k == 0 else 0.0)
        v_top, a, j, _ = ramps[k]
        if end - begin > _EPS or abs(nxt.speed - z.speed) > _EPS or here.acceleration != 0.0:
            ramp = state_to_state(here, AxisState(end, nxt.speed, 0.0), max(v_top, z.speed, nxt.speed), a, j)
            if ramp.min_velocity() < -1e-9:
                raise ValueError("the motion cannot follow the path from its start state without going back")
            pieces.append(ramp)
        if nxt.end > nxt.begin:
            length = float(s[nxt.end] - s[nxt.begin])
            pieces.append(JerkProfile.constant(AxisState(end, nxt.speed), length / nxt.speed))
    profile = pieces[0] if pieces else JerkProfile.constant(AxisState(lo))
    for piece in pieces[1:]:
        profile = profile.then(piece)
    return profile


def plan_timing(path: Path, limits: MotionLimits, start: AxisState = AxisState(), terms: PathTerms | None = None) -> JerkProfile:
    """s(t) from `start` (at s = 0, at rest or moving forward) to rest at the path's end, stopping at its stops."""
    if start.position != 0.0 or start.velocity < 0.0:
        raise ValueError("a path motion starts at the path's start, at rest or moving forward along it")
    terms = terms if terms is not None else PathTerms.of(path)
    bounds = [0.0, *path.stops_m, path.length_m]
    profile = None
    for k, (lo, hi) in enumerate(zip(bounds, bounds[1:])):
        stretch = _plan_stretch(terms, lo, hi, limits, start if k == 0 else AxisState(lo))
        profile = stretch if profile is None else profile.then(stretch)
    return profile
