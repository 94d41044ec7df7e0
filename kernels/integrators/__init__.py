"""Stages shared by the surface integrators (path.py, direct.py): camera sample,
direct lighting with the light strategies, environment emission, shadow rays
through null surfaces and the per-light-group accumulator written to the film.
In: the device structs (Accel, SceneShading, MaterialTable, LightTable,
SpectrumTables, CameraParams, SamplerParams, FilmDevice); out: film samples.
"""

import os

import warp as wp

from ..bvh_traverse import MODE_FLAT, MODE_GENERAL, MODE_STATIC, MODE_TRIANGLES, Accel, Hit, traverse, world_from_instance
from ..camera import CameraParams, CameraRay, generate_camera_ray
from ..film import FilmDevice, film_add_sample
from ..lights import STRATEGY_ALL, LightTable, area_le, env_le, sample_light
from ..materials import MATERIAL_NULL, MaterialTable, bsdf_eval
from ..samplers.sampler import SamplerParams, sampler_get_keyed, sampler_key
from ..scene_data import SceneShading, SurfacePoint, normal_matrix, quadric_surface, surface_at, triangle_surface
from ..spectrum import SpectrumTables, sample_wavelengths, spectrum_to_xyz

wp.set_module_options({"enable_backward": False})

# cpu codegen of the integrator kernels: LLVM inlines the whole sample (traversal, shading,
# light sampling, film deposit) into the kernel only above Warp's default inline threshold
# (9000). A call left out of line takes every scene struct by value (KBs of copies per
# vertex) and blocks register allocation across it: 1.6x faster per sample when inlined.
INTEGRATOR_CPU_FLAGS = ("-march=native -mllvm=-inline-threshold=40000 "
                        "-mllvm=-inline-cold-callsite-threshold=20000 -mllvm=-slp-recursion-max-depth=4")

# LUXWARP_CUDA_MAXREG=N caps the render kernels' registers on CUDA, for occupancy experiments (benchmarks/render.py)
_MAXREG = int(os.environ["LUXWARP_CUDA_MAXREG"]) if os.environ.get("LUXWARP_CUDA_MAXREG") else None


def kernel_options(fast_math: bool = False) -> dict:
    """Options of a generated render kernel (one Warp module per variant, see path.make_render_path).
    fast_math: approximate division, sqrt and transcendentals, for the CUDA variants (the CPU's stay
    exact). On an H100 (session 5, benchmarks/render.py, Cornell box 1024^2 depth 8) it took the path
    kernel from 134 to 686 Msamples/s (Mitsuba 3 cuda_ad_rgb: 351 in the same run); the rendered image
    did not change at 8 bits (256^2, 1024 spp, same seed)."""
    opts = {"enable_backward": False, "module": "unique",
            "module_options": {"enable_backward": False, "cpu_compiler_flags": INTEGRATOR_CPU_FLAGS}}
    if fast_math:
        opts["module_options"]["fast_math"] = True
    if _MAXREG:
        opts["cuda_max_registers"] = _MAXREG
    return opts

MAX_GROUPS = wp.constant(8)
GroupAcc = wp.types.matrix(shape=(8, 4), dtype=float)  # radiance per light group x wavelength

RR_EFFICIENCY = wp.constant(0)
RR_PROBABILITY = wp.constant(1)
RR_NONE = wp.constant(2)

FIRST_FREE_DIM = wp.constant(6)  # 0-1 pixel, 2-3 lens, 4 time, 5 wavelengths
SHADOW_DIMS = wp.constant(4)  # per shadow ray: light pick, primitive pick, (u1, u2)
BOUNCE_DIMS = wp.constant(4)  # per vertex: BSDF (u1, u2), RR, spare
MAX_NULL_CROSSINGS = wp.constant(32)
FAR = wp.constant(1.0e30)


