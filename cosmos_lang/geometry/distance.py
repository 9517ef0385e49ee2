"""Signed distance between a link's capsule and an obstacle primitive: plain Python, compiled by numba.

These functions are the readable reference and what the checker calls (a program's check needs a few
hundred distances, not numba's 0.2 s import); `distance_kernel.py` compiles the very same functions for
the avoidance kernel, which calls them every millisecond.

Conventions (those of shapes.py): every primitive is centred on its own frame.
  BOX      (0) dims = (hx, hy, hz) half extents.
  CYLINDER (1) dims = (radius, half_length, 0), solid and capped, axis z.
  CONE     (2) dims = (radius, height, 0), solid, base disc at z = -height/2, apex at +height/2.
  SPHERE   (3) dims = (radius, 0, 0).
  CAPSULE  (4) dims = (radius, half_length, 0), segment z in [-half_length, half_length].
A pose (R, p) maps x_world = R @ x_local + p. Distances are negative inside (penetration).

Method. The signed distance sd(x) to a convex set is convex, so along the link's segment
x(t) = a + t (b - a), t in [0, 1], f(t) = sd(x(t)) is convex and rho = min f - radius.
The minimiser t* is found
  SPHERE, CAPSULE: in closed form (segment-point, segment-segment);
  BOX, CYLINDER, CONE, segment entering the solid: exactly. Inside, sd is the max of the faces'
    functions (affine in t, or r(t) - R), and that max is below sd outside, so when its minimum
    is <= 0 it is min f: at an end, at a piece's own minimum or where two pieces cross;
  BOX, segment outside: exactly, the squared distance being piecewise quadratic in t
    (breakpoints where a coordinate crosses +-h): each piece is minimised analytically;
  CYLINDER, CONE, segment outside: f is then C1 and f'(t) = n(x(t)).(b - a); a bracketed root
    search on f' (Illinois and bisection) to |f'| <= 1e-12 m, which bounds the error of rho by
    1e-12 m and the normal's tilt by 1e-12 m / |b - a|.
Everything else (closest points, normal) comes from the point distance at x(t*), so
pa - pb = rho * n holds by construction, penetrating or not.
Written for numba: no np.dot / @ / np.linalg (they need SciPy's BLAS), and no allocation: scalars and tuples.
"""

from __future__ import annotations

import math

BOX, CYLINDER, CONE, SPHERE, CAPSULE = 0, 1, 2, 3, 4

_SLOPE = 1e-12  # [m] |f'(t)| at which the cylinder's and the cone's search stops
_MAX_STEPS = 200  # a safeguard: the bracket at least halves every 3 steps, 1e-15 wide in ~150


def _box(hx, hy, hz, x, y, z):
    qx, qy, qz = abs(x) - hx, abs(y) - hy, abs(z) - hz
    if qx > 0.0 or qy > 0.0 or qz > 0.0:
        cx, cy, cz = min(max(x, -hx), hx), min(max(y, -hy), hy), min(max(z, -hz), hz)
        dx, dy, dz = x - cx, y - cy, z - cz
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        if d > 0.0:
            return d, cx, cy, cz, dx / d, dy / d, dz / d
    # inside (or on the surface): the nearest face is the one with the largest q
    sx, sy, sz = math.copysign(1.0, x), math.copysign(1.0, y), math.copysign(1.0, z)
    if qx >= qy and qx >= qz:
        return qx, sx * hx, y, z, sx, 0.0, 0.0
    if qy >= qz:
        return qy, x, sy * hy, z, 0.0, sy, 0.0
    return qz, x, y, sz * hz, 0.0, 0.0, sz


def _cylinder2(radius, half, r, z):
    """(d, r_c, z_c, n_r, n_z) in the half-plane r >= 0: a 2-D box [-radius, radius] x [-half, half]."""
    qr, qz = r - radius, abs(z) - half
    if qr > 0.0 or qz > 0.0:
        rc, zc = min(r, radius), min(max(z, -half), half)
        d = math.sqrt((r - rc) ** 2 + (z - zc) ** 2)
        if d > 0.0:
            return d, rc, zc, (r - rc) / d, (z - zc) / d
    if qr >= qz:
        return qr, radius, z, 1.0, 0.0
    sz = math.copysign(1.0, z)
    return qz, r, sz * half, 0.0, sz


