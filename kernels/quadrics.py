"""Analytic quadrics on the device: ray intersection, normal, area, area sampling.

In: a quadric's kind and its row of `params` (float32[8], layout below, built by
`luxwarp.geometry.quadrics_host`), an OBJECT-space ray. Out: (t, u, v) with
LuxRender 0.8's (u, v); outward geometric normals; uniform area samples.

params rows (angles in radians; phimax in (0, 2*pi]):
  SPHERE        [radius, zmin, zmax, phimax, thetamin, thetamax, 0, 0]   thetamin = acos(zmin/r)
  CYLINDER      [radius, zmin, zmax, phimax, 0, 0, 0, 0]
  DISK          [height, radius, innerradius, phimax, 0, 0, 0, 0]
  CONE          [radius, h_apex, zcut, phimax, 0, 0, 0, 0]   rho(z) = radius*(1 - z/h_apex), 0 <= z <= zcut
  PARABOLOID    [radius, zmin, zmax, phimax, 0, 0, 0, 0]     z = zmax*(x^2+y^2)/radius^2
  HYPERBOLOID   [a, c, z1, z2, phimax, ref_az, kx, ky]       x^2+y^2 = a z^2 + c, z from z1 (v=0) to z2 (v=1);
                phi is measured from the azimuth of the generating segment at that height,
                ref_az + atan2(v ky, 1 + v kx) (LuxRender's `shapes/hyperboloid.cpp` inverse mapping)
  LENSCOMPONENT [radius, zmin, zmax, phimax, thetamin, thetamax, aperture_radius, 0]

Every surface but the disk is x^2 + y^2 = Q(z) = alpha z^2 + beta z + gamma, so one
stable quadratic (plus one Newton step along the ray, for float32 accuracy far away)
serves them all; both roots are tried against the z/phi clipping (lenscomponent:
only the nearest root, as LuxRender does).
"""

import warp as wp

from .trig import sin_cos

wp.set_module_options({"enable_backward": False})

QUADRIC_SPHERE = wp.constant(0)
QUADRIC_CYLINDER = wp.constant(1)
QUADRIC_DISK = wp.constant(2)
QUADRIC_CONE = wp.constant(3)
QUADRIC_PARABOLOID = wp.constant(4)
QUADRIC_HYPERBOLOID = wp.constant(5)
QUADRIC_LENSCOMPONENT = wp.constant(6)

TWO_PI = wp.constant(6.283185307179586)


@wp.struct
class QuadricSample:
    """A point drawn on a quadric: object-space position and outward unit normal,
    its (u, v), and the area density pdf at it (1/area where the draw is uniform)."""

    p: wp.vec3
    n: wp.vec3
    u: float
    v: float
    pdf_area: float


@wp.func
def quadric_phimax(kind: int, params: wp.array2d(dtype=float), q: int) -> float:
    if kind == QUADRIC_HYPERBOLOID:
        return params[q, 4]
    return params[q, 3]


@wp.func
def quadric_coeffs(kind: int, params: wp.array2d(dtype=float), q: int) -> wp.vec3:
    """(alpha, beta, gamma) of x^2 + y^2 = alpha z^2 + beta z + gamma."""
    r = params[q, 0]
    if kind == QUADRIC_SPHERE or kind == QUADRIC_LENSCOMPONENT:
        return wp.vec3(-1.0, 0.0, r * r)
    if kind == QUADRIC_CYLINDER:
        return wp.vec3(0.0, 0.0, r * r)
    if kind == QUADRIC_CONE:
        h = params[q, 1]
        k = r / h
        return wp.vec3(k * k, -2.0 * r * k, r * r)
    if kind == QUADRIC_PARABOLOID:
        return wp.vec3(0.0, r * r / params[q, 2], 0.0)
    return wp.vec3(params[q, 0], 0.0, params[q, 1])  # hyperboloid


@wp.func
def azimuth(p: wp.vec3) -> float:
    phi = wp.atan2(p[1], p[0])
    if phi < 0.0:
        phi = phi + TWO_PI
    return phi


