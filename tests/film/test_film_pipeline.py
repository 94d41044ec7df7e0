"""Imaging pipeline: colour-space matrices (colour-science, fact-sheet values),
gamut constraint, LDR clamp methods, gamma, each tone mapper against the fact
sheet's formulas written out per pixel, light-group matrices and the CRF."""

import math

import numpy as np
import pytest

from luxwarp.film import pipeline as pl
from luxwarp.film.crf import CameraResponse, load_camera_response, parse_dorf
from luxwarp.lxs.errors import Diagnostics

DEFAULT_CS = ((0.63, 0.34), (0.31, 0.595), (0.155, 0.07), (0.314275, 0.329411))


@pytest.fixture
def cs():
    return pl.ColourSpace(*DEFAULT_CS)


def test_default_matrix_matches_fact_sheet(cs):
    expected = [[3.448670, -1.711340, -0.535161], [-1.073452, 1.985928, 0.035316],
                [0.056735, -0.198475, 1.057944]]
    np.testing.assert_allclose(cs.rgb_from_xyz, expected, atol=2e-6)
    # the white point maps to (1, 1, 1): no chromatic adaptation
    np.testing.assert_allclose(cs.to_rgb(cs.white_xyz()), 1.0, atol=1e-9)
    # equal-energy spectrum of Y = 1 comes out pinkish (fact sheet §7.4)
    np.testing.assert_allclose(cs.to_rgb([1.0, 1.0, 1.0]), [1.201, 0.947, 0.916], atol=1.5e-3)


def test_matrix_vs_colour_science_colourspace():
    colour = pl.colour_module()
    srgb = colour.RGB_COLOURSPACES["sRGB"]  # its matrix is the IEC one, rounded to 4 places
    ours = pl.ColourSpace(*srgb.primaries, srgb.whitepoint)
    np.testing.assert_allclose(ours.rgb_from_xyz, srgb.matrix_XYZ_to_RGB, atol=5e-4)
    derived = colour.RGB_Colourspace("fleximage default", np.array(DEFAULT_CS[:3]), np.array(DEFAULT_CS[3]))
    np.testing.assert_allclose(pl.ColourSpace(*DEFAULT_CS).rgb_from_xyz, derived.matrix_XYZ_to_RGB,
                               rtol=1e-9, atol=1e-12)
    # primaries from first principles: P columns (x/y, 1, z/y) scaled so P S = W
    p = np.array([[x / y, 1.0, (1 - x - y) / y] for x, y in DEFAULT_CS[:3]]).T
    x, y = DEFAULT_CS[3]
    s = np.linalg.solve(p, [x / y, 1.0, (1 - x - y) / y])
    np.testing.assert_allclose(pl.ColourSpace(*DEFAULT_CS).xyz_from_rgb, p * s, rtol=1e-10)


def test_constrain():
    lum = np.array([0.5, -0.1, 0.3])
    rgb = np.array([[1.0, -0.5, 0.5], [0.2, 0.3, -0.1], [0.1, 0.2, 0.3]])
    out = pl.constrain(lum, rgb)
    t = 0.5 / (0.5 + 0.5)
    np.testing.assert_allclose(out[0], np.maximum(0, (1 - t) * 0.5 + t * rgb[0]))
    assert out[0].min() == 0.0
    np.testing.assert_array_equal(out[1], 0.0)  # Y < 0: black
    np.testing.assert_array_equal(out[2], rgb[2])  # in gamut: unchanged


def test_limit_methods(cs):
    rgb = np.array([[2.0, 0.5, 0.1], [0.5, 0.4, 0.3], [3.0, 3.0, 3.0]])
    cut = pl.limit(rgb, "cut", cs)
    np.testing.assert_allclose(cut, np.clip(rgb, 0, 1))
    lum = pl.limit(rgb, "lum", cs)
    l = cs.xyz_from_rgb[1] @ rgb[0]
    t = (1 - l) / (2.0 - l)
    np.testing.assert_allclose(lum[0], (1 - t) * l + t * rgb[0])
    assert lum[0].max() == pytest.approx(1.0)
    np.testing.assert_allclose(lum[1], rgb[1])
    np.testing.assert_allclose(lum[2], 1.0)  # l > 1: white
    hue = pl.limit(rgb, "hue", cs)
    t = (1 - 1 / 3) / (2.0 - 1 / 3)
    np.testing.assert_allclose(hue[0], (1 - t) / 3 + t * rgb[0])


