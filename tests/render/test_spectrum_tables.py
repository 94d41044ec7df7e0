"""Spectral model (luxrender-08-core.md 7): Smits bases and their scales, XYZ
with 683 lm/W, blackbody, and the device functions against the host ones."""

import numpy as np
import pytest

from luxwarp.data import spectra as S


def xy(xyz):
    return np.asarray(xyz[:2]) / np.sum(xyz)


def test_white_illuminant_has_unit_luminance():
    white = S.rgb_to_spd((1, 1, 1), illuminant=True)
    assert S.spd_luminance(white) == pytest.approx(1.0, abs=1e-4)
    # fact sheet 7.3: seen directly, XYZ ~ (0.9517, 1.0000, 1.0857)
    np.testing.assert_allclose(S.spd_xyz(white), [0.9517, 1.0000, 1.0857], atol=6e-4)
    np.testing.assert_allclose(xy(S.spd_xyz(white)), [0.3133, 0.3292], atol=2e-4)


def test_white_reflectance_is_flat_and_white_diffuser_keeps_the_light():
    r = S.rgb_to_spd((1, 1, 1))
    assert r.min() > 0.9970 and r.max() < 1.0001
    prod = S.rgb_to_spd((1, 1, 1), illuminant=True) * r
    np.testing.assert_allclose(S.spd_xyz(prod), [0.9515, 0.9996, 1.0854], atol=6e-4)


def test_primaries_chromaticities_match_fact_sheet():
    refl = {"r": (0.6458, 0.3274), "g": (0.3057, 0.5887), "b": (0.1498, 0.0588)}
    illum = {"r": (0.6435, 0.3279), "g": (0.3059, 0.5892), "b": (0.1490, 0.0581)}
    from luxwarp.data.smits_tables import ILLUMINANT_SCALE

    for k, rgb, basis in zip("rgb", np.eye(3), (S.R, S.G, S.B)):
        np.testing.assert_allclose(xy(S.spd_xyz(S.rgb_to_spd(rgb))), refl[k], atol=6e-4)
        # the sheet's illuminant values are of the raw basis curves (before the clamp)
        raw = S.ILLUMINANT_BASIS[basis] * ILLUMINANT_SCALE
        np.testing.assert_allclose(xy(S.spd_xyz(raw)), illum[k], atol=6e-4)
    # clamping the green curve's small negative lobes moves it by ~0.002 in y
    np.testing.assert_allclose(xy(S.spd_xyz(S.rgb_to_spd((0, 1, 0), True))), illum["g"], atol=3e-3)


def test_illuminant_negatives_clamped_reflectance_not():
    assert S.rgb_to_spd((1, 0, 0), True).min() >= 0.0
    assert S.rgb_to_spd((0, 1, 0)).min() < 0.0  # the basis has small negative lobes


@pytest.mark.parametrize("illuminant", [False, True])
def test_smits_round_trip_within_three_percent(illuminant):
    """RGB -> spectrum -> XYZ -> RGB through the basis' own primaries: close, not exact
    (fact sheet 9.20: +-2-3 %)."""
    prim = np.stack([S.spd_xyz(S.rgb_to_spd(c, illuminant)) for c in np.eye(3)], axis=1)
    rng = np.random.default_rng(3)
    for rgb in rng.uniform(0.05, 1.0, size=(40, 3)):
        back = np.linalg.solve(prim, S.spd_xyz(S.rgb_to_spd(rgb, illuminant)))
        assert np.abs(back - rgb).max() <= 0.03 * rgb.max()


def test_blackbody_is_planck_normalised_to_peak():
    for temp in (2700.0, 6500.0):
        bb = S.blackbody_spd(temp)
        lam = S.spd_grid(len(bb))
        assert bb.max() == pytest.approx(1.0)
        planck = lam ** -5.0 / np.expm1(1.4388e-2 / (lam * 1e-9 * temp)) * 1e-45
        np.testing.assert_allclose(bb / bb[0], planck / planck[0], rtol=1e-9)
    # fact sheet 7.5: Y ~ 6.47e4 at 6500 K, ~ 3.15e4 at 2700 K
    assert S.spd_luminance(S.blackbody_spd(6500)) == pytest.approx(6.47e4, rel=2e-3)
    assert S.spd_luminance(S.blackbody_spd(2700)) == pytest.approx(3.15e4, rel=2e-3)


def test_cmf_from_colour_science():
    cmf = S.cie_cmf_1nm()
    assert cmf.shape == (471, 3)
    assert cmf[555 - 360, 1] == pytest.approx(1.0)
    assert cmf[600 - 360, 0] == pytest.approx(1.0622)