@wp.func
def wrap_angle(a: float) -> float:
    """a in [0, 2 pi)."""
    b = a - TWO_PI * wp.floor(a / TWO_PI)
    if b >= TWO_PI:
        b = 0.0
    return b


@wp.func
def hyperboloid_ref_azimuth(params: wp.array2d(dtype=float), q: int, v: float) -> float:
    """Azimuth of the generating segment's point at parameter v (where phi = 0)."""
    return params[q, 5] + wp.atan2(v * params[q, 7], 1.0 + v * params[q, 6])


@wp.func
def quadric_zrange(kind: int, params: wp.array2d(dtype=float), q: int) -> wp.vec2:
    """The z interval kept by the clipping (a lens component is not clipped in z)."""
    if kind == QUADRIC_SPHERE or kind == QUADRIC_CYLINDER or kind == QUADRIC_PARABOLOID:
        return wp.vec2(params[q, 1], params[q, 2])
    if kind == QUADRIC_CONE:
        return wp.vec2(0.0, params[q, 2])
    if kind == QUADRIC_HYPERBOLOID:
        return wp.vec2(wp.min(params[q, 2], params[q, 3]), wp.max(params[q, 2], params[q, 3]))
    return wp.vec2(-1.0e30, 1.0e30)


@wp.func
def quadric_v(kind: int, params: wp.array2d(dtype=float), q: int, z: float) -> float:
    """LuxRender's v at height z (every kind but the disk)."""
    if kind == QUADRIC_SPHERE or kind == QUADRIC_LENSCOMPONENT:
        theta = wp.acos(wp.clamp(z / params[q, 0], -1.0, 1.0))
        return (theta - params[q, 4]) / (params[q, 5] - params[q, 4])
    if kind == QUADRIC_CYLINDER or kind == QUADRIC_PARABOLOID:
        return (z - params[q, 1]) / (params[q, 2] - params[q, 1])
    if kind == QUADRIC_CONE:
        return z / params[q, 1]
    return (z - params[q, 2]) / (params[q, 3] - params[q, 2])


@wp.func
def quadric_uv_if_inside(kind: int, params: wp.array2d(dtype=float), q: int, p: wp.vec3) -> wp.vec3:
    """(1, u, v) when the surface point p lies in the clipped part, else (0, 0, 0)."""
    miss = wp.vec3(0.0, 0.0, 0.0)
    phimax = quadric_phimax(kind, params, q)
    phi = azimuth(p)
    if kind == QUADRIC_HYPERBOLOID:
        phi = wrap_angle(phi - hyperboloid_ref_azimuth(params, q, quadric_v(kind, params, q, p[2])))
    if kind != QUADRIC_LENSCOMPONENT and phimax < TWO_PI and phi > phimax:
        return miss
    zr = quadric_zrange(kind, params, q)
    if p[2] < zr[0] or p[2] > zr[1]:
        return miss
    if kind == QUADRIC_LENSCOMPONENT:
        a = params[q, 6]
        if p[0] * p[0] + p[1] * p[1] > a * a:
            return miss
    return wp.vec3(1.0, phi / phimax, quadric_v(kind, params, q, p[2]))


@wp.func
def surface_f(c: wp.vec3, p: wp.vec3) -> float:
    return p[0] * p[0] + p[1] * p[1] - (c[0] * p[2] + c[1]) * p[2] - c[2]


@wp.func
def surface_grad(c: wp.vec3, p: wp.vec3) -> wp.vec3:
    return wp.vec3(2.0 * p[0], 2.0 * p[1], -(2.0 * c[0] * p[2] + c[1]))


@wp.func
def refine_root(c: wp.vec3, o: wp.vec3, d: wp.vec3, t: float) -> float:
    """One Newton step on F(o + t d) = 0; skipped near tangency where it could jump roots."""
    p = o + t * d
    g = wp.dot(surface_grad(c, p), d)
    if wp.abs(g) < 1.0e-20:
        return t
    dt = surface_f(c, p) / g
    if wp.abs(dt) > 1.0e-3 * (wp.abs(t) + 1.0e-6):
        return t
    return t - dt


