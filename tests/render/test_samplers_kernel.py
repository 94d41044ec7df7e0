"""Sampler values on the device: a pure function of (seed, pixel, sample index, dimension),
in [0, 1); random is uniform and uncorrelated; lowdiscrepancy stratifies each pass of each
pixel in every dimension and every dimension pair (elementary intervals of a (0,m,2)-net)."""

import numpy as np
import pytest

from luxwarp.render.samplers import SamplerSettings


def table(device, kind, pixelsamples, pixels, n_samples, n_dims, seed=7, start=0):
    import warp as wp

    from luxwarp.kernels.samplers.sampler import fill_samples

    s = SamplerSettings(type=kind, pixelsamples=pixelsamples, pixelsampler="linear", seed=seed).device_params()
    pix = wp.array(np.asarray(pixels, np.int32), dtype=int, device=device)
    out = wp.zeros((len(pixels), n_samples, n_dims), dtype=float, device=device)
    wp.launch(fill_samples, out.shape, [s, pix, start, out], device=device)
    return out.numpy()


@pytest.mark.parametrize("kind", ["random", "lowdiscrepancy"])
def test_values_are_reproducible_and_in_unit_interval(device, kind):
    a = table(device, kind, 8, [0, 3, 77, 2**30], 24, 10)
    assert a.min() >= 0.0 and a.max() < 1.0
    np.testing.assert_array_equal(a, table(device, kind, 8, [0, 3, 77, 2**30], 24, 10))
    # sample k depends only on (pixel, k, dim, seed): a table starting at k = 5 matches
    np.testing.assert_array_equal(a[:, 5:], table(device, kind, 8, [0, 3, 77, 2**30], 19, 10, start=5))
    np.testing.assert_array_equal(a[1:2], table(device, kind, 8, [3], 24, 10))
    other_seed = table(device, kind, 8, [0, 3, 77, 2**30], 24, 10, seed=8)
    assert np.mean(a == other_seed) < 0.01
    assert len(np.unique(a)) > 0.99 * a.size


def test_random_is_uniform_and_uncorrelated(device):
    a = table(device, "random", 4, np.arange(64), 64, 6).reshape(-1, 6)  # 4096 x 6
    counts = np.array([np.histogram(a[:, d], bins=16, range=(0, 1))[0] for d in range(6)])
    chi2 = ((counts - 256.0) ** 2 / 256.0).sum(axis=1)
    assert np.all(chi2 < 45.0)  # 15 dof: p ~ 1e-4
    corr = np.corrcoef(a.T)
    assert np.max(np.abs(corr - np.eye(6))) < 0.06
    # neighbouring pixels and samples are not correlated either
    assert abs(np.corrcoef(a[:-1, 0], a[1:, 0])[0, 1]) < 0.06


@pytest.mark.parametrize("n", [1, 2, 4, 16, 64])
def test_lowdiscrepancy_stratifies_each_pass(device, n):
    passes = 2
    a = table(device, "lowdiscrepancy", n, [0, 5, 1234], passes * n, 8)
    m = n.bit_length() - 1
    for p in range(a.shape[0]):
        for k0 in range(0, passes * n, n):
            s = a[p, k0:k0 + n]
            for d in range(8):  # 1-D: one sample per stratum
                np.testing.assert_array_equal(np.sort(np.floor(s[:, d] * n)), np.arange(n))
            for d in range(0, 8, 2):  # 2-D: every elementary interval of area 1/n once
                for bx in range(m + 1):
                    cells = set(zip(np.floor(s[:, d] * 2**bx).astype(int),
                                    np.floor(s[:, d + 1] * 2 ** (m - bx)).astype(int)))
                    assert len(cells) == n
    if n >= 16:  # passes and pixels differ; pairs are shuffled against each other
        assert not np.array_equal(a[0, :n], a[0, n:2 * n]) and not np.array_equal(a[0, :n], a[1, :n])
        flat = a[:, :, :].reshape(-1, 8)
        corr = np.corrcoef(flat.T)
        assert np.max(np.abs(corr - np.eye(8))) < 0.35


def test_lowdiscrepancy_beats_random_on_a_smooth_integral(device):
    # integrate x*y over the unit square (1/4) with 16 samples per pixel, 256 pixels
    err = {}
    for kind in ("random", "lowdiscrepancy"):
        a = table(device, kind, 16, np.arange(256), 16, 2)
        est = (a[:, :, 0] * a[:, :, 1]).mean(axis=1)
        err[kind] = np.sqrt(np.mean((est - 0.25) ** 2))
    assert err["lowdiscrepancy"] < 0.5 * err["random"]


@pytest.mark.parametrize("kind", ["random", "lowdiscrepancy"])
def test_keyed_fast_path_gives_the_same_values(device, kind):
    import warp as wp

    from luxwarp.kernels.samplers.sampler import fill_samples_keyed

    s = SamplerSettings(type=kind, pixelsamples=4, pixelsampler="linear", seed=3).device_params()
    pixels = [0, 9, 4096]
    pix = wp.array(np.asarray(pixels, np.int32), dtype=int, device=device)
    out = wp.zeros((3, 12, 9), dtype=float, device=device)
    wp.launch(fill_samples_keyed, (3, 12), [s, pix, 2, out], device=device)
    np.testing.assert_array_equal(out.numpy(), table(device, kind, 4, pixels, 12, 9, seed=3, start=2))
