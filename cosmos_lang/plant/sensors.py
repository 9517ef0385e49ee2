"""What the controller reads and how its commands reach the motors, on a plant that is not ideal.

`Sensors` turns the simulator's exact state into readings: joint encoders with a
resolution, a wrist force/torque sensor with bias, drift, noise, its own sample
rate and low-pass filter, and an obstacle tracker with a sample rate, latency
and noise. `Actuators` delays the torque command by whole servo ticks and adds
torque ripple. Random effects come from the run's seed streams (`plant_draw.streams`).
Nothing here touches MuJoCo: the plant's exact values go in, readings come out.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from cosmos_lang.plant.plant_spec import ActuationSpec, SensorSpec, TrackerSpec


def quantised(q_rad: np.ndarray, resolution_rad: float) -> np.ndarray:
    """Encoder angles: whole counts of `resolution_rad` (0: exact)."""
    if resolution_rad <= 0.0:
        return np.array(q_rad, dtype=float)
    return resolution_rad * np.round(np.asarray(q_rad) / resolution_rad)


class WristSensor:
    """A force/torque sensor: reading = lowpass(sample-and-hold(true + bias + drift t + noise)).

    The bias is drawn once per run (U(-b, b) per axis); the drift grows linearly in time
    along a random unit direction (force and torque each). Samples are taken at the
    sensor's rate on the task clock and held between samples; the sensor's own first-order
    filter runs at the servo rate on the held samples.
    """

    def __init__(self, spec: SensorSpec, rng: np.random.Generator, servo_period_s: float):
        self.spec, self.rng, self.period_s = spec, rng, servo_period_s
        scale = np.array([spec.ft_bias_N] * 3 + [spec.ft_bias_Nm] * 3)
        self.bias = scale * rng.uniform(-1.0, 1.0, 6)
        directions = rng.normal(size=(2, 3))
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        self.drift_per_s = np.concatenate([directions[0] * spec.ft_drift_N_per_min, directions[1] * spec.ft_drift_Nm_per_min]) / 60.0
        self.sigma = np.array([spec.ft_noise_N] * 3 + [spec.ft_noise_Nm] * 3)
        self.sample_period_s = 1.0 / spec.ft_rate_hz if spec.ft_rate_hz > 0 else 0.0
        # first-order filter y += a (x - y), a = 1 - exp(-2 pi f dt): exact for a held input
        self.alpha = 1.0 - np.exp(-2.0 * np.pi * spec.ft_lowpass_hz * servo_period_s) if spec.ft_lowpass_hz > 0 else 1.0
        self._next_sample_s = -np.inf
        self._held = None
        self._filtered = None

    def read(self, wrench_true: np.ndarray, t_s: float) -> np.ndarray:
        """(6,) the sensor's reading at task time `t_s` of the exact wrench (sensor frame) [N, N m]."""
        if t_s >= self._next_sample_s - 1e-9 or self._held is None:
            noise = self.sigma * self.rng.standard_normal(6)
            self._held = np.asarray(wrench_true, dtype=float) + self.bias + self.drift_per_s * t_s + noise
            if self.sample_period_s > 0:
                start = self._next_sample_s if np.isfinite(self._next_sample_s) else t_s
                while start <= t_s + 1e-9:
                    start += self.sample_period_s
                self._next_sample_s = start
        if self._filtered is None:
            self._filtered = self._held.copy()
        else:
            self._filtered += self.alpha * (self._held - self._filtered)
        return self._filtered.copy()

    def offset_at(self, t_s: float) -> np.ndarray:
        """(6,) bias + drift at `t_s`: what a reading is off by, noise and filtering aside (for validation)."""
        return self.bias + self.drift_per_s * t_s


@dataclass(frozen=True)
class TrackedPose:
    """One tracker sample: where an obstacle's frame was at `captured_s`, known from `arrived_s`."""

    captured_s: float
    arrived_s: float
    position_m: np.ndarray  # (3,) world, with the tracker's noise
    rotation: np.ndarray  # (3, 3) world (the tracker's orientation is taken as exact)


class Tracker:
    """A camera tracker of moving obstacles: samples at `rate_hz`, each arriving `latency_s` later."""

    def __init__(self, spec: TrackerSpec, rng: np.random.Generator, count: int):
        self.spec, self.rng = spec, rng
        self.period_s = 1.0 / spec.rate_hz
        self._next_capture_s = 0.0
        self._in_flight: deque[tuple[int, TrackedPose]] = deque()
        self.latest: list[TrackedPose | None] = [None] * count
        self.previous: list[TrackedPose | None] = [None] * count

    def observe(self, t_s: float, true_poses) -> bool:
        """Capture the obstacles' true (position, rotation) if a sample is due; deliver what has arrived by `t_s`.

        `true_poses()` is called only when a sample is taken. Returns whether a sample arrived.
        """
        while t_s >= self._next_capture_s - 1e-9:
            for k, (position_m, rotation) in enumerate(true_poses(self._next_capture_s)):
                noisy = np.asarray(position_m, dtype=float) + self.spec.noise_m * self.rng.standard_normal(3)
                sample = TrackedPose(self._next_capture_s, self._next_capture_s + self.spec.latency_s, noisy, np.asarray(rotation))
                self._in_flight.append((k, sample))
            self._next_capture_s += self.period_s
        arrived = False
        while self._in_flight and self._in_flight[0][1].arrived_s <= t_s + 1e-9:
            k, sample = self._in_flight.popleft()
            self.previous[k], self.latest[k] = self.latest[k], sample
            arrived = True
        return arrived


class Actuators:
    """The torque command's way to the motors: a delay of whole servo ticks, then ripple."""

    def __init__(self, spec: ActuationSpec, gear_ratios: np.ndarray):
        self.spec = spec
        self.gear = np.asarray(gear_ratios, dtype=float)
        self._queue: deque[np.ndarray] = deque()

    def applied(self, tau_commanded: np.ndarray, q_rad: np.ndarray) -> np.ndarray:
        """The torque the motors give this tick for this tick's command (before the plant's clamping)."""
        tau = np.array(tau_commanded, dtype=float)
        if self.spec.delay_ticks > 0:
            if not self._queue:  # the first command also stands for the ticks before it
                self._queue.extend(tau.copy() for _ in range(self.spec.delay_ticks))
            self._queue.append(tau)
            tau = self._queue.popleft()
        if self.spec.torque_ripple_fraction > 0:
            tau = tau * (1.0 + self.spec.torque_ripple_fraction * np.sin(6.0 * self.gear * np.asarray(q_rad)))
        return tau