@wp.func
def intersect_disk(params: wp.array2d(dtype=float), q: int, o: wp.vec3, d: wp.vec3,
                   tmin: float, tmax: float) -> wp.vec3:
    miss = wp.vec3(-1.0, 0.0, 0.0)
    if d[2] == 0.0:
        return miss
    t = (params[q, 0] - o[2]) / d[2]
    if t <= tmin or t >= tmax:
        return miss
    p = o + t * d
    r = params[q, 1]
    ri = params[q, 2]
    dist2 = p[0] * p[0] + p[1] * p[1]
    if dist2 > r * r or dist2 < ri * ri:
        return miss
    phimax = params[q, 3]
    phi = azimuth(p)
    if phimax < TWO_PI and phi > phimax:
        return miss
    return wp.vec3(t, phi / phimax, 1.0 - (wp.sqrt(dist2) - ri) / (r - ri))


@wp.func
def surface_roots(c: wp.vec3, o: wp.vec3, d: wp.vec3) -> wp.vec3:
    """Where o + t d meets x^2 + y^2 = Q(z): (number of roots (0 or 2), t0 <= t1)."""
    # restart the ray at its closest approach to the object origin, so that the
    # coefficients do not cancel catastrophically for far-away origins
    scale = wp.dot(d, d)
    tc = -wp.dot(o, d) / scale
    s = o + tc * d
    a = d[0] * d[0] + d[1] * d[1] - c[0] * d[2] * d[2]
    b = 2.0 * (s[0] * d[0] + s[1] * d[1] - c[0] * s[2] * d[2]) - c[1] * d[2]
    cc = surface_f(c, s)
    t0 = float(0.0)
    t1 = float(0.0)
    if wp.abs(a) <= 1.0e-12 * scale:
        # ray parallel to the axis (cylinder) or a generator (cone, paraboloid): linear.
        # (A tiny but nonzero a is fine below: the stable form gives the huge root as qq/a.)
        if b == 0.0:
            return wp.vec3(0.0, 0.0, 0.0)
        t0 = -cc / b
        t1 = t0
    else:
        disc = b * b - 4.0 * a * cc
        if disc < 0.0:
            return wp.vec3(0.0, 0.0, 0.0)
        qq = -0.5 * (b + wp.sign(b) * wp.sqrt(disc))  # the stable quadratic formula
        t0 = qq / a
        t1 = t0
        if qq != 0.0:
            t1 = cc / qq
    return wp.vec3(2.0, refine_root(c, o, d, wp.min(t0, t1) + tc), refine_root(c, o, d, wp.max(t0, t1) + tc))


@wp.func
def intersect_quadric(kind: int, params: wp.array2d(dtype=float), q: int, o: wp.vec3, d: wp.vec3,
                      tmin: float, tmax: float) -> wp.vec3:
    """Closest hit in (tmin, tmax) of an object-space ray: (t, u, v); t < 0 means no hit."""
    miss = wp.vec3(-1.0, 0.0, 0.0)
    if kind == QUADRIC_DISK:
        return intersect_disk(params, q, o, d, tmin, tmax)
    roots = surface_roots(quadric_coeffs(kind, params, q), o, d)
    if roots[0] == 0.0:
        return miss
    for i in range(2):
        t = roots[1 + i]
        if t > tmin and t < tmax:
            hit = quadric_uv_if_inside(kind, params, q, o + t * d)
            if hit[0] > 0.0:
                return wp.vec3(t, hit[1], hit[2])
            if kind == QUADRIC_LENSCOMPONENT:
                return miss  # LuxRender tests only the nearest root of a lens component
    return miss


@wp.func
def quadric_normal(kind: int, params: wp.array2d(dtype=float), q: int, p_obj: wp.vec3) -> wp.vec3:
    """Outward unit geometric normal at an object-space surface point (dp/du x dp/dv; disk: +z)."""
    if kind == QUADRIC_DISK:
        return wp.vec3(0.0, 0.0, 1.0)
    c = quadric_coeffs(kind, params, q)
    g = surface_grad(c, p_obj)
    if kind == QUADRIC_HYPERBOLOID and params[q, 3] < params[q, 2]:
        g = -g  # v runs downward: dp/du x dp/dv points toward the axis
    return wp.normalize(g)


