"""Mass properties of solid primitives, against voxel integration."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.shapes import Box, Cone, Cylinder, PlacedShape, Sphere, capsule_between, combined_inertia
from cosmos_lang.geometry.transforms import rotx


def voxel_inertia(inside, half_extent_m: float, mass_kg: float, n: int = 120) -> tuple[np.ndarray, np.ndarray]:
    """COM and inertia about it of a uniform solid given by an `inside(points)` test (midpoint rule)."""
    axis = (np.arange(n) + 0.5) / n * 2 * half_extent_m - half_extent_m
    X, Y, Z = np.meshgrid(axis, axis, axis, indexing="ij")
    points = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    points = points[inside(points)]
    m = mass_kg / len(points)
    com = points.mean(axis=0)
    r = points - com
    inertia = m * ((r * r).sum(axis=1).sum() * np.eye(3) - r.T @ r)
    return com, inertia


@pytest.mark.parametrize(
    "shape, inside",
    [
        (Box((0.1, 0.05, 0.2)), lambda p: np.all(np.abs(p) <= [0.1, 0.05, 0.2], axis=1)),
        (Cylinder(0.08, 0.15), lambda p: (p[:, 0] ** 2 + p[:, 1] ** 2 <= 0.08**2) & (np.abs(p[:, 2]) <= 0.15)),
        (Sphere(0.12), lambda p: (p**2).sum(axis=1) <= 0.12**2),
    ],
)
def test_principal_moments_match_voxel_integration(shape, inside):
    _, inertia = voxel_inertia(inside, 0.2, 2.0)
    # Midpoint voxels on a 120^3 grid: 1.5 % is well above the discretisation error.
    np.testing.assert_allclose(shape.inertia_about_centre(2.0), np.diag(inertia), rtol=0.015)


def test_combined_inertia_of_a_rotated_offset_pair_matches_voxels():
    rod = PlacedShape(Cylinder(0.03, 0.1), Pose.from_matrix(rotx(np.pi / 2)), mass_kg=1.0)  # rod along y
    ball = PlacedShape(Sphere(0.05), Pose((0.0, 0.0, 0.12)), mass_kg=1.0)
    mass, com, inertia = combined_inertia((rod, ball))
    assert mass == 2.0
    np.testing.assert_allclose(com, [0, 0, 0.06], atol=1e-15)
    # Independent: voxelise each solid with its own density (equal masses, different volumes).
    com_rod, i_rod = voxel_inertia(lambda p: (p[:, 0] ** 2 + p[:, 2] ** 2 <= 0.03**2) & (np.abs(p[:, 1]) <= 0.1), 0.11, 1.0)
    com_ball, i_ball = voxel_inertia(lambda p: (p**2).sum(axis=1) <= 0.05**2, 0.06, 1.0)
    com_ball = com_ball + [0, 0, 0.12]
    expected = np.zeros((3, 3))
    for m, c, i in ((1.0, com_rod, i_rod), (1.0, com_ball, i_ball)):
        r = c - com
        expected += i + m * (r @ r * np.eye(3) - np.outer(r, r))
    np.testing.assert_allclose(inertia, expected, rtol=0.02, atol=1e-6)


def test_capsule_between_spans_its_end_points():
    placed = capsule_between([0.1, 0.2, 0.3], [0.1, -0.2, 0.3], 0.05)
    T = placed.pose.matrix()
    h = placed.shape.half_length_m
    assert h == pytest.approx(0.2)
    np.testing.assert_allclose(T @ [0, 0, h, 1], [0.1, -0.2, 0.3, 1], atol=1e-12)
    np.testing.assert_allclose(T @ [0, 0, -h, 1], [0.1, 0.2, 0.3, 1], atol=1e-12)


def test_cone_vertices_are_centred_with_apex_up():
    v = Cone(0.1, 0.3).mesh_vertices(segments=16)
    np.testing.assert_allclose(v[0], [0, 0, 0.15])
    np.testing.assert_allclose(v[1:, 2], -0.15)
    np.testing.assert_allclose(np.hypot(v[1:, 0], v[1:, 1]), 0.1)


@pytest.mark.parametrize("make", [lambda: Box((0.1, 0.0, 0.1)), lambda: Sphere(-1.0), lambda: Cylinder(0.1, float("nan"))])
def test_degenerate_shapes_are_refused(make):
    with pytest.raises(ValueError):
        make()
