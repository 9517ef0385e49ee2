"""The plant (MuJoCo) and the controller's model (pinocchio) agree to 1e-9.

Both are built from sim/puma560.toml by separate builders; this is what makes
a model-based controller's cancellation exact on the simulated arm.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.plant import Plant, Scene
from cosmos_lang.robot import Puma560

TOL = 1e-9


@pytest.mark.parametrize("tool", ["none", "peg", "probe"])
def test_pose_jacobian_mass_matrix_and_bias_agree_at_50_random_configurations(tool):
    plant, arm = Plant(Scene(tool=tool)), Puma560(tool)
    rng = np.random.default_rng(560)
    for _ in range(50):
        q = rng.uniform(arm.q_min, arm.q_max)
        qd = rng.uniform(-2.0, 2.0, size=6)  # [rad/s], brisk but realistic
        plant.set_state(q, qd)
        np.testing.assert_allclose(plant.frame6_pose(), arm.fkine(q), atol=TOL)
        np.testing.assert_allclose(plant.tool_pose(), arm.tool_pose(q), atol=TOL)
        np.testing.assert_allclose(plant.sensor_pose(), arm.flange_pose(q), atol=TOL)
        np.testing.assert_allclose(plant.site_jacobian("frame6"), arm.jacobian(q), atol=TOL)
        np.testing.assert_allclose(plant.site_jacobian("tool_point"), arm.tool_jacobian(q), atol=TOL)
        np.testing.assert_allclose(plant.mass_matrix(), arm.mass_matrix(q), atol=TOL)
        np.testing.assert_allclose(plant.bias_torque(), arm.bias(q, qd), atol=TOL)


def test_intermediate_dh_frames_agree_with_the_dh_product():
    from cosmos_lang.geometry.transforms import dh_transform

    plant, arm = Plant(), Puma560()
    q = np.radians([10, 50, -140, 20, 30, 40])
    plant.set_state(q)
    T = np.eye(4)
    for i, link in enumerate(arm.params.links, start=1):
        T = T @ dh_transform(q[i - 1], link.d_m, link.a_m, link.alpha_rad)
        np.testing.assert_allclose(plant.site_pose(f"frame{i}"), T, atol=TOL)
