"""The controller's pinocchio model: reference values and independent checks.

References: the issue's values (Corke's Robotics Toolbox `Puma560`), an
independent product of DH matrices, finite differences, and energy.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from cosmos_lang.geometry.transforms import dh_transform
from cosmos_lang.robot import Puma560


@pytest.fixture(scope="module")
def arm():
    return Puma560()


@pytest.fixture(scope="module")
def configurations(arm):
    rng = np.random.default_rng(20261213)
    return [rng.uniform(arm.q_min, arm.q_max) for _ in range(50)]


def test_frame6_at_qz(arm):
    T = arm.fkine(arm.named("qz"))
    np.testing.assert_allclose(T[:3, 3], [0.4521, -0.15005, 1.10363], atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-12)


def test_gravity_torque_at_qz(arm):
    # Reference given to 4 decimals.
    np.testing.assert_allclose(arm.gravity(arm.named("qz")), [0, 37.4837, 0.2489, 0, 0, 0], atol=6e-5)


def test_mass_matrix_at_qz_matches_the_toolbox(arm):
    # Corke's Robotics Toolbox, p560.inertia(qz), rounded to 4 decimals. Our link 3 has Izz
    # raised from 0.0125 to 0.020 (docs/model.md); at qz its z3 axis is parallel to joint 1's,
    # so exactly M11 grows by 0.0075.
    toolbox = np.array(
        [
            [3.9611, -0.1627, -0.1389, 0.0016, -0.0004, 0.0000],
            [-0.1627, 4.4566, 0.3727, 0.0000, 0.0019, 0.0000],
            [-0.1389, 0.3727, 0.9387, 0.0000, 0.0019, 0.0000],
            [0.0016, 0.0000, 0.0000, 0.1924, 0.0000, 0.0000],
            [-0.0004, 0.0019, 0.0019, 0.0000, 0.1713, 0.0000],
            [0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.1941],
        ]
    )
    toolbox[0, 0] += 0.020 - 0.0125
    np.testing.assert_allclose(arm.mass_matrix(arm.named("qz")), toolbox, atol=6e-5)


def test_fkine_equals_the_product_of_dh_matrices(arm, configurations):
    dh = [(link.d_m, link.a_m, link.alpha_rad) for link in arm.params.links]
    for q in configurations:
        T = np.eye(4)
        for q_i, (d, a, alpha) in zip(q, dh):
            T = T @ dh_transform(q_i, d, a, alpha)
        np.testing.assert_allclose(arm.fkine(q), T, atol=1e-12)


def test_jacobian_matches_finite_differences_of_fkine(arm, configurations):
    eps = 1e-6
    for q in configurations[:10]:
        J = arm.jacobian(q)
        T0 = arm.fkine(q)
        for j in range(6):
            dq = np.zeros(6)
            dq[j] = eps
            Tp, Tm = arm.fkine(q + dq), arm.fkine(q - dq)
            v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * eps)
            W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * eps) @ T0[:3, :3].T  # skew(w)
            w = np.array([W[2, 1], W[0, 2], W[1, 0]])
            np.testing.assert_allclose(J[:, j], np.concatenate([v, w]), atol=1e-8)


def test_mass_matrix_is_symmetric_positive_definite(arm, configurations):
    for q in configurations:
        M = arm.mass_matrix(q)
        np.testing.assert_allclose(M, M.T, atol=0)
        assert np.linalg.eigvalsh(M).min() > 0.1  # rotor inertia alone puts ~0.17 on each diagonal


def test_mass_matrix_carries_the_rotor_inertia(arm):
    q = arm.named("qn")
    with_rotors = arm.mass_matrix(q)
    arm.model.armature[:] = 0.0
    try:
        without = arm.mass_matrix(q)
    finally:
        arm.model.armature[:] = [link.armature_kgm2 for link in arm.params.links]
    np.testing.assert_allclose(with_rotors - without, np.diag([l.armature_kgm2 for l in arm.params.links]), atol=1e-12)


def test_gravity_is_the_gradient_of_potential_energy(arm, configurations):
    def potential(q):
        return pin.computePotentialEnergy(arm.model, arm.data, q)

    eps = 1e-6
    for q in configurations[:10]:
        grad = [(potential(q + eps * e) - potential(q - eps * e)) / (2 * eps) for e in np.eye(6)]
        np.testing.assert_allclose(arm.gravity(q), grad, atol=1e-6)


def test_bias_is_gravity_plus_velocity_terms_quadratic_in_qd(arm, configurations):
    rng = np.random.default_rng(1)
    for q in configurations[:10]:
        qd = rng.normal(size=6)
        c1 = arm.bias(q, qd) - arm.gravity(q)
        c2 = arm.bias(q, 2 * qd) - arm.gravity(q)
        np.testing.assert_allclose(c2, 4 * c1, atol=1e-10)
        # Power balance: qd^T (M_dot - 2 C) qd = 0, i.e. d/dt(1/2 qd^T M qd) = qd^T (tau - g) with qdd = M^-1 (tau - bias).
        eps = 1e-7
        M_dot = (arm.mass_matrix(q + eps * qd) - arm.mass_matrix(q - eps * qd)) / (2 * eps)
        assert qd @ (0.5 * M_dot @ qd - c1) == pytest.approx(0.0, abs=1e-6)


def test_tool_point_sits_on_the_flange_axis(arm):
    peg = Puma560("peg")
    q = arm.named("qn")
    T6, T_tool = peg.fkine(q), peg.tool_pose(q)
    np.testing.assert_allclose(np.linalg.inv(T6) @ T_tool[:, 3], [0, 0, 0.05625 + 0.100, 1], atol=1e-12)


def test_tool_mass_adds_its_lever_times_weight_to_the_gravity_torque():
    bare, peg = Puma560(), Puma560("peg")
    q = bare.named("qz")
    # At qz joints 2 and 3 turn about -y0; the peg's COM lies above frame {6}, so its lever
    # about each joint is the horizontal distance from that joint's axis to frame {6}.
    x6 = bare.fkine(q)[0, 3]
    x_elbow = bare.params.links[1].a_m
    weight = 0.2 * 9.81
    expected = [0.0, weight * x6, weight * (x6 - x_elbow), 0.0, 0.0, 0.0]
    np.testing.assert_allclose(peg.gravity(q) - bare.gravity(q), expected, atol=1e-12)


def test_the_operational_point_can_be_any_pose_in_frame_6():
    from cosmos_lang.geometry import Pose

    T_6_point = Pose((0.01, -0.02, 0.2), (np.cos(0.2), 0.0, np.sin(0.2), 0.0))
    arm = Puma560("probe", T_6_tool_point=T_6_point)
    q = arm.named("qn")
    np.testing.assert_allclose(arm.tool_pose(q), arm.fkine(q) @ T_6_point.matrix(), atol=1e-12)
    # the probe's mass is still carried
    np.testing.assert_allclose(arm.gravity(q), Puma560("probe").gravity(q), atol=1e-12)
