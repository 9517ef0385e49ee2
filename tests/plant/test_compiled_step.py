"""`compiled_step.step_plant` steps the plant exactly as `Plant.step` does, and sees MuJoCo's warnings."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.plant import Plant, Scene, compiled_step
from cosmos_lang.plant.compiled_step import step_plant

pytestmark = pytest.mark.skipif(not compiled_step.AVAILABLE, reason="no compiled step here (NUMBA_DISABLE_JIT, or no MuJoCo library)")

Q0 = np.radians([10, 40, -150, 20, 50, -30])


def compiled(plant: Plant, tau, steps: int) -> bool:
    h = plant.compiled_handles()
    return step_plant(h.model_address, h.data_address, h.ctrl, np.asarray(tau, dtype=float), steps, h.warnings)


def test_the_same_state_bit_for_bit_as_plant_step():
    rng = np.random.default_rng(3)
    a, b = Plant(Scene(tool="peg")), Plant(Scene(tool="peg"))
    a.reset(Q0)
    b.reset(Q0)
    for k in range(200):
        tau = rng.uniform(-20.0, 20.0, 6)
        steps = 1 + k % 3
        a.step(tau, steps)
        assert not compiled(b, tau, steps)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.qd, b.qd) and a.time_s == b.time_s
    assert np.array_equal(a.wrench_on_tool(), b.wrench_on_tool())
    assert np.array_equal(a.applied_torque, b.applied_torque)


def test_a_non_finite_torque_is_reported():
    plant = Plant(Scene(tool="peg"))
    plant.reset(Q0)
    assert compiled(plant, np.full(6, np.nan), 1)  # MuJoCo counted a bad control (and zeroed it)


def test_the_handles_are_live_views_of_the_plant():
    plant = Plant(Scene(tool="peg"))
    plant.reset(Q0)
    h = plant.compiled_handles()
    compiled(plant, np.zeros(6), 5)
    assert np.array_equal(h.qpos, plant.q) and np.array_equal(h.qvel, plant.qd)
    assert np.array_equal(h.wrench, plant.wrench_on_tool())