def _cone2(radius, height, r, z):
    """(d, r_c, z_c, n_r, n_z) to the triangle (0,-h/2), (radius,-h/2), (0,h/2), for r >= 0: only
    the base and the slant, the axis edge being no surface (and, for r >= 0, never the nearest)."""
    hh = 0.5 * height
    s = math.sqrt(radius * radius + height * height)
    nsr, nsz = height / s, radius / s  # outward normal of the slant
    db = -hh - z  # signed distances to the base plane and to the slant line
    ds = (r - radius) * nsr + (z + hh) * nsz
    if db <= 0.0 and ds <= 0.0:  # inside: the nearest of the two face planes
        if db >= ds:
            return db, r, -hh, 0.0, -1.0
        return ds, r - ds * nsr, z - ds * nsz, nsr, nsz
    # outside: the regions of the two faces, then of the two vertices. On a face the normal is
    # the face's, not (x - c) / d, which is rounding noise for a point within ~1e-17 of the face.
    w = ((radius - r) * radius + (z + hh) * height) / (s * s)  # slant parameter, rim 0 to apex 1
    if ds > 0.0 and 0.0 < w < 1.0:
        return ds, r - ds * nsr, z - ds * nsz, nsr, nsz
    if db > 0.0 and r <= radius:
        return db, r, -hh, 0.0, -1.0
    rc, zc = (0.0, hh) if w >= 1.0 else (radius, -hh)  # the apex, or the base rim
    d = math.sqrt((r - rc) ** 2 + (z - zc) ** 2)
    nr, nz = ((r - rc) / d, (z - zc) / d) if d > 0.0 else (nsr, nsz)
    if w >= 1.0 and nz * nsr < nr * nsz:  # z - h/2 rounded (d ~ 1 ulp): back into the apex's normal cone
        nr, nz = nsr, nsz
    return d, rc, zc, nr, nz


def _point(kind, d0, d1, d2, x, y, z):
    """Signed distance, closest surface point and outward normal, all primitive-local."""
    if kind == BOX:
        return _box(d0, d1, d2, x, y, z)
    if kind == SPHERE or kind == CAPSULE:
        zc = min(max(z, -d1), d1) if kind == CAPSULE else 0.0  # nearest point of the core
        vx, vy, vz = x, y, z - zc
        v = math.sqrt(vx * vx + vy * vy + vz * vz)
        if v > 0.0:
            nx, ny, nz = vx / v, vy / v, vz / v
        else:  # on the core: any direction normal to the axis is a valid normal
            nx, ny, nz = 1.0, 0.0, 0.0
        return v - d0, d0 * nx, d0 * ny, zc + d0 * nz, nx, ny, nz
    # solids of revolution: 2-D problem in the (radial, z) half-plane, lifted back
    r = math.sqrt(x * x + y * y)
    if kind == CYLINDER:
        d, rc, zc, nr, nz = _cylinder2(d0, d1, r, z)
    elif kind == CONE:
        d, rc, zc, nr, nz = _cone2(d0, d1, r, z)
    else:
        raise ValueError("unknown primitive kind")
    ux, uy = (x / r, y / r) if r > 0.0 else (1.0, 0.0)  # on the axis any radial direction does
    return d, rc * ux, rc * uy, zc, nr * ux, nr * uy, nz


def point_signed_distance(kind, dims, x_local):
    """(d, cx, cy, cz, nx, ny, nz): signed distance from a primitive-local point to the surface,
    the closest surface point and the outward unit normal there (local coordinates)."""
    return _point(kind, dims[0], dims[1], dims[2], x_local[0], x_local[1], x_local[2])


def _piece(A, B, v, a, u, h):
    """Add coordinate a + t u's term to the quadratic A t^2 + 2 B t + ... if outside its slab at v."""
    if v > h:
        return A + u * u, B + u * (a - h)
    if v < -h:
        return A + u * u, B + u * (a + h)
    return A, B


def _box_inside(h0, h1, h2, a0, a1, a2, u0, u1, u2, t):
    """max_i |x_i(t)| - h_i: sd inside the box, below it outside."""
    return max(abs(a0 + t * u0) - h0, abs(a1 + t * u1) - h1, abs(a2 + t * u2) - h2)


def _div(x, y):
    return x / y if y != 0.0 else -1.0  # -1: no candidate in [0, 1]


