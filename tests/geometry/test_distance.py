"""Capsule-primitive signed distances (cosmos_lang.geometry.distance) against independent oracles.

- Point distance: dense sampling of the primitive's parametrised surface, refined locally around the
  best sample of every patch; the sign from a closed-form inside test.
- Capsule distance:
  1. brute force: the point distance (itself checked against the surface sampling) at 20001 points of
     the segment, then refined on the two cells around the best sample (f is convex, so the minimum
     lies there);
  2. coal (GJK) for separated cases, and coal.collide for the sign of penetrating ones;
  3. for separated cases, the separating-plane certificate: for any unit n,
     dist >= min(a.n, b.n) - r - h_primitive(n) (closed-form support functions), and
     dist <= |pa - pb|, so the two bracket the true distance.
Every tolerance below says why it is what it is.
"""

from __future__ import annotations

import math
import time

import coal
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from cosmos_lang.geometry import distance as plain
from cosmos_lang.geometry.distance import BOX, CAPSULE, CONE, CYLINDER, SPHERE
from cosmos_lang.geometry.distance_kernel import capsule_distance, point_signed_distance  # what the kernel calls
from cosmos_lang.validation.distances import coal_shape  # coal's conventions for our primitives

KINDS = (BOX, CYLINDER, CONE, SPHERE, CAPSULE)
NAMES = {BOX: "box", CYLINDER: "cylinder", CONE: "cone", SPHERE: "sphere", CAPSULE: "capsule"}
N_POINTS = 1000  # point cases per kind
N_CASES = 2000  # capsule cases per kind

# Rounding only: every quantity is O(1 m) and computed in a few dozen flops.
TOL_ROUND = 1e-12
# Point distance vs the surface sampling: the oracle's refinement goes down to 1e-15 in the surface
# parameters, so it is exact to rounding too (measured max ~1e-15).
TOL_POINT = 1e-12
# Capsule vs brute force: the brute force is exact to rounding (8 refinements of 200x); box, sphere
# and capsule are closed forms, and so are the cylinder and the cone when the segment enters them;
# otherwise their search stops at |f'(t)| <= 1e-12 m, which bounds f(t) - min f by 1e-12 m.
TOL_BRUTE = {BOX: 1e-13, SPHERE: 1e-13, CAPSULE: 1e-13, CYLINDER: 1.1e-12, CONE: 1.1e-12}
# Separating-plane certificate: exact for the closed forms. For the cylinder and the cone the bound
# also loses the normal's tilt out of the segment's normal plane, |n.u| <= 1e-12 m at the returned t
# (the segment's support is not smooth there): 1e-12 of error in rho plus 1e-12 of tilt. (The search
# can also stop on t's own resolution, f'' being huge for a segment grazing an edge; measured max
# 9.8e-13 m over 160 000 cases.)
TOL_CERT = {BOX: 1e-12, SPHERE: 1e-12, CAPSULE: 1e-12, CYLINDER: 2.1e-12, CONE: 2.1e-12}
# coal: its support functions inflate boxes, cylinders and cones by a factor 1 + 1e-10 on some sides
# (coal-library/coal, src/narrowphase/support_functions.cpp, "inflate"), i.e. up to ~0.9e-10 m for
# 0.5 m shapes (its own nearest points lie that far outside), plus its GJK tolerance, set to 1e-12
# (at 1e-13 it does not converge and returns DBL_MAX).
TOL_COAL = 2e-10
COAL_GJK_TOLERANCE = 1e-12


# ---------------------------------------------------------------- independent geometry (oracle side)
# (cache=False: numba's cache would key on this module's import name, which pytest's mode decides)


@njit(cache=False)
def _disc(u, v):
    """A smooth bijection of [0, 1]^2 onto the unit disc (Fong's elliptical map): no polar singularity."""
    x, y = 2.0 * u - 1.0, 2.0 * v - 1.0
    return x * math.sqrt(1.0 - 0.5 * y * y), y * math.sqrt(1.0 - 0.5 * x * x)


