"""FLM files: byte layout of the fact sheet, encode/decode round trip, a Film's
save/load, resume (two half renders merged equal one whole render), restart,
incompatible files, settings override; and the device film's sample rejection."""

import gzip
import os
import struct

import numpy as np
import pytest

from conftest import deposit
from luxwarp.film import flm
from luxwarp.film.device import set_warmup_done
from luxwarp.lxs.errors import Diagnostics


def _data(groups=2, nb=2, h=3, w=4):
    rng = np.random.default_rng(2)
    bufs = rng.uniform(-1, 5, (groups, nb, h, w, 5)).astype(np.float32)
    params = [flm.FlmParam(flm.PARAM_FLOAT, 1, 0, 1.5), flm.FlmParam(flm.PARAM_STRING, 63, 0, "a.crf"),
              flm.FlmParam(flm.PARAM_DOUBLE, 9, 0, 0.314275)]
    return flm.FlmData(w, h, [0, 1][:nb], np.array([12345.0, 2.0**40 + 1])[:groups], bufs, params)


def test_layout_and_round_trip():
    d = _data()
    blob = flm.encode(d)
    raw = gzip.decompress(blob)
    assert raw[:4] == bytes([0x16, 0xD8, 0xBC, 0xCE])
    assert struct.unpack("<iIIII", raw[4:24]) == (0, 4, 3, 2, 2)
    assert struct.unpack("<ii", raw[24:32]) == (0, 1)
    assert struct.unpack("<I", raw[32:36]) == (3,)
    assert struct.unpack("<iIiIf", raw[36:56]) == (0, 4, 1, 0, 1.5)
    back = flm.decode(blob)
    assert (back.xres, back.yres, back.buffer_types) == (4, 3, [0, 1])
    np.testing.assert_array_equal(back.buffers, d.buffers)
    np.testing.assert_array_equal(back.counts, d.counts)  # float64: 2^40 + 1 survives
    assert [(p.type, p.id, p.value) for p in back.params] == [(0, 1, 1.5), (1, 63, "a.crf"), (2, 9, 0.314275)]
    with pytest.raises(flm.FlmError):
        flm.decode(gzip.compress(b"\x00" * 40))
    with pytest.raises(flm.FlmError):
        flm.decode(blob[: len(blob) // 2])


def test_film_params_count_and_override(make_film, tmp_path):
    film = make_film({"xresolution": 6, "yresolution": 4, "tonemapkernel": "linear", "gamma": 1.8},
                     light_groups=["default", "sky"])
    film.groups[1]["scale"] = 3.0
    path = film.save_flm()
    assert path == str(tmp_path / "luxout.flm")
    data = flm.read_flm(path)
    assert len(data.params) == 53 + 2 * 7
    assert [p.id for p in data.params[:12]] == [0, 1, 2, 3, 4, 5, 6, 7, 8, 64, 9, 10]
    assert data.param(0) == 1.0 and data.param(17) == pytest.approx(1.8)
    assert data.param(52, 1) == "sky" and data.param(53, 1) == 3.0
    diags = Diagnostics()
    other = make_film({"xresolution": 6, "yresolution": 4}, light_groups=["default", "sky"],
                      diagnostics=diags)
    assert other.load_flm(path)
    assert other.settings.tonemapkernel == "linear" and other.settings.gamma == pytest.approx(1.8)
    assert other.groups[1]["scale"] == 3.0
    # the override is said once, naming what changed (float32 rounding of 2.8 etc. is no change)
    notes = [d.message for d in diags.warnings if "overrides" in d.message]
    assert len(notes) == 1 and "tonemapkernel, " in notes[0] and "gamma" in notes[0]
    assert "linear_fstop" not in notes[0] and "reinhard_burn" not in notes[0]
    same = Diagnostics()
    assert make_film({"xresolution": 6, "yresolution": 4, "tonemapkernel": "linear", "gamma": 1.8},
                     light_groups=["default", "sky"], diagnostics=same).load_flm(path)
    assert not [d for d in same.warnings if "overrides" in d.message]


def _render(film, device, n, seed):
    rng = np.random.default_rng(seed)
    x0, x1, y0, y1 = film.sample_extent
    xs, ys = rng.uniform(x0, x1, n), rng.uniform(y0, y1, n)
    xyz = np.stack([xs * 0.01 + 0.1, ys * 0.02 + 0.2, np.full(n, 0.3)], axis=-1)
    df = film.device_film(device)
    # per-sample xyz varies: use one launch per constant chunk to stay simple
    deposit_many(df, device, xs, ys, xyz)
    film.add_samples(n)
    film.accumulate_from_device()


def deposit_many(df, device, xs, ys, xyz):
    import warp as wp

    from luxwarp.kernels.film import add_samples_at

    n = len(xs)
    f32 = lambda a, t=wp.float32: wp.array(np.asarray(a, np.float32), dtype=t, device=device)  # noqa: E731
    wp.launch(add_samples_at, dim=n, device=device,
              inputs=[df, 0, f32(xs), f32(ys), f32(xyz, wp.vec3), f32(np.ones(n)), f32(np.zeros(n)),
                      f32(np.ones(n)), 0])


def test_resume_equals_whole_render(make_film, device, tmp_path):
    params = {"xresolution": 10, "yresolution": 7, "write_resume_flm": True, "write_png": False,
              "reject_warmup": 0}
    whole = make_film(params, output_base=str(tmp_path / "whole"))
    _render(whole, device, 3000, 1)
    _render(whole, device, 3000, 2)
    first = make_film(params)
    assert not first.prepare_resume()  # nothing to resume yet
    _render(first, device, 3000, 1)
    assert first.write_outputs() == [str(tmp_path / "luxout.flm")]
    second = make_film(params)
    assert second.prepare_resume()  # loads and adds luxout.flm
    _render(second, device, 3000, 2)
    np.testing.assert_allclose(second.xyza, whole.xyza, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(second.weight, whole.weight, rtol=1e-5, atol=1e-6)
    np.testing.assert_array_equal(second.counts, whole.counts)
    np.testing.assert_allclose(second.compose()[0], whole.compose()[0], rtol=1e-5)


def test_restart_and_incompatible(make_film, tmp_path):
    params = {"xresolution": 5, "yresolution": 4, "write_resume_flm": True, "restart_resume_flm": True}
    film = make_film(params)
    film.counts[:] = 7
    film.save_flm()
    fresh = make_film(params)
    assert not fresh.prepare_resume()
    assert os.path.exists(str(tmp_path / "luxout.flm1")) and not os.path.exists(str(tmp_path / "luxout.flm"))
    assert fresh.counts.sum() == 0
    diags = Diagnostics()
    wrong = make_film({"xresolution": 6, "yresolution": 4}, diagnostics=diags)
    assert not wrong.load_flm(str(tmp_path / "luxout.flm1"))
    assert "does not fit" in diags.errors[0].message
    two = make_film({"xresolution": 5, "yresolution": 4}, integrator="bidirectional", diagnostics=diags)
    assert two.buffer_types == [0, 1]
    assert not two.load_flm(str(tmp_path / "luxout.flm1"))


def test_rejection_on_device(make_film, device):
    # reject_warmup 1 spp: 1 x samplesPerPass contributions watched, then Y > max is dropped
    film = make_film({"xresolution": 4, "yresolution": 4, "reject_warmup": 1}, "box")
    n = film.samples_per_pass
    assert film.reject_warmup_contributions() == n
    df = film.device_film(device)
    assert df.reject_warmup_done == 0  # the host ends the warm-up (it counts contributions)
    cx, cy = np.full(n, 1.5), np.full(n, 1.5)
    deposit(df, device, cx, cy, np.array([0.0, 1.0, 0.0]))
    set_warmup_done(df, True)
    deposit(df, device, [1.5, 1.5], [1.5, 1.5], np.array([0.0, 5.0, 0.0]))  # brighter: rejected
    deposit(df, device, [1.5], [1.5], np.array([0.0, 0.5, 0.0]))  # dimmer: kept
    bad = np.array([[np.nan, 1, 1], [1, -1, 1], [1, np.inf, 1]], float)
    for v in bad:
        deposit(df, device, [1.5], [1.5], v)
    deposit(df, device, [1.5], [1.5], np.array([0.0, 0.1, 0.0]), alpha=[-1.0])  # negative alpha
    film.accumulate_from_device()
    assert film.weight[0, 1, 1] == pytest.approx(n + 1)
    assert film.xyza[0, 1, 1, 1] == pytest.approx(n + 0.5)
    # debug disables the rule
    dbg = make_film({"xresolution": 4, "yresolution": 4, "reject_warmup": 1, "debug": True}, "box")
    assert dbg.reject_warmup_contributions() == 0
    # ... but not the outlier density test: 0.8's AddSample runs it whatever debug says
    dbg_k = make_film({"xresolution": 4, "yresolution": 4, "outlierrejection_k": 3, "debug": True}, "box")
    assert dbg_k.outlier_k() == 3 and dbg_k.reject_warmup_contributions() == 0


def test_splats_and_sample_counts(make_film, device):
    film = make_film({"xresolution": 4, "yresolution": 3}, "box", integrator="bidirectional")
    df = film.device_film(device)
    deposit(df, device, [0.2, 3.9], [0.1, 2.5], np.array([1.0, 2.0, 3.0]), mode=2)
    deposit(df, device, [1.5], [1.5], np.array([1.0, 1.0, 1.0]), mode=1)
    film.add_samples(6)
    film.accumulate_from_device()
    assert film.screen_xyza[0, 0, 0, 1] == pytest.approx(2.0)
    assert film.screen_xyza[0, 2, 3, 2] == pytest.approx(3.0)
    assert film.screen_xyza[0, 1, 1, 0] == pytest.approx(1.0)
    xyz, _ = film.compose()
    # per-screen readout: sum x pixels / samples = 2 * 12 / 6
    assert xyz[0, 0, 1] == pytest.approx(4.0)
    assert film.weight.sum() == 0.0


def test_threads_share_the_warmup(make_film, device):
    # two device films (two CPU threads) of one film watch one warm-up together
    film = make_film({"xresolution": 2, "yresolution": 2, "reject_warmup": 1}, "box")
    n = film.samples_per_pass
    a, b = film.device_film(device), film.device_film(device)
    assert a.reject_max_y.ptr == b.reject_max_y.ptr
    deposit(a, device, np.full(n - 1, 0.5), np.full(n - 1, 0.5), np.array([0.0, 1.0, 0.0]))
    deposit(b, device, [0.5], [0.5], np.array([0.0, 2.0, 0.0]))  # the last warm-up contribution
    set_warmup_done(a, True)
    set_warmup_done(b, True)
    deposit(b, device, [0.5], [0.5], np.array([0.0, 3.0, 0.0]))  # after: brighter than 2, dropped
    deposit(a, device, [0.5], [0.5], np.array([0.0, 1.5, 0.0]))  # kept
    film.accumulate_from_device()
    assert film.weight[0, 0, 0] == pytest.approx(n + 1)
    assert film.xyza[0, 0, 0, 1] == pytest.approx(n - 1 + 2.0 + 1.5)
