"""The pieces of a path, each parametrized by its own arclength u in [0, length_m].

`geometry(u)` gives, for an array of u, the position x and its derivatives in
arclength (world frame, each (n, 3)):

- x' = t, the unit tangent;
- x'' = kappa n, the curvature vector (perpendicular to t);
- x''', its rate (for the jerk: j = x''' s_dot^3 + 3 x'' s_dot s_ddot + x' s_dddot).

`Line` and `Arc` are exact; `Blend` is a quintic Hermite curve that rounds a
corner matching position, tangent and curvature at both ends (G2), tabulated
by arclength.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np

MIN_LENGTH_M = 1e-6  # [m] points closer than this are the same point
COLLINEAR_SINE = 1e-4  # the angle at the via of an arc's triangle must have a larger sine (radius < 5000 chords)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


@dataclass(frozen=True, eq=False)
class Line:
    start_m: np.ndarray  # (3,)
    end_m: np.ndarray  # (3,)
    direction: np.ndarray = field(init=False, repr=False)  # (3,) unit
    _scalars: tuple = field(init=False, repr=False)

    def __post_init__(self) -> None:
        t = _unit(self.end_m - self.start_m)
        object.__setattr__(self, "direction", t)
        object.__setattr__(self, "_scalars", (tuple(map(float, self.start_m)), tuple(map(float, t))))

    @property
    def length_m(self) -> float:
        return float(np.linalg.norm(self.end_m - self.start_m))

    def geometry(self, u: np.ndarray):
        zero = np.zeros((len(u), 3))
        return self.start_m + np.outer(u, self.direction), np.tile(self.direction, (len(u), 1)), zero, zero

    def frame(self, u: float):
        """(x, x', x'') at one arclength, as tuples of floats (the servo's per-tick path)."""
        (x0, y0, z0), (dx, dy, dz) = self._scalars
        return (x0 + u * dx, y0 + u * dy, z0 + u * dz), (dx, dy, dz), (0.0, 0.0, 0.0)

    def cut(self, u0: float, u1: float) -> Line:
        return Line(self.start_m + u0 * self.direction, self.start_m + u1 * self.direction)

    def nearest(self, point: np.ndarray) -> float:
        return float(np.clip((point - self.start_m) @ self.direction, 0.0, self.length_m))


@dataclass(frozen=True, eq=False)
class Arc:
    """x(u) = centre + r (cos(u/r) e1 + sin(u/r) e2), for u in [0, r angle]."""

    centre_m: np.ndarray  # (3,)
    radius_m: float
    e1: np.ndarray  # (3,) unit: from the centre to the start
    e2: np.ndarray  # (3,) unit: the direction of motion at the start
    angle_rad: float  # in (0, 2 pi)
    _scalars: tuple = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_scalars", tuple(tuple(map(float, v)) for v in (self.centre_m, self.e1, self.e2)))

    @property
    def length_m(self) -> float:
        return self.radius_m * self.angle_rad

    @property
    def normal(self) -> np.ndarray:
        return np.cross(self.e1, self.e2)

    def geometry(self, u: np.ndarray):
        r = self.radius_m
        c, s = np.cos(u / r)[:, None], np.sin(u / r)[:, None]
        radial = c * self.e1 + s * self.e2
        tangent = -s * self.e1 + c * self.e2
        return self.centre_m + r * radial, tangent, -radial / r, -tangent / r**2

    def frame(self, u: float):
        r, (centre, e1, e2) = self.radius_m, self._scalars
        c, s = math.cos(u / r), math.sin(u / r)
        radial = [c * a + s * b for a, b in zip(e1, e2)]
        return (
            tuple(o + r * q for o, q in zip(centre, radial)),
            tuple(-s * a + c * b for a, b in zip(e1, e2)),
            tuple(-q / r for q in radial),
        )

    def cut(self, u0: float, u1: float) -> Arc:
        a = u0 / self.radius_m
        e1 = np.cos(a) * self.e1 + np.sin(a) * self.e2
        e2 = -np.sin(a) * self.e1 + np.cos(a) * self.e2
        return Arc(self.centre_m, self.radius_m, e1, e2, (u1 - u0) / self.radius_m)

    def nearest(self, point: np.ndarray) -> float:
        d = point - self.centre_m
        angle = float(np.arctan2(d @ self.e2, d @ self.e1)) % (2.0 * np.pi)
        if angle > self.angle_rad:  # outside the arc: the nearer end
            to_start, to_end = 2.0 * np.pi - angle, angle - self.angle_rad
            angle = 0.0 if to_start < to_end else self.angle_rad
        return angle * self.radius_m


def arc_through(start_m, via_m, end_m) -> Arc:
    """The circular arc from `start_m` through `via_m` to `end_m`; ValueError when the points define no arc."""
    A, B, C = (np.asarray(p, dtype=float) for p in (start_m, via_m, end_m))
    for (p, q), names in (((A, B), "start and via"), ((B, C), "via and end"), ((A, C), "start and end")):
        if np.linalg.norm(q - p) < MIN_LENGTH_M:
            hint = "; a full circle is two arcs" if names == "start and end" else ""
            raise ValueError(f"the arc's {names} points are the same point: no circle is defined{hint}")
    a, b = A - B, C - B
    if np.linalg.norm(np.cross(a, b)) < COLLINEAR_SINE * np.linalg.norm(a) * np.linalg.norm(b):
        raise ValueError("the arc's three points are on one line: no circle passes through them; move the via point off that line")
    u, v = B - A, C - A
    w = np.cross(u, v)
    centre = A + ((u @ u) * np.cross(v, w) + (v @ v) * np.cross(w, u)) / (2.0 * (w @ w))
    radius = float(np.linalg.norm(A - centre))
    e1 = (A - centre) / radius
    e2 = np.cross(_unit(w), e1)
    d = C - centre
    angle = float(np.arctan2(d @ e2, d @ e1)) % (2.0 * np.pi)
    return Arc(centre, radius, e1, e2, angle)


def _quintic(p0, v0, a0, p1, v1, a1) -> np.ndarray:
    """(6, 3) power-basis coefficients of the quintic with the given value, 1st and 2nd derivative at 0 and 1."""
    c = np.empty((6, 3))
    c[0], c[1], c[2] = p0, v0, 0.5 * a0
    rhs = np.array([p1 - c[0] - c[1] - c[2], v1 - c[1] - 2.0 * c[2], a1 - 2.0 * c[2]])
    c[3:] = np.linalg.solve(np.array([[1.0, 1.0, 1.0], [3.0, 4.0, 5.0], [6.0, 12.0, 20.0]]), rhs)
    return c


def _derivatives(c: np.ndarray, w: np.ndarray) -> list[np.ndarray]:
    """p, p', p'', p''' of the quintic at parameters w, each (n, 3)."""
    powers = np.vander(w, 6, increasing=True)  # (n, 6): w^0..w^5
    out = []
    for order in range(4):
        k = np.arange(order, 6)
        factor = np.ones(len(k))
        for i in range(order):
            factor = factor * (k - i)
        out.append(powers[:, : 6 - order] @ (factor[:, None] * c[order:]))
    return out


def curve_geometry(c: np.ndarray, w: np.ndarray):
    """x, x', x'', x''' in arclength of the quintic at parameters w, and |p'(w)|."""
    p, dp, ddp, dddp = _derivatives(c, w)
    sigma = np.linalg.norm(dp, axis=1)[:, None]
    t = dp / sigma
    ddp_t = np.sum(ddp * t, axis=1)[:, None]
    q = ddp - ddp_t * t
    d2 = q / sigma**2
    dq = dddp - np.sum(dddp * t, axis=1)[:, None] * t - (np.sum(ddp * q, axis=1)[:, None] / sigma) * t - ddp_t * q / sigma
    d3 = (dq / sigma**2 - 2.0 * q * ddp_t / sigma**3) / sigma
    return p, t, d2, d3, sigma[:, 0]