@njit(cache=False)
def _sphere(R, u, v, pole_x, half):
    """Sphere point, pole on z (u periodic) or on x (no singularity at the z pole); `half`: z >= 0 only."""
    theta = (math.pi if half and pole_x else 2.0 * math.pi) * u
    phi = (0.5 * math.pi if half and not pole_x else math.pi) * v
    a, b, c = R * math.cos(phi), R * math.sin(phi) * math.cos(theta), R * math.sin(phi) * math.sin(theta)
    return (a, b, c) if pole_x else (b, c, a)


@njit(cache=False)
def surface_point(kind, dims, patch, u, v):
    """Point (u, v) in [0, 1]^2 of one smooth patch of the primitive's surface (local frame).

    The patches overlap where one parametrisation is singular (poles), so that every surface
    point is a regular point of some patch: the local refinement then converges there.
    """
    if kind == BOX:
        k, sign, e1, e2 = patch // 2, 1.0 if patch % 2 == 0 else -1.0, 2.0 * u - 1.0, 2.0 * v - 1.0
        if k == 0:
            return sign * dims[0], e1 * dims[1], e2 * dims[2]
        if k == 1:
            return e1 * dims[0], sign * dims[1], e2 * dims[2]
        return e1 * dims[0], e2 * dims[1], sign * dims[2]
    R, L = dims[0], dims[1]
    c, s = math.cos(2.0 * math.pi * u), math.sin(2.0 * math.pi * u)
    if kind == CYLINDER:
        if patch == 0:
            return R * c, R * s, (2.0 * v - 1.0) * L
        x, y = _disc(u, v)
        return R * x, R * y, L if patch == 1 else -L
    if kind == CONE:  # the slant over the base disc (apex at its centre), then the base
        x, y = _disc(u, v)
        return R * x, R * y, 0.5 * L - L * math.sqrt(x * x + y * y) if patch == 0 else -0.5 * L
    if kind == SPHERE:
        return _sphere(R, u, v, patch == 1, False)
    if patch == 0:  # capsule: side, then each hemisphere in two parametrisations
        return R * c, R * s, (2.0 * v - 1.0) * L
    x, y, z = _sphere(R, u, v, patch % 2 == 0, True)
    return x, y, (L + z) if patch <= 2 else -(L + z)


N_PATCHES = {BOX: 6, CYLINDER: 3, CONE: 2, SPHERE: 2, CAPSULE: 5}


@njit(cache=False)
def _periodic_u(kind, patch):
    return (kind == CYLINDER and patch == 0) or kind == SPHERE or (kind == CAPSULE and (patch == 0 or patch % 2 == 1))


@njit(cache=False)
def _d2(kind, dims, patch, u, v, x):
    px, py, pz = surface_point(kind, dims, patch, u, v)
    return (px - x[0]) ** 2 + (py - x[1]) ** 2 + (pz - x[2]) ** 2


@njit(cache=False)
def surface_distance(kind, dims, x):
    """Unsigned distance from x to the surface: a 49 x 49 grid on every patch, then a pattern search
    (9 x 9 points, moved while it improves, then halved) around the best sample down to 1e-15."""
    n_patches = (6, 3, 2, 2, 5)[kind]
    best = math.inf
    n = 48
    for patch in range(n_patches):
        periodic = _periodic_u(kind, patch)
        bd, bu, bv = math.inf, 0.0, 0.0
        for i in range(n + 1):
            for j in range(n + 1):
                d = _d2(kind, dims, patch, i / n, j / n, x)
                if d < bd:
                    bd, bu, bv = d, i / n, j / n
        step = 1.0 / n
        while step > 1e-15:
            for _ in range(1000):  # move the pattern while it improves, then refine it
                cu, cv = bu, bv
                for i in range(-4, 5):
                    for j in range(-4, 5):
                        u, v = cu + 0.5 * i * step, min(max(cv + 0.5 * j * step, 0.0), 1.0)
                        if not periodic:
                            u = min(max(u, 0.0), 1.0)
                        d = _d2(kind, dims, patch, u, v, x)
                        if d < bd:
                            bd, bu, bv = d, u, v
                if bu == cu and bv == cv:
                    break
            step *= 0.5
        best = min(best, bd)
    return math.sqrt(best)


