"""The controller's joint-rate and obstacle estimates (control/state_estimation.py)."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.control.state_estimation import JointRateEstimator, TrackedObstacle
from cosmos_lang.plant.sensors import quantised

DT = 0.001


def test_a_constant_rate_is_estimated_exactly_once_the_filter_has_settled():
    est = JointRateEstimator(100.0, DT)
    rate = np.array([0.5, -0.2, 0.0, 1.0, 0.3, -1.5])
    for k in range(200):
        qd = est.update(rate * k * DT)
    assert np.allclose(qd, rate, atol=1e-9 * np.abs(rate).max())


def test_the_filter_lags_a_step_in_rate_like_a_first_order_system():
    f = 20.0
    est = JointRateEstimator(f, DT)
    q, history = 0.0, []
    for k in range(300):
        q += (1.0 if k > 0 else 0.0) * DT
        history.append(est.update(np.array([q]))[0])
    tau_ticks = int(round(1 / (2 * np.pi * f) / DT))
    assert history[tau_ticks] == pytest.approx(1 - np.exp(-tau_ticks * DT * 2 * np.pi * f), abs=0.02)


def test_quantised_angles_give_a_rate_within_the_filters_noise():
    """Encoder steps of 1e-4 rad at 1 kHz: raw differences jump by 0.1 rad/s; filtered, a few mrad/s off."""
    est = JointRateEstimator(100.0, DT)
    rate = 0.0137
    errors = []
    for k in range(3000):
        qd = est.update(quantised(np.array([rate * k * DT + 0.3]), 1e-4))
        if k > 200:
            errors.append(qd[0] - rate)
    assert abs(np.mean(errors)) < 1e-3
    assert np.max(np.abs(errors)) < 0.05


def test_a_tracked_obstacle_moving_at_constant_velocity_is_extrapolated_through_the_latency():
    track = TrackedObstacle()
    v = np.array([0.1, -0.05, 0.02])
    for k in range(60):
        t = k / 30
        track.update(t, v * t, np.eye(3))
    pose, twist = track.pose_at(59 / 30 + 0.02)
    assert np.allclose(pose.position, v * (59 / 30 + 0.02), atol=1e-9)
    assert np.allclose(twist[:3], v, atol=1e-9)


def test_tracker_noise_is_smoothed():
    rng = np.random.default_rng(4)
    track = TrackedObstacle()
    errors = []
    for k in range(300):
        t = k / 30
        truth = np.array([0.05 * t, 0.0, 0.0])
        track.update(t, truth + 0.002 * rng.standard_normal(3), np.eye(3))
        if k > 30:
            errors.append(track.pose_at(t)[0].position - truth)
    assert np.sqrt(np.mean(np.square(errors))) < 0.002  # better than one raw sample


def test_an_estimate_needs_a_sample():
    with pytest.raises(ValueError, match="no tracker sample"):
        TrackedObstacle().pose_at(0.0)
