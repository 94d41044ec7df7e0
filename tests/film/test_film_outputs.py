"""Film settings (crop sizing, sample extent, output names) and every output
format and channel option written by Film.write_outputs and read back: PNG 8/16
bit (own reader and Pillow), TGA, EXR through OpenEXR (half/float, every
compression, applyimaging on/off, data window, ZBuf)."""

import os
import struct

import numpy as np
import pytest

from luxwarp.film import outputs
from luxwarp.film.pipeline import GREY_EXR, GREY_LDR, ColourSpace, apply_gamma, imaging, limit
from luxwarp.lxs.errors import Diagnostics


def _fill(film, seed=5, zbuf=False):
    """Known raw sums: per-pixel XYZ in [0, 2] with weight 2 and alpha 0.25..1."""
    rng = np.random.default_rng(seed)
    h, w = film.height, film.width
    xyz = rng.uniform(0.0, 2.0, (h, w, 3))
    alpha = rng.uniform(0.25, 1.0, (h, w))
    film.xyza[0, ..., :3] = 2 * xyz
    film.xyza[0, ..., 3] = 2 * alpha
    film.weight[0] = 2.0
    film.counts[:] = 100
    if zbuf:
        film.zsum[:] = rng.uniform(1.0, 5.0, (h, w))
        film.zcount[:] = 1.0
        film.zsum[0, 0] = film.zcount[0, 0] = 0.0  # a pixel without depth
    return xyz, alpha


def test_crop_window_and_extent(make_film):
    f = make_film({"xresolution": 100, "yresolution": 50, "cropwindow": [0.75, 0.25, 0.1, 0.3]})
    assert (f.x_start, f.width, f.y_start, f.height) == (25, 50, 5, 10)
    assert f.sample_extent == (23, 77, 3, 17)  # mitchell w = 2
    assert f.samples_per_pass == 54 * 14
    g = make_film({"xresolution": 10, "yresolution": 10, "cropwindow": [0.5, 0.5, -1.0, 2.0]}, "box")
    assert (g.x_start, g.width, g.y_start, g.height) == (5, 1, 0, 10)
    assert g.sample_extent == (5, 7, 0, 11)  # floor(start + 1/2 + count + w) with w = 1/2
    d = make_film()
    assert (d.xres, d.yres, d.sample_extent) == (800, 600, (-2, 802, -2, 602))


def test_defaults_and_names(make_film, tmp_path):
    f = make_film({"filename": "render.png"})
    s = f.settings
    assert (s.tonemapkernel, s.ldr_clamp_method, s.gamma, s.reject_warmup) == ("reinhard", "lum", 2.2, 64.0)
    assert (s.writeinterval, s.flmwriteinterval, s.haltspp, s.halttime) == (60, 60, -1, -1)
    assert f.output_base == os.path.join(str(tmp_path), "render.png")  # verbatim: render.png.png
    o = make_film(output_base=str(tmp_path / "out" / "x.exr"))
    assert o.output_base == str(tmp_path / "out" / "x")
    r = make_film({"xresolution": 64}, resolution=(20, 10))
    assert (r.width, r.height) == (20, 10)
    diags = Diagnostics()
    make_film({"tonemapkernel": "filmic", "ldr_clamp_method": "soft"}, diagnostics=diags)
    assert len(diags.warnings) == 2


def _ldr_expected(film, xyz, alpha, channels):
    cs = ColourSpace.from_settings(film.settings)
    avg = xyz[..., 1].mean()
    lim = limit(imaging(xyz, film.settings, cs, None, avg), film.settings.ldr_clamp_method, cs)
    g = apply_gamma(lim, 2.2)
    if channels.startswith("Y"):
        planes = [g @ GREY_LDR]  # 0.8: Y() of the gamma-encoded colours
    else:
        planes = [g[..., k] for k in range(3)]
    if channels.endswith("A"):
        planes.append(alpha)
    return np.stack(planes, axis=-1)


@pytest.mark.parametrize("channels", ["Y", "YA", "RGB", "RGBA"])
@pytest.mark.parametrize("bits16", [False, True])
def test_png(make_film, tmp_path, channels, bits16):
    film = make_film({"xresolution": 9, "yresolution": 7, "write_png_channels": channels,
                      "write_png_16bit": bits16, "filename": "img.png"})
    xyz, alpha = _fill(film)
    written = film.write_outputs()
    path = str(tmp_path / "img.png.png")
    assert written == [path]
    img, chunks = outputs.read_png(path)
    expected = outputs.quantise_png(_ldr_expected(film, xyz, alpha, channels), bits16)
    np.testing.assert_array_equal(img, expected)
    assert "gAMA" not in chunks
    white = struct.unpack(">8I", chunks["cHRM"])[:2]
    assert white == (31428, 32941)  # colorspace_white (0.314275, 0.329411) x 100000, rounded
    if not bits16:
        from PIL import Image

        pil = np.array(Image.open(path))
        np.testing.assert_array_equal(pil.reshape(img.shape), img)