def inside(kind, dims, x):
    """Closed-form membership of the solid (local point x)."""
    r = math.hypot(x[0], x[1])
    if kind == BOX:
        return bool(np.all(np.abs(x) <= dims))
    if kind == CYLINDER:
        return r <= dims[0] and abs(x[2]) <= dims[1]
    if kind == CONE:
        hh = 0.5 * dims[1]
        return x[2] >= -hh and r * dims[1] <= dims[0] * (hh - x[2])
    if kind == SPHERE:
        return float(np.linalg.norm(x)) <= dims[0]
    return math.hypot(r, x[2] - np.clip(x[2], -dims[1], dims[1])) <= dims[0]


def surface_residual(kind, dims, X):
    """(n,) implicit-function residuals of local points X (n, 3): zero exactly on the surface."""
    r = np.hypot(X[:, 0], X[:, 1])
    d0, d1 = dims[:, 0], dims[:, 1]
    if kind == BOX:
        res = np.max(np.abs(X) - dims, axis=1)
    elif kind == CYLINDER:
        res = np.maximum(r - d0, np.abs(X[:, 2]) - d1)
    elif kind == CONE:
        res = np.maximum(-0.5 * d1 - X[:, 2], r - d0 * (0.5 * d1 - X[:, 2]) / d1)
    elif kind == SPHERE:
        res = np.linalg.norm(X, axis=1) - d0
    else:
        res = np.hypot(r, X[:, 2] - np.clip(X[:, 2], -d1, d1)) - d0
    return np.abs(res)


def support(kind, dims, N):
    """(n,) support function max_{y in solid} y.n for local unit directions N (n, 3)."""
    nxy, nz = np.hypot(N[:, 0], N[:, 1]), N[:, 2]
    d0, d1 = dims[:, 0], dims[:, 1]
    if kind == BOX:
        return np.sum(np.abs(N) * dims, axis=1)
    if kind == CYLINDER:
        return d0 * nxy + d1 * np.abs(nz)
    if kind == CONE:
        return np.maximum(0.5 * d1 * nz, -0.5 * d1 * nz + d0 * nxy)
    if kind == SPHERE:
        return d0 * np.linalg.norm(N, axis=1)
    return d0 * np.linalg.norm(N, axis=1) + d1 * np.abs(nz)


def segment_distance(X, A, B):
    """(n,) distances of points X to segments A-B (all (n, 3))."""
    U = B - A
    uu = np.sum(U * U, axis=1)
    t = np.where(uu > 0, np.clip(np.sum((X - A) * U, axis=1) / np.where(uu > 0, uu, 1.0), 0, 1), 0.0)
    return np.linalg.norm(X - A - t[:, None] * U, axis=1)


# ---------------------------------------------------------------- random cases


def random_rotation(rng):
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def random_dims(kind, rng):
    s = np.exp(rng.uniform(math.log(0.01), math.log(0.5), 3))  # 1 cm to 50 cm, log-uniform
    if kind == BOX:
        return s
    if kind == SPHERE:
        return np.array([s[0], 0.0, 0.0])
    if kind == CAPSULE and rng.random() < 0.1:
        s[1] = 0.0  # a capsule of zero length is a sphere
    return np.array([s[0], s[1], 0.0])


def extent(kind, dims):
    """Half-size of a bounding box of the primitive."""
    if kind == BOX:
        return float(np.max(dims))
    if kind == SPHERE:
        return float(dims[0])
    return float(max(dims[0], dims[1] + (dims[0] if kind == CAPSULE else 0.0)))