@wp.func
def quadric_dpdu(kind: int, params: wp.array2d(dtype=float), q: int, p_obj: wp.vec3) -> wp.vec3:
    """dp/du in object space (u = phi/phimax); the disk carries LuxRender's extra phimax/2pi."""
    phimax = quadric_phimax(kind, params, q)
    t = wp.vec3(-phimax * p_obj[1], phimax * p_obj[0], 0.0)
    if kind == QUADRIC_DISK:
        t = t * (phimax / TWO_PI)
    return t


@wp.func
def quadric_dpdv(kind: int, params: wp.array2d(dtype=float), q: int, p_obj: wp.vec3) -> wp.vec3:
    """dp/dv in object space, from LuxRender's v of each kind (see quadric_v)."""
    rho = wp.max(wp.sqrt(p_obj[0] * p_obj[0] + p_obj[1] * p_obj[1]), 1.0e-12)
    e = wp.vec3(p_obj[0] / rho, p_obj[1] / rho, 0.0)  # unit radial direction
    z = p_obj[2]
    if kind == QUADRIC_SPHERE or kind == QUADRIC_LENSCOMPONENT:
        return (params[q, 5] - params[q, 4]) * (z * e - wp.vec3(0.0, 0.0, rho))
    if kind == QUADRIC_CYLINDER:
        return wp.vec3(0.0, 0.0, params[q, 2] - params[q, 1])
    if kind == QUADRIC_DISK:
        return -(params[q, 1] - params[q, 2]) * e
    if kind == QUADRIC_CONE:
        return wp.vec3(-params[q, 0] * e[0], -params[q, 0] * e[1], params[q, 1])
    if kind == QUADRIC_PARABOLOID:
        dz = params[q, 2] - params[q, 1]
        dq = params[q, 0] * params[q, 0] / params[q, 2]  # d(rho^2)/dz
        return dz * (dq / (2.0 * rho) * e + wp.vec3(0.0, 0.0, 1.0))
    dz = params[q, 3] - params[q, 2]
    radial = dz * (params[q, 0] * z / rho * e + wp.vec3(0.0, 0.0, 1.0))
    # the phi = 0 line turns with the segment's azimuth: d(ref_az)/dv
    v = quadric_v(kind, params, q, z)
    w = 1.0 + v * params[q, 6]
    dref = params[q, 7] / (w * w + v * v * params[q, 7] * params[q, 7])
    return radial + rho * dref * wp.vec3(-e[1], e[0], 0.0)


@wp.func
def hyperboloid_density(params: wp.array2d(dtype=float), q: int, z: float) -> float:
    """dA / (dz dphi) of x^2+y^2 = Q(z): sqrt(Q + Q'^2/4)."""
    qz = params[q, 0] * z * z + params[q, 1]
    if qz < 0.0:
        return 0.0  # no surface at this height (LuxRender's fit can give two sheets)
    dq = 2.0 * params[q, 0] * z
    return wp.sqrt(qz + 0.25 * dq * dq)


@wp.func
def hyperboloid_area_per_radian(params: wp.array2d(dtype=float), q: int) -> float:
    """Simpson's rule over z of the area density (no closed form with LuxRender's fit)."""
    z1 = params[q, 2]
    z2 = params[q, 3]
    n = int(256)
    h = (z2 - z1) / float(n)
    s = hyperboloid_density(params, q, z1) + hyperboloid_density(params, q, z2)
    for i in range(1, n):
        w = 2.0
        if i % 2 == 1:
            w = 4.0
        s = s + w * hyperboloid_density(params, q, z1 + h * float(i))
    return wp.abs(s * h / 3.0)


