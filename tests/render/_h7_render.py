"""Helpers for H7's light-transport tests: render .lxs text through the real
loader, geometry grouping, film, camera and sampler, with luxwarp's shading and
integrators, and return per-light-group XYZ images.
"""

from __future__ import annotations

import numpy as np

from luxwarp.lxs.errors import Diagnostics

HEADER = """Film "fleximage" "integer xresolution" [{w}] "integer yresolution" [{h}] "bool debug" ["true"]
  "string filename" ["{out}"]
PixelFilter "box"
Sampler "{sampler}" "integer pixelsamples" [{spp}]
"""


def build_shape_fn():
    from luxwarp.geometry.shapes import build_shape

    return build_shape


def render_text(text, tmp_path, device="cpu", width=8, height=8, spp=4, seed=1, passes=1, trace_mode=1,
                sampler="random"):
    """-> (dict group name -> (H, W, 3) mean XYZ, alpha (H, W), diagnostics). trace_mode: the kernel
    variant's traversal (1 general, as default here; None: the one the renderer picks, Accel.trace_mode)."""
    from luxwarp.film import Film
    from luxwarp.render.camera import make_camera
    from luxwarp.render.compile import build_geometry, build_scene_accel
    from luxwarp.render.integrators import IntegratorRenderer, integrator_settings
    from luxwarp.render.samplers import make_sampler
    from luxwarp.render.shading import build_shading
    from luxwarp.scene.loader import load_string

    diag = Diagnostics()
    scene = HEADER.format(w=width, h=height, spp=spp, out=str(tmp_path / "h7out"), sampler=sampler) + text
    desc = load_string(scene, path=str(tmp_path / "scene.lxs"), diagnostics=diag)
    film = Film.from_description(desc, diagnostics=diag)
    geometry = build_geometry(desc, diag, build_shape_fn())
    accel_host = build_scene_accel(geometry, device)
    accel = accel_host.device_struct()
    settings = integrator_settings(desc, diag)
    shading = build_shading(desc, geometry, accel, device, diag, groups=[g["name"] for g in film.groups],
                            strategy=settings.lightstrategy, shadow_rays=settings.shadowraycount)
    cam = make_camera(desc.camera, film, diag)
    sampler = make_sampler(desc.sampler, diag, seed=seed)
    renderer = IntegratorRenderer(settings, shading, accel, cam, sampler.device_params(),
                                  film.sample_extent, device,
                                  trace_mode=accel_host.trace_mode if trace_mode is None else trace_mode)
    dev_film = film.device_film(device)
    for k in range(passes):
        renderer.launch(dev_film, k * sampler.pixelsamples, sampler.pixelsamples)
    film.accumulate_from_device()
    images = {}
    for g, info in enumerate(film.groups):
        w = film.weight[g]
        images[info["name"]] = film.xyza[g, ..., :3] / np.where(w == 0, 1, w)[..., None]
    w0 = film.weight[0]
    alpha = film.xyza[0, ..., 3] / np.where(w0 == 0, 1, w0)
    return images, alpha, diag


def product_xyz(*spds):
    """683 int cmf * prod(spds) over 380-720 nm (what a converged pixel holds)."""
    from luxwarp.data import spectra

    lam = np.linspace(380.0, 720.0, 3401)
    s = np.ones_like(lam)
    for v in spds:
        s = s * spectra.spd_eval(v, lam)
    return spectra.spd_xyz(np.interp(np.linspace(380, 720, 3401), lam, s))