@wp.struct
class IntegratorParams:
    max_depth: int
    rr_strategy: int  # RR_*
    rr_continue: float
    include_env: int
    groups: int  # light groups on the film (<= MAX_GROUPS)
    dims_per_bounce: int  # BOUNCE_DIMS + SHADOW_DIMS * shadow rays per vertex
    x0: int  # sample extent origin (raster pixels) and width
    y0: int
    width: int
    sample_start: int  # sample index of this launch's first sample of every pixel
    spp: int  # samples per pixel in this launch
    count: int  # samples in this launch (pixels x spp)
    per_thread: int  # samples each kernel thread renders in turn (cpu: amortises the per-thread
    # copy of the kernel arguments; 1 on cuda)


@wp.struct
class EyeSample:
    ray: CameraRay
    x: float  # raster position
    y: float
    lam: wp.vec4
    pixel: int  # extent index (the sampler's pixel id)
    index: int  # sample index
    key: wp.uint32  # sampler_key(pixel, index): one hash per sampler value after it


@wp.func
def eye_sample(cam: CameraParams, sampler: SamplerParams, order: wp.array(dtype=int),
               ip: IntegratorParams, tid: int, kf: int) -> EyeSample:
    """Sample `tid` of the launch (pixel-major: the spp samples of a pixel in a row; on an H100
    sample-major order rendered no faster)."""
    es = EyeSample()
    es.pixel = order[tid / ip.spp]
    es.index = ip.sample_start + tid % ip.spp
    es.key = sampler_key(sampler, es.pixel, es.index, kf)
    px = es.pixel % ip.width
    py = es.pixel / ip.width
    es.x = float(ip.x0 + px) + sampler_get_keyed(sampler, es.key, es.index, 0, kf)
    es.y = float(ip.y0 + py) + sampler_get_keyed(sampler, es.key, es.index, 1, kf)
    es.ray = generate_camera_ray(cam, es.x, es.y, sampler_get_keyed(sampler, es.key, es.index, 2, kf),
                                 sampler_get_keyed(sampler, es.key, es.index, 3, kf),
                                 sampler_get_keyed(sampler, es.key, es.index, 4, kf), kf)
    es.lam = sample_wavelengths(sampler_get_keyed(sampler, es.key, es.index, 5, kf))
    return es


@wp.func
def hit_surface(accel: Accel, sc: SceneShading, h: Hit, o: wp.vec3, d: wp.vec3, time: float,
                general: int) -> SurfacePoint:
    """The SurfacePoint of a hit; moving (MotionInstance) triangles get their normal
    matrix at the ray's time, moving quadrics their whole transform. general: the kernel's
    traversal mode; in MODE_TRIANGLES and MODE_FLAT scenes of static triangles, MODE_STATIC static
    instances: the compiler drops the quadric and motion code these never run (on sm_90 the flat
    path kernel's quadric code was 40 KB of its 200 KB)."""
    if general == MODE_TRIANGLES or general == MODE_FLAT:
        sp = triangle_surface(sc, h.inst, sc.mesh_tri_start[h.geom] + h.prim, h.u, h.v, sc.inst_nmat[h.inst])
        sp.p = o + d * h.t
        return sp
    nmat = wp.mat33(0.0)  # a static quadric's surface takes its own matrices
    if h.kind == 0:
        nmat = sc.inst_nmat[h.inst]  # mesh instances only: quadric instances come after them in Hit.inst
    if general == MODE_GENERAL and accel.inst_motion[h.inst] >= 0:
        m = world_from_instance(accel, h.inst, time)
        if h.kind == 0:
            nmat = normal_matrix(m)
        else:  # a quadric of a MotionInstance: its whole transform at the ray's time
            sp = quadric_surface(sc, h.geom, o + d * h.t, h.u, h.v, wp.inverse(m), normal_matrix(m))
            sp.p = o + d * h.t
            return sp
    return surface_at(sc, h.inst, h.geom, h.prim, h.kind, h.u, h.v, o + d * h.t, nmat)


@wp.func
def add_group(acc: GroupAcc, g: int, v: wp.vec4, ng: int) -> GroupAcc:
    """ng: light groups the kernel variant keeps (a constant at every call: with 1 the
    compiler keeps one row of the accumulator in registers instead of eight)."""
    gi = int(0)  # a constant row when ng == 1 (a run-time row index keeps all eight rows alive)
    if ng > 1:
        gi = wp.max(0, wp.min(g, ng - 1))
    for i in range(4):
        acc[gi, i] = acc[gi, i] + v[i]
    return acc


