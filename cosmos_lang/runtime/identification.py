"""Measuring the arm before a task: its joints' friction and its weight (a calibration session).

The controller's model is the parameter file; a plant that is not the ideal one differs from it
(docs/plant.md). As a cell is calibrated before it works, `identify` moves the arm alone (no
fixtures, no obstacles: a clear workspace) through slow constant-rate passes about a few poses,
under a joint-space PD of its own, and reads only what the controller can: its encoders (and
the rates it estimates from them) and the torques it commanded. `robot/identified.py` turns the
torques into friction and weight; `Identification.params` is the model with them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cosmos_lang.plant.plant import Plant
from cosmos_lang.plant.plant_draw import realise
from cosmos_lang.plant.plant_spec import PlantSpec
from cosmos_lang.plant.scene import Scene
from cosmos_lang.errors import ModelError
from cosmos_lang.robot.identified import (JointFriction, fit_friction, fit_gravity, gravity_parameters, gravity_regressor,
                                          identified_params)
from cosmos_lang.robot.params import ArmParams, Tool
from cosmos_lang.robot.arm import Arm
from cosmos_lang.runtime.plant_interface import PlantInterface
from cosmos_lang.runtime.servo_loop import servo_steps

SLOW_RAD_S = 0.1  # the passes' rate at every pose (weight and friction) ...
SLOW_SWEEP_RAD = 0.06  # ... every joint from -S to +S about the pose, all together
FAST_RAD_S = 0.3  # and at the first pose a second rate (viscous friction) ...
FAST_SWEEP_RAD = 0.1  # ... over a longer sweep (its ramps are longer)
WINDOW_RAD = 0.04  # torques are averaged where |s| <= this, the same angles both ways (the weight cancels) ...
TRANSIENT_S = 0.1  # ... and not before this long after the constant rate began
ACCEL_RAD_S2 = 2.0  # [rad/s^2] to and from the passes' rate
HOLD_S = 0.2  # at rest between passes
TRANSFER_RAD_S = 0.5  # joint rate between poses
WN_RAD_S = 30.0  # the tracking PD: kp = wn^2, kd = 2 wn, times the model's inertia at the pose
COULOMB_SMOOTHING_RAD_S = 1e-3  # the PD's Coulomb feed-forward is Tc tanh(qd_ref / this): the reference's sign
SAMPLES_PER_WINDOW = 5  # regressor evaluations averaged over a window


@dataclass(frozen=True)
class Identification:
    """What the calibration measured: friction per joint, the change of each body's (m, m c), how well it fits."""

    friction: JointFriction
    gravity_change: np.ndarray  # (n, 4) [kg, kg m] per body, joint frames
    gravity_rms_before_Nm: float  # the measured weight torques against the drawing's model
    gravity_rms_after_Nm: float  # ... and against the identified one
    duration_s: float  # simulated time the calibration took

    def params(self, params: ArmParams) -> ArmParams:
        """The controller's model: `params` with the measured friction and weight."""
        return identified_params(params, self.friction, self.gravity_change)

    def to_dict(self) -> dict:
        """For a recording's meta (plain numbers)."""
        return {
            "coulomb_Nm": [float(v) for v in self.friction.coulomb_Nm],
            "viscous_Nms": [float(v) for v in self.friction.viscous_Nms],
            "mass_change_kg": [float(v) for v in self.gravity_change[:, 0]],
            "first_moment_change_kgm": [[float(v) for v in row[1:]] for row in self.gravity_change],
            "gravity_rms_before_Nm": self.gravity_rms_before_Nm,
            "gravity_rms_after_Nm": self.gravity_rms_after_Nm,
            "duration_s": self.duration_s,
        }