def test_gamma_is_pure_power():
    c = np.array([0.0, 0.001, 0.5, 1.0])
    np.testing.assert_allclose(pl.apply_gamma(c, 2.2), c ** (1 / 2.2))
    assert pl.apply_gamma(np.array([-0.5]), 2.2)[0] == 0.0


def _field():
    rng = np.random.default_rng(11)
    xyz = rng.uniform(0, 3, (4, 5, 3))
    xyz[0, 0] = 0.0  # a black pixel (counted in N, skipped in the sums)
    return xyz


def test_reinhard_formula():
    xyz = _field()
    pre, post, burn = 1.3, 0.8, 5.0
    ys = [xyz[j, i, 1] for j in range(4) for i in range(5)]
    ywa = sum(y for y in ys if y > 0) / 20
    yw = pre * 0.1 * burn
    out = pl.reinhard(xyz, pre, post, burn)
    for j in range(4):
        for i in range(5):
            y = xyz[j, i, 1]
            s = post * pre * 0.1 / ywa * (1 + y / yw**2) / (1 + y)
            np.testing.assert_allclose(out[j, i], s * xyz[j, i], rtol=1e-12)


def test_linear_formula():
    assert pl.linear_scale() == pytest.approx(0.295118, abs=1e-6)
    xyz = _field()
    s = 2.0 / 4.0**2 * 100 / 10 * (118 / 255) ** 2.2
    np.testing.assert_allclose(pl.linear(xyz, 100, 2.0, 4.0, 2.2), xyz * s)


def test_contrast_formula():
    xyz = _field()
    ys = xyz[..., 1].ravel()
    lbar = math.exp(sum(math.log(y) for y in ys if y > 0) / 20)
    s = ((1.219 + 3.0**0.4) / (1.219 + lbar**0.4)) ** 2.5 / 100
    np.testing.assert_allclose(pl.contrast(xyz, 3.0), xyz * s)


def test_maxwhite_and_autolinear():
    xyz = _field()
    np.testing.assert_allclose(pl.maxwhite(xyz), xyz / xyz[..., 1].max())
    avg = xyz[..., 1].mean()
    np.testing.assert_allclose(pl.autolinear(xyz, 2.2), xyz * 0.229436 / avg, rtol=1e-5)
    np.testing.assert_array_equal(pl.autolinear(np.zeros((2, 2, 3)), 2.2), 0.0)


def test_group_matrix(cs):
    np.testing.assert_allclose(pl.group_matrix(cs), np.eye(3))
    np.testing.assert_allclose(pl.group_matrix(cs, scale=2.5), 2.5 * np.eye(3))
    # 0.8's tabulated Bradford inverse is close to the exact inverse
    np.testing.assert_allclose(pl.BRADFORD_INV @ pl.BRADFORD, np.eye(3), atol=2e-6)
    m = pl.group_matrix(cs, rgb_scale=(1.0, 0.5, 0.25))
    assert not np.allclose(m, np.eye(3))


CRF_TEXT = """TestFilmRed
graph: 1
I = 0.0, 0.25, 0.5, 1.0
B = 0.0, 0.0625, 0.25, 1.0
TestFilmGreen
graph: 2
I = 0.0, 0.25, 0.5, 1.0
B = 0.0, 0.0625, 0.25, 1.0
TestFilmBlue
graph: 3
I =
0.0 0.25 0.5
1.0
B =
0.0 0.0625 0.25 1.0
"""


def test_crf_parse_and_gamma_removal(tmp_path):
    curves = parse_dorf(CRF_TEXT)
    assert set(curves) == {"Red", "Green", "Blue"}
    assert curves["Blue"] == ([0.0, 0.25, 0.5, 1.0], [0.0, 0.0625, 0.25, 1.0])
    path = tmp_path / "film.crf"
    path.write_text(CRF_TEXT)
    crf = CameraResponse.from_file(str(path))
    # B = I^2 at every sample: the fit finds gamma 2 and removes it (curves become B = I)
    assert crf.gamma == pytest.approx(2.0, rel=1e-6)
    np.testing.assert_allclose(crf.curves["Green"][1], [0.0, 0.25, 0.5, 1.0], atol=1e-6)
    rgb = np.array([[0.5, 0.5, 0.5], [2.0, -1.0, 0.25]])
    out = crf.apply(rgb)
    i, b = crf.curves["Red"]
    np.testing.assert_allclose(out[:, 0], np.interp(rgb[:, 0], i, b))
    assert out[1, 0] == pytest.approx(1.0)  # clamped to the end value
    raw = CameraResponse.from_file(str(path), remove_gamma=False)
    np.testing.assert_allclose(raw.apply(np.array([[0.5, 0.375, 0.5]])), [[0.25, 0.15625, 0.25]])


