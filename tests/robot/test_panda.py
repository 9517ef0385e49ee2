"""The Panda's parameter file (sim/panda.toml): Franka's modified DH table and limits, Gaz et al.'s dynamics.

Checked against computations that share nothing with the model builders: the modified-DH product of
Franka's table written out here, Franka's documented poses, and the gravity torque as the gradient of the
potential energy summed from the file's masses by that product. The MuJoCo plant and the pinocchio model
are built from the file by separate builders and must agree to 1e-9.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.errors import ModelError
from cosmos_lang.geometry.transforms import modified_dh_transform, trans
from cosmos_lang.plant import Plant, Scene
from cosmos_lang.robot.arm import Arm
from cosmos_lang.robot.params import DHConvention, built_in_params_path, load_arm_params

TOL = 1e-9
# Franka's table, row i: (a_{i-1} [m], d_i [m], alpha_{i-1} [rad]); the flange 0.107 m along z7.
FRANKA_DH = ((0.0, 0.333, 0.0), (0.0, 0.0, -np.pi / 2), (0.0, 0.316, np.pi / 2), (0.0825, 0.0, np.pi / 2),
             (-0.0825, 0.384, -np.pi / 2), (0.0, 0.0, np.pi / 2), (0.088, 0.0, np.pi / 2))
FLANGE_M = 0.107
# Franka's limits (rad, rad/s, N m) as its documentation lists them.
Q_MIN = (-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973)
Q_MAX = (2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973)
RATE_MAX = (2.1750,) * 4 + (2.6100,) * 3
TORQUE_MAX = (87.0,) * 4 + (12.0,) * 3
G_TOTAL_MASS_KG = 4.970684 + 0.646926 + 3.228604 + 3.587895 + 1.225946 + 1.666555 + 0.735522  # Gaz et al., table VIII


@pytest.fixture(scope="module")
def params():
    return load_arm_params(built_in_params_path("panda"))


def frames_by_the_table(q) -> list[np.ndarray]:
    """World poses of frames {1}..{7} and the flange: Craig's product of Franka's rows."""
    T, frames = np.eye(4), []
    for q_i, (a, d, alpha) in zip(q, FRANKA_DH):
        T = T @ modified_dh_transform(q_i, d, a, alpha)
        frames.append(T)
    return frames + [T @ trans(z_m=FLANGE_M)]


def test_the_file_is_franka_s_table_and_limits(params):
    assert params.dof == 7 and params.convention is DHConvention.MODIFIED
    for link, (a, d, alpha), lo, hi, rate, tau in zip(params.links, FRANKA_DH, Q_MIN, Q_MAX, RATE_MAX, TORQUE_MAX):
        assert (link.a_m, link.d_m) == (a, d) and link.alpha_rad == pytest.approx(alpha, abs=1e-15)
        assert (link.q_min_rad, link.q_max_rad, link.rate_limit_rad_s, link.torque_limit_Nm) == (lo, hi, rate, tau)
    assert sum(link.mass_kg for link in params.links) == pytest.approx(G_TOTAL_MASS_KG, abs=1e-12)
    assert set(params.tools) >= {"none", "peg", "probe", "hand"}


def test_the_flange_at_zero_angles_and_the_hand_at_the_ready_pose_are_franka_s(params):
    flange = Arm("none", params).flange_pose(np.zeros(7))
    np.testing.assert_allclose(flange[:3, 3], [0.088, 0.0, 0.926], atol=1e-12)  # the table's offsets summed
    np.testing.assert_allclose(flange[:3, :3], np.diag([1.0, -1.0, -1.0]), atol=1e-12)  # z7 points down
    # libfranka's O_T_EE with the hand at the ready pose: x 0.307 m, z 0.487 m, the TCP's axes (1, -1, -1)
    tcp = Arm("hand", params).tool_pose(params.configuration("ready"))
    np.testing.assert_allclose(tcp[:3, 3], [0.307, 0.0, 0.487], atol=1e-3)
    np.testing.assert_allclose(tcp[:3, :3], np.diag([1.0, -1.0, -1.0]), atol=1e-12)


@pytest.mark.parametrize("tool", ["none", "hand"])
def test_model_and_plant_follow_the_table_and_agree(params, tool):
    plant, arm = Plant(Scene(params=params, tool=tool)), Arm(tool, params)
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = rng.uniform(arm.q_min, arm.q_max)
        qd = rng.uniform(-2.0, 2.0, size=7)
        plant.set_state(q, qd)
        table = frames_by_the_table(q)
        for i in range(7):
            np.testing.assert_allclose(plant.site_pose(f"frame{i + 1}"), table[i], atol=TOL)
        np.testing.assert_allclose(arm.fkine(q), table[6], atol=TOL)
        np.testing.assert_allclose(arm.flange_pose(q), table[7], atol=TOL)
        np.testing.assert_allclose(plant.sensor_pose(), table[7], atol=TOL)
        np.testing.assert_allclose(plant.tool_pose(), arm.tool_pose(q), atol=TOL)
        np.testing.assert_allclose(plant.site_jacobian("tool_point"), arm.tool_jacobian(q), atol=TOL)
        np.testing.assert_allclose(plant.mass_matrix(), arm.mass_matrix(q), atol=TOL)
        np.testing.assert_allclose(plant.bias_torque(), arm.bias(q, qd), atol=TOL)


def potential_energy_J(params, q) -> float:
    """Sum of m g h over the links: each centre of mass placed by the table's product (frame {i} coordinates)."""
    g = np.asarray(params.gravity_m_s2)
    frames = frames_by_the_table(q)
    return -sum(link.mass_kg * g @ (frames[i] @ np.array([*link.com_m, 1.0]))[:3] for i, link in enumerate(params.links))