@wp.func
def deposit(film: FilmDevice, spectra: SpectrumTables, ip: IntegratorParams, lam: wp.vec4,
            acc: GroupAcc, x: float, y: float, alpha: float, z: float, ng: int, kf: int):
    """One film sample per light group (every group gets weight, as 0.8 does)."""
    if ng == 1:
        v0 = wp.vec4(acc[0, 0], acc[0, 1], acc[0, 2], acc[0, 3])
        film_add_sample(film, 0, x, y, spectrum_to_xyz(spectra, lam, v0), alpha, z, kf)
        return
    for g in range(wp.min(ip.groups, ng)):
        v = wp.vec4(acc[g, 0], acc[g, 1], acc[g, 2], acc[g, 3])
        film_add_sample(film, g, x, y, spectrum_to_xyz(spectra, lam, v), alpha, z, kf)


@wp.func
def ray_eps(p: wp.vec3) -> float:
    return 1.0e-4 * wp.max(1.0, wp.max(wp.abs(p[0]), wp.max(wp.abs(p[1]), wp.abs(p[2]))))


@wp.func
def offset_origin(p: wp.vec3, ng: wp.vec3, w: wp.vec3) -> wp.vec3:
    """p pushed off the surface to the side direction w leaves from."""
    return p + ng * wp.where(wp.dot(ng, w) >= 0.0, ray_eps(p), -ray_eps(p))


@wp.func
def surface_material(sc: SceneShading, inst: int, geom: int, prim: int, kind: int) -> int:
    if kind == 0:
        if sc.inst_material[inst] >= 0:
            return sc.inst_material[inst]
        return sc.shape_material[sc.tri_shape[sc.mesh_tri_start[geom] + prim]]
    return sc.shape_material[sc.q_shape[geom]]


@wp.func
def unoccluded(accel: Accel, sc: SceneShading, mats: MaterialTable, o: wp.vec3, d: wp.vec3,
               tmax: float, time: float, general: int) -> int:
    """1 if nothing but null surfaces lies on the segment (shadow rays pass null).
    general: 0 for scenes of static meshes only (kernel variant constant, see traverse)."""
    if sc.has_null == 0:
        return 1 - traverse(accel, o, d, 0.0, tmax, time, 1, general).hit
    t0 = float(0.0)
    for _i in range(MAX_NULL_CROSSINGS):
        h = traverse(accel, o, d, t0, tmax, time, 0, general)
        if h.hit == 0 or h.t > tmax:
            return 1
        if mats.kind[surface_material(sc, h.inst, h.geom, h.prim, h.kind)] != MATERIAL_NULL:
            return 0
        t0 = h.t + ray_eps(o + d * h.t)
    return 0


@wp.struct
class ShadowRay:
    o: wp.vec3
    d: wp.vec3
    tmax: float
    c: wp.vec4  # Le f |cos| / pdf if unoccluded (unweighted by the strategy)
    light: int
    valid: int  # 0: the ray carries nothing (no light sample, or f Le = 0): not traced


@wp.func
def shadow_ray(lights: LightTable, sc: SceneShading, mats: MaterialTable, spectra: SpectrumTables,
               sampler: SamplerParams, key: wp.uint32, index: int, d0: int, k: int, p: wp.vec3,
               ng: wp.vec3, ns: wp.vec3, m: int, kd: wp.vec4, wo: wp.vec3, lam: wp.vec4,
               general: int, kf: int) -> ShadowRay:
    """Shadow ray k of the vertex at p, from dimensions d0 .. d0 + 3: the light ('all': k / n, else
    picked uniformly), its sample and the BSDF towards it. general: the traversal mode (quadric
    emitters exist only in MODE_GENERAL and MODE_STATIC scenes)."""
    sr = ShadowRay()
    n = lights.shadow_rays
    sr.light = k / n
    if lights.strategy != STRATEGY_ALL:
        u = sampler_get_keyed(sampler, key, index, d0, kf)
        sr.light = wp.min(int(u * float(lights.count)), lights.count - 1)
    quadrics = wp.where(general == MODE_GENERAL or general == MODE_STATIC, 1, 0)
    ls = sample_light(lights, sc, spectra, sr.light, p, lam, quadrics, sampler_get_keyed(sampler, key, index, d0 + 1, kf),
                      sampler_get_keyed(sampler, key, index, d0 + 2, kf),
                      sampler_get_keyed(sampler, key, index, d0 + 3, kf))
    if ls.valid == 0:
        return sr
    c = wp.cw_mul(bsdf_eval(mats, m, kd, ns, ng, wo, ls.wi), ls.value)
    if c[0] + c[1] + c[2] + c[3] <= 0.0:
        return sr
    sr.o = offset_origin(p, ng, ls.wi)
    sr.d = ls.wi
    sr.tmax = wp.where(ls.dist >= FAR, FAR, ls.dist * (1.0 - 1.0e-4) - ray_eps(sr.o))
    sr.c = c
    sr.valid = 1
    return sr