def random_surface_point(kind, dims, rng):
    return np.array(surface_point(kind, dims, int(rng.integers(N_PATCHES[kind])), rng.random(), rng.random()))


def unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def special_segment(kind, dims, rng):
    """A local segment in a degenerate position: along an axis, through the axis or apex, parallel to a face."""
    e = np.eye(3)[rng.integers(3)] * rng.choice([-1.0, 1.0])
    length = rng.uniform(0.0, 1.0)
    case = rng.integers(4)
    if case == 0:  # parallel to a primitive axis (to faces, or along the revolution axis)
        c = random_surface_point(kind, dims, rng) + unit(rng) * rng.uniform(-0.05, 0.05)
        return c - 0.5 * length * e, c + 0.5 * length * e
    if case == 1:  # on the z axis
        z0, z1 = rng.uniform(-1.0, 1.0, 2)
        return np.array([0.0, 0.0, z0]), np.array([0.0, 0.0, z1])
    if case == 2:  # through the axis, the apex or a vertex
        top = 0.5 * dims[1] if kind == CONE else (dims[2] if kind == BOX else 0.0)
        c = np.array([dims[0] if kind == BOX else 0.0, dims[1] if kind == BOX else 0.0, top])
        d = unit(rng) * length
        w = rng.random()
        return c - w * d, c + (1.0 - w) * d
    # degenerate: a single point
    c = random_surface_point(kind, dims, rng) + unit(rng) * rng.uniform(-0.1, 0.1)
    return c, c.copy()


def make_cases(kind, n, seed):
    """Random capsules around a random primitive: generic, near contact, special, far."""
    rng = np.random.default_rng(seed)
    cases = []
    for i in range(n):
        dims = random_dims(kind, rng)
        R, p = random_rotation(rng), rng.uniform(-0.5, 0.5, 3)
        radius = float(np.exp(rng.uniform(math.log(0.005), math.log(0.1))))
        mode, d = i % 5, unit(rng)
        length = rng.uniform(0.0, 1.0)
        if mode == 0:  # anywhere around it
            c = rng.uniform(-1.0, 1.0, 3) * (extent(kind, dims) + 0.3)
        elif mode == 1:  # near contact: a surface point moved by 0.1 um to 10 cm, either way
            c = random_surface_point(kind, dims, rng) + unit(rng) * 10.0 ** rng.uniform(-7, -1)
        elif mode == 2:
            c = None
        elif mode == 3:  # the segment's closest point near the surface, penetrating or not
            c = random_surface_point(kind, dims, rng) + unit(rng) * rng.uniform(-1.5, 1.5) * radius
        else:  # far
            c = unit(rng) * rng.uniform(1.0, 3.0)
        if c is None:
            a_l, b_l = special_segment(kind, dims, rng)
        else:
            w = rng.random()
            a_l, b_l = c - w * length * d, c + (1.0 - w) * length * d
        cases.append((dims, R, p, R @ a_l + p, R @ b_l + p, radius))
    return cases


@njit(cache=False)
def brute_force_sd(kind, dims, a, b):
    """min over t in [0, 1] of the point signed distance at a + t (b - a) (local a, b)."""
    x = np.empty(3)
    best, best_t = math.inf, 0.0
    n = 20001
    for i in range(n):
        t = i / (n - 1)
        for k in range(3):
            x[k] = a[k] + t * (b[k] - a[k])
        d = point_signed_distance(kind, dims, x)[0]
        if d < best:
            best, best_t = d, t
    h = 1.0 / (n - 1)
    for _ in range(8):  # f convex: the minimum is within one cell of the best sample
        lo, hi = max(best_t - h, 0.0), min(best_t + h, 1.0)
        for i in range(201):
            t = lo + (hi - lo) * i / 200
            for k in range(3):
                x[k] = a[k] + t * (b[k] - a[k])
            d = point_signed_distance(kind, dims, x)[0]
            if d < best:
                best, best_t = d, t
        h = (hi - lo) / 200
    return best