def test_gravity_torque_is_the_gradient_of_the_potential_energy(params):
    arm, rng, h = Arm("none", params), np.random.default_rng(19), 1e-6
    for _ in range(10):
        q = rng.uniform(arm.q_min, arm.q_max)
        gradient = [(potential_energy_J(params, q + h * e) - potential_energy_J(params, q - h * e)) / (2 * h)
                    for e in np.eye(7)]
        np.testing.assert_allclose(arm.gravity(q), gradient, atol=1e-7)  # central difference: O(h^2) ~ 1e-12 N m


def test_an_unknown_robot_names_the_built_in_ones():
    with pytest.raises(ModelError) as caught:
        built_in_params_path("kuka")
    assert "puma560" in caught.value.hint and "panda" in caught.value.hint


def test_inverse_kinematics_of_the_panda_continues_from_nearby_and_finds_far_poses(params):
    """No closed form for 7 joints: from a seed 0.1 rad away the solution is the nearby one (the posture continued,
    within 0.15 rad of where the pose was made); from the ready pose, any pose made within the limits is found."""
    from cosmos_lang.robot.ik import has_closed_form, reach

    arm = Arm("peg", params)
    assert not has_closed_form(arm) and has_closed_form(Arm("peg"))
    rng = np.random.default_rng(3)
    for _ in range(15):
        q = rng.uniform(arm.q_min + 0.2, arm.q_max - 0.2)
        T = arm.tool_pose(q)
        nearby = reach(arm, T, q + rng.uniform(-0.1, 0.1, 7))
        assert nearby is not None and np.max(np.abs(nearby - q)) < 0.15
        for found in (nearby, reach(arm, T, params.configuration("ready"))):
            assert found is not None and np.all(found >= arm.q_min) and np.all(found <= arm.q_max)
            np.testing.assert_allclose(arm.tool_pose(found), T, atol=1e-8)
    beyond = np.eye(4)
    beyond[:3, 3] = [1.5, 0.0, 0.5]  # 1.5 m out: the Panda reaches 0.855 m
    assert reach(arm, beyond, params.configuration("ready")) is None
