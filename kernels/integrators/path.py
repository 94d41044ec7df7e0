"""The `path` surface integrator (luxrender-08-scene.md 5.1): one thread per
(pixel, sample); maxdepth counts every intersection (null ones too), emission
is added only on camera / specular / pass-through paths, direct lighting at
every vertex, Russian roulette (efficiency / probability / none) from the 5th
scattering vertex. Out: one film sample per light group.
"""

import warp as wp

from ..bvh_traverse import Accel, traverse
from ..camera import CameraParams
from ..features import KF_ALL
from ..film import FilmDevice
from ..lights import LightTable
from ..materials import (MATERIAL_NULL, SAMPLE_NONE, SAMPLE_PASS, MaterialTable, bsdf_sample,
                         material_albedo)
from ..samplers.sampler import SamplerParams, sampler_get_keyed
from ..scene_data import SceneShading, SurfacePoint
from ..spectrum import SpectrumTables, spectrum_mean
from . import (BOUNCE_DIMS, FAR, FIRST_FREE_DIM, RR_EFFICIENCY, RR_PROBABILITY, EyeSample, GroupAcc,
               IntegratorParams, add_emission, add_environment, deposit, direct_lighting, eye_sample, hit_surface,
               kernel_options, offset_origin)

wp.set_module_options({"enable_backward": False})  # its kernels live in modules of their own (kernel_options)


@wp.struct
class PathState:
    o: wp.vec3
    d: wp.vec3
    tmin: float
    tmax: float
    beta: wp.vec4  # path throughput
    specular: int  # previous event specular (camera ray, pass-through keeps it)
    vertices: int  # scattering (non pass-through) vertices so far
    length: int  # intersections so far
    done: int
    acc: GroupAcc
    alpha: float
    z: float


@wp.func
def russian_roulette(ip: IntegratorParams, st: PathState, weight: wp.vec4, u: float) -> float:
    """Continuation probability of this bounce (0 = terminate), 1 when RR is off."""
    if st.vertices <= 3:
        return 1.0
    q = float(1.0)
    if ip.rr_strategy == RR_EFFICIENCY:
        q = wp.min(1.0, spectrum_mean(weight))
    elif ip.rr_strategy == RR_PROBABILITY:
        q = ip.rr_continue
    if q < u:
        return 0.0
    return q


@wp.func
def path_scatter(mats: MaterialTable, sampler: SamplerParams, ip: IntegratorParams, key: wp.uint32,
                 index: int, dim: int, sp: SurfacePoint, m: int, kd: wp.vec4, st: PathState,
                 kf: int) -> PathState:
    """Sample the BSDF, apply RR, move the ray to the new direction."""
    wo = -st.d
    bs = bsdf_sample(mats, m, kd, sp.ns, sp.ng, wo, sampler_get_keyed(sampler, key, index, dim, kf),
                     sampler_get_keyed(sampler, key, index, dim + 1, kf))
    if bs.kind == SAMPLE_NONE:
        st.done = 1
        return st
    if bs.kind != SAMPLE_PASS:  # pass-through: no vertex, no RR, specular flag kept
        q = russian_roulette(ip, st, bs.weight, sampler_get_keyed(sampler, key, index, dim + 2, kf))
        if q <= 0.0:
            st.done = 1
            return st
        st.beta = wp.cw_mul(st.beta, bs.weight) / q
        st.specular = 0
        st.vertices = st.vertices + 1
    st.o = offset_origin(sp.p, sp.ng, bs.wi)
    st.d = bs.wi
    st.tmin = 0.0
    st.tmax = FAR
    return st


@wp.func
def path_escape(lights: LightTable, spectra: SpectrumTables, ip: IntegratorParams, lam: wp.vec4,
                st: PathState, ng: int) -> PathState:
    """The ray left the scene: environment emission on camera / specular paths."""
    if st.specular != 0 and (ip.include_env != 0 or st.vertices > 0):
        st.acc = add_environment(lights, spectra, st.d, lam, st.beta, st.acc, ng)
    if st.length == 0:
        st.alpha = 0.0
    st.done = 1
    return st