def z_to(v):
    """A rotation taking z to the unit vector v (for coal's capsule, along its z)."""
    z = np.array([0.0, 0.0, 1.0])
    axis, c = np.cross(z, v), float(z @ v)
    s = np.linalg.norm(axis)
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = axis / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * K + (1 - c) * K @ K


def coal_distance_and_collision(kind, dims, R, p, a, b, radius):
    length = float(np.linalg.norm(b - a))
    T1 = coal.Transform3s(R, p)
    T2 = coal.Transform3s(z_to((b - a) / length) if length > 0 else np.eye(3), 0.5 * (a + b))
    request = coal.DistanceRequest()
    request.gjk_tolerance = COAL_GJK_TOLERANCE
    result = coal.DistanceResult()
    distance = coal.distance(coal_shape(kind, dims), T1, coal.Capsule(radius, length), T2, request, result)
    collision = coal.CollisionResult()
    coal.collide(coal_shape(kind, dims), T1, coal.Capsule(radius, length), T2, coal.CollisionRequest(), collision)
    return distance, collision.isCollision()


# ---------------------------------------------------------------- point distance


@pytest.mark.parametrize("kind", KINDS, ids=NAMES.get)
def test_point_signed_distance_against_surface_sampling(kind):
    rng = np.random.default_rng(100 + kind)
    worst = 0.0
    for i in range(N_POINTS):
        dims = random_dims(kind, rng)
        e = extent(kind, dims)
        mode = i % 5
        if mode == 0:
            x = rng.uniform(-1.3, 1.3, 3) * e
        elif mode == 1:  # close to the surface, either side
            x = random_surface_point(kind, dims, rng) + unit(rng) * 10.0 ** rng.uniform(-8, -1)
        elif mode == 2:  # on an axis (the cylinder's and cone's radial direction is undefined there)
            x = np.zeros(3)
            x[2 if kind != BOX else rng.integers(3)] = rng.uniform(-1.3, 1.3) * e
        elif mode == 3:  # exactly a surface sample
            x = random_surface_point(kind, dims, rng)
        else:
            x = unit(rng) * rng.uniform(1.0, 3.0)
        d, cx, cy, cz, nx, ny, nz = point_signed_distance(kind, dims, x)
        oracle = surface_distance(kind, dims, x) * (-1.0 if inside(kind, dims, x) else 1.0)
        c, n = np.array([cx, cy, cz]), np.array([nx, ny, nz])
        assert abs(np.linalg.norm(n) - 1.0) <= TOL_ROUND
        assert np.linalg.norm(x - c - d * n) <= TOL_ROUND  # c = x - d n, inside or out
        assert surface_residual(kind, dims[None], c[None])[0] <= TOL_ROUND  # c on the surface
        # n is an outward normal at c: the plane through c normal to n supports the solid
        assert abs(support(kind, dims[None], n[None])[0] - n @ c) <= TOL_ROUND
        worst = max(worst, abs(d - oracle))
    print(f"\n{NAMES[kind]}: point distance vs surface sampling, {N_POINTS} points, max |error| {worst:.2e} m")
    assert worst <= TOL_POINT


