"""The sensor, tracker and actuator models of a realistic plant (plant/sensors.py)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from cosmos_lang.plant.plant_spec import ActuationSpec, SensorSpec, TrackerSpec
from cosmos_lang.plant.sensors import Actuators, Tracker, WristSensor, quantised

DT = 0.001


@given(st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6))
def test_encoder_angles_are_whole_counts_within_half_a_count(q):
    q = np.array(q)
    counts = quantised(q, 1e-4) / 1e-4
    assert np.allclose(counts, np.round(counts), atol=1e-6)
    assert np.all(np.abs(quantised(q, 1e-4) - q) <= 0.5e-4 + 1e-12)


def test_an_exact_encoder_gives_the_angle():
    q = np.array([0.123456789] * 6)
    assert np.array_equal(quantised(q, 0.0), q)


def test_the_wrist_sensor_noise_has_its_sigma_and_the_bias_its_range():
    spec = SensorSpec(ft_noise_N=0.1, ft_noise_Nm=0.005, ft_bias_N=1.0, ft_bias_Nm=0.05)
    sensor = WristSensor(spec, np.random.default_rng(1), DT)
    true = np.array([1.0, -2.0, 3.0, 0.1, 0.2, -0.3])
    readings = np.array([sensor.read(true, k * DT) for k in range(20000)])
    error = readings - true - sensor.bias
    assert np.all(np.abs(sensor.bias[:3]) <= 1.0) and np.all(np.abs(sensor.bias[3:]) <= 0.05)
    # sample standard deviation of 20000 normal draws: within 3 % of sigma (about 6 standard errors)
    assert np.allclose(error.std(axis=0)[:3], 0.1, rtol=0.03)
    assert np.allclose(error.std(axis=0)[3:], 0.005, rtol=0.03)
    assert np.all(np.abs(error.mean(axis=0)) < 6 * np.array([0.1] * 3 + [0.005] * 3) / np.sqrt(20000))


def test_the_drift_grows_at_its_rate():
    spec = SensorSpec(ft_drift_N_per_min=0.1, ft_drift_Nm_per_min=0.005)
    sensor = WristSensor(spec, np.random.default_rng(2), DT)
    zero = np.zeros(6)
    assert np.allclose(sensor.read(zero, 0.0), 0.0)
    after_a_minute = sensor.read(zero, 60.0)
    assert np.linalg.norm(after_a_minute[:3]) == pytest.approx(0.1, rel=1e-9)
    assert np.linalg.norm(after_a_minute[3:]) == pytest.approx(0.005, rel=1e-9)


def test_the_sensor_holds_samples_at_its_rate_and_filters_them():
    sensor = WristSensor(SensorSpec(ft_rate_hz=250.0), np.random.default_rng(0), DT)
    values = [sensor.read(np.full(6, float(k)), k * DT)[0] for k in range(12)]
    assert values == [0, 0, 0, 0, 4, 4, 4, 4, 8, 8, 8, 8]  # a sample every 4 ms, held between
    filtered = WristSensor(SensorSpec(ft_lowpass_hz=50.0), np.random.default_rng(0), DT)
    step = [filtered.read(np.ones(6) if k else np.zeros(6), k * DT)[0] for k in range(400)]
    tau_s = 1.0 / (2 * np.pi * 50.0)
    assert step[int(round(tau_s / DT))] == pytest.approx(1 - np.exp(-round(tau_s / DT) * DT / tau_s), abs=1e-12)
    assert step[-1] == pytest.approx(1.0, abs=1e-9)


def test_tracker_samples_arrive_after_the_latency_at_the_rate():
    tracker = Tracker(TrackerSpec(rate_hz=30.0, latency_s=0.020, noise_m=0.0), np.random.default_rng(0), 1)
    truth = lambda t: [(np.array([t, 0.0, 0.0]), np.eye(3))]  # noqa: E731
    arrivals = []
    for k in range(200):
        t = k * DT
        if tracker.observe(t, truth):
            arrivals.append((t, tracker.latest[0].captured_s, tracker.latest[0].position_m[0]))
    assert [round(a[0], 3) for a in arrivals[:3]] == [0.020, 0.054, 0.087]  # captured at 0, 1/30, 2/30 s: the first tick after + 20 ms
    for t, captured, x in arrivals:
        assert x == pytest.approx(captured) and t - captured == pytest.approx(0.020, abs=DT)


def test_tracker_noise_has_its_sigma():
    tracker = Tracker(TrackerSpec(rate_hz=1000.0, latency_s=0.0, noise_m=0.002), np.random.default_rng(3), 1)
    xs = []
    for k in range(5000):
        if tracker.observe(k * DT, lambda t: [(np.zeros(3), np.eye(3))]):
            xs.append(tracker.latest[0].position_m)
    assert np.allclose(np.std(xs, axis=0), 0.002, rtol=0.06)


def test_actuators_delay_the_command_by_whole_ticks():
    actuators = Actuators(ActuationSpec(delay_ticks=2), np.ones(6))
    applied = [actuators.applied(np.full(6, float(k)), np.zeros(6))[0] for k in range(1, 6)]
    assert applied == [1.0, 1.0, 1.0, 2.0, 3.0]  # the first command stands for the two ticks before it


def test_torque_ripple_is_six_cycles_per_motor_turn():
    actuators = Actuators(ActuationSpec(torque_ripple_fraction=0.05), np.full(6, 10.0))
    q = np.full(6, np.pi / 120)  # a quarter of a ripple cycle: 6 G q = pi / 2
    assert np.allclose(actuators.applied(np.full(6, 2.0), q), 2.0 * 1.05)
