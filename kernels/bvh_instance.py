"""Instance transforms at a ray's time. Static instances store instance_from_world; motion instances store
the decomposition of their start and end matrices (translation, rotation quaternion, scale; shear and
perspective dropped, as LuxRender 0.8's motion system) and are lerped / slerped at the time clamped to [t0, t1].
"""

import warp as wp

from .trig import sin_cos

wp.set_module_options({"enable_backward": False})


@wp.func
def quat_slerp_short(q0: wp.quat, q1: wp.quat, t: float) -> wp.quat:
    """Shortest-arc spherical interpolation (normalised lerp when the quaternions are nearly equal)."""
    c = q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3]
    b = q1
    if c < 0.0:
        c = -c
        b = wp.quat(-q1[0], -q1[1], -q1[2], -q1[3])
    w0 = 1.0 - t
    w1 = t
    if c < 0.9995:
        theta = wp.acos(wp.min(c, 1.0))
        sin_theta = wp.sqrt(1.0 - c * c)
        w0 = sin_cos((1.0 - t) * theta)[0] / sin_theta
        w1 = sin_cos(t * theta)[0] / sin_theta
    q = wp.quat(w0 * q0[0] + w1 * b[0], w0 * q0[1] + w1 * b[1], w0 * q0[2] + w1 * b[2], w0 * q0[3] + w1 * b[3])
    return wp.normalize(q)


@wp.func
def motion_parameter(time: float, t01: wp.vec2) -> float:
    span = t01[1] - t01[0]
    if span <= 0.0:
        return wp.where(time >= t01[1], 1.0, 0.0)
    return wp.clamp((time - t01[0]) / span, 0.0, 1.0)


@wp.func
def motion_world_from_instance(
    t01: wp.vec2, tr0: wp.vec3, tr1: wp.vec3, q0: wp.quat, q1: wp.quat, s0: wp.vec3, s1: wp.vec3, time: float
) -> wp.mat44:
    f = motion_parameter(time, t01)
    tr = (1.0 - f) * tr0 + f * tr1
    s = (1.0 - f) * s0 + f * s1
    r = wp.quat_to_matrix(quat_slerp_short(q0, q1, f))
    return wp.mat44(
        r[0, 0] * s[0], r[0, 1] * s[1], r[0, 2] * s[2], tr[0],
        r[1, 0] * s[0], r[1, 1] * s[1], r[1, 2] * s[2], tr[1],
        r[2, 0] * s[0], r[2, 1] * s[1], r[2, 2] * s[2], tr[2],
        0.0, 0.0, 0.0, 1.0,
    )  # fmt: skip


@wp.func
def motion_instance_from_world(
    t01: wp.vec2, tr0: wp.vec3, tr1: wp.vec3, q0: wp.quat, q1: wp.quat, s0: wp.vec3, s1: wp.vec3, time: float
) -> wp.mat44:
    """Inverse of motion_world_from_instance: diag(1/s) R^T (p - t)."""
    f = motion_parameter(time, t01)
    tr = (1.0 - f) * tr0 + f * tr1
    s = (1.0 - f) * s0 + f * s1
    r = wp.quat_to_matrix(quat_slerp_short(q0, q1, f))
    ix = 1.0 / s[0]
    iy = 1.0 / s[1]
    iz = 1.0 / s[2]
    m = wp.mat33(
        r[0, 0] * ix, r[1, 0] * ix, r[2, 0] * ix,
        r[0, 1] * iy, r[1, 1] * iy, r[2, 1] * iy,
        r[0, 2] * iz, r[1, 2] * iz, r[2, 2] * iz,
    )  # fmt: skip
    t = -(m @ tr)
    return wp.mat44(
        m[0, 0], m[0, 1], m[0, 2], t[0],
        m[1, 0], m[1, 1], m[1, 2], t[1],
        m[2, 0], m[2, 1], m[2, 2], t[2],
        0.0, 0.0, 0.0, 1.0,
    )  # fmt: skip
