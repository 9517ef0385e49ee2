"""Path geometry: arcs through three points, G2 blends at every kind of junction, orientation along the path."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from cosmos_lang.geometry import Pose
from cosmos_lang.geometry.rotations import exp_so3, log_so3
from cosmos_lang.geometry.transforms import quat_from_matrix
from cosmos_lang.setpoints.path import ArcTo, LineTo, build_path, path_arc, path_through
from cosmos_lang.setpoints.path_pieces import Arc, Blend, arc_through

DOWN = (0.0, 1.0, 0.0, 0.0)  # tool z pointing down
coords = st.floats(-0.3, 0.3)
points = st.tuples(coords, coords, coords).map(np.array)


def _pose(p, quat=DOWN) -> Pose:
    return Pose(tuple(float(v) for v in p), quat)


def _square(blend_m=0.005, side_m=0.1):
    c = np.array([0.5, 0.0, 0.3])
    corners = [c + (side_m, 0, 0), c + (side_m, side_m, 0), c + (0, side_m, 0), c]
    return c, corners, path_through(_pose(c), [_pose(p) for p in corners], blend_m)


@settings(max_examples=200, deadline=None)
@given(points, points, points)
def test_the_arc_through_three_points_is_their_circle(a, b, c):
    sides = (np.linalg.norm(b - a), np.linalg.norm(c - b), np.linalg.norm(c - a))
    assume(min(sides) > 1e-3)
    assume(np.linalg.norm(np.cross(b - a, c - a)) > 1e-3 * max(sides) ** 2)  # clearly not on one line
    arc = arc_through(a, b, c)
    # independent: the centre is on the plane of the points and on the two bisector planes
    M = np.array([np.cross(b - a, c - a), b - a, c - a])
    rhs = np.array([M[0] @ a, 0.5 * (b @ b - a @ a), 0.5 * (c @ c - a @ a)])
    centre = np.linalg.solve(M, rhs)
    scale = max(1.0, np.linalg.norm(centre))
    np.testing.assert_allclose(arc.centre_m, centre, atol=1e-9 * scale)
    assert arc.radius_m == pytest.approx(np.linalg.norm(a - centre), rel=1e-9)
    u = np.linspace(0.0, arc.length_m, 2001)
    x = arc.geometry(u)[0]
    np.testing.assert_allclose(x[0], a, atol=1e-9 * scale)
    np.testing.assert_allclose(x[-1], c, atol=1e-9 * scale)
    assert np.min(np.linalg.norm(x - b, axis=1)) < arc.length_m / 1000  # it passes the via point, in order
    k_via = int(np.argmin(np.linalg.norm(x - b, axis=1)))
    assert 0 < k_via < len(u) - 1


def test_arc_derivatives_are_the_arclength_derivatives():
    arc = arc_through((0.5, 0.0, 0.2), (0.45, 0.05, 0.25), (0.4, 0.0, 0.3))
    u, h = np.linspace(0.01, arc.length_m - 0.01, 50), 1e-6
    x, t, k, dk = arc.geometry(u)
    plus, minus = arc.geometry(u + h), arc.geometry(u - h)
    np.testing.assert_allclose((plus[0] - minus[0]) / (2 * h), t, atol=1e-8)
    np.testing.assert_allclose((plus[1] - minus[1]) / (2 * h), k, atol=1e-6)
    np.testing.assert_allclose((plus[2] - minus[2]) / (2 * h), dk, atol=1e-4)
    np.testing.assert_allclose(np.linalg.norm(k, axis=1), 1.0 / arc.radius_m, rtol=1e-12)


@pytest.mark.parametrize(
    ("via", "end", "message"),
    [
        ((0.55, 0.0, 0.2), (0.6, 0.0, 0.2), "on one line"),  # via between the ends
        ((0.7, 0.0, 0.2), (0.6, 0.0, 0.2), "on one line"),  # via beyond the end
        ((0.5, 0.0, 0.2), (0.6, 0.0, 0.2), "start and via points are the same point"),
        ((0.55, 0.05, 0.2), (0.55, 0.05, 0.2), "via and end points are the same point"),
        ((0.55, 0.05, 0.2), (0.5, 0.0, 0.2), "full circle is two arcs"),
    ],
)
def test_an_arc_without_a_circle_is_refused_with_a_clear_message(via, end, message):
    with pytest.raises(ValueError, match=message):
        path_arc(_pose((0.5, 0.0, 0.2)), via, _pose(end))


def _junctions(path):
    """Position, tangent and curvature vector on both sides of every junction of pieces."""
    for k in range(1, len(path.pieces)):
        before, after = path.pieces[k - 1], path.pieces[k]
        left = [g[0] for g in (before.geometry(np.array([before.length_m]))[:3])]
        right = [g[0] for g in (after.geometry(np.array([0.0]))[:3])]
        yield k, left, right


def test_square_corners_are_rounded_with_g2_blends_within_the_radius():
    c, corners, path = _square()
    kinds = [type(p).__name__ for p in path.pieces]
    assert kinds == ["Line", "Blend", "Line", "Blend", "Line", "Blend", "Line"]
    for _, (x0, t0, k0), (x1, t1, k1) in _junctions(path):
        np.testing.assert_allclose(x1, x0, atol=1e-12)
        np.testing.assert_allclose(t1, t0, atol=1e-12)
        np.testing.assert_allclose(k1, k0, atol=1e-9)  # [1/m]: both 0 at a line
    s = np.linspace(0.0, path.length_m, 20001)
    x = path.geometry(s).position
    for corner in corners[:-1]:
        near = np.linalg.norm(x - corner, axis=1)
        assert near.min() <= 0.005  # the path passes within R of the via point
        # and leaves the polyline only inside the sphere of radius R about the corner
        off_line = np.minimum.reduce([np.abs(x[:, 0] - c[0] - 0.1), np.abs(x[:, 1] - c[1] - 0.1), np.abs(x[:, 0] - c[0]), np.abs(x[:, 1] - c[1])])
        assert np.all((off_line < 1e-12) | (np.linalg.norm(x - np.array(corners)[:, None], axis=2).min(axis=0) <= 0.005 + 1e-12))
    np.testing.assert_allclose(x[-1], corners[-1], atol=1e-12)


def test_blend_curvature_is_continuous_and_its_tabulation_is_by_arclength():
    _, _, path = _square()
    blend = path.pieces[1]
    assert isinstance(blend, Blend)
    u, h = np.linspace(0.0, blend.length_m, 801), 1e-7
    x, t, k, dk = blend.geometry(u)
    np.testing.assert_allclose(np.linalg.norm(t, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.sum(t * k, axis=1), 0.0, atol=1e-6)
    inner = u[1:-1]
    plus, minus = blend.geometry(inner + h), blend.geometry(inner - h)
    np.testing.assert_allclose((plus[0] - minus[0]) / (2 * h), t[1:-1], atol=1e-7)  # |dx/du| = 1: u is arclength
    np.testing.assert_allclose((plus[2] - minus[2]) / (2 * h), dk[1:-1], rtol=1e-4, atol=1e-2 * np.abs(dk).max() * 1e-3)
    # the scalar per-tick path gives the same numbers
    frames = np.array([np.concatenate(blend.frame(v)) for v in u])
    np.testing.assert_allclose(frames, np.hstack([x, t, k]), atol=1e-12)


@pytest.mark.parametrize("first", ["line", "arc"])
@pytest.mark.parametrize("second", ["line", "arc"])
def test_every_kind_of_corner_gets_a_g2_blend(first, second):
    start = np.array([0.5, 0.0, 0.2])
    corner, end = start + (0.1, 0.0, 0.0), start + (0.1, 0.1, 0.03)
    leg1 = ArcTo(tuple(start + (0.05, 0.02, 0.0)), _pose(corner), 0.01) if first == "arc" else LineTo(_pose(corner), 0.01)
    leg2 = ArcTo(tuple(corner + (0.02, 0.05, 0.01)), _pose(end)) if second == "arc" else LineTo(_pose(end))
    path = build_path(_pose(start), [leg1, leg2])
    assert [type(p).__name__ for p in path.pieces][1] == "Blend" and path.stops_m == ()
    for _, (x0, t0, k0), (x1, t1, k1) in _junctions(path):
        np.testing.assert_allclose(x1, x0, atol=1e-12)
        np.testing.assert_allclose(t1, t0, atol=1e-9)
        np.testing.assert_allclose(k1, k0, atol=1e-6 * max(1.0, np.linalg.norm(k0)))


def test_two_arcs_of_one_circle_need_no_blend_and_stay_on_it():
    centre, r = np.array([0.5, 0.0, 0.2]), 0.04
    P = lambda a: centre + r * np.array([np.cos(a), np.sin(a), 0.0])  # noqa: E731
    legs = [ArcTo(tuple(P(np.pi / 2)), _pose(P(np.pi)), blend_m=0.005), ArcTo(tuple(P(1.5 * np.pi)), _pose(P(2 * np.pi)))]
    path = build_path(_pose(P(0.0)), legs)
    assert [type(p) for p in path.pieces] == [Arc, Arc] and path.stops_m == ()
    assert path.length_m == pytest.approx(2 * np.pi * r, rel=1e-12)
    x = path.geometry(np.linspace(0.0, path.length_m, 10001)).position
    assert np.abs(np.linalg.norm(x - centre, axis=1) - r).max() < 1e-12


def test_a_corner_without_blend_is_a_stop():
    _, _, path = _square(blend_m=0.0)
    assert [type(p).__name__ for p in path.pieces] == ["Line"] * 4
    np.testing.assert_allclose(path.stops_m, [0.1, 0.2, 0.3], atol=1e-12)


def test_short_legs_shrink_the_blend_to_half_of_each():
    start = np.array([0.5, 0.0, 0.2])
    path = path_through(_pose(start), [_pose(start + (0.004, 0.0, 0.0)), _pose(start + (0.004, 0.1, 0.0))], blend_m=0.01)
    first, blend = path.pieces[0], path.pieces[1]
    assert first.length_m == pytest.approx(0.002, abs=1e-12)  # half of the 4 mm leg is left
    assert np.linalg.norm(blend.geometry(np.array([0.0]))[0][0] - (start + (0.002, 0, 0))) < 1e-12


def test_orientation_passes_the_via_orientations_with_continuous_rates():
    start = np.array([0.5, 0.0, 0.3])
    R0 = Pose((0, 0, 0), DOWN).rotation
    rotations = [exp_so3([0.0, 0.0, 0.6]) @ R0, exp_so3([0.3, 0.0, 1.2]) @ R0, R0]
    targets = [_pose(start + d, tuple(quat_from_matrix(R))) for d, R in zip([(0.1, 0, 0), (0.1, 0.1, 0), (0.0, 0.1, 0.05)], rotations)]
    path = path_through(_pose(start), targets, blend_m=0.01)
    knots = path.orientation.knots_m
    R_at = path.geometry(knots).rotation
    for R, expected in zip(R_at, [R0, *rotations]):
        np.testing.assert_allclose(R, expected, atol=1e-12)
    s, h = np.linspace(0.001, path.length_m - 0.001, 3001), 1e-6
    g, plus, minus = path.geometry(s), path.geometry(s + h), path.geometry(s - h)
    w_fd = np.array([log_so3(a @ b.T) for a, b in zip(plus.rotation, minus.rotation)]) / (2 * h)
    np.testing.assert_allclose(w_fd, g.omega, atol=1e-7)
    # w is C1 in s: no step anywhere (a step would show as a jump between grid neighbours)
    assert np.abs(np.diff(g.omega_rate, axis=0)).max() < 0.05 * np.abs(g.omega_rate).max()


def test_a_leg_that_only_turns_is_refused():
    start = _pose((0.5, 0.0, 0.3))
    turned = Pose(start.position_m, tuple(quat_from_matrix(exp_so3([0, 0, 0.5]) @ start.rotation)))
    with pytest.raises(ValueError, match="reorient on the spot"):
        path_through(start, [turned, _pose((0.6, 0.0, 0.3))])
    with pytest.raises(ValueError, match="no length"):
        path_through(start, [start])


@settings(max_examples=50, deadline=None)
@given(st.floats(0.0, 1.0), st.floats(-0.001, 0.001), st.sampled_from([0, 1, 3, 5]))
def test_nearest_point_and_distance_to_the_path(fraction, offset, piece):
    # offsets within 1 mm, less than the blends' smallest radius of curvature (3.4 mm): the foot point is the nearest
    _, _, path = _square()
    p = path.pieces[piece]
    u = 0.001 + fraction * (p.length_m - 0.002)
    x, t, _, _ = p.geometry(np.array([u]))
    normal = np.cross(t[0], (0.0, 0.0, 1.0))  # in the plane of the square, across the path
    s, distance = path.nearest(x[0] + offset * normal)
    assert distance == pytest.approx(abs(offset), abs=1e-7)
    assert s == pytest.approx(path.starts_m[piece] + u, abs=1e-5)