@pytest.mark.parametrize("kind", KINDS, ids=NAMES.get)
def test_point_normals_within_rounding_of_edges_and_vertices(kind):
    """1e-18 to 1e-8 m from an edge or a vertex, x - c is rounding noise: the normal must still be valid."""
    rng = np.random.default_rng(200 + kind)
    for i in range(2000):
        dims = random_dims(kind, rng)
        v = random_surface_point(kind, dims, rng)
        if kind == BOX and i % 2:
            v = dims * rng.choice([-1.0, 1.0], 3)
        elif kind in (CYLINDER, CONE) and i % 2:
            theta = rng.uniform(0.0, 2.0 * math.pi)
            z = dims[1] * rng.choice([-1.0, 1.0]) if kind == CYLINDER else -0.5 * dims[1]
            v = np.array([dims[0] * math.cos(theta), dims[0] * math.sin(theta), z])  # a rim
        if kind == CONE and i % 3 == 0:
            v = np.array([0.0, 0.0, 0.5 * dims[1]])  # the apex
        x = v + unit(rng) * 10.0 ** rng.uniform(-18, -8)
        d, cx, cy, cz, nx, ny, nz = point_signed_distance(kind, dims, x)
        c, n = np.array([cx, cy, cz]), np.array([nx, ny, nz])
        assert abs(np.linalg.norm(n) - 1.0) <= TOL_ROUND
        assert surface_residual(kind, dims[None], c[None])[0] <= TOL_ROUND
        assert abs(support(kind, dims[None], n[None])[0] - n @ c) <= TOL_ROUND


def test_point_signed_distance_special_points():
    cone = np.array([0.1, 0.4, 0.0])  # apex at z = 0.2, base at z = -0.2
    d, cx, cy, cz, nx, ny, nz = point_signed_distance(CONE, cone, np.array([0.0, 0.0, 0.5]))
    assert (d, cx, cy, cz, nx, ny, nz) == pytest.approx((0.3, 0.0, 0.0, 0.2, 0.0, 0.0, 1.0), abs=1e-15)
    for kind, dims in ((CONE, cone), (CYLINDER, np.array([0.1, 0.2, 0.0])), (CAPSULE, np.array([0.1, 0.2, 0.0]))):
        for z in (-0.3, -0.2, -0.05, 0.0, 0.1, 0.2, 0.3):
            out = point_signed_distance(kind, dims, np.array([0.0, 0.0, z]))
            assert math.isclose(math.hypot(*out[4:]), 1.0, abs_tol=1e-15)
    d, *_ = point_signed_distance(BOX, np.array([0.1, 0.2, 0.3]), np.zeros(3))
    assert d == -0.1
    with pytest.raises(ValueError):
        point_signed_distance(7, cone, np.zeros(3))
    with pytest.raises(ValueError):
        capsule_distance(np.zeros(3), np.ones(3), 0.1, 7, cone, np.eye(3), np.zeros(3))


# ---------------------------------------------------------------- capsule distance


def check_outputs(kind, cases, outs):
    """Invariants that need no oracle. Returns the separating-plane certificate gaps (separated cases)."""
    dims = np.array([c[0] for c in cases])
    Rs, ps = np.array([c[1] for c in cases]), np.array([c[2] for c in cases])
    A, B, radius = np.array([c[3] for c in cases]), np.array([c[4] for c in cases]), np.array([c[5] for c in cases])
    rho, pa, pb, n = outs[:, 0], outs[:, 1:4], outs[:, 4:7], outs[:, 7:10]
    assert np.max(np.abs(np.linalg.norm(n, axis=1) - 1.0)) <= TOL_ROUND
    assert np.max(np.linalg.norm(pa - pb - rho[:, None] * n, axis=1)) <= TOL_ROUND
    n_local = np.einsum("kji,kj->ki", Rs, n)
    pb_local = np.einsum("kji,kj->ki", Rs, pb - ps)
    assert np.max(surface_residual(kind, dims, pb_local)) <= TOL_ROUND  # pb on the primitive
    # pa = x(t*) - r n: on the capsule's surface while the segment stays outside (n is then normal to
    # the segment, or t* an end), else in the capsule (the deepest point of the sphere at x(t*))
    to_core = segment_distance(pa, A, B) - radius
    assert np.max(to_core) <= TOL_ROUND
    assert np.max(np.abs(to_core[rho + radius > 1e-9]), initial=0.0) <= TOL_ROUND
    # n is the primitive's outward normal at pb, penetrating or not
    assert np.max(np.abs(support(kind, dims, n_local) - np.sum(n_local * pb_local, axis=1))) <= TOL_ROUND
    # separated: the plane normal to n separates, so min(a.n, b.n) - r - h(n) <= distance <= rho
    lower = np.minimum(np.sum(A * n, axis=1), np.sum(B * n, axis=1)) - radius
    lower -= support(kind, dims, n_local) + np.sum(ps * n, axis=1)
    separated = rho > 1e-9
    gaps = rho[separated] - lower[separated]
    assert np.min(gaps, initial=0.0) >= -TOL_ROUND
    return gaps