def _ramp(s0: float, s1: float, rate: float, dt: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(s, ds/dt, time the constant rate starts) of a trapezoidal move from s0 to s1, one sample per tick."""
    distance = abs(s1 - s0)
    sign = math.copysign(1.0, s1 - s0)
    t_acc = min(rate / ACCEL_RAD_S2, math.sqrt(distance / ACCEL_RAD_S2))
    v_top = ACCEL_RAD_S2 * t_acc
    t_total = 2 * t_acc + (distance - ACCEL_RAD_S2 * t_acc**2) / v_top
    t = np.arange(0.0, t_total + dt, dt)
    t_dec = t_total - t_acc
    v = np.where(t < t_acc, ACCEL_RAD_S2 * t, np.where(t > t_dec, np.maximum(0.0, ACCEL_RAD_S2 * (t_total - t)), v_top))
    s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt)])
    s = np.minimum(s, distance)
    return s0 + sign * s, sign * v, t_acc


class _Session:
    """The arm on its plant under the calibration's joint PD, one servo tick at a time."""

    def __init__(self, arm: Arm, plant: Plant, interface: PlantInterface, steps: int):
        self.arm, self.plant, self.interface, self.steps = arm, plant, interface, steps
        self.period_s = interface.period_s
        links = arm.params.links
        self.coulomb = np.array([link.coulomb_Nm for link in links])
        self.viscous = np.array([link.viscous_Nms for link in links])
        self.gain_M = arm.mass_matrix(plant.q)
        self.ticks = 0

    def follow(self, q_ref: np.ndarray, qd_ref: np.ndarray) -> np.ndarray:
        """Track the reference rows; returns the commanded torques (k, n)."""
        commanded = np.empty_like(q_ref)
        for k in range(len(q_ref)):
            reading = self.interface.read(self.ticks * self.period_s)
            q, qd = reading.q_rad, reading.qd_rad_s
            feedback = self.gain_M @ (WN_RAD_S**2 * (q_ref[k] - q) + 2.0 * WN_RAD_S * (qd_ref[k] - qd))
            coulomb = self.coulomb * np.tanh(qd_ref[k] / COULOMB_SMOOTHING_RAD_S)
            tau = self.arm.gravity(q) + self.viscous * qd_ref[k] + coulomb + feedback
            tau = np.clip(tau, -self.arm.torque_limit, self.arm.torque_limit)
            self.interface.command(tau, self.steps)
            commanded[k] = tau
            self.ticks += 1
        return commanded

    def hold(self, q: np.ndarray, duration_s: float) -> None:
        n = max(1, int(round(duration_s / self.period_s)))
        self.follow(np.tile(q, (n, 1)), np.zeros((n, len(q))))

    def move(self, q0: np.ndarray, q1: np.ndarray) -> None:
        """From q0 to q1 along a straight line in joint space."""
        s, sd, _ = _ramp(0.0, 1.0, TRANSFER_RAD_S / max(np.max(np.abs(q1 - q0)), 1e-9), self.period_s)
        self.follow(q0 + np.outer(s, q1 - q0), np.outer(sd, q1 - q0))

    def sweep(self, pose: np.ndarray, s0: float, s1: float, rate: float) -> tuple[np.ndarray, np.ndarray]:
        """Every joint from pose + s0 to pose + s1 at `rate`: (mean torque over the window, the window's s samples).

        The window is |s| <= half-width, the same both ways: past the ramp and its transient whichever way.
        """
        s, sd, t_cruise = _ramp(s0, s1, rate, self.period_s)
        ones = np.ones(len(pose))
        tau = self.follow(pose + np.outer(s, ones), np.outer(sd, ones))
        half = min(WINDOW_RAD, abs(s1 - s0) / 2 - 0.5 * rate**2 / ACCEL_RAD_S2 - rate * TRANSIENT_S)
        window = np.abs(s) <= half
        if not half > 0 or window.sum() < 2:
            raise ValueError("the calibration's pass has no window: sweep, window and rates do not fit")
        return tau[window].mean(axis=0), np.linspace(-half, half, SAMPLES_PER_WINDOW)


def identify(params: ArmParams, tool: Tool, spec: PlantSpec, seed: int, *, servo_rate_hz: float = 1000.0,
             rate_filter_hz: float = 100.0) -> Identification:
    """Calibrate the arm `spec` draws from `seed`, carrying `tool`, in a clear workspace; the model is `params`."""
    scene, _ = realise(Scene(params=params, tool=tool, objects=()), spec, seed)
    plant = Plant(scene)
    poses = np.array(params.calibration_poses_rad, dtype=float)  # the arm's file's [calibration] poses_deg
    plant.reset(q=poses[0])
    steps = servo_steps(plant, servo_rate_hz)
    interface = PlantInterface(plant, spec, seed, period_s=steps * plant.timestep_s, rate_filter_hz=rate_filter_hz,
                               gear_ratios=[link.gear_ratio for link in params.links])
    arm = Arm(tool, params)
    session = _Session(arm, plant, interface, steps)
    rates, halves, regressors, gravity_torques = [], [], [], []
    data = arm.model.createData()
    here = poses[0]
    for k, pose in enumerate(poses):
        session.gain_M = arm.mass_matrix(pose)
        for rate, sweep in ((SLOW_RAD_S, SLOW_SWEEP_RAD), (FAST_RAD_S, FAST_SWEEP_RAD))[: 2 if k == 0 else 1]:
            session.move(here, pose - sweep)
            session.hold(pose - sweep, HOLD_S)
            forward, s_window = session.sweep(pose, -sweep, sweep, rate)
            session.hold(pose + sweep, HOLD_S)
            backward, _ = session.sweep(pose, sweep, -sweep, rate)
            here = pose - sweep
            rates.append(np.full(len(pose), rate))
            halves.append(0.5 * (forward - backward))
            if rate == SLOW_RAD_S:
                Y = np.mean([gravity_regressor(arm.model, data, pose + s) for s in s_window], axis=0)
                regressors.append(Y)
                gravity_torques.append(0.5 * (forward + backward))
    friction = fit_friction(np.array(rates), np.array(halves), [link.coulomb_smoothing_rad_s for link in params.links])
    change = fit_gravity(arm.model, np.array(regressors), np.array(gravity_torques))
    pi, Y, g = gravity_parameters(arm.model), np.array(regressors), np.array(gravity_torques)
    before = float(np.sqrt(np.mean((Y @ pi - g) ** 2)))
    after = float(np.sqrt(np.mean((Y @ (pi + change.reshape(-1)) - g) ** 2)))
    return Identification(friction, change, before, after, session.ticks * session.period_s)


_IDENTIFIED: dict[tuple, Identification] = {}  # one calibration per arm, tool and plant draw, per process


def identified(params: ArmParams, tool: Tool, spec: PlantSpec, seed: int) -> Identification:
    """`identify`, once per (model, tool, plant, seed) in a process: the same arm is calibrated once."""
    if not params.calibration_poses_rad:
        raise ModelError(f"{params.name} has no calibration poses: its model cannot be identified", path=params.source,
                         hint="give its file a [calibration] poses_deg (sim/puma560.toml shows one), or run with "
                         "--model nominal (the controller then uses the arm's file as it is)")
    key = (repr(params), repr(tool), repr(spec), int(seed))
    if key not in _IDENTIFIED:
        _IDENTIFIED[key] = identify(params, tool, spec, seed)
    return _IDENTIFIED[key]
