"""Orientation along a path: a C2 function of arclength through the via orientations.

R(s) = exp(phi(s)) R_0: phi is the rotation vector from the start orientation
R_0, a natural cubic spline of s through the via rotation vectors (each one
taken on the side of +-2 pi nearest the previous, so a long reorientation is
not folded back at 180 degrees). The world-frame angular velocity and
acceleration per unit of path speed follow from the left Jacobian of SO(3):

    w = J_l(phi) phi' s_dot
    alpha = (J_l phi'' + dJ_l[phi'] phi') s_dot^2 + J_l phi' s_ddot

(' = d/ds). With phi C2 in s, w and alpha are continuous wherever s(t) is.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cosmos_lang.geometry.rotations import exp_so3, exp_so3_many, log_so3

_SMALL = 1e-4  # [rad] below this angle the Jacobian's coefficients come from their series


def _coefficients(theta: np.ndarray):
    """a = (1 - cos t)/t^2, b = (t - sin t)/t^3 and (da/dt)/t, (db/dt)/t, for an array of angles."""
    small = theta < _SMALL
    t = np.where(small, 1.0, theta)
    t2 = theta * theta
    a = np.where(small, 0.5 - t2 / 24.0, (1.0 - np.cos(t)) / t**2)
    b = np.where(small, 1.0 / 6.0 - t2 / 120.0, (t - np.sin(t)) / t**3)
    da = np.where(small, -1.0 / 12.0 + t2 / 180.0, (t * np.sin(t) - 2.0 * (1.0 - np.cos(t))) / t**4)
    db = np.where(small, -1.0 / 60.0 + t2 / 1260.0, (3.0 * np.sin(t) - 2.0 * t - t * np.cos(t)) / t**5)
    return a, b, da, db


def angular_rates(phi: np.ndarray, dphi: np.ndarray, ddphi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World angular velocity and acceleration of R = exp(phi) R_0, per unit of the parameter's rate.

    For (n, 3) phi, phi', phi'': returns J_l phi' and J_l phi'' + dJ_l[phi'] phi', each (n, 3).
    """
    theta = np.linalg.norm(phi, axis=1)
    a, b, da, db = (c[:, None] for c in _coefficients(theta))
    cross = np.cross(phi, dphi)  # phi x phi'
    omega = dphi + a * cross + b * np.cross(phi, cross)  # J_l phi' = phi' + a phi x phi' + b phi x (phi x phi')
    dot = np.sum(phi * dphi, axis=1)[:, None]  # theta theta'
    jl_dd = ddphi + a * np.cross(phi, ddphi) + b * np.cross(phi, np.cross(phi, ddphi))
    # d/ds of J_l applied to phi': the terms of a', b' (a' theta' = (a'/theta) phi.phi') and of b's K K' + K' K
    rate = jl_dd + da * dot * cross + db * dot * np.cross(phi, cross) + b * np.cross(dphi, cross)
    return omega, rate


def _unwrapped(rotvec: np.ndarray, previous: np.ndarray) -> np.ndarray:
    """The representative rotvec + 2 pi k axis (k = -1, 0, 1) nearest `previous`: the same rotation."""
    angle = float(np.linalg.norm(rotvec))
    if angle < 1e-12:
        return rotvec
    axis = rotvec / angle
    candidates = [rotvec + k * 2.0 * np.pi * axis for k in (-1, 0, 1)]
    return min(candidates, key=lambda c: float(np.linalg.norm(c - previous)))