@pytest.mark.parametrize("kind", KINDS, ids=NAMES.get)
def test_capsule_distance_against_oracles(kind):
    cases = make_cases(kind, N_CASES, seed=kind)
    outs = np.array([capsule_distance(a, b, r, kind, dims, R, p) for dims, R, p, a, b, r in cases])
    gaps = check_outputs(kind, cases, outs)

    brute = np.array([brute_force_sd(kind, dims, R.T @ (a - p), R.T @ (b - p)) - r for dims, R, p, a, b, r in cases])
    err_brute = outs[:, 0] - brute

    err_coal, sign_ok, n_sign = [], 0, 0
    for (dims, R, p, a, b, r), rho in zip(cases, outs[:, 0]):
        if abs(rho) < 1e-6:  # within GJK/EPA's reach of contact: the sign is not coal's to decide
            continue
        distance, collision = coal_distance_and_collision(kind, dims, R, p, a, b, r)
        n_sign += 1
        sign_ok += collision == (rho < 0)
        if rho > 0:
            err_coal.append(rho - distance)
    err_coal = np.array(err_coal)
    n_pen = int(np.sum(outs[:, 0] < 0))
    print(
        f"\n{NAMES[kind]}: {N_CASES} cases ({n_pen} penetrating); vs brute force max |err| "
        f"{np.max(np.abs(err_brute)):.2e} m; vs coal ({len(err_coal)} separated) max |err| "
        f"{np.max(np.abs(err_coal)):.2e} m; certificate max gap {np.max(gaps):.2e} m; "
        f"sign agrees with coal.collide {sign_ok}/{n_sign}"
    )
    assert np.max(np.abs(err_brute)) <= TOL_BRUTE[kind]
    assert np.max(np.abs(err_coal)) <= TOL_COAL
    assert np.max(gaps) <= TOL_CERT[kind]
    assert sign_ok == n_sign
    assert 0.1 * N_CASES < n_pen < 0.9 * N_CASES  # both regimes are exercised


LATTICE = st.integers(-10, 10).map(lambda k: 0.05 * k)  # hits faces, rims, the axis and the apex exactly
QUARTER_TURNS = [
    np.eye(3),
    np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]]),
    np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]),
]


@settings(max_examples=300, deadline=None)
@given(
    kind=st.sampled_from(KINDS),
    size=st.tuples(*[st.sampled_from([0.05, 0.1, 0.25, 0.4])] * 3),
    a=st.tuples(LATTICE, LATTICE, LATTICE),
    b=st.tuples(LATTICE, LATTICE, LATTICE),
    radius=st.sampled_from([0.0, 0.05, 0.1]),
    turn=st.sampled_from([0, 1, 2]),
)
def test_capsule_distance_on_lattice_cases(kind, size, a, b, radius, turn):
    """Degenerate alignments: segments in face planes, along or through the axis, through the apex."""
    dims = np.array(size) if kind == BOX else np.array([size[0], size[1] if kind != SPHERE else 0.0, 0.0])
    R, p, a, b = QUARTER_TURNS[turn], np.array([0.05, 0.0, -0.05]), np.array(a), np.array(b)
    case = (dims, R, p, a, b, radius)
    outs = np.array([capsule_distance(a, b, radius, kind, dims, R, p)])
    gaps = check_outputs(kind, [case], outs)
    assert np.all(gaps <= TOL_CERT[kind])
    brute = brute_force_sd(kind, dims, R.T @ (a - p), R.T @ (b - p)) - radius
    assert abs(outs[0, 0] - brute) <= TOL_BRUTE[kind]


