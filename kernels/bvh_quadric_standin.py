"""STAND-IN (engineer H3) for kernels/quadrics.py's intersect_quadric, used only while that module is absent:
full spheres only (params[q, 0] = radius), object space. Remove once H5's quadrics.py has landed.
In: quadric kind/params/index and an object-space ray; out: (t, u, v), t < 0 on a miss.
"""

import warp as wp

wp.set_module_options({"enable_backward": False})


@wp.func
def intersect_quadric(
    kind: int, params: wp.array2d(dtype=float), q: int, o: wp.vec3, d: wp.vec3, tmin: float, tmax: float
) -> wp.vec3:
    radius = params[q, 0]
    a = wp.dot(d, d)
    b = 2.0 * wp.dot(o, d)
    c = wp.dot(o, o) - radius * radius
    disc = b * b - 4.0 * a * c
    if disc < 0.0 or a == 0.0:
        return wp.vec3(-1.0, 0.0, 0.0)
    root = wp.sqrt(disc)
    qq = wp.where(b < 0.0, -0.5 * (b - root), -0.5 * (b + root))
    t0 = qq / a
    t1 = wp.where(qq != 0.0, c / qq, t0)
    lo = wp.min(t0, t1)
    hi = wp.max(t0, t1)
    t = lo
    if t <= tmin:
        t = hi
    if t <= tmin or t >= tmax:
        return wp.vec3(-1.0, 0.0, 0.0)
    p = o + t * d
    phi = wp.atan2(p[1], p[0])
    if phi < 0.0:
        phi += 2.0 * wp.pi
    theta = wp.acos(wp.clamp(p[2] / radius, -1.0, 1.0))
    return wp.vec3(t, phi / (2.0 * wp.pi), (wp.pi - theta) / wp.pi)
