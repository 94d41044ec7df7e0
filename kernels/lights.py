"""Light device functions: point, spot, distant, area (triangles and quadrics,
front side only) and constant infinite lights. In: the LightTable struct (built
by luxwarp.render.lights), a shading point and uniform numbers. Out: light
samples (direction, distance, radiance / pdf at 4 wavelengths), emission seen
by a ray that hits an emitter or escapes. Conventions: luxrender-08-scene.md 3.
"""

import warp as wp

from .quadrics import sample_quadric
from .scene_data import SceneShading
from .spectrum import SpectrumTables, spd_sample
from .trig import sin_cos

wp.set_module_options({"enable_backward": False})

LIGHT_POINT = wp.constant(0)
LIGHT_SPOT = wp.constant(1)
LIGHT_DISTANT = wp.constant(2)
LIGHT_AREA = wp.constant(3)
LIGHT_INFINITE = wp.constant(4)

STRATEGY_ALL = wp.constant(0)
STRATEGY_ONE = wp.constant(1)

FAR = wp.constant(1.0e30)
FOUR_PI = wp.constant(12.566370614359172)
TWO_PI = wp.constant(6.283185307179586)


@wp.struct
class LightTable:
    count: int
    strategy: int  # STRATEGY_ALL / STRATEGY_ONE (auto resolved on the host)
    shadow_rays: int  # shadowraycount
    kind: wp.array(dtype=int)
    group: wp.array(dtype=int)  # light group (film buffer) index
    spd: wp.array(dtype=int)  # SPD row of L (illuminant basis or blackbody)
    scale: wp.array(dtype=float)  # gain (x power/efficacy normalisation for area lights)
    pos: wp.array(dtype=wp.vec3)  # point / spot position
    axis: wp.array(dtype=wp.vec3)  # spot: cone axis; distant: unit direction towards the light
    cone: wp.array(dtype=wp.vec2)  # spot: (cos total, cos falloff start); distant: (cos max, 0)
    prim_start: wp.array(dtype=int)  # area: emitter primitives [start, start + count)
    prim_count: wp.array(dtype=int)
    area: wp.array(dtype=float)  # area: world-space area of the shape
    # emitter primitives of area lights
    eprim_cdf: wp.array(dtype=float)  # cumulative area fraction within its light (last = 1)
    eprim_kind: wp.array(dtype=int)  # 0 triangle, 1 quadric
    eprim_p0: wp.array(dtype=wp.vec3)  # world-space triangle
    eprim_p1: wp.array(dtype=wp.vec3)
    eprim_p2: wp.array(dtype=wp.vec3)
    eprim_flip: wp.array(dtype=float)  # -1: emitting side is opposite cross(p1-p0, p2-p0)
    eprim_q: wp.array(dtype=int)  # quadric index in SceneShading
    eprim_sphere: wp.array(dtype=wp.vec4)  # full spheres (similarity transform): world centre, radius; r 0 = no
    env: wp.array(dtype=int)  # lights an escaping ray can see (infinite, distant with a cone)
    env_count: int


@wp.struct
class LightSample:
    wi: wp.vec3  # unit direction from the shading point towards the light
    dist: float  # shadow ray length (FAR for lights at infinity)
    value: wp.vec4  # incident radiance x |cos at light| / pdf (solid-angle measure folded in)
    valid: int


@wp.func
def light_le(lights: LightTable, spectra: SpectrumTables, l: int, lam: wp.vec4) -> wp.vec4:
    return spd_sample(spectra, lights.spd[l], lam) * lights.scale[l]


@wp.func
def spot_falloff(cone: wp.vec2, c: float) -> float:
    if c < cone[0]:
        return 0.0
    if c > cone[1]:
        return 1.0
    x = (c - cone[0]) / (cone[1] - cone[0])
    return x * x * x * x


