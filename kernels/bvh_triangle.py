"""Watertight ray/triangle test (Woop, Benthin, Wald 2013): the ray is sheared so that it runs along +z;
edge functions of the sheared vertices decide the hit. Each edge function is a difference of two separately
rounded products (never fused into an FMA), so a shared edge gives exactly opposite values in its two
triangles: a ray through it hits at least one of them (both when the value is exactly 0) -- no cracks.
(The paper's float64 re-evaluation of exact zeros only picks a single owner; it costs ~10 GPU registers.)
In: per-ray RayShear from make_ray_shear; out: (t, u, v) with p = (1-u-v)*v0 + u*v1 + v*v2, t < 0 on a miss.
"""

import warp as wp

wp.set_module_options({"enable_backward": False})


@wp.struct
class RayShear:
    k: wp.vec3i  # axis permutation (kx, ky, kz), kz = dominant axis of the direction
    s: wp.vec3  # shear (dx/dz, dy/dz, 1/dz) in the permuted frame
    o: wp.vec3  # ray origin, permuted


@wp.func
def pick(v: wp.vec3, k: int) -> float:
    return wp.where(k == 0, v[0], wp.where(k == 1, v[1], v[2]))


@wp.func
def permute(v: wp.vec3, k: wp.vec3i) -> wp.vec3:
    return wp.vec3(pick(v, k[0]), pick(v, k[1]), pick(v, k[2]))


@wp.func
def make_ray_shear(o: wp.vec3, d: wp.vec3) -> RayShear:
    ad = wp.vec3(wp.abs(d[0]), wp.abs(d[1]), wp.abs(d[2]))
    kz = int(2)
    if ad[0] >= ad[1] and ad[0] >= ad[2]:
        kz = 0
    elif ad[1] >= ad[2]:
        kz = 1
    kx = (kz + 1) % 3
    ky = (kx + 1) % 3
    if pick(d, kz) < 0.0:
        tmp = kx
        kx = ky
        ky = tmp
    r = RayShear()
    r.k = wp.vec3i(kx, ky, kz)
    dp = permute(d, r.k)
    r.s = wp.vec3(dp[0] / dp[2], dp[1] / dp[2], 1.0 / dp[2])
    r.o = permute(o, r.k)
    return r


@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
return __fsub_rn(__fmul_rn(a, b), __fmul_rn(c, d));
#else
{
#pragma clang fp contract(off)
    return a * b - c * d;
}
#endif
"""
)
def diff_of_products(a: float, b: float, c: float, d: float) -> float:
    """a*b - c*d with both products rounded (no FMA contraction): antisymmetric in (a,b) <-> (c,d)."""
    ...


@wp.func
def intersect_triangle(r: RayShear, v0: wp.vec3, v1: wp.vec3, v2: wp.vec3, tmin: float, tmax: float) -> wp.vec3:
    a = permute(v0, r.k) - r.o
    b = permute(v1, r.k) - r.o
    c = permute(v2, r.k) - r.o
    ax = a[0] - r.s[0] * a[2]
    ay = a[1] - r.s[1] * a[2]
    bx = b[0] - r.s[0] * b[2]
    by = b[1] - r.s[1] * b[2]
    cx = c[0] - r.s[0] * c[2]
    cy = c[1] - r.s[1] * c[2]
    u = diff_of_products(cx, by, cy, bx)
    v = diff_of_products(ax, cy, ay, cx)
    w = diff_of_products(bx, ay, by, ax)
    miss = wp.vec3(-1.0, 0.0, 0.0)
    if (u < 0.0 or v < 0.0 or w < 0.0) and (u > 0.0 or v > 0.0 or w > 0.0):
        return miss
    det = u + v + w
    if det == 0.0:
        return miss
    t_scaled = r.s[2] * (u * a[2] + v * b[2] + w * c[2])
    if det > 0.0:
        if t_scaled <= tmin * det or t_scaled >= tmax * det:
            return miss
    else:
        if t_scaled >= tmin * det or t_scaled <= tmax * det:
            return miss
    inv = 1.0 / det
    return wp.vec3(t_scaled * inv, v * inv, w * inv)
