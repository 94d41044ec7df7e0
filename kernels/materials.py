"""Material device functions: matte (Lambert, or Oren-Nayar when sigma > 0)
and null (pass-through). In: the MaterialTable struct (one row per material,
colours as SPD-table rows), the shading normal and directions in world space.
Out: f * |cos theta_i| values and cosine-weighted BSDF samples (4 wavelengths).
"""

import warp as wp

from .spectrum import SpectrumTables, spd_sample
from .trig import sin_cos

wp.set_module_options({"enable_backward": False})

MATERIAL_MATTE = wp.constant(0)
MATERIAL_NULL = wp.constant(1)

SAMPLE_NONE = wp.constant(0)  # no valid direction: path ends
SAMPLE_DIFFUSE = wp.constant(1)
SAMPLE_PASS = wp.constant(2)  # null: specular transmission along -wo, not a vertex

INV_PI = wp.constant(0.3183098861837907)
TWO_PI = wp.constant(6.283185307179586)


@wp.struct
class MaterialTable:
    kind: wp.array(dtype=int)  # MATERIAL_*
    kd: wp.array(dtype=int)  # SPD row of Kd (reflectance basis)
    on_ab: wp.array(dtype=wp.vec2)  # Oren-Nayar (A, B); (1, 0) = Lambert


@wp.struct
class BsdfSample:
    wi: wp.vec3
    weight: wp.vec4  # f |cos theta_i| / pdf
    pdf: float
    kind: int  # SAMPLE_*


@wp.func
def material_albedo(mats: MaterialTable, spectra: SpectrumTables, m: int, lam: wp.vec4) -> wp.vec4:
    """Kd at the 4 wavelengths, clamped to [0, 1] like every reflectance colour."""
    kd = spd_sample(spectra, mats.kd[m], lam)
    return wp.vec4(wp.clamp(kd[0], 0.0, 1.0), wp.clamp(kd[1], 0.0, 1.0),
                   wp.clamp(kd[2], 0.0, 1.0), wp.clamp(kd[3], 0.0, 1.0))


@wp.func
def oren_nayar_factor(ab: wp.vec2, n: wp.vec3, wo: wp.vec3, wi: wp.vec3) -> float:
    """A + B max(0, cos(phi_i - phi_o)) sin(ti) sin(to) / max(|cos ti|, |cos to|)."""
    if ab[1] == 0.0:
        return ab[0]
    ci = wp.dot(n, wi)
    co = wp.dot(n, wo)
    si2 = wp.max(0.0, 1.0 - ci * ci)
    so2 = wp.max(0.0, 1.0 - co * co)
    term = float(0.0)
    if si2 > 1.0e-8 and so2 > 1.0e-8:  # sin theta > 1e-4 on both sides
        # sin ti sin to cos(dphi) = tangential dot product
        term = wp.max(0.0, wp.dot(wi, wo) - ci * co) / wp.max(wp.abs(ci), wp.abs(co))
    return ab[0] + ab[1] * term


@wp.func
def bsdf_eval(mats: MaterialTable, m: int, kd: wp.vec4, n: wp.vec3, ng: wp.vec3,
              wo: wp.vec3, wi: wp.vec3) -> wp.vec4:
    """f(wo, wi) |n . wi| for a matte; 0 across the geometric surface or for null."""
    if mats.kind[m] != MATERIAL_MATTE:
        return wp.vec4(0.0)
    if wp.dot(ng, wi) * wp.dot(ng, wo) <= 0.0:
        return wp.vec4(0.0)
    # n is on wo's side (see orient_normals); cosine from the shading normal
    cos_i = wp.abs(wp.dot(n, wi))
    return kd * (INV_PI * cos_i * oren_nayar_factor(mats.on_ab[m], n, wo, wi))


@wp.func
def onb_from(n: wp.vec3, a: wp.vec3) -> wp.vec3:
    """Tangent orthogonal to n (branchless frame of Duff et al. 2017)."""
    sign = wp.where(n[2] >= 0.0, 1.0, -1.0)
    s = -1.0 / (sign + n[2])
    b = n[0] * n[1] * s
    t = wp.vec3(1.0 + sign * n[0] * n[0] * s, sign * b, -sign * n[0])
    return t * a[0] + wp.vec3(b, sign + n[1] * n[1] * s, -n[1]) * a[1] + n * a[2]


@wp.func
def cosine_hemisphere(n: wp.vec3, u1: float, u2: float) -> wp.vec3:
    r = wp.sqrt(u1)
    phi = TWO_PI * u2
    sico = sin_cos(phi)
    local = wp.vec3(r * sico[1], r * sico[0], wp.sqrt(wp.max(0.0, 1.0 - u1)))
    return wp.normalize(onb_from(n, local))


@wp.func
def bsdf_sample(mats: MaterialTable, m: int, kd: wp.vec4, n: wp.vec3, ng: wp.vec3,
                wo: wp.vec3, u1: float, u2: float) -> BsdfSample:
    s = BsdfSample()
    if mats.kind[m] == MATERIAL_NULL:
        s.wi = -wo
        s.weight = wp.vec4(1.0)
        s.pdf = 1.0
        s.kind = SAMPLE_PASS
        return s
    wi = cosine_hemisphere(n, u1, u2)
    pdf = wp.abs(wp.dot(n, wi)) * INV_PI
    s.wi = wi
    s.pdf = pdf
    s.kind = SAMPLE_NONE
    if pdf > 0.0 and wp.dot(ng, wi) * wp.dot(ng, wo) > 0.0:
        s.weight = bsdf_eval(mats, m, kd, n, ng, wo, wi) / pdf
        s.kind = SAMPLE_DIFFUSE
    return s
