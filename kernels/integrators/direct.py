"""The `directlighting` surface integrator (luxrender-08-scene.md 5.3): at
every hit add the surface's emission and direct light by the light strategy,
then follow only specular lobes (here: null pass-through) while depth <
maxdepth; escaping rays always see the environment lights.
"""

import warp as wp

from ..bvh_traverse import Accel, traverse
from ..camera import CameraParams
from ..features import KF_ALL
from ..film import FilmDevice
from ..lights import LightTable
from ..materials import MATERIAL_NULL, MaterialTable, material_albedo
from ..samplers.sampler import SamplerParams
from ..scene_data import SceneShading
from ..spectrum import SpectrumTables
from . import (BOUNCE_DIMS, FAR, FIRST_FREE_DIM, GroupAcc, IntegratorParams, kernel_options,
               add_emission, add_environment, deposit, direct_lighting, eye_sample, hit_surface,
               offset_origin)

wp.set_module_options({"enable_backward": False})  # its kernels live in modules of their own (kernel_options)


@wp.struct
class DirectState:
    o: wp.vec3
    d: wp.vec3
    tmin: float
    tmax: float
    depth: int
    done: int
    acc: GroupAcc
    alpha: float
    z: float


@wp.func
def direct_vertex(accel: Accel, sc: SceneShading, mats: MaterialTable, lights: LightTable,
                  spectra: SpectrumTables, sampler: SamplerParams, ip: IntegratorParams, key: wp.uint32,
                  index: int, lam: wp.vec4, time: float, st: DirectState, general: int,
                  ng: int, kf: int) -> DirectState:
    h = traverse(accel, st.o, st.d, st.tmin, st.tmax, time, 0, general)
    one = wp.vec4(1.0)
    if h.hit == 0 or h.t > st.tmax:
        st.acc = add_environment(lights, spectra, st.d, lam, one, st.acc, ng)
        if st.depth == 0:
            st.alpha = 0.0
        st.done = 1
        return st
    if st.depth == 0:
        st.z = h.t
    sp = hit_surface(accel, sc, h, st.o, st.d, time, general)
    wo = -st.d
    st.acc = add_emission(lights, spectra, sp, wo, lam, one, st.acc, ng)
    m = sp.material
    if mats.kind[m] != MATERIAL_NULL:
        kd = material_albedo(mats, spectra, m, lam)
        dim = FIRST_FREE_DIM + st.depth * ip.dims_per_bounce + BOUNCE_DIMS
        st.acc = direct_lighting(accel, sc, mats, lights, spectra, sampler, key, index, dim, sp,
                                 m, kd, wo, lam, time, one, st.acc, general, ng, kf)
        st.done = 1  # matte has no specular lobe to follow
        return st
    if st.depth >= ip.max_depth:
        st.done = 1
        return st
    st.o = offset_origin(sp.p, sp.ng, st.d)  # null: specular transmission along the ray
    st.tmin = 0.0
    st.tmax = FAR
    st.depth = st.depth + 1
    return st


def make_render_direct(general: int, groups: int, features: int = int(KF_ALL), fast_math: bool = False):
    """The directlighting kernel of one variant (see path.make_render_path)."""
    GENERAL = wp.constant(general)
    NG = wp.constant(groups)
    KF = wp.constant(features)

    @wp.kernel(**kernel_options(fast_math))
    def render_direct(accel: Accel, sc: SceneShading, mats: MaterialTable, lights: LightTable,
                      spectra: SpectrumTables, cam: CameraParams, sampler: SamplerParams,
                      film: FilmDevice, order: wp.array(dtype=int), ip: IntegratorParams):
        first = wp.tid() * ip.per_thread  # samples first .. first + per_thread - 1, in turn
        for s in range(first, wp.min(first + ip.per_thread, ip.count)):
            es = eye_sample(cam, sampler, order, ip, s, KF)
            st = DirectState()
            st.o = es.ray.o
            st.d = es.ray.d
            st.tmin = es.ray.tmin
            st.tmax = es.ray.tmax
            st.alpha = 1.0
            st.done = 1 - es.ray.valid
            while st.done == 0:
                st = direct_vertex(accel, sc, mats, lights, spectra, sampler, ip, es.key, es.index,
                                   es.lam, es.ray.time, st, GENERAL, NG, KF)
            if es.ray.valid == 0:
                st.alpha = 0.0
            deposit(film, spectra, ip, es.lam, st.acc, es.x, es.y, st.alpha, st.z, NG, KF)

    return render_direct
