"""Pixel filters: weight functions against the fact sheet's formulas, footprints,
per-sample normalisation, and the device film on a uniform field (every interior
pixel must come out equal to the constant splatted at random positions)."""

import numpy as np
import pytest

from conftest import deposit
from luxwarp.film import filters
from luxwarp.film.settings import FilterSettings

FILTERS = [("box", {}), ("triangle", {}), ("gaussian", {}), ("mitchell", {}),
           ("mitchell", {"supersample": True}), ("sinc", {}), ("blackmanharris", {})]


def test_weight_formulas():
    B = C = 1.0 / 3.0
    m = FilterSettings("mitchell", 2.0, 2.0, B=B, C=C)
    assert filters.evaluate(m, 0.0, 0.0) == pytest.approx(1 - B / 3)
    # radial: r = sqrt((1/2)^2 + (1/2)^2), u = 2r > 1 branch
    u = 2 * np.sqrt(0.5)
    outer = (-B / 6 - C) * u**3 + (B + 5 * C) * u**2 + (-2 * B - 8 * C) * u + (4 * B / 3 + 4 * C)
    assert filters.evaluate(m, 1.0, 1.0) == pytest.approx(outer)
    assert filters.evaluate(m, 2.0, 0.1) == 0.0
    g = FilterSettings("gaussian", 2.0, 2.0, alpha=2.0)
    e = lambda d: np.exp(-2 * d * d) - np.exp(-2 * 4.0)  # noqa: E731
    assert filters.evaluate(g, 0.5, 1.0) == pytest.approx(e(0.5) * e(1.0))
    t = FilterSettings("triangle", 2.0, 1.5)
    assert filters.evaluate(t, 0.5, 1.0) == pytest.approx(1.5 * 0.5)
    s = FilterSettings("sinc", 4.0, 4.0, tau=3.0)
    x = 1.0 / 4.0
    lz = np.sin(np.pi * x * 3) / (np.pi * x * 3) * np.sin(np.pi * x) / (np.pi * x)
    assert filters.evaluate(s, 1.0, 0.0) == pytest.approx(lz)
    b = FilterSettings("box", 0.5, 0.5)
    assert filters.evaluate(b, 0.5, 0.5) == 1.0 and filters.evaluate(b, 0.6, 0.0) == 0.0
    ss = FilterSettings("mitchell", 2.0, 2.0, supersample=True)
    assert filters.half_widths(ss) == pytest.approx((10 / 3, 10 / 3))
    a0 = (76 - 16 * B + 8 * C) / 81
    a1 = (1 - a0) / 2
    mit = lambda t: filters._mitchell_1d(t, B, C)  # noqa: E731
    assert filters.evaluate(ss, 0.0, 0.0) == pytest.approx(a1 * mit(2 / 3) + a0 * mit(0) + a1 * mit(2 / 3))


def test_lut_resolution():
    assert [filters.lut_resolution(q) for q in (0, 1, 4, 6, 9)] == [2, 2, 16, 64, 64]


@pytest.mark.parametrize("name,extra", FILTERS)
def test_footprint_and_normalisation(name, extra):
    # anisotropic widths where the filter allows them (sinc at w = 1.5, tau = 3 has
    # zeros at every pixel-centre offset of a sample on a pixel edge: degenerate)
    widths = {"box": (0.5, 0.5), "sinc": (4.0, 3.0), "blackmanharris": (2.0, 2.5)}.get(name, (1.5, 2.5))
    f = FilterSettings(name, *widths, **extra)
    table = filters.build_table(f, 4)
    rng = np.random.default_rng(3)
    for x, y in rng.uniform(-3, 9, (40, 2)):
        xs, ys, w = filters.splat_weights(table, x, y)
        assert w.sum() == pytest.approx(1.0, abs=2e-6)
        # brute force: |p + 1/2 - X| <= w at the quantised position
        qx, qy = np.floor(x * 16 + 0.5) / 16, np.floor(y * 16 + 0.5) / 16
        p = np.arange(-10, 20)
        assert list(xs) == list(p[np.abs(p + 0.5 - qx) <= table.wx + 1e-9])
        assert list(ys) == list(p[np.abs(p + 0.5 - qy) <= table.wy + 1e-9])
        ref = filters.evaluate(f, xs[None, :] + 0.5 - qx, ys[:, None] + 0.5 - qy)
        np.testing.assert_allclose(w, ref / ref.sum(), rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("name,extra", FILTERS)
def test_uniform_field_on_device(make_film, device, name, extra):
    film = make_film({"xresolution": 12, "yresolution": 9}, name, extra)
    df = film.device_film(device)
    x0, x1, y0, y1 = film.sample_extent
    rng = np.random.default_rng(7)
    n = 60000
    xs, ys = rng.uniform(x0, x1, n), rng.uniform(y0, y1, n)
    value = np.array([0.25, 0.5, 2.0])
    deposit(df, device, xs, ys, value)
    film.add_samples(n)
    film.accumulate_from_device()
    xyz, alpha = film.compose()
    assert xyz.shape == (9, 12, 3)
    np.testing.assert_allclose(xyz, np.broadcast_to(value, xyz.shape), rtol=2e-4)
    np.testing.assert_allclose(alpha, 1.0, rtol=2e-4)


def test_device_matches_host_reference(make_film, device):
    film = make_film({"xresolution": 10, "yresolution": 8, "cropwindow": [0.2, 0.9, 0.0, 0.6]}, "mitchell")
    assert (film.x_start, film.width, film.y_start, film.height) == (2, 7, 0, 5)
    df = film.device_film(device)
    x, y = 3.37, 1.81
    deposit(df, device, [x], [y], np.array([1.0, 1.0, 1.0]))
    film.accumulate_from_device()
    xs, ys, w = filters.splat_weights(film.filter_table, x, y)
    expected = np.zeros((film.height, film.width))
    for j, py in enumerate(ys):
        for i, px in enumerate(xs):
            r, c = py - film.y_start, px - film.x_start
            if 0 <= r < film.height and 0 <= c < film.width:
                expected[r, c] += w[j, i]
    np.testing.assert_allclose(film.weight[0], expected, atol=1e-6)
    np.testing.assert_allclose(film.xyza[0, ..., 1], expected, atol=1e-6)