@wp.func
def quadric_area(kind: int, params: wp.array2d(dtype=float), q: int) -> float:
    """Area of the clipped surface (what LuxRender's area-light rescale uses)."""
    phimax = quadric_phimax(kind, params, q)
    r = params[q, 0]
    if kind == QUADRIC_SPHERE:
        return phimax * r * (params[q, 2] - params[q, 1])
    if kind == QUADRIC_CYLINDER:
        return phimax * r * (params[q, 2] - params[q, 1])
    if kind == QUADRIC_DISK:
        ri = params[q, 2]
        R = params[q, 1]
        return 0.5 * phimax * (R * R - ri * ri)
    if kind == QUADRIC_CONE:
        h = params[q, 1]
        zc = params[q, 2]
        rc = r * (1.0 - zc / h)
        return 0.5 * phimax * (r + rc) * wp.sqrt((r - rc) * (r - rc) + zc * zc)
    if kind == QUADRIC_PARABOLOID:
        k = params[q, 2] / (r * r)
        a1 = 1.0 + 4.0 * k * params[q, 1]  # 1 + 4 k^2 rho^2 with rho^2 = z / k
        a2 = 1.0 + 4.0 * k * params[q, 2]
        return phimax / (12.0 * k * k) * (a2 * wp.sqrt(a2) - a1 * wp.sqrt(a1))
    if kind == QUADRIC_LENSCOMPONENT:
        a = wp.min(params[q, 6], r)
        zc = wp.sqrt(r * r - a * a)
        return 2.0 * TWO_PI * r * (r - zc)  # the two caps inside the aperture
    return phimax * hyperboloid_area_per_radian(params, q)


@wp.func
def sample_profile(kind: int, params: wp.array2d(dtype=float), q: int, u1: float) -> wp.vec2:
    """(rho, z) of the sample's height: inverse area CDF along the profile (hyperboloid: uniform z)."""
    r = params[q, 0]
    z = float(0.0)
    if kind == QUADRIC_SPHERE:
        z = params[q, 1] + u1 * (params[q, 2] - params[q, 1])  # Archimedes: uniform in z
        return wp.vec2(wp.sqrt(wp.max(r * r - z * z, 0.0)), z)
    if kind == QUADRIC_LENSCOMPONENT:
        zc = wp.sqrt(wp.max(r * r - params[q, 6] * params[q, 6], 0.0))
        w = 2.0 * u1 - 1.0  # two caps of equal area: the sign picks the cap
        z = wp.sign(w) * (zc + wp.abs(w) * (r - zc))
        return wp.vec2(wp.sqrt(wp.max(r * r - z * z, 0.0)), z)
    if kind == QUADRIC_CYLINDER:
        return wp.vec2(r, params[q, 1] + u1 * (params[q, 2] - params[q, 1]))
    if kind == QUADRIC_DISK:
        ri = params[q, 2]
        return wp.vec2(wp.sqrt(ri * ri + u1 * (params[q, 1] * params[q, 1] - ri * ri)), params[q, 0])
    if kind == QUADRIC_CONE:
        h = params[q, 1]
        rc = r * (1.0 - params[q, 2] / h)
        rho = wp.sqrt(rc * rc + u1 * (r * r - rc * rc))  # area density proportional to rho
        return wp.vec2(rho, h * (1.0 - rho / r))
    if kind == QUADRIC_PARABOLOID:
        k = params[q, 2] / (r * r)
        a1 = 1.0 + 4.0 * k * params[q, 1]
        a2 = 1.0 + 4.0 * k * params[q, 2]
        a15 = a1 * wp.sqrt(a1)
        m = wp.pow(a15 + u1 * (a2 * wp.sqrt(a2) - a15), 2.0 / 3.0)  # inverse of the area CDF
        z = (m - 1.0) / (4.0 * k)
        return wp.vec2(wp.sqrt(wp.max(z / k, 0.0)), z)
    z = params[q, 2] + u1 * (params[q, 3] - params[q, 2])
    return wp.vec2(wp.sqrt(wp.max(params[q, 0] * z * z + params[q, 1], 0.0)), z)