def test_capsule_distance_closed_cases():
    I, o = np.eye(3), np.zeros(3)
    dims = np.array([0.1, 0.3, 0.0])
    # along the cylinder's axis, right through: the deepest point is the centre, 0.1 from the side
    rho, *_ = capsule_distance(np.array([0, 0, -1.0]), np.array([0, 0, 1.0]), 0.02, CYLINDER, dims, I, o)
    assert rho == pytest.approx(-0.12, abs=1e-15)
    # a degenerate segment is a sphere: the point distance minus the radius
    x = np.array([0.3, -0.2, 0.5])
    for kind in KINDS:
        out = capsule_distance(x, x, 0.05, kind, dims, I, o)
        assert out[0] == pytest.approx(point_signed_distance(kind, dims, x)[0] - 0.05, abs=1e-15)
    # parallel to a box face, overhanging it: a plateau, rho is still exact
    box = np.array([0.1, 0.2, 0.3])
    rho, *_ = capsule_distance(np.array([-1.0, 0.5, 0.3]), np.array([1.0, 0.5, 0.3]), 0.1, BOX, box, I, o)
    assert rho == pytest.approx(0.2, abs=1e-15)


@pytest.mark.parametrize("kind", KINDS, ids=NAMES.get)
def test_the_plain_functions_are_the_compiled_ones(kind):
    """The checker's plain Python (distance.py) and the kernel's compiled twins (distance_kernel.py) agree to
    rounding on the oracle tests' cases: the oracles above, run on the compiled twins, hold for both."""
    cases = make_cases(kind, 200, seed=90 + kind)
    compiled = np.array([capsule_distance(a, b, r, kind, dims, R, p) for dims, R, p, a, b, r in cases])
    python = np.array([plain.capsule_distance(a, b, r, kind, dims, R, p) for dims, R, p, a, b, r in cases])
    np.testing.assert_allclose(python, compiled, rtol=0, atol=1e-14)
    x = np.array([c[3] for c in cases])
    compiled = np.array([point_signed_distance(kind, dims, xi) for (dims, *_), xi in zip(cases, x)])
    python = np.array([plain.point_signed_distance(kind, dims, xi) for (dims, *_), xi in zip(cases, x)])
    np.testing.assert_allclose(python, compiled, rtol=0, atol=1e-14)


@njit(cache=False)
def _call_loop(A, B, radius, kind, dims, Rs, ps, repeats):
    s = 0.0
    for _ in range(repeats):
        for i in range(A.shape[0]):
            s += capsule_distance(A[i], B[i], radius[i], kind, dims[i], Rs[i], ps[i])[0]
    return s


def test_report_time_per_call():
    """Prints (does not assert) the time per capsule_distance call from compiled code."""
    lines = []
    for kind in KINDS:
        cases = make_cases(kind, 2000, seed=50 + kind)
        arrays = [np.ascontiguousarray([c[k] for c in cases]) for k in (3, 4, 5, 0, 1, 2)]
        A, B, radius, dims, Rs, ps = arrays
        _call_loop(A, B, radius, kind, dims, Rs, ps, 1)  # compile, warm up
        best = math.inf
        for _ in range(5):  # the best of 5 runs, less exposed to the machine's load
            t0 = time.perf_counter()
            _call_loop(A, B, radius, kind, dims, Rs, ps, 10)
            best = min(best, (time.perf_counter() - t0) / (10 * len(cases)))
        lines.append(f"{NAMES[kind]:>8}: {best * 1e9:6.0f} ns per call")
    print("\ncapsule_distance from an njit loop (mixed random cases):\n" + "\n".join(lines))