def _box_t(h0, h1, h2, a0, a1, a2, u0, u1, u2):
    """Exact minimiser over [0, 1] of the box's signed distance along a + t u."""
    lo, hi = 0.0, 1.0  # clip the segment to the box (Liang-Barsky): does it enter?
    for a, u, h in ((a0, u0, h0), (a1, u1, h1), (a2, u2, h2)):
        if u != 0.0:
            t1, t2 = (-h - a) / u, (h - a) / u
            lo, hi = max(lo, min(t1, t2)), min(hi, max(t1, t2))
        elif abs(a) > h:
            hi = -1.0
    if lo <= hi:  # min of _box_inside, convex piecewise linear: at t = 1 or where a rising line
        # |u_i| t + s_i a_i - h_i (s_i = sign u_i) meets a falling one -|u_j| t - s_j a_j - h_j
        s0, s1, s2 = math.copysign(1.0, u0), math.copysign(1.0, u1), math.copysign(1.0, u2)
        r0, r1, r2 = s0 * a0 - h0, s1 * a1 - h1, s2 * a2 - h2
        q0, q1, q2 = -s0 * a0 - h0, -s1 * a1 - h1, -s2 * a2 - h2
        p0, p1, p2 = abs(u0), abs(u1), abs(u2)
        best_t, best_f = 0.0, _box_inside(h0, h1, h2, a0, a1, a2, u0, u1, u2, 0.0)
        for t in (1.0, _div(q0 - r0, p0 + p0), _div(q1 - r0, p0 + p1), _div(q2 - r0, p0 + p2),
                  _div(q0 - r1, p1 + p0), _div(q1 - r1, p1 + p1), _div(q2 - r1, p1 + p2),
                  _div(q0 - r2, p2 + p0), _div(q1 - r2, p2 + p1), _div(q2 - r2, p2 + p2)):
            if 0.0 < t <= 1.0:
                f = _box_inside(h0, h1, h2, a0, a1, a2, u0, u1, u2, t)
                if f < best_f:
                    best_t, best_f = t, f
        if best_f <= 0.0:  # it enters or touches: that is min sd (else rounding: outside)
            return best_t
    # outside: the squared distance is piecewise quadratic, breakpoints where x_i(t) = +-h_i
    bp = (0.0, 1.0, _div(-h0 - a0, u0), _div(h0 - a0, u0), _div(-h1 - a1, u1), _div(h1 - a1, u1),
          _div(-h2 - a2, u2), _div(h2 - a2, u2))
    best_t, best_g = 0.0, math.inf
    for tl in bp:  # each piece [tl, tr] between consecutive breakpoints
        if not (0.0 <= tl < 1.0):
            continue
        tr = 1.0
        for tb in bp:
            if tl < tb < tr:
                tr = tb
        m = 0.5 * (tl + tr)  # which coordinates are outside their slab on this piece
        A, B = _piece(0.0, 0.0, a0 + m * u0, a0, u0, h0)
        A, B = _piece(A, B, a1 + m * u1, a1, u1, h1)
        A, B = _piece(A, B, a2 + m * u2, a2, u2, h2)
        t = min(max(-B / A, tl), tr) if A > 0.0 else m
        g = max(abs(a0 + t * u0) - h0, 0.0) ** 2 + max(abs(a1 + t * u1) - h1, 0.0) ** 2
        g += max(abs(a2 + t * u2) - h2, 0.0) ** 2
        if g < best_g:
            best_t, best_g = t, g
    return best_t


def _segment_axis_t(a0, a1, a2, u0, u1, u2, half):
    """Closed-form t of the closest pair between a + t u and the z-axis segment [-half, half].

    Ericson, Real-Time Collision Detection 5.1.9, with the axis as the second segment.
    """
    A = u0 * u0 + u1 * u1 + u2 * u2
    if A <= 1e-300:
        return 0.0
    E = 4.0 * half * half  # axis: (0, 0, -half) + s (0, 0, 2 half)
    C = u0 * a0 + u1 * a1 + u2 * (a2 + half)
    if E <= 1e-300:
        return min(max(-C / A, 0.0), 1.0)
    F = 2.0 * half * (a2 + half)
    Bv = 2.0 * half * u2
    denom = A * E - Bv * Bv  # 0 when parallel: then any t with a feasible s is a closest pair
    t = min(max((Bv * F - C * E) / denom, 0.0), 1.0) if denom > 0.0 else 0.0
    s = (Bv * t + F) / E
    if s < 0.0:
        t = min(max(-C / A, 0.0), 1.0)
    elif s > 1.0:
        t = min(max((Bv - C) / A, 0.0), 1.0)
    return t


