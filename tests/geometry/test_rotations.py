"""SO(3) exp/log: round trips up to 180 degrees, against an independent quaternion route."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from cosmos_lang.geometry.rotations import exp_so3, exp_so3_many, log_so3, skew
from cosmos_lang.geometry.transforms import matrix_from_quat

unit = st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.1)


@given(unit, st.floats(0.0, np.pi - 1e-9))
def test_log_inverts_exp_up_to_180_degrees(axis, angle):
    w = np.asarray(axis) / np.linalg.norm(axis) * angle
    np.testing.assert_allclose(log_so3(exp_so3(w)), w, atol=1e-7)


@given(unit, st.floats(0.0, np.pi))
def test_exp_matches_the_quaternion_formula(axis, angle):
    a = np.asarray(axis) / np.linalg.norm(axis)
    quat = np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * a])
    np.testing.assert_allclose(exp_so3(a * angle), matrix_from_quat(quat), atol=1e-12)


def test_log_at_exactly_180_degrees_returns_an_axis_of_length_pi():
    for a in (np.array([1.0, 0, 0]), np.array([0.0, 0.6, 0.8])):
        w = log_so3(2 * np.outer(a, a) - np.eye(3))
        assert abs(np.linalg.norm(w) - np.pi) < 1e-12
        assert abs(abs(w @ a) - np.pi) < 1e-9


@given(st.lists(unit, min_size=1, max_size=5), st.floats(0, 3))
def test_vectorised_exp_equals_the_single_one(axes, scale):
    W = np.asarray(axes) * scale
    np.testing.assert_allclose(exp_so3_many(W), np.stack([exp_so3(w) for w in W]), atol=1e-12)


def test_skew_is_the_cross_product():
    a, b = np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.1, -4.0])
    np.testing.assert_allclose(skew(a) @ b, np.cross(a, b))