def _gauss_length(c: np.ndarray, w0: np.ndarray, w1: np.ndarray) -> np.ndarray:
    """Arclength of the quintic over each [w0, w1] (5-point Gauss-Legendre)."""
    x, weights = np.polynomial.legendre.leggauss(5)
    mid, half = 0.5 * (w0 + w1), 0.5 * (w1 - w0)
    nodes = (mid[:, None] + half[:, None] * x[None, :]).ravel()
    speed = np.linalg.norm(_derivatives(c, nodes)[1], axis=1).reshape(len(w0), 5)
    return half * (speed @ weights)


@dataclass(frozen=True, eq=False)
class Blend:
    """A quintic Hermite curve p(w), w in [0, 1], tabulated so that w is a function of arclength u."""

    coefficients: np.ndarray  # (6, 3)
    nodes: int = 1024  # intervals of equal parameter: short where the curve turns tightly
    w_nodes: np.ndarray = field(init=False, repr=False)
    u_nodes: np.ndarray = field(init=False, repr=False)
    dw_du: np.ndarray = field(init=False, repr=False)
    _lists: tuple = field(init=False, repr=False)  # the table as Python lists, for `frame`
    _stacked: np.ndarray = field(init=False, repr=False)  # (6, 9): p, p', p'' from the powers of w

    def __post_init__(self) -> None:
        w = np.linspace(0.0, 1.0, self.nodes + 1)
        u = np.concatenate([[0.0], np.cumsum(_gauss_length(self.coefficients, w[:-1], w[1:]))])
        sigma = curve_geometry(self.coefficients, w)[4]
        object.__setattr__(self, "w_nodes", w)
        object.__setattr__(self, "u_nodes", u)
        object.__setattr__(self, "dw_du", 1.0 / sigma)
        # w(u) per interval as a cubic in (u - u_k): the Hermite interpolant of `parameter`, in power form
        h, slope = np.diff(u), 1.0 / sigma
        dw = np.diff(w)
        c2 = (3.0 * dw / h - 2.0 * slope[:-1] - slope[1:]) / h
        c3 = (slope[:-1] + slope[1:] - 2.0 * dw / h) / h**2
        object.__setattr__(self, "_lists", (u.tolist(), np.stack([w[:-1], slope[:-1], c2, c3], axis=1).tolist()))
        # p, p' and p'' of the quintic as one (6, 9) matrix applied to (1, w, ..., w^5)
        c = self.coefficients
        stacked = np.zeros((6, 9))
        stacked[:, 0:3] = c
        stacked[:5, 3:6] = np.arange(1, 6)[:, None] * c[1:]
        stacked[:4, 6:9] = (np.arange(2, 6) * np.arange(1, 5))[:, None] * c[2:]
        object.__setattr__(self, "_stacked", stacked)

    @staticmethod
    def hermite(p0, t0, k0, p1, t1, k1, tangent_scale_m: float) -> np.ndarray:
        """(6, 3) coefficients of the quintic from p0 (unit tangent t0, curvature vector k0) to p1 (t1, k1).

        |p'| = tangent_scale_m at both ends and p'' = scale^2 k: the curve's
        curvature vector is k there, whatever the scale.
        """
        ell = tangent_scale_m
        return _quintic(p0, ell * t0, ell * ell * k0, p1, ell * t1, ell * ell * k1)

    @property
    def length_m(self) -> float:
        return float(self.u_nodes[-1])

    def parameter(self, u: np.ndarray) -> np.ndarray:
        """w(u): cubic Hermite interpolation of the table (values and exact slopes dw/du)."""
        u = np.clip(u, 0.0, self.length_m)
        k = np.clip(np.searchsorted(self.u_nodes, u, side="right") - 1, 0, self.nodes - 1)
        h = self.u_nodes[k + 1] - self.u_nodes[k]
        x = (u - self.u_nodes[k]) / h
        h00, h10, h01, h11 = 2 * x**3 - 3 * x**2 + 1, x**3 - 2 * x**2 + x, -2 * x**3 + 3 * x**2, x**3 - x**2
        return h00 * self.w_nodes[k] + h10 * h * self.dw_du[k] + h01 * self.w_nodes[k + 1] + h11 * h * self.dw_du[k + 1]

    def geometry(self, u: np.ndarray):
        return curve_geometry(self.coefficients, self.parameter(np.asarray(u, dtype=float)))[:4]

    def frame(self, u: float):
        """(x, x', x'') at one arclength in plain floats: the same w(u) and formulas as `geometry`, faster for one point."""
        us, cubics = self._lists
        u = min(max(u, 0.0), us[-1])
        k = min(max(bisect.bisect_right(us, u) - 1, 0), self.nodes - 1)
        a, b, c, d = cubics[k]
        x = u - us[k]
        w = a + x * (b + x * (c + x * d))
        p0, p1, p2, t0, t1, t2, q0, q1, q2 = np.dot((1.0, w, w * w, w**3, w**4, w**5), self._stacked).tolist()
        sigma = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
        t0, t1, t2 = t0 / sigma, t1 / sigma, t2 / sigma
        along, s2 = q0 * t0 + q1 * t1 + q2 * t2, sigma * sigma
        return (p0, p1, p2), (t0, t1, t2), ((q0 - along * t0) / s2, (q1 - along * t1) / s2, (q2 - along * t2) / s2)

    def nearest(self, point: np.ndarray) -> float:
        nodes = curve_geometry(self.coefficients, self.w_nodes)[0]
        k = int(np.argmin(np.linalg.norm(nodes - point, axis=1)))
        u = u_node = float(self.u_nodes[k])
        for _ in range(4):  # Gauss-Newton on |x(u) - point|^2: the foot point, where (point - x) is normal to the curve
            x, t, _ = self.frame(u)
            u = min(max(u + float(np.dot(np.subtract(point, x), t)), 0.0), self.length_m)
        # far from a tight curve (beyond its radius of curvature) the iteration may not converge: keep the node then
        return u if np.linalg.norm(np.subtract(self.frame(u)[0], point)) <= np.linalg.norm(nodes[k] - point) else u_node