def _crossings(a0, a1, u0, u1, cross, k, m):
    """The t where |(a0, a1) + t (u0, u1)| = k + m t (the squared equation: a spurious root is harmless).

    Every coefficient is a product, never a difference of near-equal squares: the discriminant
    |k u - m a|^2 - cross^2 (cross = a x u) stays accurate when the segment passes near the axis.
    """
    nu, na = math.sqrt(u0 * u0 + u1 * u1), math.sqrt(a0 * a0 + a1 * a1)
    w = math.sqrt((k * u0 - m * a0) ** 2 + (k * u1 - m * a1) ** 2)
    A = (nu - abs(m)) * (nu + abs(m))
    B = a0 * u0 + a1 * u1 - m * k
    C = (na - abs(k)) * (na + abs(k))
    q = -(B + math.copysign(math.sqrt(max((w - abs(cross)) * (w + abs(cross)), 0.0)), B))
    return (q / A if A != 0.0 else math.nan), (C / q if q != 0.0 else math.nan)


def _inside_t(kind, d0, d1, a0, a1, a2, u0, u1, u2):
    """(t, m): the minimum m over [0, 1] of the max of the faces' functions, which is sd inside
    (r - R, +-z - L; or the base's and the slant's) and below sd outside: when m <= 0, m = min f.

    It is convex (r(t) is), so its minimum is at an end, at a piece's own minimum, or where two
    pieces cross: closed forms.
    """
    al, be, cross = u0 * u0 + u1 * u1, a0 * u0 + a1 * u1, a0 * u1 - a1 * u0
    t_axis = -be / al if al > 0.0 else 0.0  # the closest approach to the axis: min of r(t)
    if kind == CYLINDER:
        r1, r2 = _crossings(a0, a1, u0, u1, cross, d0 - d1 + a2, u2)  # r - R = z - L
        r3, r4 = _crossings(a0, a1, u0, u1, cross, d0 - d1 - a2, -u2)  # r - R = -z - L
        t5 = -a2 / u2 if u2 != 0.0 else 0.0  # the caps' pieces cross at z = 0
    else:  # cone, base = slant: h r = R h - (s + R) (z + h/2)
        h, sR = d1, math.sqrt(d0 * d0 + d1 * d1) + d0
        r1, r2 = _crossings(a0, a1, u0, u1, cross, d0 - sR * (a2 + 0.5 * h) / h, -sR * u2 / h)
        # the slant's own minimum, h r'(t) = -R u2, with al r^2 = (al t + be)^2 + cross^2
        den = (h * math.sqrt(al) - d0 * abs(u2)) * (h * math.sqrt(al) + d0 * abs(u2))
        r3 = r4 = t5 = math.nan
        if den > 0.0:  # (then al > 0)
            off = d0 * abs(u2 * cross) / math.sqrt(den)
            r3, r4 = (-be + off) / al, (-be - off) / al
    best_t, best_f, s = 0.0, math.inf, math.sqrt(d0 * d0 + d1 * d1)
    for t in (0.0, 1.0, t_axis, t5, r1, r2, r3, r4):
        if 0.0 <= t <= 1.0:  # false for nan
            r, z = math.sqrt((a0 + t * u0) ** 2 + (a1 + t * u1) ** 2), a2 + t * u2
            if kind == CYLINDER:
                f = max(r - d0, abs(z) - d1)
            else:
                f = max(-0.5 * d1 - z, ((r - d0) * d1 + (z + 0.5 * d1) * d0) / s)
            if f < best_f:
                best_t, best_f = t, f
    return best_t, best_f


def _f_slope(kind, d0, d1, a0, a1, a2, u0, u1, u2, t):
    d, cx, cy, cz, nx, ny, nz = _point(kind, d0, d1, 0.0, a0 + t * u0, a1 + t * u1, a2 + t * u2)
    return d, nx * u0 + ny * u1 + nz * u2  # f(t) and a subgradient (the normal is sd's gradient)