def test_cmf_cache_round_trip_and_corrupt_file(tmp_path, monkeypatch):
    """The cached table (user cache dir) is colour-science's, bit for bit; a damaged
    cache file is ignored and rewritten."""
    monkeypatch.setenv("LUXWARP_CACHE_DIR", str(tmp_path))
    S.cie_cmf_1nm.cache_clear()
    try:
        first = S.cie_cmf_1nm()  # computed and stored
        from luxwarp.data.colour_cache import cache_path

        path = cache_path(S.CMF_CACHE_NAME)
        assert path.startswith(str(tmp_path))
        S.cie_cmf_1nm.cache_clear()
        assert np.array_equal(S.cie_cmf_1nm(), first)  # read back
        assert np.array_equal(first, S._cmf_from_colour())
        with open(path, "wb") as fh:
            fh.write(b"not an npy file")
        S.cie_cmf_1nm.cache_clear()
        assert np.array_equal(S.cie_cmf_1nm(), first)
        assert np.array_equal(np.load(path), first)  # rewritten
    finally:
        S.cie_cmf_1nm.cache_clear()

# -- device functions ---------------------------------------------------------------------

def _device_results(device):
    import warp as wp

    from luxwarp.kernels.spectrum import (SpectrumTables, make_spectrum_tables, rgb_to_spectrum_illuminant,
                                          rgb_to_spectrum_reflectance, sample_wavelengths, spd_sample,
                                          spectrum_to_xyz)

    @wp.kernel
    def probe(t: SpectrumTables, us: wp.array(dtype=float), rgbs: wp.array(dtype=wp.vec3),
              lam_out: wp.array(dtype=wp.vec4), refl: wp.array(dtype=wp.vec4),
              illum: wp.array(dtype=wp.vec4), row: wp.array(dtype=wp.vec4),
              xyz: wp.array(dtype=wp.vec3)):
        i = wp.tid()
        lam = sample_wavelengths(us[i])
        lam_out[i] = lam
        c = rgbs[i % rgbs.shape[0]]
        refl[i] = rgb_to_spectrum_reflectance(t, c, lam)
        illum[i] = rgb_to_spectrum_illuminant(t, c, lam)
        row[i] = spd_sample(t, 0, lam)
        xyz[i] = spectrum_to_xyz(t, lam, spd_sample(t, 1, lam))

    table = S.SpdTable()
    table.add_blackbody(3000.0)
    table.add_rgb((1, 1, 1), illuminant=True)
    tables = make_spectrum_tables(table, device)
    n = 4096
    us = (np.arange(n) + 0.5) / n
    # every ordering of r, g, b (the six cases of Smits' rule) plus grey
    import itertools

    rgbs = np.array(list(itertools.permutations((0.2, 0.5, 0.9))) + [(0.4, 0.4, 0.4)], np.float32)
    outs = [wp.zeros(n, dtype=d, device=device) for d in (wp.vec4, wp.vec4, wp.vec4, wp.vec4, wp.vec3)]
    wp.launch(probe, n, inputs=[tables, wp.array(us.astype(np.float32), dtype=float, device=device),
                                wp.array(rgbs, dtype=wp.vec3, device=device)], outputs=outs, device=device)
    return [o.numpy() for o in outs], rgbs


def test_device_spectral_functions(device):
    (lam, refl, illum, row, xyz), rgbs = _device_results(device)
    # one wavelength in each 85 nm stratum, one shared offset
    strata = np.floor((lam - 380.0) / 85.0)
    np.testing.assert_array_equal(strata, np.tile(np.arange(4), (len(lam), 1)))
    np.testing.assert_allclose(np.diff(lam, axis=1), 85.0, atol=1e-3)
    for i in list(range(0, len(lam), 97)) + list(range(7)):
        c = rgbs[i % len(rgbs)]
        np.testing.assert_allclose(refl[i], S.spd_eval(S.rgb_to_spd(c), lam[i]), atol=2e-5)
        np.testing.assert_allclose(illum[i], S.spd_eval(S.rgb_to_spd(c, True), lam[i]), rtol=1e-4, atol=1e-9)
        np.testing.assert_allclose(row[i], S.spd_eval(S.blackbody_spd(3000.0), lam[i]), rtol=1e-4)
    # the estimator's mean over the wavelength offset is 683 * int cmf * S
    white = S.spd_xyz(S.rgb_to_spd((1, 1, 1), True))
    np.testing.assert_allclose(xyz.mean(axis=0), white, rtol=2e-3)
