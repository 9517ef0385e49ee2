"""The two-rate loop: the schedule of the two levels, and errors for rates that cannot run."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.control.osc import OperationalSpaceController
from cosmos_lang.errors import CosmosError
from cosmos_lang.geometry import Pose
from cosmos_lang.plant import Plant, Scene
from cosmos_lang.robot import Puma560
from cosmos_lang.runtime.two_rate import run_two_rate
from cosmos_lang.setpoints import CartesianSample, ControllerConfig

Q0 = np.radians([0, 45, -160, 0, 45, 0])


def hold(arm):
    return CartesianSample.at_rest(Pose.from_matrix(arm.tool_pose(Q0)))


@pytest.mark.parametrize("servo_hz, param_hz, ticks, evaluations", [(1000, 250, 1000, 250), (1000, 100, 1000, 100), (125, 40, 125, 40)])
def test_each_level_runs_at_its_rate(servo_hz, param_hz, ticks, evaluations):
    arm = Puma560("peg")
    plant = Plant(Scene(tool="peg"))
    plant.reset(Q0)
    controller = OperationalSpaceController(arm, ControllerConfig(servo_rate_hz=servo_hz, parameter_rate_hz=param_hz))
    trace = run_two_rate(plant, controller, hold(arm), 1.0)
    assert len(trace.time_s) == ticks
    assert trace.parameter_ticks.sum() == evaluations
    # at 125/40 Hz evaluations come at the first servo tick after each 25 ms mark: never late by a period
    gaps = np.diff(trace.time_s[trace.parameter_ticks])
    assert gaps.max() < 1.0 / param_hz + 1.0 / servo_hz + 1e-9
    assert plant.time_s == pytest.approx(1.0)
    assert np.abs(trace.error[:, :3]).max() < 1e-3  # holding: it stays put


def test_a_servo_rate_that_is_not_a_whole_number_of_plant_steps_is_refused():
    arm = Puma560()
    controller = OperationalSpaceController(arm, ControllerConfig(servo_rate_hz=300, parameter_rate_hz=100))
    with pytest.raises(CosmosError, match="300 Hz is not a whole number"):
        run_two_rate(Plant(), controller, hold(arm), 0.1)