@wp.func
def cone_direction(axis: wp.vec3, cos_max: float, u1: float, u2: float) -> wp.vec3:
    """Uniform direction inside the cone of half-angle acos(cos_max) around axis."""
    c = 1.0 - u1 * (1.0 - cos_max)
    s = wp.sqrt(wp.max(0.0, 1.0 - c * c))
    phi = TWO_PI * u2
    sign = wp.where(axis[2] >= 0.0, 1.0, -1.0)
    a = -1.0 / (sign + axis[2])
    b = axis[0] * axis[1] * a
    t1 = wp.vec3(1.0 + sign * axis[0] * axis[0] * a, sign * b, -sign * axis[0])
    t2 = wp.vec3(b, sign + axis[1] * axis[1] * a, -axis[1])
    sico = sin_cos(phi)
    return wp.normalize(t1 * (s * sico[1]) + t2 * (s * sico[0]) + axis * c)


@wp.func
def pick_prim(lights: LightTable, l: int, u: float) -> int:
    """Binary search of the light's area CDF."""
    lo = lights.prim_start[l]
    hi = lo + lights.prim_count[l] - 1
    while lo < hi:
        mid = (lo + hi) / 2
        if lights.eprim_cdf[mid] < u:
            lo = mid + 1
        else:
            hi = mid
    return lo


@wp.struct
class AreaPoint:
    p: wp.vec3  # world point
    n: wp.vec3  # unit normal of the emitting side
    pdf: float  # area density (world)


@wp.func
def sample_area_point(lights: LightTable, sc: SceneShading, l: int, quadrics: int, u0: float, u1: float,
                      u2: float) -> AreaPoint:
    """A point drawn uniformly by area on area light l (prim by the area CDF); quadrics as sample_light's."""
    ap = AreaPoint()
    k = pick_prim(lights, l, u0)
    if quadrics == 0 or lights.eprim_kind[k] == 0:
        su = wp.sqrt(u1)
        b1 = 1.0 - su
        b2 = u2 * su
        p0 = lights.eprim_p0[k]
        ap.p = p0 * (1.0 - b1 - b2) + lights.eprim_p1[k] * b1 + lights.eprim_p2[k] * b2
        ap.n = wp.normalize(wp.cross(lights.eprim_p1[k] - p0, lights.eprim_p2[k] - p0)) * lights.eprim_flip[k]
        ap.pdf = 1.0 / lights.area[l]
        return ap
    q = lights.eprim_q[k]
    qs = sample_quadric(sc.q_kind[q], sc.q_params, q, u1, u2)
    m = sc.q_world_from_object[q]
    ap.p = wp.transform_point(m, qs.p)
    nw = sc.q_nmat[q] * qs.n
    ap.n = wp.normalize(nw) * lights.eprim_flip[k]
    # area density in world space: object density / local area scale |det M| |M^-T n|
    m3 = wp.mat33(m[0, 0], m[0, 1], m[0, 2], m[1, 0], m[1, 1], m[1, 2], m[2, 0], m[2, 1], m[2, 2])
    ap.pdf = qs.pdf_area / (wp.abs(wp.determinant(m3)) * wp.length(nw))
    return ap


@wp.func
def sample_sphere_cone(lights: LightTable, k: int, p: wp.vec3, le: wp.vec4, u1: float,
                       u2: float) -> LightSample:
    """A full sphere seen from outside: uniform in the cone it subtends (0.8's
    sphere sampling), pdf 1 / (2 pi (1 - cos theta_max)); the point is where the
    direction meets the sphere."""
    ls = LightSample()
    sph = lights.eprim_sphere[k]
    c = wp.vec3(sph[0], sph[1], sph[2])
    r = sph[3]
    dc = c - p
    d2 = wp.dot(dc, dc)
    cos_max = wp.sqrt(wp.max(0.0, 1.0 - r * r / d2))
    ls.wi = cone_direction(dc / wp.sqrt(d2), cos_max, u1, u2)
    b = wp.dot(dc, ls.wi)
    ls.dist = b - wp.sqrt(wp.max(0.0, r * r - (d2 - b * b)))
    n = (p + ls.wi * ls.dist - c) / r * lights.eprim_flip[k]
    if -wp.dot(n, ls.wi) <= 0.0:  # only the outside can be seen: an inward emitter is dark
        return ls
    ls.value = le * (TWO_PI * (1.0 - cos_max))
    ls.valid = 1
    return ls