@wp.func
def start_path(es: EyeSample) -> PathState:
    st = PathState()
    st.o = es.ray.o
    st.d = es.ray.d
    st.tmin = es.ray.tmin
    st.tmax = es.ray.tmax
    st.beta = wp.vec4(es.ray.weight)
    st.specular = 1
    st.alpha = 1.0
    st.done = 1 - es.ray.valid
    return st


def make_render_path(general: int, groups: int, features: int = int(KF_ALL), fast_math: bool = False):
    """The path kernel of one variant: general = the traversal mode (bvh_traverse MODE_*),
    groups = light groups kept (1 or MAX_GROUPS). Both are constants of the generated code, so
    the compiler drops what the variant never uses (registers: occupancy on the GPU)."""
    GENERAL = wp.constant(general)
    NG = wp.constant(groups)
    KF = wp.constant(features)

    @wp.kernel(**kernel_options(fast_math))
    def render_path(accel: Accel, sc: SceneShading, mats: MaterialTable, lights: LightTable,
                    spectra: SpectrumTables, cam: CameraParams, sampler: SamplerParams,
                    film: FilmDevice, order: wp.array(dtype=int), ip: IntegratorParams):
        """Samples tid * per_thread ... of the launch, one after the other, with path
        regeneration: one loop iteration is one intersection, and a lane whose path ended
        deposits it and starts its next sample before the warp's next intersection, so on the
        GPU the lanes of a warp stay busy instead of idling until the warp's longest path ends.
        (This shape, intersection code outside any branch, kept 160 registers on sm_90 where an
        if/else around it took 214; the flat variant with the Cornell box's features now takes 118.)
        The vertex loop is written out here, not in a @wp.func: a
        call that is not inlined copies every scene struct (kilobytes) per vertex on cpu."""
        first = wp.tid() * ip.per_thread
        end = wp.min(first + ip.per_thread, ip.count)
        s = first - 1  # the sample in flight (none yet)
        es = EyeSample()
        st = PathState()
        st.done = 1
        while True:
            while st.done != 0:  # deposit the finished sample, start the next (one call site each)
                if s >= first:
                    if es.ray.valid == 0:
                        st.alpha = 0.0
                    deposit(film, spectra, ip, es.lam, st.acc, es.x, es.y, st.alpha, st.z, NG, KF)
                s = s + 1
                if s >= end:
                    return
                es = eye_sample(cam, sampler, order, ip, s, KF)
                st = start_path(es)
            # one intersection: escape / emission / depth test / direct light / scatter
            h = traverse(accel, st.o, st.d, st.tmin, st.tmax, es.ray.time, 0, GENERAL)
            if h.hit == 0 or h.t > st.tmax:
                st = path_escape(lights, spectra, ip, es.lam, st, NG)
            else:
                if st.length == 0:
                    st.z = h.t
                sp = hit_surface(accel, sc, h, st.o, st.d, es.ray.time, GENERAL)
                wo = -st.d
                if st.specular != 0:
                    st.acc = add_emission(lights, spectra, sp, wo, es.lam, st.beta, st.acc, NG)
                if st.length == ip.max_depth:
                    st.done = 1
                else:
                    m = sp.material
                    kd = material_albedo(mats, spectra, m, es.lam)
                    dim = FIRST_FREE_DIM + st.length * ip.dims_per_bounce
                    if mats.kind[m] != MATERIAL_NULL:
                        st.acc = direct_lighting(accel, sc, mats, lights, spectra, sampler, es.key,
                                                 es.index, dim + BOUNCE_DIMS, sp, m, kd, wo, es.lam,
                                                 es.ray.time, st.beta, st.acc, GENERAL, NG, KF)
                    st = path_scatter(mats, sampler, ip, es.key, es.index, dim, sp, m, kd, st, KF)
                    st.length = st.length + 1

    return render_path
