"""The max-Y warm-up (reject_warmup) is counted on the host: the same warm-up set,
hence the same frozen max and the same film, however a worker's samples are cut
into launches and kernel threads (real scene, real integrator, every device)."""

import numpy as np
import pytest

SCENE = """Film "fleximage" "integer xresolution" [6] "integer yresolution" [5]
  "integer reject_warmup" [{warmup}] "string filename" ["{out}"]
PixelFilter "box"
Sampler "random" "integer pixelsamples" [1]
SurfaceIntegrator "directlighting" "integer maxdepth" [1]
LookAt 0 0 4  0 0 0  0 1 0
Camera "perspective" "float fov" [30]
WorldBegin
AttributeBegin
  AreaLightSource "area" "color L" [400 400 400]
  Shape "trianglemesh" "integer indices" [0 1 2 0 2 3]
    "point P" [-0.05 -0.05 0.08  0.05 -0.05 0.08  0.05 0.05 0.08  -0.05 0.05 0.08]
AttributeEnd
Material "matte" "color Kd" [0.8 0.8 0.8]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-3 -3 0  3 -3 0  3 3 0  -3 3 0]
WorldEnd
"""
SPP = 4


def _render(tmp_path, device, chunks, warmup=1, warmup_samples=None):
    """Render SPP spp as launches of `chunks` spp on one worker -> (film sums, max Y).
    warmup_samples: the worker's warm-up in samples, replacing reject_warmup x pass."""
    from luxwarp.render.compile import compile_scene
    from luxwarp.scene.loader import load_string

    desc = load_string(SCENE.format(warmup=warmup, out=str(tmp_path / "w")), path=str(tmp_path / "w.lxs"))
    scene = compile_scene(desc, device=device, seed=5)
    wf = scene.new_worker_film(1)
    if warmup_samples is not None:
        wf.warmup_left = warmup_samples
    start = 0
    for n in chunks:
        scene.launch(wf, start, n)
        start += n
    assert start == SPP and wf.warmup_left == 0
    scene.merge(wf)
    f = scene.film
    return f.xyza.copy(), f.weight.copy(), float(wf.device.reject_max_y.numpy()[0]), f


@pytest.mark.parametrize("chunks,per_thread,mid_pass", [
    ([1, 1, 1, 1], 16, False), ([3, 1], 1, True), ([2, 2], 5, True), ([1, 3], 16, True)])
def test_warmup_set_does_not_depend_on_launch_split(tmp_path, device, chunks, per_thread, mid_pass,
                                                    monkeypatch):
    from luxwarp.render import integrators

    xyza, weight, max_y, film = _render(tmp_path, device, [SPP])
    assert wf_warmup(film) == film.samples_per_pass and max_y > 0.0  # reject_warmup 1: one pass
    ws = film.samples_per_pass * 3 // 2 if mid_pass else None  # ends in the 2nd pass, mid row
    if ws is not None:
        xyza, weight, max_y, _ = _render(tmp_path, device, [SPP], warmup_samples=ws)
    monkeypatch.setattr(integrators, "CPU_SAMPLES_PER_THREAD", per_thread)
    xyza2, weight2, max_y2, _ = _render(tmp_path, device, chunks, warmup_samples=ws)
    assert max_y2 == max_y  # a max does not depend on the order it is taken in
    if device == "cpu":  # serial atomics: bit for bit
        assert np.array_equal(xyza2, xyza) and np.array_equal(weight2, weight)
    else:  # same accepted set, float sums in another order
        np.testing.assert_allclose(weight2, weight, rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(xyza2, xyza, rtol=1e-4, atol=1e-5)


def wf_warmup(film):
    return film.reject_warmup_contributions()


def test_warmup_rule_rejects_and_freezes_the_max(tmp_path, device):
    # a short warm-up (the first 5 samples: part of the top row) misses the bright light
    # (seen directly), so the rule has something to reject
    xyza, weight, max_y, film = _render(tmp_path, device, [1, 3], warmup_samples=5)
    # without the rule (warm-up longer than the render) more weight lands
    _, weight_all, max_all, _ = _render(tmp_path, device, [SPP], warmup=SPP)
    assert weight.sum() < weight_all.sum() - 0.5
    # the frozen max is the warm-up's own: a longer warm-up can only raise it
    assert 0.0 <= max_y < max_all
    # no sample after the warm-up may exceed the frozen max, so neither can any pixel mean
    # of the post-warm-up spp (contributions are means of accepted Y, all <= max_y)
    w = np.where(weight[0] > 0, weight[0], 1.0)
    assert (xyza[0, ..., 1] / w).max() <= max_y * (1 + 1e-5)
