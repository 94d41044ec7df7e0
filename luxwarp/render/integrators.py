"""SurfaceIntegrator entity -> IntegratorSettings, and the launch of the path /
directlighting kernels (kernels/integrators/) for one batch of samples.

path: maxdepth 16, rrstrategy efficiency|probability|none, rrcontinueprob
0.65, includeenvironment true; directlighting: maxdepth 5; both: lightstrategy
(legacy `strategy`) auto|one|all, shadowraycount 1. Other surface integrators
run as path, volume integrators are ignored (one warning each).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from .materials import param, registry_warned

RR = {"efficiency": 0, "probability": 1, "none": 2}
SUBSTITUTED_AS_PATH = ("bidirectional", "distributedpath", "exphotonmap", "igi", "sppm")


@dataclass
class IntegratorSettings:
    type: str = "path"  # what runs: "path" | "directlighting"
    maxdepth: int = 16
    rrstrategy: str = "efficiency"
    rrcontinueprob: float = 0.65
    includeenvironment: bool = True
    lightstrategy: str = "auto"
    shadowraycount: int = 1
    requested: str = "path"


def integrator_settings(description, diagnostics) -> IntegratorSettings:
    ent = description.surface_integrator
    requested = ent.type if ent is not None else "path"
    kind = requested
    loc = getattr(ent, "loc", None)
    if kind in SUBSTITUTED_AS_PATH:
        if not registry_warned(ent):
            diagnostics.warn_once(("integrator-path", kind), loc,
                                  f'surface integrator "{kind}" is not supported yet; rendering with "path"')
        kind = "path"
    elif kind not in ("path", "directlighting"):
        diagnostics.warning(loc, f'unknown surface integrator "{kind}"; rendering with "path"')
        kind = "path"
    s = IntegratorSettings(type=kind, requested=requested)
    if kind == requested and ent is not None:
        s.maxdepth = int(param(ent, "maxdepth", 16 if kind == "path" else 5))
        s.rrstrategy = str(param(ent, "rrstrategy", "efficiency"))
        if s.rrstrategy not in RR:
            diagnostics.warning(loc, f'unknown rrstrategy "{s.rrstrategy}"; using "efficiency" (as 0.8)')
            s.rrstrategy = "efficiency"
        s.rrcontinueprob = float(param(ent, "rrcontinueprob", 0.65))
        s.includeenvironment = bool(param(ent, "includeenvironment", True))
        s.shadowraycount = max(1, int(param(ent, "shadowraycount", 1)))
        strategy = param(ent, "lightstrategy", None) or param(ent, "strategy", "auto")
        s.lightstrategy = str(strategy)
    elif ent is not None:
        _substitute_depth(s, ent, requested)
    if s.lightstrategy not in ("auto", "one", "all"):
        diagnostics.warn_once(("lightstrategy", s.lightstrategy), loc,
                              f'light strategy "{s.lightstrategy}" is not supported yet; using "auto"')
        s.lightstrategy = "auto"
    vol = description.volume_integrator
    if registry_warned(vol):
        pass  # the registry already said media are ignored
    elif (vol is not None and vol.type != "emission") or description.volumes or description.named_volumes:
        diagnostics.warn_once(("volume-integrator",), getattr(vol, "loc", None),
                              "volume integrators and media are not supported yet; ignored")
    return s


def _substitute_depth(s: IntegratorSettings, ent, requested: str) -> None:
    """Depth and light strategy of an integrator run as path: the closest 0.8
    parameters (bidirectional: eyedepth; distributedpath: its deepest branch;
    exphotonmap: maxdepth) so the substitute renders about as deep as asked."""
    if requested == "bidirectional":
        s.maxdepth = int(param(ent, "eyedepth", 8))
    elif requested == "distributedpath":
        s.maxdepth = max(int(param(ent, name, d)) for name, d in (
            ("diffusereflectdepth", 3), ("diffuserefractdepth", 5), ("glossyreflectdepth", 2),
            ("glossyrefractdepth", 5), ("specularreflectdepth", 2), ("specularrefractdepth", 5)))
    elif requested in ("exphotonmap", "igi"):
        s.maxdepth = int(param(ent, "maxdepth", 5))
    if requested in ("bidirectional", "distributedpath"):
        s.lightstrategy = str(param(ent, "strategy", "auto"))
    elif requested == "exphotonmap":
        s.lightstrategy = str(param(ent, "lightstrategy", None) or param(ent, "strategy", "auto"))
        s.shadowraycount = max(1, int(param(ent, "shadowraycount", 1)))


# cpu: samples per kernel thread. A cpu launch runs its threads one after the other, each
# first copying the kernel's arguments (several KB of structs); a few samples per thread
# amortise that. On the GPU the path kernel regenerates (a lane whose path ended starts its
# next sample at once), so a few samples per thread keep the warps full (H100, Cornell box 1024^2, fast
# math: 4 / 8 / 16 per thread gave 654 / 686 / 700 Msamples/s in one run, 1 gave 585 in another);
# LUXWARP_CUDA_SAMPLES_PER_THREAD overrides it (benchmarks/render.py sweeps).
CPU_SAMPLES_PER_THREAD = 16
CUDA_SAMPLES_PER_THREAD = int(os.environ.get("LUXWARP_CUDA_SAMPLES_PER_THREAD", "8"))
# approximate math in the CUDA render kernels (kernels/integrators kernel_options); LUXWARP_FAST_MATH=0 turns it off
CUDA_FAST_MATH = os.environ.get("LUXWARP_FAST_MATH", "1") != "0"
# kernel features (kernels/features.py): "auto" compiles each CUDA kernel for what its scene uses (camera,
# sampler, outlier rejection; fewer registers) and one kernel with every feature on the CPU (fewer
# compiles; registers do not matter there); "1" specialises everywhere, "0" nowhere
SPECIALIZE = os.environ.get("LUXWARP_SPECIALIZE", "auto")


def kernel_features(camera, sampler, outliers: bool, device) -> int:
    """The feature mask (kernels/features.py) of the kernel for this camera (CameraParams), sampler
    (SamplerParams) and film (outliers: outlier rejection on)."""
    import warp as wp

    from luxwarp.kernels import camera as cam_k
    from luxwarp.kernels import features as kf
    from luxwarp.kernels.samplers.sampler import SAMPLER_LOWDISCREPANCY

    if SPECIALIZE == "0" or (SPECIALIZE != "1" and wp.get_device(device).is_cpu):
        return int(kf.KF_ALL)
    pinhole = (camera.type == int(cam_k.CAMERA_PERSPECTIVE) and not camera.lens_radius > 0.0
               and camera.motion == 0 and camera.shutter_distribution != int(cam_k.SHUTTER_GAUSSIAN))
    mask = 0 if pinhole else int(kf.KF_CAMERA)
    mask |= int(kf.KF_LOWDISCREPANCY) if sampler.type == int(SAMPLER_LOWDISCREPANCY) else int(kf.KF_RANDOM)
    return mask | (int(kf.KF_OUTLIERS) if outliers else 0)


def integrator_params(settings: IntegratorSettings, shading, extent, sample_start: int, spp: int,
                      count: int = 0, per_thread: int = 1):
    """The IntegratorParams struct for one launch (extent = film.sample_extent) of `count`
    samples, `per_thread` of them per kernel thread."""
    from luxwarp.kernels.integrators import BOUNCE_DIMS, MAX_GROUPS, SHADOW_DIMS, IntegratorParams

    x0, x1, y0, _ = (int(v) for v in extent)
    ip = IntegratorParams()
    ip.max_depth = int(settings.maxdepth)
    ip.rr_strategy = RR[settings.rrstrategy]
    ip.rr_continue = float(settings.rrcontinueprob)
    ip.include_env = 1 if settings.includeenvironment else 0
    ip.groups = min(len(shading.groups), int(MAX_GROUPS))
    ip.dims_per_bounce = int(BOUNCE_DIMS) + int(SHADOW_DIMS) * shading.shadow_rays_per_vertex
    ip.x0, ip.y0, ip.width = x0, y0, x1 - x0
    ip.sample_start = int(sample_start)
    ip.spp = int(spp)
    ip.count = int(count)
    ip.per_thread = max(1, int(per_thread))
    return ip


def launch_integrator(settings, scene, camera, sampler, film, sample_start, spp, device, order=None,
                      extent=None, warmup_samples=0):
    """Render samples sample_start .. sample_start + spp - 1 of every pixel of the
    sample extent into the FilmDevice `film`.

    scene: ShadingScene (+ .accel, the device Accel struct); camera: CameraParams;
    sampler: SamplerParams; order: wp.array of extent pixel indices (default: all,
    row-major); extent: (x0, x1, y0, y1), default scene.extent.

    warmup_samples: the first that many samples of this launch in PASS order (sample
    index first, then the visit order, as 0.8's passes) belong to the film's max-Y
    warm-up. They run as their own launches with film.reject_warmup_done = 0 and the
    rest with 1, so the warm-up set depends neither on thread timing nor on how the
    samples were cut into launches (the kernels' own order is pixel-major)."""
    import warp as wp

    extent = extent if extent is not None else scene.extent
    if order is None:
        x0, x1, y0, y1 = (int(v) for v in extent)
        order = wp.array(np.arange((x1 - x0) * (y1 - y0), dtype=np.int32), dtype=int, device=device)
    spp, start, pixels = int(spp), int(sample_start), order.shape[0]
    if spp <= 0 or pixels == 0:
        return
    w = min(max(int(warmup_samples), 0), pixels * spp)
    full, part = divmod(w, pixels)  # whole warm-up passes, then `part` pixels of the next
    go = lambda s, n, o, done: _launch(settings, scene, camera, sampler, film, s, n, device, o,  # noqa: E731
                                       extent, done)
    if full:
        go(start, full, order, 0)
    if part:
        go(start + full, 1, order[:part], 0)
        go(start + full, 1, order[part:], 1)
        full += 1
    if full < spp:  # no warm-up in this launch: the flag stays as the host set it
        go(start + full, spp - full, order, 1 if w else None)


_KERNELS = {}


def integrator_kernel(kind: str, mode: int, groups: int, features: int | None = None, fast_math: bool = False):
    """The render kernel of one variant (made once per process): `mode` the traversal mode
    (Accel.trace_mode: 2 one world mesh, 0 static meshes, 3 static meshes and quadrics, 1 motion too), `groups` the
    film's light groups, `features` the kernel_features mask (None: all), fast_math for CUDA; a variant
    is generated code of its own, so a scene compiles only the one it uses."""
    from luxwarp.kernels.features import KF_ALL
    from luxwarp.kernels.integrators import MAX_GROUPS

    key = ("directlighting" if kind == "directlighting" else "path", int(mode),
           1 if groups <= 1 else int(MAX_GROUPS), int(KF_ALL) if features is None else int(features), bool(fast_math))
    if key not in _KERNELS:
        if key[0] == "directlighting":
            from luxwarp.kernels.integrators.direct import make_render_direct as make
        else:
            from luxwarp.kernels.integrators.path import make_render_path as make
        _KERNELS[key] = make(int(key[1]), key[2], key[3], key[4])
    return _KERNELS[key]


def _launch(settings, scene, camera, sampler, film, sample_start, spp, device, order, extent, done):
    """One kernel launch of (order x spp) samples with film.reject_warmup_done = done
    (None: as it is; the struct is copied at launch, so changing it afterwards is safe)."""
    import warp as wp

    if done is not None:
        film.reject_warmup_done = int(done)
    count = order.shape[0] * spp
    cpu = wp.get_device(device).is_cpu
    per_thread = CPU_SAMPLES_PER_THREAD if cpu else CUDA_SAMPLES_PER_THREAD if settings.type != "directlighting" else 1
    ip = integrator_params(settings, scene, extent, sample_start, spp, count, per_thread)
    from luxwarp.kernels.film import REJECT_OUTLIERS

    kernel = scene_kernel(settings, scene, camera, sampler, film.reject_mode == int(REJECT_OUTLIERS), device)
    wp.launch(kernel, dim=(count + per_thread - 1) // per_thread,
              inputs=[scene.accel, scene.shading, scene.materials, scene.lights, scene.spectra,
                      camera, sampler, film, order, ip], device=device)


def scene_kernel(settings, scene, camera, sampler, outliers: bool, device):
    """The kernel variant for this ShadingScene (scene.trace_mode: Accel.trace_mode), camera, sampler,
    film (outliers: it rejects outliers) and device: the one place that picks it."""
    import warp as wp

    return integrator_kernel(settings.type, getattr(scene, "trace_mode", 1), contributions_per_sample(scene),
                             kernel_features(camera, sampler, outliers, device),
                             CUDA_FAST_MATH and not wp.get_device(device).is_cpu)


def contributions_per_sample(scene) -> int:
    """Film contributions one eye sample makes: one per light group (kernels deposit)."""
    from luxwarp.kernels.integrators import MAX_GROUPS

    return max(1, min(len(scene.groups), int(MAX_GROUPS)))


class IntegratorRenderer:
    """The object compile.DeviceScene.renderer expects: launch(dev_film, start, nspp,
    warmup_samples=0) and contributions_per_sample()."""

    def __init__(self, settings, shading_scene, accel_struct, camera, sampler, extent, device, order=None,
                 trace_mode=1, film_outliers=False):
        self.settings, self.scene, self.device = settings, shading_scene, device
        self.scene.accel = accel_struct
        self.scene.trace_mode = int(trace_mode)  # Accel.trace_mode: the kernel variant's traversal
        self.scene.extent = tuple(int(v) for v in extent)
        self.camera, self.sampler, self.order = camera, sampler, order
        self.film_outliers = bool(film_outliers)  # the film rejects outliers (kernel features)

    def samples_per_launch_pass(self) -> int:
        """Samples one spp of a launch renders (pixels of the visit order)."""
        return int(self.order.shape[0]) if self.order is not None else _extent_size(self.scene.extent)

    def contributions_per_sample(self) -> int:
        return contributions_per_sample(self.scene)

    def kernel(self):
        """The kernel launches use (their film's outlier setting decides; film_outliers predicts it)."""
        return scene_kernel(self.settings, self.scene, self.camera, self.sampler, self.film_outliers, self.device)

    def launch(self, dev_film, sample_start: int, nspp: int, warmup_samples: int = 0):
        launch_integrator(self.settings, self.scene, self.camera, self.sampler, dev_film,
                          sample_start, nspp, self.device, order=self.order, warmup_samples=warmup_samples)


def _extent_size(extent) -> int:
    x0, x1, y0, y1 = (int(v) for v in extent)
    return (x1 - x0) * (y1 - y0)