def test_crf_gamma_fit_uses_rec709_grey(tmp_path, cs):
    # 0.8 fits the gamma to RGBColor::Y (Rec.709 weights) of the mapped grey, not to the
    # film colour space's Y: with a steep blue curve the two fits differ by ~0.02
    i = np.linspace(0.0, 1.0, 21)
    fmt = lambda v: ", ".join(f"{x:.9g}" for x in v)  # noqa: E731
    text = "".join(f"film{c}\ngraph: I\nI = {fmt(i)}\nB = {fmt(i ** g)}\n"
                   for c, g in (("Red", 1.0), ("Green", 1.0), ("Blue", 8.0)))
    (tmp_path / "steep.crf").write_text(text)
    crf = CameraResponse.from_file(str(tmp_path / "steep.crf"))
    grid = np.linspace(0.9, 1.4, 50001)  # least squares over I > 0, brute force
    ssr = lambda w: (((np.stack([i, i, i ** 8], -1) @ w)[1:, None] - i[1:, None] ** grid) ** 2).sum(0)  # noqa: E731
    rec709 = grid[np.argmin(ssr(np.array([0.212671, 0.715160, 0.072169])))]
    film_y = grid[np.argmin(ssr(cs.xyz_from_rgb[1]))]
    assert abs(rec709 - film_y) > 0.015
    assert crf.gamma == pytest.approx(rec709, abs=2e-3)
    # monochrome curves map Rec.709 Y too, whatever colour space the caller passes
    mono = CameraResponse(parse_dorf("Mono\ngraph\nI = 0, 1\nB = 0, 1\n"), remove_gamma=False)
    np.testing.assert_allclose(mono.apply(np.array([[1.0, 0.0, 0.0]]), cs), 0.212671)


def test_crf_monochrome_and_errors(tmp_path):
    mono = CameraResponse(parse_dorf("Mono\ngraph\nI = 0, 1\nB = 0, 1\n"), remove_gamma=False)
    out = mono.apply(np.array([[1.0, 0.0, 0.0]]))
    np.testing.assert_allclose(out, 0.212671)
    diags = Diagnostics()
    assert load_camera_response("Portra_400VCCD", str(tmp_path), diags) is None
    assert "built-in preset" in diags.warnings[0].message
    assert load_camera_response("nofile.crf", str(tmp_path), diags) is None
    assert "not found" in diags.warnings[1].message
    (tmp_path / "bad.crf").write_text("ARed\ngraph\nI = 0, 1\nB = 0\n")
    assert load_camera_response("bad.crf", str(tmp_path), diags) is None


def test_imaging_default_chain(cs):
    from luxwarp.film.settings import FilmSettings

    s = FilmSettings.from_entities(None, None)
    xyz = _field()
    rgb = pl.imaging(xyz, s, cs)
    np.testing.assert_allclose(rgb, cs.to_rgb_constrained(pl.reinhard(xyz, 1.0, 1.0, 6.0)))
    ldr = pl.to_ldr(rgb, s, cs)
    np.testing.assert_allclose(ldr, pl.apply_gamma(pl.limit(rgb, "lum", cs), 2.2))
    assert ldr.max() <= 1.0 + 1e-12


def test_primary_matrix_cache_equals_colour_science(tmp_path, monkeypatch):
    # the matrix is computed by colour-science once, then read from the user's cache dir
    monkeypatch.setenv("LUXWARP_CACHE_DIR", str(tmp_path))
    prim, white = np.array(DEFAULT_CS[:3], float), np.array(DEFAULT_CS[3], float)
    expected = np.asarray(pl.colour_module().normalised_primary_matrix(prim, white))
    first = pl.normalised_primary_matrix(prim, white)
    files = list(tmp_path.glob("npm_*_colour-*.npy"))
    assert len(files) == 1 and np.array_equal(np.load(files[0]), expected)
    pl.normalised_primary_matrix(prim[[1, 0, 2]], white)
    assert len(list(tmp_path.glob("npm_*_colour-*.npy"))) == 2  # another colour space, another entry
    monkeypatch.setattr(pl, "colour_module", lambda: pytest.fail("colour imported on a cache hit"))
    cached = pl.ColourSpace(*prim, white).xyz_from_rgb
    assert np.array_equal(first, expected) and np.array_equal(cached, expected)  # bit for bit