@wp.func
def sample_light(lights: LightTable, sc: SceneShading, spectra: SpectrumTables, l: int,
                 p: wp.vec3, lam: wp.vec4, quadrics: int, u0: float, u1: float, u2: float) -> LightSample:
    """quadrics: 0 when the scene has no quadric shapes (a constant at the call: the compiler then
    drops quadric emitters' code)."""
    ls = LightSample()
    ls.valid = 0
    ls.dist = FAR
    kind = lights.kind[l]
    le = light_le(lights, spectra, l, lam)
    if kind == LIGHT_POINT or kind == LIGHT_SPOT:
        d = lights.pos[l] - p
        d2 = wp.dot(d, d)
        ls.dist = wp.sqrt(d2)
        ls.wi = d / ls.dist
        ls.value = le / d2
        if kind == LIGHT_SPOT:
            ls.value = ls.value * spot_falloff(lights.cone[l], -wp.dot(ls.wi, lights.axis[l]))
    elif kind == LIGHT_DISTANT:
        ls.wi = lights.axis[l]
        if lights.cone[l][0] < 1.0:
            ls.wi = cone_direction(lights.axis[l], lights.cone[l][0], u1, u2)
        ls.value = le  # L gain is the irradiance: Le / pdf over the cone
    elif kind == LIGHT_INFINITE:
        z = 1.0 - 2.0 * u1
        r = wp.sqrt(wp.max(0.0, 1.0 - z * z))
        sico = sin_cos(TWO_PI * u2)
        ls.wi = wp.vec3(r * sico[1], r * sico[0], z)
        ls.value = le * FOUR_PI
    else:
        k = lights.prim_start[l]
        sph = lights.eprim_sphere[k]
        if quadrics != 0 and lights.prim_count[l] == 1 and sph[3] > 0.0:
            dp = p - wp.vec3(sph[0], sph[1], sph[2])
            if wp.dot(dp, dp) > 1.0001 * sph[3] * sph[3]:
                return sample_sphere_cone(lights, k, p, le, u1, u2)
        ap = sample_area_point(lights, sc, l, quadrics, u0, u1, u2)
        d = ap.p - p
        d2 = wp.dot(d, d)
        ls.dist = wp.sqrt(d2)
        ls.wi = d / ls.dist
        cos_l = -wp.dot(ap.n, ls.wi)
        # back side: area lights emit from the front only; grazing (e.g. an emitter's own
        # plane sampled from its surface) carries nothing but rounding noise
        if cos_l <= 1.0e-5 or ap.pdf <= 0.0:
            return ls
        ls.value = le * (cos_l / (d2 * ap.pdf))
    ls.valid = 1
    return ls


@wp.func
def env_le(lights: LightTable, spectra: SpectrumTables, l: int, d: wp.vec3, lam: wp.vec4) -> wp.vec4:
    """Radiance an escaping ray in direction d sees from light l."""
    kind = lights.kind[l]
    if kind == LIGHT_INFINITE:
        return light_le(lights, spectra, l, lam)
    if kind == LIGHT_DISTANT:
        cmax = lights.cone[l][0]
        if cmax < 1.0 and wp.dot(d, lights.axis[l]) >= cmax:
            return light_le(lights, spectra, l, lam) / (TWO_PI * (1.0 - cmax))
    return wp.vec4(0.0)


@wp.func
def area_le(lights: LightTable, spectra: SpectrumTables, l: int, ng: wp.vec3, wo: wp.vec3,
            lam: wp.vec4) -> wp.vec4:
    """Emission of area light l towards wo (unit, away from the surface); front side only."""
    if l < 0 or wp.dot(ng, wo) <= 0.0:
        return wp.vec4(0.0)
    return light_le(lights, spectra, l, lam)
