"""Rotations, quaternions and poses: round trips and group laws."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.transforms import (
    dh_fixed,
    dh_transform,
    matrix_from_quat,
    quat_from_matrix,
    rotation_aligning_z,
    rotx,
    roty,
    rotz,
    trans,
)

angles = st.floats(-2 * np.pi, 2 * np.pi, allow_nan=False)
coords = st.floats(-5.0, 5.0, allow_nan=False)
unit_quats = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(lambda v: np.linalg.norm(v) > 0.1)


def random_rotation(a: float, b: float, c: float) -> np.ndarray:
    return (rotz(a) @ roty(b) @ rotx(c))[:3, :3]


@given(angles, angles, angles)
def test_quaternion_round_trip_recovers_the_rotation(a, b, c):
    R = random_rotation(a, b, c)
    q = quat_from_matrix(R)
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12
    assert q[0] >= 0.0
    np.testing.assert_allclose(matrix_from_quat(q), R, atol=1e-12)


@given(unit_quats)
def test_matrix_from_quat_is_a_rotation(v):
    R = matrix_from_quat(v)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert abs(np.linalg.det(R) - 1.0) < 1e-12


def test_quat_from_matrix_is_exact_near_180_degrees():
    # The trace-only formula loses all precision here; Shepperd's method must not.
    for axis in (np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([1.0, 1.0, 1.0]) / np.sqrt(3)):
        R = 2.0 * np.outer(axis, axis) - np.eye(3)  # rotation by pi about `axis`
        q = quat_from_matrix(R)
        np.testing.assert_allclose(abs(q[1:]), abs(axis), atol=1e-12)
        assert abs(q[0]) < 1e-12


def test_elementary_rotations_turn_the_right_way():
    np.testing.assert_allclose(rotz(np.pi / 2)[:3, :3] @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(rotx(np.pi / 2)[:3, :3] @ [0, 1, 0], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(roty(np.pi / 2)[:3, :3] @ [0, 0, 1], [1, 0, 0], atol=1e-15)


@given(angles, coords, coords, angles)
def test_dh_transform_is_rz_tz_tx_rx(q, d, a, alpha):
    expected = rotz(q) @ trans(z_m=d) @ trans(x_m=a) @ rotx(alpha)
    np.testing.assert_allclose(dh_transform(q, d, a, alpha), expected, atol=1e-12)
    np.testing.assert_allclose(dh_transform(q, d, a, alpha), rotz(q) @ dh_fixed(d, a, alpha), atol=1e-12)


@given(st.lists(coords, min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 1e-3))
def test_rotation_aligning_z_points_z_along_the_direction(v):
    R = rotation_aligning_z(v)
    np.testing.assert_allclose(R[:, 2], np.asarray(v) / np.linalg.norm(v), atol=1e-12)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) > 0


@settings(max_examples=50)
@given(coords, coords, coords, angles, angles, angles, coords, coords, coords, angles, angles, angles)
def test_pose_composition_matches_matrices_and_inverts(x, y, z, a, b, c, u, v, w, d, e, f):
    T1 = trans(x, y, z) @ rotz(a) @ roty(b) @ rotx(c)
    T2 = trans(u, v, w) @ rotz(d) @ roty(e) @ rotx(f)
    P1, P2 = Pose.from_matrix(T1), Pose.from_matrix(T2)
    np.testing.assert_allclose((P1 @ P2).matrix(), T1 @ T2, atol=1e-10)
    np.testing.assert_allclose((P1 @ P1.inverse()).matrix(), np.eye(4), atol=1e-10)


def test_pose_normalises_its_quaternion_to_one_representative():
    assert Pose((0, 0, 0), (-2.0, 0, 0, 0)) == Pose()


@given(st.tuples(coords, coords, coords), unit_quats)
def test_a_pose_read_back_from_its_fields_is_the_pose_bit_for_bit(p, q):
    """What JSON keeps of a pose gives it back exactly (normalising again would move last bits)."""
    pose = Pose(p, q)
    assert Pose.from_stored(list(pose.position_m), list(pose.quat_wxyz)) == pose


def test_a_stored_quaternion_that_is_no_pose_s_normal_form_is_normalised():
    assert Pose.from_stored([0, 0, 0], [-2.0, 0, 0, 0]) == Pose()
    assert Pose.from_stored([1, 2, 3], [0.0, 0.0, 0.0, 3.0]).quat_wxyz == (0.0, 0.0, 0.0, 1.0)


@given(st.floats(-np.pi, np.pi), st.floats(-np.pi / 2, np.pi / 2), st.floats(-np.pi, np.pi))
def test_rpy_round_trips_through_the_matrix(roll, pitch, yaw):
    from cosmos_lang.geometry.transforms import rpy_from_matrix, rpy_matrix

    R = rpy_matrix(roll, pitch, yaw)
    np.testing.assert_allclose(rpy_matrix(*rpy_from_matrix(R)), R, atol=1e-9)
    np.testing.assert_allclose(R, rotz(yaw)[:3, :3] @ roty(pitch)[:3, :3] @ rotx(roll)[:3, :3], atol=1e-15)