@pytest.mark.parametrize("channels", ["Y", "RGB", "RGBA"])
def test_tga(make_film, tmp_path, channels):
    film = make_film({"xresolution": 6, "yresolution": 5, "write_png": False, "write_tga": True,
                      "write_tga_channels": channels})
    xyz, alpha = _fill(film)
    assert film.write_outputs() == [str(tmp_path / "luxout.tga")]
    img = outputs.read_tga(str(tmp_path / "luxout.tga"))
    expected = outputs.quantise_tga(_ldr_expected(film, xyz, alpha, channels))
    np.testing.assert_array_equal(img, expected)
    from PIL import Image

    np.testing.assert_array_equal(np.array(Image.open(str(tmp_path / "luxout.tga"))).reshape(img.shape), img)


def test_grey_is_y_of_the_gamma_encoded_colour(make_film, tmp_path):
    """0.8's PNG/TGA writers take Y() of the Limit-ed, gamma-encoded RGB (pngio.cpp,
    tgaio.cpp), not the gamma of the linear Y: for pure red they differ a lot."""
    film = make_film({"xresolution": 1, "yresolution": 1, "write_png_channels": "Y",
                      "write_tga": True, "write_tga_channels": "Y", "tonemapkernel": "linear",
                      "linear_sensitivity": 10.0, "linear_exposure": 1.0, "linear_fstop": 1.0})
    cs = ColourSpace.from_settings(film.settings)
    film.xyza[0, 0, 0, :3] = cs.xyz_from_rgb @ np.array([0.5, 0.0, 0.0])  # linear scale 1
    film.weight[0] = 1.0
    film.write_outputs()
    # linear tone map s = 1/1^2 * 10/10 * (118/255)^1; in gamut and < 1, so no Limit
    red = (0.5 * 118.0 / 255.0) ** (1 / 2.2)
    png = outputs.read_png(str(tmp_path / "luxout.png"))[0][0, 0, 0]
    tga = outputs.read_tga(str(tmp_path / "luxout.tga"))[0, 0, 0]
    assert png == int(np.floor(255 * 0.212671 * red))
    assert tga == int(np.floor(256 * 0.212671 * red))


def test_quantisation_png_vs_tga():
    c = np.array([0.0, 0.5, 0.999, 1.0, 1.5])
    np.testing.assert_array_equal(outputs.quantise_png(c, False), [0, 127, 254, 255, 255])
    np.testing.assert_array_equal(outputs.quantise_tga(c), [0, 128, 255, 255, 255])
    np.testing.assert_array_equal(outputs.quantise_png(c, True), [0, 32767, 65469, 65535, 65535])


@pytest.mark.parametrize("compression", list(outputs.EXR_COMPRESSION))
@pytest.mark.parametrize("half", [True, False])
def test_exr_compression_and_type(make_film, tmp_path, compression, half):
    film = make_film({"xresolution": 8, "yresolution": 6, "cropwindow": [0.25, 1.0, 0.0, 0.5],
                      "write_png": False, "write_exr": True, "write_exr_halftype": half,
                      "write_exr_compressiontype": compression, "write_exr_applyimaging": False})
    xyz, alpha = _fill(film)
    assert film.write_outputs() == [str(tmp_path / "luxout.exr")]
    header, ch = outputs.read_exr(str(tmp_path / "luxout.exr"))
    assert set(ch) == {"R", "G", "B"}
    assert ch["R"].dtype == (np.float16 if half else np.float32)
    assert [list(v) for v in header["dataWindow"]] == [[2, 0], [7, 2]]
    assert [list(v) for v in header["displayWindow"]] == [[0, 0], [7, 5]]
    assert compression.split()[0].upper().replace("NONE", "NO") in str(header["compression"])
    rgb = ColourSpace.from_settings(film.settings).to_rgb_constrained(xyz)
    got = np.stack([ch[k] for k in "RGB"], axis=-1).astype(np.float64)
    tol = 1e-3 if half and "Pxr24" not in compression else (1e-3 if half else 3e-5)
    np.testing.assert_allclose(got, rgb, rtol=tol, atol=tol)


