"""The simplest closed loop: a torque law of the measured joint state, every plant step."""

from __future__ import annotations

from typing import Callable

import numpy as np

from cosmos_lang.plant.plant import Plant

TorqueLaw = Callable[[np.ndarray, np.ndarray], np.ndarray]


def run_torque_law(plant: Plant, law: TorqueLaw, duration_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Apply `law(q, qd)` each step for `duration_s`: returns (times, q (steps, joints), applied torque (steps, joints))."""
    n = int(round(duration_s / plant.timestep_s))
    times, q_log, tau_log = np.empty(n), np.empty((n, plant.dof)), np.empty((n, plant.dof))
    t0 = plant.time_s
    for k in range(n):
        q, qd = plant.q, plant.qd
        times[k], q_log[k] = plant.time_s - t0, q
        plant.step(law(q, qd))
        tau_log[k] = plant.applied_torque
    return times, q_log, tau_log