@wp.func
def sample_quadric(kind: int, params: wp.array2d(dtype=float), q: int, u1: float, u2: float) -> QuadricSample:
    """A point on the clipped surface from two uniform numbers in [0, 1).

    Uniform by area (pdf_area = 1/area) for every kind but the hyperboloid, which is
    drawn uniform in (z, phi) and reports its true area density (0 where a two-sheet
    fit leaves no surface at that z: discard such a sample). Note: LuxRender 0.8
    samples the *unclipped* quadric; luxwarp samples the part that is hit.
    """
    s = QuadricSample()
    phimax = quadric_phimax(kind, params, q)
    if kind == QUADRIC_LENSCOMPONENT:
        phimax = TWO_PI  # phimax does not clip a lens component
    phi = u2 * phimax
    rz = sample_profile(kind, params, q, u1)
    az = phi
    if kind == QUADRIC_HYPERBOLOID:  # phi counts from the segment's azimuth at this height
        az = phi + hyperboloid_ref_azimuth(params, q, quadric_v(kind, params, q, rz[1]))
    sico = sin_cos(az)
    s.p = wp.vec3(rz[0] * sico[1], rz[0] * sico[0], rz[1])
    s.n = quadric_normal(kind, params, q, s.p)
    s.u = phi / quadric_phimax(kind, params, q)
    if kind == QUADRIC_DISK:
        s.v = 1.0 - (rz[0] - params[q, 2]) / (params[q, 1] - params[q, 2])
    else:
        s.v = quadric_v(kind, params, q, rz[1])
    if kind == QUADRIC_HYPERBOLOID:
        g = hyperboloid_density(params, q, rz[1])
        s.pdf_area = 0.0  # 0: no surface at this z, discard the sample
        if g > 0.0:
            s.pdf_area = 1.0 / (phimax * wp.abs(params[q, 3] - params[q, 2]) * g)
    else:
        s.pdf_area = 1.0 / quadric_area(kind, params, q)
    return s


@wp.kernel
def intersect_quadrics_batch(kinds: wp.array(dtype=int), params: wp.array2d(dtype=float),
                             ray_quadric: wp.array(dtype=int), origins: wp.array(dtype=wp.vec3),
                             dirs: wp.array(dtype=wp.vec3), tmin: float, tmax: float,
                             out_tuv: wp.array(dtype=wp.vec3), out_n: wp.array(dtype=wp.vec3)):
    """Ray i against quadric ray_quadric[i]: (t, u, v) and the outward normal at the hit."""
    i = wp.tid()
    q = ray_quadric[i]
    k = kinds[q]
    r = intersect_quadric(k, params, q, origins[i], dirs[i], tmin, tmax)
    out_tuv[i] = r
    if r[0] >= 0.0:
        out_n[i] = quadric_normal(k, params, q, origins[i] + r[0] * dirs[i])
    else:
        out_n[i] = wp.vec3(0.0, 0.0, 0.0)


@wp.kernel
def sample_quadrics_batch(kinds: wp.array(dtype=int), params: wp.array2d(dtype=float), q: int,
                          us: wp.array(dtype=wp.vec2), out_p: wp.array(dtype=wp.vec3),
                          out_n: wp.array(dtype=wp.vec3), out_uvpdf: wp.array(dtype=wp.vec3),
                          out_area: wp.array(dtype=float)):
    """Samples of quadric q from the uniform pairs `us`; out_uvpdf = (u, v, pdf_area)."""
    i = wp.tid()
    s = sample_quadric(kinds[q], params, q, us[i][0], us[i][1])
    out_p[i] = s.p
    out_n[i] = s.n
    out_uvpdf[i] = wp.vec3(s.u, s.v, s.pdf_area)
    if i == 0:
        out_area[0] = quadric_area(kinds[q], params, q)


@wp.kernel
def quadric_partials_batch(kinds: wp.array(dtype=int), params: wp.array2d(dtype=float), q: int,
                           points: wp.array(dtype=wp.vec3), out_dpdu: wp.array(dtype=wp.vec3),
                           out_dpdv: wp.array(dtype=wp.vec3)):
    """dp/du and dp/dv of quadric q at object-space surface points."""
    i = wp.tid()
    out_dpdu[i] = quadric_dpdu(kinds[q], params, q, points[i])
    out_dpdv[i] = quadric_dpdv(kinds[q], params, q, points[i])
