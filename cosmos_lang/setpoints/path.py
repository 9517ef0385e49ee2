"""Geometric paths through via points: straight pieces and circular arcs, corners rounded by G2 blends.

A path is built from a start pose and a list of legs:

    path = build_path(start, [LineTo(A, blend_m=0.005), LineTo(B, blend_m=0.005), LineTo(C)])
    path = build_path(start, [ArcTo(via_m, B)])           # the arc from start through via_m to B

The legs are joined end to end. Where two join with a corner and the first
leg has `blend_m` = R > 0, the corner is rounded: the path leaves the first
leg R before the corner and joins the next R after it (less where a leg is
shorter than 2 R: at most half of each), along a quintic that matches
position, tangent and curvature at both cut points, so the curvature (and the
acceleration at constant speed, v^2 kappa n) has no step. Where two legs
already join with the same tangent and curvature (two arcs of one circle),
nothing is rounded. A corner that is not rounded is a point where the motion
stops (`Path.stops_m`). The orientation goes through each leg's target
orientation (at the middle of its blend), as a C2 function of arclength;
an arc's via fixes only the circle, not the orientation.
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.setpoints.motion import MotionLimits
from cosmos_lang.setpoints.orientation import OrientationSpline
from cosmos_lang.setpoints.path_pieces import MIN_LENGTH_M, Arc, Blend, Line, arc_through, curve_geometry

CURVE_JERK_SHARE = 0.7  # a curve at constant speed uses at most this share of j_max: the rest is for a stop in it
MAX_BLENDED_TURN_DEG = 175.0  # a sharper corner (nearly back on itself) is not rounded: the motion stops there
_G1_RAD, _G2_REL = 1e-7, 1e-6  # tangents this close and curvatures this close (relative) need no blend


@dataclass(frozen=True)
class LineTo:
    """A straight leg to `target`; `blend_m` rounds the corner at its end."""

    target: Pose
    blend_m: float = 0.0


@dataclass(frozen=True)
class ArcTo:
    """The circular leg from where the path is, through `via_m`, to `target`; `blend_m` rounds the corner at its end."""

    via_m: tuple[float, float, float]
    target: Pose
    blend_m: float = 0.0


@dataclass(frozen=True, eq=False)
class PathGeometry:
    """A path at n arclengths: x and its arclength derivatives, R, and w per unit speed with its arclength rate."""

    position: np.ndarray  # (n, 3) [m]
    tangent: np.ndarray  # (n, 3) x'
    curvature: np.ndarray  # (n, 3) x'' [1/m]
    curvature_rate: np.ndarray  # (n, 3) x''' [1/m^2]
    rotation: np.ndarray  # (n, 3, 3) R_world_desired
    omega: np.ndarray  # (n, 3) dw/d(s_dot) [rad/m]
    omega_rate: np.ndarray  # (n, 3) its derivative in s [rad/m^2]


@dataclass(frozen=True, eq=False)
class Path:
    pieces: tuple  # Line | Arc | Blend, end to end
    starts_m: np.ndarray  # (len(pieces) + 1,) arclength at the start of each piece, then the length
    orientation: OrientationSpline
    stops_m: tuple[float, ...]  # arclengths of the corners that are not rounded: the motion stops there
    corners_m: tuple[tuple[float, float, float], ...]  # the via points between legs (rounded or not)
    legs: tuple[int, ...] = ()  # the input leg of each interval between orientation knots (a leg that goes nowhere has none)
    _starts: list = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_starts", self.starts_m.tolist())

    @property
    def length_m(self) -> float:
        return float(self.starts_m[-1])

    def geometry(self, s_m) -> PathGeometry:
        """The path at arclengths `s_m` (an array; clamped to [0, length])."""
        s = np.clip(np.atleast_1d(np.asarray(s_m, dtype=float)), 0.0, self.length_m)
        k = np.clip(np.searchsorted(self.starts_m, s, side="right") - 1, 0, len(self.pieces) - 1)
        out = [np.empty((len(s), 3)) for _ in range(4)]
        for i in np.unique(k):
            rows = k == i
            for array, values in zip(out, self.pieces[i].geometry(s[rows] - self.starts_m[i])):
                array[rows] = values
        rotation, omega, omega_rate = self.orientation.evaluate(s)
        return PathGeometry(*out, rotation, omega, omega_rate)

    def frame(self, s_m: float):
        """(x, x', x'', R, w per unit speed, its rate) at one arclength: the per-tick path of `geometry`."""
        s = min(max(float(s_m), 0.0), self.length_m)
        k = min(max(bisect.bisect_right(self._starts, s) - 1, 0), len(self.pieces) - 1)
        x, t, curvature = self.pieces[k].frame(s - self._starts[k])
        return (x, t, curvature, *self.orientation.frame(s))

    def nearest(self, position_m) -> tuple[float, float]:
        """(s, distance): the arclength of the path point nearest `position_m`, and how far it is [m]."""
        p = np.asarray(position_m, dtype=float)
        best = (0.0, np.inf)
        for start, piece in zip(self.starts_m, self.pieces):
            u = piece.nearest(p)
            d = float(np.linalg.norm(piece.geometry(np.array([u]))[0][0] - p))
            if d < best[1]:
                best = (float(start + u), d)
        return best


def _ends(piece):
    """(position, tangent, curvature vector) at the start and at the end of a piece."""
    g = piece.geometry(np.array([0.0, piece.length_m]))
    return (g[0][0], g[1][0], g[2][0]), (g[0][1], g[1][1], g[2][1])


def _cut(piece, u0: float, u1: float):
    return piece.cut(u0, u1) if (u0 > 0.0 or u1 < piece.length_m) else piece


def _blend_speed(coefficients: np.ndarray, limits: MotionLimits) -> float:
    """The constant speed a blend allows: |x''| v^2 <= a_max and |x'''| v^3 <= share j_max."""
    _, _, d2, d3, _ = curve_geometry(coefficients, np.linspace(0.0, 1.0, 129))
    kappa, rate = np.linalg.norm(d2, axis=1).max(), np.linalg.norm(d3, axis=1).max()
    return min(np.sqrt(limits.a_max_m_s2 / max(kappa, 1e-12)), np.cbrt(CURVE_JERK_SHARE * limits.j_max_m_s3 / max(rate, 1e-12)))


def _round(end_in, start_out, cut_in: float, cut_out: float, limits: MotionLimits) -> Blend:
    """The quintic between two cut points whose tangent scale lets the highest speed through (golden section)."""
    (p0, t0, k0), (p1, t1, k1) = end_in, start_out
    speed = lambda ell: _blend_speed(Blend.hermite(p0, t0, k0, p1, t1, k1, ell), limits)  # noqa: E731
    # the tangent scale [m]: about the chord for a gentle corner, up to the cut lengths for a hairpin (the chord -> 0)
    lo, hi, g = 0.2 * float(np.linalg.norm(p1 - p0)), 1.5 * (cut_in + cut_out), (np.sqrt(5.0) - 1.0) / 2.0
    a, b = hi - g * (hi - lo), lo + g * (hi - lo)
    va, vb = speed(a), speed(b)
    for _ in range(14):  # the bracket shrinks to 0.3 % of its width
        if va > vb:
            hi, b, vb = b, a, va
            a = hi - g * (hi - lo)
            va = speed(a)
        else:
            lo, a, va = a, b, vb
            b = lo + g * (hi - lo)
            vb = speed(b)
    return Blend(Blend.hermite(p0, t0, k0, p1, t1, k1, 0.5 * (lo + hi)))


def _legs_to_pieces(start: Pose, legs: Sequence[LineTo | ArcTo]):
    """The raw pieces (no blends) with their leg's target rotation, blend radius and index (a leg that goes nowhere is left out)."""
    pieces, here = [], start.position
    for n, leg in enumerate(legs, 1):
        if not leg.blend_m >= 0.0:
            raise ValueError(f"leg {n}: the blend radius must be >= 0, got {leg.blend_m}")
        to = leg.target.position
        if isinstance(leg, ArcTo):
            piece = arc_through(here, leg.via_m, to)
        elif np.linalg.norm(to - here) < MIN_LENGTH_M:
            previous = pieces[-1][1] if pieces else start.rotation
            if np.abs(leg.target.rotation - previous).max() > 1e-9:
                raise ValueError(f"leg {n} goes nowhere but turns: a path cannot reorient on the spot; use a separate move")
            continue
        else:
            piece = Line(here, to)
        pieces.append((piece, leg.target.rotation, float(leg.blend_m), n - 1))
        here = to
    if not pieces:
        raise ValueError("the path has no length: every via point is where it starts")
    return pieces


def build_path(start: Pose, legs: Sequence[LineTo | ArcTo], limits: MotionLimits = MotionLimits()) -> Path:
    """The path from `start` along `legs`; ValueError (with a message for the user) when it cannot be built.

    `limits` shape the blends only (each quintic lets the highest speed through under them).
    """
    raw = _legs_to_pieces(start, legs)
    n = len(raw)
    cut_in, cut_out = [0.0] * n, [0.0] * n  # how much of each piece its start and end blends take
    blends, stops = [False] * n, [False] * n  # after each piece: a blend, or a stop
    for i in range(n - 1):
        (piece, _, radius, _), (nxt, _, _, _) = raw[i], raw[i + 1]
        (_, t0, k0), ((_, t1, k1), _) = _ends(piece)[1], _ends(nxt)
        turn = float(np.arccos(np.clip(t0 @ t1, -1.0, 1.0)))
        g2 = turn < _G1_RAD and np.linalg.norm(k1 - k0) <= _G2_REL * max(np.linalg.norm(k0), np.linalg.norm(k1)) + 1e-9
        if g2:
            continue
        if radius < MIN_LENGTH_M or np.degrees(turn) > MAX_BLENDED_TURN_DEG:  # a blend under 1 um is none
            stops[i] = True
            continue
        cut_out[i] = min(radius, 0.5 * piece.length_m)
        cut_in[i + 1] = min(radius, 0.5 * nxt.length_m)
        blends[i] = True
    pieces, knots, rotations, stops_m, corners = [], [0.0], [start.rotation], [], []
    s = 0.0
    for i, (piece, rotation, _, _) in enumerate(raw):
        part = None
        if piece.length_m - cut_out[i] - cut_in[i] > MIN_LENGTH_M * 1e-3:  # two blends may take all of a short leg
            part = _cut(piece, cut_in[i], piece.length_m - cut_out[i])
            pieces.append(part)
            s += part.length_m
        if i == n - 1:
            knots.append(s)
            rotations.append(rotation)
            break
        corners.append(tuple(float(v) for v in _ends(piece)[1][0]))
        if blends[i]:
            nxt = raw[i + 1][0]
            end_in = _ends(part)[1] if part is not None else _ends(_cut(piece, 0.0, piece.length_m - cut_out[i]))[1]
            start_out = _ends(_cut(nxt, cut_in[i + 1], nxt.length_m))[0]
            blend = _round(end_in, start_out, cut_out[i], cut_in[i + 1], limits)
            pieces.append(blend)
            knots.append(s + 0.5 * blend.length_m)
            s += blend.length_m
        else:
            knots.append(s)
            if stops[i]:
                stops_m.append(s)
        rotations.append(rotation)
    starts = np.concatenate([[0.0], np.cumsum([p.length_m for p in pieces])])
    spline = OrientationSpline(np.array(knots), np.array(rotations))
    return Path(tuple(pieces), starts, spline, tuple(stops_m), tuple(corners), tuple(leg for *_, leg in raw))


def path_through(start: Pose, targets: Sequence[Pose], blend_m: float = 0.0, limits: MotionLimits = MotionLimits()) -> Path:
    """Straight pieces from `start` through `targets`, every corner rounded within `blend_m`."""
    return build_path(start, [LineTo(t, blend_m) for t in targets], limits)


def path_arc(start: Pose, via_m, target: Pose) -> Path:
    """The arc from `start` through the point `via_m` to `target`; the orientation goes from start to target."""
    return build_path(start, [ArcTo(tuple(float(v) for v in via_m), target)])