@pytest.mark.parametrize("channels", ["Y", "YA", "RGB", "RGBA"])
def test_exr_channels_and_imaging(make_film, tmp_path, channels):
    film = make_film({"xresolution": 5, "yresolution": 4, "write_png": False, "write_exr": True,
                      "write_exr_channels": channels, "write_exr_halftype": False})
    xyz, alpha = _fill(film)
    film.write_outputs()
    _, ch = outputs.read_exr(str(tmp_path / "luxout.exr"))
    cs = ColourSpace.from_settings(film.settings)
    rgb = imaging(xyz, film.settings, cs, None, xyz[..., 1].mean())  # tone-mapped, no gamma
    if channels.endswith("A"):
        np.testing.assert_allclose(ch["A"], alpha, rtol=1e-6)
        rgb = rgb * alpha[..., None]  # premultiplied on output (straightcolors off)
    if channels.startswith("Y"):
        np.testing.assert_allclose(ch["Y"], rgb @ GREY_EXR, rtol=1e-5)
    else:
        np.testing.assert_allclose(np.stack([ch[k] for k in "RGB"], -1), rgb, rtol=1e-5)


def test_exr_straightcolors_and_zbuf(make_film, tmp_path):
    film = make_film({"xresolution": 5, "yresolution": 4, "write_png": False, "write_exr": True,
                      "write_exr_channels": "RGBA", "write_exr_straightcolors": True,
                      "write_exr_halftype": False, "write_exr_applyimaging": False,
                      "write_exr_ZBuf": True, "write_exr_zbuf_normalizationtype": "Min/Max"})
    xyz, alpha = _fill(film, zbuf=True)
    film.write_outputs()
    _, ch = outputs.read_exr(str(tmp_path / "luxout.exr"))
    rgb = ColourSpace.from_settings(film.settings).to_rgb_constrained(xyz)
    np.testing.assert_allclose(np.stack([ch[k] for k in "RGB"], -1), rgb, rtol=1e-5)
    z = film.zsum
    lo, hi = z[z > 0].min(), z[z > 0].max()
    expected = np.where(z > 0, (z - lo) / (hi - lo), 0.0)
    np.testing.assert_allclose(ch["Z"], expected, rtol=1e-5, atol=1e-6)
    assert ch["Z"].min() == 0.0 and ch["Z"].max() == pytest.approx(1.0)


@pytest.mark.parametrize("fmt", ["png", "tga"])
def test_ldr_zbuf_images(make_film, tmp_path, fmt):
    film = make_film({"xresolution": 5, "yresolution": 4, "write_png": fmt == "png", "write_tga": fmt == "tga",
                      f"write_{fmt}_ZBuf": True, f"write_{fmt}_zbuf_normalizationtype": "Min/Max"})
    _fill(film, zbuf=True)
    written = film.write_outputs()
    zpath = str(tmp_path / f"luxout_zbuf.{fmt}")
    assert written == [str(tmp_path / f"luxout.{fmt}"), zpath]
    img = outputs.read_png(zpath)[0] if fmt == "png" else outputs.read_tga(zpath)
    assert img.shape == (4, 5, 1) and img[0, 0, 0] == 0 and img.max() == 255


def test_premultiplyalpha_forces_alpha(make_film, tmp_path):
    diags = Diagnostics()
    film = make_film({"xresolution": 4, "yresolution": 3, "premultiplyalpha": True}, diagnostics=diags)
    _fill(film)
    film.write_outputs()
    assert outputs.read_png(str(tmp_path / "luxout.png"))[0].shape == (3, 4, 4)
    # one warning per format whose channels lack alpha (defaults: RGB everywhere)
    assert sum("premultiplyalpha" in d.message for d in diags.warnings) == 3


def test_premultiplyalpha_keeps_a_grey_tga_grey(make_film, tmp_path):
    # 0.8 forces RGB -> RGBA for TGA only: a "Y" TGA stays one grey channel; PNG Y -> YA
    diags = Diagnostics()
    film = make_film({"xresolution": 4, "yresolution": 3, "premultiplyalpha": True, "write_tga": True,
                      "write_tga_channels": "Y", "write_png_channels": "Y", "write_exr_channels": "YA"},
                     diagnostics=diags)
    _fill(film)
    film.write_outputs()
    assert outputs.read_tga(str(tmp_path / "luxout.tga")).shape == (3, 4, 1)
    assert outputs.read_png(str(tmp_path / "luxout.png"))[0].shape == (3, 4, 2)
    assert [d.message for d in diags.warnings if "premultiplyalpha" in d.message] == [
        'premultiplyalpha is on but write_png_channels "Y" has no alpha: PNG output gets an alpha '
        'channel (as 0.8)']
