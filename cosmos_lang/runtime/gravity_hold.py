"""Hold a configuration with gravity compensation alone: Gamma = g(q) from the model.

The smallest closed loop there is (measured q in, model torque out). It
checks that the controller's model and the plant agree: if they do, an arm
released at rest stays where it is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosmos_lang.plant.plant import Plant
from cosmos_lang.robot.puma560 import Puma560


@dataclass(frozen=True)
class HoldResult:
    q_start_rad: np.ndarray
    q_final_rad: np.ndarray
    max_error_rad: float  # largest |q - q_start| over all joints and all steps
    duration_s: float

    @property
    def final_error_rad(self) -> np.ndarray:
        return self.q_final_rad - self.q_start_rad


def hold_with_gravity_compensation(plant: Plant, arm: Puma560, q_rad, duration_s: float) -> HoldResult:
    """Release the arm at rest at `q_rad` and command the model's gravity torque every step."""
    q_start = np.asarray(q_rad, dtype=float)
    plant.reset(q_start)
    n_steps = int(round(duration_s / plant.timestep_s))
    max_error = 0.0
    for _ in range(n_steps):
        plant.step(arm.gravity(plant.q))
        max_error = max(max_error, float(np.max(np.abs(plant.q - q_start))))
    return HoldResult(q_start, plant.q, max_error, n_steps * plant.timestep_s)
