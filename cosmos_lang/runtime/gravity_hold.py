"""Hold a configuration with gravity compensation alone: Gamma = g(q) from the model.

The smallest closed loop there is (measured q in, model torque out). It
checks that the controller's model and the plant agree: if they do, an arm
released at rest stays where it is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosmos_lang.plant.plant import Plant
from cosmos_lang.robot.arm import Arm
from cosmos_lang.runtime.torque_loop import run_torque_law


@dataclass(frozen=True)
class HoldResult:
    q_start_rad: np.ndarray
    q_final_rad: np.ndarray
    max_error_rad: float  # largest |q - q_start| over all joints and all steps
    duration_s: float

    @property
    def final_error_rad(self) -> np.ndarray:
        return self.q_final_rad - self.q_start_rad


def hold_with_gravity_compensation(plant: Plant, arm: Arm, q_rad, duration_s: float) -> HoldResult:
    """Release the arm at rest at `q_rad` and command the model's gravity torque every step."""
    q_start = np.asarray(q_rad, dtype=float)
    plant.reset(q_start)
    times, q_log, _ = run_torque_law(plant, lambda q, qd: arm.gravity(q), duration_s)
    q_final = plant.q
    max_error = float(max(np.abs(q_log - q_start).max(initial=0.0), np.abs(q_final - q_start).max()))
    return HoldResult(q_start, q_final, max_error, plant.time_s)
