"""Pixel visit orders (fact sheet §5.4): every pixel of the sample extent exactly once per
pass, in each sampler's own order."""

import numpy as np
import pytest

from luxwarp.render.pixelsamplers import (PIXEL_SAMPLERS, hilbert_xy, indices_to_xy, lowdiscrepancy_order,
                                          pixel_order)


@pytest.mark.parametrize("name", PIXEL_SAMPLERS)
@pytest.mark.parametrize("extent", [(-2, 35, -2, 22), (0, 1, 0, 1), (3, 67, 5, 6), (-2, 66, -2, 98)])
def test_every_pixel_exactly_once(name, extent):
    w, h = extent[1] - extent[0], extent[3] - extent[2]
    for pass_index in (0, 1):
        order = pixel_order(name, extent, seed=4, pass_index=pass_index)
        assert order.dtype == np.int32
        np.testing.assert_array_equal(np.sort(order), np.arange(w * h))


def test_linear_and_xy():
    order = pixel_order("linear", (-2, 3, 10, 12))
    np.testing.assert_array_equal(indices_to_xy(order, (-2, 3, 10, 12))[:7],
                                  [[-2, 10], [-1, 10], [0, 10], [1, 10], [2, 10], [-2, 11], [-1, 11]])


def test_tile_order_is_32x32_tiles():
    w, h = 70, 40
    xy = indices_to_xy(pixel_order("tile", (0, w, 0, h)), (0, w, 0, h))
    np.testing.assert_array_equal(xy[:33], [[x, 0] for x in range(32)] + [[0, 1]])
    first_tile = xy[:32 * 32]
    assert first_tile[:, 0].max() == 31 and first_tile[:, 1].max() == 31
    np.testing.assert_array_equal(xy[1024], [32, 0])  # next tile to the right
    third = xy[2 * 1024:2 * 1024 + 6 * 32]  # the last tile of the row is 6 wide
    np.testing.assert_array_equal(third[:7], [[64 + i, 0] for i in range(6)] + [[64, 1]])
    np.testing.assert_array_equal(xy[2 * 1024 + 6 * 32], [0, 32])  # then the next row of tiles


def test_hilbert_curve_steps_to_neighbours():
    x, y = hilbert_xy(4, np.arange(256))
    assert np.all(np.abs(np.diff(x)) + np.abs(np.diff(y)) == 1)
    assert (x[0], y[0]) == (0, 0) and len(set(zip(x, y))) == 256
    xy = indices_to_xy(pixel_order("hilbert", (0, 7, 0, 7)), (0, 7, 0, 7))  # 8x8 curve, 7x7 kept
    assert np.mean(np.abs(np.diff(xy, axis=0)).sum(axis=1) == 1) > 0.85


def test_vegas_is_a_seeded_shuffle_fixed_across_passes():
    a = pixel_order("vegas", (0, 20, 0, 10), seed=1)
    np.testing.assert_array_equal(a, pixel_order("vegas", (0, 20, 0, 10), seed=1, pass_index=3))
    assert not np.array_equal(a, pixel_order("vegas", (0, 20, 0, 10), seed=2))
    assert not np.array_equal(a, np.arange(200))


def test_lowdiscrepancy_draws_are_a_0_2_net():
    # 0.8's raw draws: for a 2^a x 2^b extent each pass of w*h draws is a (0, a+b, 2)-net,
    # so it hits every pixel once; otherwise pixels repeat and the order fills the misses in
    raw = lowdiscrepancy_order(16, 8, seed=5, pass_index=2, allow_repeats=True)
    np.testing.assert_array_equal(np.sort(raw), np.arange(128))
    raw = lowdiscrepancy_order(10, 6, seed=5, allow_repeats=True)
    assert len(np.unique(raw)) < 60
    fixed = lowdiscrepancy_order(10, 6, seed=5)
    _, first = np.unique(raw, return_index=True)
    np.testing.assert_array_equal(fixed[:len(first)], raw[np.sort(first)])
    assert not np.array_equal(lowdiscrepancy_order(16, 8, seed=5), lowdiscrepancy_order(16, 8, seed=5, pass_index=1))


@pytest.mark.parametrize("w,h", [(300, 40), (20, 600)])
def test_blockwise_hilbert_equals_the_whole_curve(w, h):
    bits = int(max(w, h)).bit_length()  # square side >= max(w, h) + 1
    x, y = hilbert_xy(bits, np.arange(1 << (2 * bits)))
    inside = (x < w) & (y < h)
    np.testing.assert_array_equal(pixel_order("hilbert", (0, w, 0, h)), (y * w + x)[inside])