@wp.func
def strategy_rays(lights: LightTable) -> int:
    """Shadow rays per vertex: shadowraycount ('one'), or that many per light ('all')."""
    if lights.strategy == STRATEGY_ALL:
        return lights.count * lights.shadow_rays
    return lights.shadow_rays


@wp.func
def strategy_weight(lights: LightTable) -> float:
    """Weight of each shadow ray: 1/n ('all'), nLights/n ('one')."""
    if lights.strategy == STRATEGY_ALL:
        return 1.0 / float(lights.shadow_rays)
    return float(lights.count) / float(lights.shadow_rays)


@wp.func
def direct_lighting(accel: Accel, sc: SceneShading, mats: MaterialTable, lights: LightTable,
                    spectra: SpectrumTables, sampler: SamplerParams, key: wp.uint32, index: int,
                    dim: int, sp: SurfacePoint, m: int, kd: wp.vec4, wo: wp.vec3, lam: wp.vec4,
                    time: float, beta: wp.vec4, acc: GroupAcc, general: int, ng: int, kf: int) -> GroupAcc:
    """Light strategy 'all' (every light, shadowraycount rays each, x 1/n) or
    'one' (each ray picks a light uniformly, x nLights/n), 0.8's EstimateDirect
    without MIS (matte is purely diffuse). Shadow ray k uses dimensions
    dim + SHADOW_DIMS k ('all': k = light x n + ray). One loop, one call of
    shadow_ray and unoccluded: the compiler inlines them (no copies of the big structs)."""
    if lights.count == 0:
        return acc
    w = strategy_weight(lights)
    for k in range(strategy_rays(lights)):
        sr = shadow_ray(lights, sc, mats, spectra, sampler, key, index, dim + SHADOW_DIMS * k, k, sp.p, sp.ng,
                        sp.ns, m, kd, wo, lam, general, kf)
        c = wp.vec4(0.0)
        if sr.valid != 0:
            if unoccluded(accel, sc, mats, sr.o, sr.d, sr.tmax, time, general) != 0:
                c = sr.c
        acc = add_group(acc, lights.group[sr.light], wp.cw_mul(beta, c) * w, ng)
    return acc


@wp.func
def add_environment(lights: LightTable, spectra: SpectrumTables, d: wp.vec3, lam: wp.vec4,
                    beta: wp.vec4, acc: GroupAcc, ng: int) -> GroupAcc:
    """Le of every light an escaping ray sees (infinite, distant cones)."""
    for k in range(lights.env_count):
        l = lights.env[k]
        acc = add_group(acc, lights.group[l], wp.cw_mul(beta, env_le(lights, spectra, l, d, lam)), ng)
    return acc


@wp.func
def add_emission(lights: LightTable, spectra: SpectrumTables, sp: SurfacePoint, wo: wp.vec3,
                 lam: wp.vec4, beta: wp.vec4, acc: GroupAcc, ng: int) -> GroupAcc:
    if sp.light < 0:
        return acc
    return add_group(acc, lights.group[sp.light], wp.cw_mul(beta, area_le(lights, spectra, sp.light,
                                                                         sp.ng, wo, lam)), ng)
