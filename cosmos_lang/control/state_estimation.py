"""The controller's estimates of what its sensors do not give directly: joint rates and obstacle motion.

On the ideal plant the simulator's joint rates and an obstacle's scripted
trajectory stand for perfect sensors, and neither estimator runs. On a realistic
plant (docs/plant.md) the controller has only encoder angles and a tracker's
delayed, noisy samples; these estimators turn them into rates and poses.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from cosmos_lang.geometry.pose import Pose


class JointRateEstimator:
    """Joint rates from successive encoder angles: the backward difference through a first-order low-pass.

    qd_k = qd_k-1 + a ((q_k - q_k-1) / dt - qd_k-1),  a = 1 - exp(-2 pi f dt).
    A difference of quantised angles is a rate in steps of resolution / dt (0.1 rad/s for
    1e-4 rad at 1 kHz); the filter averages them over about 1 / (2 pi f). (A standard
    velocity estimate for encoder-only arms: Belanger, "Estimation of angular velocity and
    acceleration from shaft encoder measurements", ICRA 1992, compares it with observers.)
    """

    def __init__(self, cutoff_hz: float, period_s: float):
        if not (cutoff_hz > 0 and period_s > 0):
            raise ValueError("the rate filter needs a cutoff > 0 Hz and a period > 0 s")
        self.period_s = period_s
        self.alpha = 1.0 - np.exp(-2.0 * np.pi * cutoff_hz * period_s)
        self._q_previous: np.ndarray | None = None
        self.qd = None

    def update(self, q_rad: np.ndarray) -> np.ndarray:
        """The rate estimate after this tick's angles (zero at the first tick: the arm starts at rest)."""
        q = np.array(q_rad, dtype=float)
        if self._q_previous is None:
            self.qd = np.zeros_like(q)
        else:
            self.qd = self.qd + self.alpha * ((q - self._q_previous) / self.period_s - self.qd)
        self._q_previous = q
        return self.qd.copy()


class TrackedObstacle:
    """An obstacle's pose and twist from a tracker's samples: an alpha-beta filter on its position.

    Each sample (captured at t_c) corrects the predicted position by alpha of the residual and
    the velocity by beta of it per sample period (Kalata, "The tracking index", IEEE Trans.
    Aerospace and Electronic Systems, 1984); between samples, and through the tracker's
    latency, the pose is extrapolated at the estimated velocity. The angular velocity is the
    rotation between the last two samples over their interval.
    """

    def __init__(self, alpha: float = 0.5, beta: float = 0.15):
        if not (0 < alpha <= 1 and 0 <= beta <= 2):
            raise ValueError("need 0 < alpha <= 1 and 0 <= beta <= 2")
        self.alpha, self.beta = alpha, beta
        self.position_m: np.ndarray | None = None
        self.velocity_m_s = np.zeros(3)
        self.rotation = np.eye(3)
        self.angular_rad_s = np.zeros(3)
        self.captured_s = 0.0

    def update(self, captured_s: float, position_m: np.ndarray, rotation: np.ndarray) -> None:
        z = np.asarray(position_m, dtype=float)
        if self.position_m is None:
            self.position_m, self.rotation, self.captured_s = z.copy(), np.asarray(rotation, dtype=float), captured_s
            return
        dt = captured_s - self.captured_s
        if dt <= 0:
            return
        predicted = self.position_m + self.velocity_m_s * dt
        residual = z - predicted
        self.position_m = predicted + self.alpha * residual
        self.velocity_m_s = self.velocity_m_s + self.beta * residual / dt
        R = np.asarray(rotation, dtype=float)
        self.angular_rad_s = pin.log3(R @ self.rotation.T) / dt
        self.rotation, self.captured_s = R, captured_s

    def pose_at(self, t_s: float) -> tuple[Pose, np.ndarray]:
        """(pose, twist [v; w] world) extrapolated to `t_s` (at the first sample's pose until one has come)."""
        if self.position_m is None:
            raise ValueError("no tracker sample yet")
        ahead = t_s - self.captured_s
        rotation = pin.exp3(self.angular_rad_s * ahead) @ self.rotation
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = rotation, self.position_m + self.velocity_m_s * ahead
        return Pose.from_matrix(T), np.concatenate([self.velocity_m_s, self.angular_rad_s])