def _natural_spline(knots: np.ndarray, values: np.ndarray) -> np.ndarray:
    """(n-1, 4, 3) power-basis coefficients per interval of the natural cubic spline (zero 2nd derivative at the ends)."""
    n = len(knots)
    h = np.diff(knots)
    m = np.zeros((n, 3))  # second derivatives at the knots
    if n > 2:
        A = np.zeros((n - 2, n - 2))
        rhs = 6.0 * (np.diff(values[1:], axis=0) / h[1:, None] - np.diff(values[:-1], axis=0) / h[:-1, None])
        for i in range(n - 2):
            A[i, i] = 2.0 * (h[i] + h[i + 1])
            if i > 0:
                A[i, i - 1] = h[i]
            if i < n - 3:
                A[i, i + 1] = h[i + 1]
        m[1:-1] = np.linalg.solve(A, rhs)
    c = np.empty((n - 1, 4, 3))
    c[:, 0] = values[:-1]
    c[:, 1] = np.diff(values, axis=0) / h[:, None] - h[:, None] * (2.0 * m[:-1] + m[1:]) / 6.0
    c[:, 2] = 0.5 * m[:-1]
    c[:, 3] = (m[1:] - m[:-1]) / (6.0 * h[:, None])
    return c


@dataclass(frozen=True, eq=False)
class OrientationSpline:
    """R(s) through `rotations[i]` at arclength `knots_m[i]` (increasing), held outside [first, last] knot."""

    knots_m: np.ndarray  # (n,)
    rotations: np.ndarray  # (n, 3, 3)
    coefficients: np.ndarray = field(init=False, repr=False)  # (n-1, 4, 3)
    _constant: bool = field(init=False, repr=False)  # every knot is the start orientation

    def __post_init__(self) -> None:
        knots = np.asarray(self.knots_m, dtype=float)
        if len(knots) < 2 or np.any(np.diff(knots) <= 0.0):
            raise ValueError("an orientation spline needs two or more knots at increasing arclengths")
        R0 = self.rotations[0]
        phis = [np.zeros(3)]
        for R in self.rotations[1:]:
            phis.append(_unwrapped(log_so3(R @ R0.T), phis[-1]))
        object.__setattr__(self, "knots_m", knots)
        object.__setattr__(self, "coefficients", _natural_spline(knots, np.array(phis)))
        object.__setattr__(self, "_constant", bool(np.all(np.array(phis) == 0.0)))


    def frame(self, s_m: float) -> tuple[np.ndarray, tuple, tuple]:
        """(R, w per unit speed, its rate) at one arclength, in plain floats where it counts (the servo's path)."""
        if self._constant:
            return self.rotations[0], (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        phi, dphi, ddphi = self.rotvecs(np.array([s_m]))
        omega, rate = angular_rates(phi, dphi, ddphi)
        return exp_so3(phi[0]) @ self.rotations[0], tuple(omega[0]), tuple(rate[0])

    def rotvecs(self, s_m) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(phi, phi', phi'') at arclengths `s_m` (an array), each (n, 3)."""
        s = np.clip(np.asarray(s_m, dtype=float), self.knots_m[0], self.knots_m[-1])
        k = np.clip(np.searchsorted(self.knots_m, s, side="right") - 1, 0, len(self.knots_m) - 2)
        u = (s - self.knots_m[k])[:, None]
        c = self.coefficients[k]
        phi = c[:, 0] + u * (c[:, 1] + u * (c[:, 2] + u * c[:, 3]))
        dphi = c[:, 1] + u * (2.0 * c[:, 2] + 3.0 * u * c[:, 3])
        ddphi = 2.0 * c[:, 2] + 6.0 * u * c[:, 3]
        outside = ((np.asarray(s_m) < self.knots_m[0]) | (np.asarray(s_m) > self.knots_m[-1]))[:, None]
        return phi, np.where(outside, 0.0, dphi), np.where(outside, 0.0, ddphi)

    def evaluate(self, s_m) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(R (n, 3, 3), w per unit speed (n, 3), d/ds of it (n, 3)) at arclengths `s_m`, world frame."""
        phi, dphi, ddphi = self.rotvecs(s_m)
        omega, rate = angular_rates(phi, dphi, ddphi)
        return exp_so3_many(phi) @ self.rotations[0], omega, rate
