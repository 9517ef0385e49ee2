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


def test_a_straight_line_move_is_tracked_on_the_simulated_arm():
    from cosmos_lang.setpoints import MotionLimits, StraightLine
    from cosmos_lang.geometry.rotations import exp_so3

    arm = Puma560("peg")
    plant = Plant(Scene(tool="peg"))  # friction on, compensation on: the default
    plant.reset(Q0)
    T0 = arm.tool_pose(Q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.10, -0.05, 0.08]
    T1[:3, :3] = exp_so3([0.0, 0.0, 0.5]) @ T0[:3, :3]
    move = StraightLine(Pose.from_matrix(T0), Pose.from_matrix(T1), MotionLimits(0.2, 1.0, 1.0, 4.0), "minimum_jerk")
    table = move.tabulate(np.arange(0.0, move.duration_s, 0.001))
    trace = run_two_rate(plant, OperationalSpaceController(arm), table, move.duration_s + 0.5)
    assert np.abs(trace.error[:, :3]).max() < 2e-3  # [m] during the move
    assert np.abs(trace.error[:, 3:]).max() < 1e-2  # [rad]
    np.testing.assert_allclose(arm.tool_pose(plant.q)[:3, 3], T1[:3, 3], atol=5e-4)


def test_goal_attraction_moves_at_most_at_v_max_and_arrives():
    from cosmos_lang.setpoints import GoalAttraction

    arm = Puma560("peg")
    plant = Plant(Scene(tool="peg"))
    plant.reset(Q0)
    T0 = arm.tool_pose(Q0)
    goal = Pose((T0[0, 3] - 0.1, T0[1, 3] + 0.15, T0[2, 3] - 0.15), Pose.from_matrix(T0).quat_wxyz)  # 23 cm away
    trace = run_two_rate(plant, OperationalSpaceController(arm), GoalAttraction(goal, v_max_m_s=0.1), 4.0)
    speed = np.linalg.norm(np.diff(trace.position_m, axis=0), axis=1) / np.diff(trace.time_s)
    assert speed.max() < 0.1 * 1.05  # Khatib's saturation: the cruise speed is v_max
    assert speed.max() > 0.1 * 0.9  # ... and it is reached, far from the goal
    np.testing.assert_allclose(trace.position_m[-1], goal.position, atol=1e-3)


@pytest.mark.parametrize("servo_hz, bandwidth_rad_s", [(1000, 100.0), (125, 0.3 * 125)])
def test_the_observer_s_bandwidth_comes_down_to_what_a_slow_servo_period_carries(servo_hz, bandwidth_rad_s):
    """Asked for 100 rad/s: at 1 kHz it gets it; at the 1987 rate of 125 Hz (8 ms, where 100 rad/s would be
    w dt = 0.8 and the discrete observer unstable) it gets 0.3 / period = 37.5 rad/s, and the arm still holds."""
    from cosmos_lang.runtime.servo_loop import ServoLoop

    arm = Puma560("peg")
    plant = Plant(Scene(tool="peg"))
    q0 = np.radians([0, 45, -160, 0, 45, 0])
    plant.reset(q0)
    config = ControllerConfig(servo_rate_hz=servo_hz, parameter_rate_hz=40, disturbance_observer_rad_s=100.0)
    controller = OperationalSpaceController(arm, config)
    loop = ServoLoop(plant, controller)
    assert loop.observer.l1 == pytest.approx(3 * bandwidth_rad_s, rel=1e-12)
    trace = run_two_rate(plant, controller, CartesianSample.at_rest(Pose.from_matrix(arm.tool_pose(q0))), 0.5)
    assert np.isfinite(trace.position_m).all() and np.abs(trace.position_m - arm.tool_pose(q0)[:3, 3]).max() < 1e-3
