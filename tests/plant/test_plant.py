"""The simulated arm's physics: holding, energy, actuator limits, the wrist sensor."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.errors import SimulationError
from cosmos_lang.plant import Plant, Scene
from cosmos_lang.robot import Puma560
from cosmos_lang.runtime.gravity_hold import hold_with_gravity_compensation


@pytest.mark.parametrize("tool", ["none", "peg"])
def test_gravity_compensation_alone_holds_qn_for_2_s_without_friction(tool):
    plant, arm = Plant(Scene(tool=tool, friction=False)), Puma560(tool)
    result = hold_with_gravity_compensation(plant, arm, arm.named("qn"), 2.0)
    assert result.duration_s == pytest.approx(2.0)
    assert result.max_error_rad < 1e-3


def test_without_compensation_the_same_arm_falls():
    # The hold test above can fail: with no torque the arm leaves qn by far more than 1e-3 rad.
    plant, arm = Plant(Scene(friction=False)), Puma560()
    plant.reset(arm.named("qn"))
    plant.step(np.zeros(6), n_steps=200)
    assert np.max(np.abs(plant.q - arm.named("qn"))) > 0.05


def release_and_measure_energy_change(friction: bool, duration_s: float = 0.5) -> tuple[float, float]:
    """Total energy change [J] of the arm released at rest with no torque, and the kinetic energy then."""
    plant = Plant(Scene(friction=friction))
    plant.reset(np.radians([20, 30, -120, 30, 40, 10]))  # falls freely, no joint limit within 0.5 s
    e0 = sum(plant.energy())
    plant.step(np.zeros(6), n_steps=int(duration_s / plant.timestep_s))
    potential, kinetic = plant.energy()
    return potential + kinetic - e0, kinetic


def test_released_arm_without_friction_nearly_conserves_energy():
    change, kinetic = release_and_measure_energy_change(friction=False)
    # implicitfast at 1 ms is not symplectic; its drift stays well under 1 % of the energy in motion.
    assert abs(change) < 0.01 * kinetic


def test_released_arm_loses_energy_faster_with_friction():
    change_without, _ = release_and_measure_energy_change(friction=False)
    change_with, _ = release_and_measure_energy_change(friction=True)
    assert change_with < 0
    assert -change_with > 20 * abs(change_without)


def test_motor_torques_are_clamped_at_the_limits():
    plant, arm = Plant(), Puma560()
    plant.reset(arm.named("qn"))
    plant.step(np.full(6, 1e4))
    np.testing.assert_allclose(plant.applied_torque, arm.torque_limit)
    plant.step(np.full(6, -1e4))
    np.testing.assert_allclose(plant.applied_torque, -arm.torque_limit)


@pytest.mark.parametrize("tool", ["peg", "probe"])
def test_wrist_sensor_reads_the_weight_of_the_tool_at_rest(tool):
    plant, arm = Plant(Scene(tool=tool, friction=False)), Puma560(tool)
    hold_with_gravity_compensation(plant, arm, np.radians([10, 40, -170, 20, 30, 50]), 0.2)
    mass, com_flange, _ = arm.tool.mass_properties()
    T = plant.sensor_pose()
    R = T[:3, :3]
    weight = mass * np.array(arm.params.gravity_m_s2)  # [N], world
    wrench = plant.wrench_on_tool()
    force_world, torque_world = R @ wrench[:3], R @ wrench[3:]
    # Statics of the tool: flange force + weight = 0; moments about the sensor origin likewise.
    np.testing.assert_allclose(force_world, -weight, atol=1e-6)
    np.testing.assert_allclose(torque_world, -np.cross(R @ com_flange, weight), atol=1e-6)


def test_bad_commands_are_refused_not_simulated():
    plant = Plant()
    with pytest.raises(SimulationError, match="6 finite numbers"):
        plant.step([0.0] * 5)
    with pytest.raises(SimulationError, match="6 finite numbers"):
        plant.step([np.nan] + [0.0] * 5)
    with pytest.raises(SimulationError, match="joint angles"):
        plant.set_state(np.zeros(4))


def test_timestep_is_configurable():
    assert Plant().timestep_s == 0.001
    assert Plant(Scene(timestep_s=0.002)).timestep_s == 0.002


def test_a_non_finite_torque_is_refused_and_the_plant_keeps_working():
    plant = Plant()
    with pytest.raises(SimulationError, match="finite"):
        plant.step([np.nan, 0, 0, 0, 0, 0])
    plant.step(np.zeros(6))  # the error was reported once; stepping on is fine


def test_a_diverging_state_is_reported_every_time_it_happens():
    plant = Plant()
    for _ in range(2):
        plant.set_state(np.zeros(6), np.full(6, 1e12))  # runaway rates: MuJoCo resets the state
        with pytest.raises(SimulationError, match="diverged"):
            plant.step(np.zeros(6))


def test_the_pandas_smooth_friction_is_the_identified_sigmoid_each_step():
    """sim/panda.toml's joints: Tc tanh(qd / v_s) (Gaz et al.'s model), applied by the plant at each step from the rate
    at its start; MuJoCo's friction loss is off for them. Against the file's numbers (1e-12 N m)."""
    from cosmos_lang.robot.params import built_in_params_path, load_arm_params

    params = load_arm_params(built_in_params_path("panda"))
    plant = Plant(Scene(params=params, tool="none"))
    assert np.all(plant.model.dof_frictionloss == 0.0)
    qd = np.array([0.3, -0.05, 0.0, 0.2, -1.0, 0.01, 0.5])
    plant.set_state(params.configuration("ready"), qd)
    plant.step(np.zeros(7))
    Tc = np.array([link.coulomb_Nm for link in params.links])
    v_s = np.array([link.coulomb_smoothing_rad_s for link in params.links])
    np.testing.assert_allclose(plant.mujoco_data.qfrc_applied[:7], -Tc * np.tanh(qd / v_s), atol=1e-12)
    assert np.all(Plant(Scene(params=params, tool="none", friction=False)).mujoco_data.qfrc_applied == 0.0)