def _search_t(kind, d0, d1, a0, a1, a2, u0, u1, u2):
    """Minimiser over [0, 1] of f(t) = sd(a + t u) when the segment is outside the solid.

    f is then convex and C1, so t* is an end or the root of f' = n.u: Illinois regula falsi on f',
    a bisection every third step. It stops at |f'(t)| <= _SLOPE, which bounds the error in both
    f (f(t) - f* <= |f'(t)| |t - t*|) and the normal's tilt (|n.u| / |u|).
    """
    f_lo, g_lo = _f_slope(kind, d0, d1, a0, a1, a2, u0, u1, u2, 0.0)
    if g_lo >= -_SLOPE:  # not decreasing at 0 (covers a == b)
        return 0.0
    f_hi, g_hi = _f_slope(kind, d0, d1, a0, a1, a2, u0, u1, u2, 1.0)
    if g_hi <= _SLOPE:
        return 1.0
    lo, hi, w_lo, w_hi, side = 0.0, 1.0, g_lo, g_hi, 0
    for i in range(_MAX_STEPS):
        t = lo - w_lo * (hi - lo) / (w_hi - w_lo)
        if i % 3 == 2 or not (lo < t < hi):
            t = 0.5 * (lo + hi)
        f, g = _f_slope(kind, d0, d1, a0, a1, a2, u0, u1, u2, t)
        if abs(g) <= _SLOPE:
            return t
        if g < 0.0:
            lo, f_lo, w_lo = t, f, g
            w_hi *= 0.5 if side < 0 else 1.0  # the same end moved twice: Illinois
            side = -1
        else:
            hi, f_hi, w_hi = t, f, g
            w_lo *= 0.5 if side > 0 else 1.0
            side = 1
        if hi - lo <= 1e-15:  # t to rounding (f'' so large that |f'| cannot reach _SLOPE)
            break
    return lo if f_lo <= f_hi else hi


def _to_local(R, p, x0, x1, x2):
    x0, x1, x2 = x0 - p[0], x1 - p[1], x2 - p[2]  # R^T (x - p)
    return (R[0, 0] * x0 + R[1, 0] * x1 + R[2, 0] * x2, R[0, 1] * x0 + R[1, 1] * x1 + R[2, 1] * x2,
            R[0, 2] * x0 + R[1, 2] * x1 + R[2, 2] * x2)


def _rotate(R, x0, x1, x2):
    return (R[0, 0] * x0 + R[0, 1] * x1 + R[0, 2] * x2, R[1, 0] * x0 + R[1, 1] * x1 + R[1, 2] * x2,
            R[2, 0] * x0 + R[2, 1] * x1 + R[2, 2] * x2)


def capsule_distance(a, b, radius, kind, dims, R, p):
    """Signed distance between the capsule (segment a-b in world, plus radius) and a primitive.

    a, b: (3,) world; dims: (3,); R: (3, 3), p: (3,) the primitive's pose. Returns the 10-tuple
    (rho, pa_x, pa_y, pa_z, pb_x, pb_y, pb_z, n_x, n_y, n_z), all in world: rho = min over the
    segment of sd - radius (< 0 penetrating); pb on the primitive's surface; n its outward unit
    normal there, from the primitive towards the capsule; pa = x(t*) - radius n, so pa - pb = rho n
    always. pa is on the capsule's surface unless the segment itself enters the primitive: then
    x(t*) is its deepest point, pb the surface point nearest to it, and pa may lie inside the capsule.
    """
    d0, d1, d2 = dims[0], dims[1], dims[2]
    a0, a1, a2 = _to_local(R, p, a[0], a[1], a[2])
    b0, b1, b2 = _to_local(R, p, b[0], b[1], b[2])
    u0, u1, u2 = b0 - a0, b1 - a1, b2 - a2
    if kind == BOX:
        t = _box_t(d0, d1, d2, a0, a1, a2, u0, u1, u2)
    elif kind == SPHERE:
        uu = u0 * u0 + u1 * u1 + u2 * u2
        t = min(max(-(a0 * u0 + a1 * u1 + a2 * u2) / uu, 0.0), 1.0) if uu > 1e-300 else 0.0
    elif kind == CAPSULE:
        t = _segment_axis_t(a0, a1, a2, u0, u1, u2, d1)
    else:
        t, m = _inside_t(kind, d0, d1, a0, a1, a2, u0, u1, u2)
        # outside, and not just touching to rounding (e.g. through the apex, where f is not C1)
        if m > 0.0 and (m > 1e-15 or _f_slope(kind, d0, d1, a0, a1, a2, u0, u1, u2, t)[0] > 1e-15):
            t = _search_t(kind, d0, d1, a0, a1, a2, u0, u1, u2)
    d, c0, c1, c2, n0, n1, n2 = _point(kind, d0, d1, d2, a0 + t * u0, a1 + t * u1, a2 + t * u2)
    nx, ny, nz = _rotate(R, n0, n1, n2)  # to world
    cx, cy, cz = _rotate(R, c0, c1, c2)
    return (d - radius, a[0] + t * (b[0] - a[0]) - radius * nx, a[1] + t * (b[1] - a[1]) - radius * ny,
            a[2] + t * (b[2] - a[2]) - radius * nz, cx + p[0], cy + p[1], cz + p[2], nx, ny, nz)
