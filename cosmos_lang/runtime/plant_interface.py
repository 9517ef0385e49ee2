"""`PlantInterface`: what the controller reads from the plant each tick, and how its torque reaches the motors.

On the ideal plant the readings are the simulator's exact joint angles, rates and
wrist wrench, and the torque acts in the tick it is commanded: the interface
passes them through unchanged. On any other plant (`PlantSpec`) the angles are
encoder counts, the rates are estimated from them (when the plant has no
tachometers), the wrench goes through the wrist sensor's model, moving obstacles
are seen through the tracker, and the command is delayed and rippled. The
random effects come from the run's seed (`plant_draw.streams`).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from cosmos_lang.control.state_estimation import JointRateEstimator, TrackedObstacle
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.plant.plant import Plant
from cosmos_lang.plant.plant_draw import streams
from cosmos_lang.plant.plant_spec import IDEAL, ActuationSpec, PlantSpec, RateSource
from cosmos_lang.plant.sensors import Actuators, Tracker, WristSensor, quantised
from cosmos_lang.setpoints.obstacles import Obstacle


STILL_WINDOW_TICKS = 20  # the window of `PlantInterface.resting_rate` on encoder angles


@dataclass(frozen=True)
class Reading:
    """One tick's sensor readings, as the controller gets them."""

    q_rad: np.ndarray  # (n,) joint angles (encoder counts on a realistic plant)
    qd_rad_s: np.ndarray  # (n,) joint rates (measured, or estimated from the angles)
    wrench: np.ndarray  # (6,) wrist sensor, sensor frame [N, N m]


class PlantInterface:
    """The controller's side of `plant` under `spec` (default: ideal), for one run from `seed`."""

    def __init__(self, plant: Plant, spec: PlantSpec = IDEAL, seed: int = 0, *, period_s: float, rate_filter_hz: float,
                 gear_ratios: Sequence[float] = (), obstacles: Sequence[Obstacle] = ()):
        self.plant, self.spec, self.seed = plant, spec, int(seed)
        self.exact = spec.is_ideal
        rng = streams(seed)
        sensors = spec.sensors
        self.resolution_rad = sensors.encoder_resolution_rad
        self.rates = JointRateEstimator(rate_filter_hz, period_s) if sensors.joint_rates == RateSource.ENCODERS else None
        self.wrist = None if sensors.wrist_exact else WristSensor(sensors, rng["wrist_sensor"], period_s)
        self.actuators = None if spec.actuation == ActuationSpec() else Actuators(spec.actuation, gear_ratios)
        moving = [o for o in obstacles if o.moving]
        self.tracked = {o.name: TrackedObstacle() for o in moving} if spec.tracker.rate_hz > 0 and moving else {}
        self.tracker = Tracker(spec.tracker, rng["tracker"], len(moving)) if self.tracked else None
        self._moving = moving
        self.reading: Reading | None = None  # the last tick's
        self._angles: deque[np.ndarray] = deque(maxlen=STILL_WINDOW_TICKS + 1)  # the last ticks' encoder angles
        self.period_s = period_s

    def read(self, t_s: float) -> Reading:
        """This tick's readings (call once per tick: the rate estimate and the sensor's filter advance)."""
        plant = self.plant
        if self.exact:
            self.reading = Reading(plant.q, plant.qd, plant.wrench_on_tool())
            return self.reading
        q = quantised(plant.q, self.resolution_rad)
        qd = self.rates.update(q) if self.rates is not None else plant.qd
        wrench = plant.wrench_on_tool()
        if self.wrist is not None:
            wrench = self.wrist.read(wrench, t_s)
        if self.tracker is not None:
            self._track(t_s)
        self.reading = Reading(q, qd, wrench)
        self._angles.append(q)
        return self.reading

    def resting_rate(self) -> float:
        """The largest joint rate by which to judge whether the arm is still [rad/s].

        Exactly the last reading's on the ideal plant; from encoder counts, their mean rate over the
        last STILL_WINDOW_TICKS ticks: one count's step is a spike of the rate estimate, not motion.
        """
        if self.exact or self.rates is None or len(self._angles) <= STILL_WINDOW_TICKS:
            return float(np.max(np.abs(self.reading.qd_rad_s)))
        return float(np.max(np.abs(self._angles[-1] - self._angles[0]))) / (STILL_WINDOW_TICKS * self.period_s)

    def angles(self) -> np.ndarray:
        """The encoders' angles now, without a tick's reading (nothing else advances)."""
        return quantised(self.plant.q, self.resolution_rad) if not self.exact else self.plant.q

    def command(self, tau_Nm: np.ndarray, steps: int) -> None:
        """Send this tick's torque; the plant steps `steps` timesteps with what reaches the motors."""
        if self.actuators is not None:
            tau_Nm = self.actuators.applied(tau_Nm, self.plant.q)
        self.plant.step(tau_Nm, steps)

    # -- moving obstacles --------------------------------------------------------

    def _track(self, t_s: float) -> None:
        def true_poses(at_s: float):
            return [(pose.position, pose.rotation) for pose in (o.pose_at(at_s)[0] for o in self._moving)]

        if self.tracker.observe(t_s, true_poses):
            for k, obstacle in enumerate(self._moving):
                sample = self.tracker.latest[k]
                if sample is not None and sample.captured_s > self.tracked[obstacle.name].captured_s - 1e-12:
                    self.tracked[obstacle.name].update(sample.captured_s, sample.position_m, sample.rotation)

    def obstacle_pose(self, obstacle: Obstacle, t_s: float) -> tuple[Pose, np.ndarray]:
        """(pose, twist) of `obstacle` as the controller knows it at `t_s`.

        Exactly its scripted trajectory without a tracker; with one, the tracker's estimate,
        or the pose the program declared until the first sample has arrived.
        """
        estimate = self.tracked.get(obstacle.name)
        if estimate is None:
            return obstacle.pose_at(t_s)
        if estimate.position_m is None:
            return obstacle.pose, np.zeros(6)
        return estimate.pose_at(t_s)

    def describe(self) -> dict:
        """Which plant and seed ran, for the recording's meta."""
        return {"name": self.spec.name, "seed": self.seed, "spec": self.spec.to_dict()}
