"""Pixel samplers: the order in which one pass visits the pixels of the sample extent
(LuxRender 0.8, fact sheet §5.4), as int32 indices (y - y0) * width + (x - x0). NumPy only.
The order matters for progressive display, not for the converged image; every order here
visits each pixel of the extent exactly once per pass (see `lowdiscrepancy_order`).
"""

from __future__ import annotations

import numpy as np

TILE_SIZE = 32


def extent_size(sample_extent) -> tuple:
    x0, x1, y0, y1 = (int(v) for v in sample_extent)
    return max(x1 - x0, 0), max(y1 - y0, 0)


def linear_order(width: int, height: int) -> np.ndarray:
    """Row-major, top row first."""
    return np.arange(width * height, dtype=np.int32)


def vegas_order(width: int, height: int, seed: int = 0) -> np.ndarray:
    """The row-major list shuffled once (the same order every pass). 0.8 swaps each position
    with a uniformly random one; we draw a uniform permutation instead (NumPy, fast)."""
    return np.random.default_rng(seed).permutation(width * height).astype(np.int32)


def tile_order(width: int, height: int, tile: int = TILE_SIZE) -> np.ndarray:
    """32x32 tiles in row-major order, row-major inside each tile. (0.8's bound test also
    visits one column and row past the extent; those lie outside it and are left out.)"""
    y, x = np.divmod(np.arange(width * height, dtype=np.int64), max(width, 1))
    tiles_x = -(-width // tile)
    tile_id = (y // tile) * tiles_x + x // tile
    inner = (y % tile) * tile + x % tile
    return np.lexsort((inner, tile_id)).astype(np.int32)


def hilbert_xy(order_bits: int, d: np.ndarray) -> tuple:
    """Points d of the Hilbert curve over a 2^order_bits square -> (x, y)."""
    x = np.zeros_like(d)
    y = np.zeros_like(d)
    t = d.copy()
    for level in range(order_bits):
        s = 1 << level
        rx = (t >> 1) & 1
        ry = (t ^ rx) & 1
        # rotate the quadrant so the sub-curves join up
        flip = (ry == 0) & (rx == 1)
        x = np.where(flip, s - 1 - x, x)
        y = np.where(flip, s - 1 - y, y)
        swap = ry == 0
        x, y = np.where(swap, y, x), np.where(swap, x, y)
        x = x + s * rx
        y = y + s * ry
        t = t >> 2
    return x, y


def hilbert_order(width: int, height: int) -> np.ndarray:
    """The Hilbert curve over the smallest power-of-two square >= max(width, height) + 1
    (0.8's size; its far edge row/column lies outside the extent and is left out),
    keeping the points inside the extent. Works block by block (4^8 consecutive points =
    one aligned 256x256 square), skipping blocks outside, so memory follows the extent."""
    side = max(width, height) + 1
    bits = max(int(side - 1).bit_length(), 1)
    block_bits = min(bits, 8)
    block = 1 << (2 * block_bits)
    starts = np.arange(1 << (2 * (bits - block_bits)), dtype=np.int64) * block
    bx, by = hilbert_xy(bits, starts)  # a point of each block's square
    cell = 1 << block_bits
    keep = starts[((bx // cell) * cell < width) & ((by // cell) * cell < height)]
    parts = []
    for start in keep:
        x, y = hilbert_xy(bits, start + np.arange(block, dtype=np.int64))
        inside = (x < width) & (y < height)
        parts.append(y[inside] * width + x[inside])
    return np.concatenate(parts).astype(np.int32) if parts else np.zeros(0, np.int32)


def _radical_inverse2(i: np.ndarray) -> np.ndarray:
    v = i.astype(np.uint32)
    for shift, m in ((1, 0x55555555), (2, 0x33333333), (4, 0x0F0F0F0F), (8, 0x00FF00FF)):
        m = np.uint32(m)
        v = ((v >> np.uint32(shift)) & m) | ((v & m) << np.uint32(shift))
    return (v >> np.uint32(16)) | (v << np.uint32(16))


def _sobol2(i: np.ndarray) -> np.ndarray:
    n = i.astype(np.uint32)
    r = np.zeros_like(n)
    v = np.uint32(0x80000000)
    for bit in range(32):
        r ^= np.where((n >> np.uint32(bit)) & np.uint32(1), v, np.uint32(0))
        v = np.uint32(v ^ (v >> np.uint32(1)))
    return r


def lowdiscrepancy_order(width: int, height: int, seed: int = 0, pass_index: int = 0,
                         allow_repeats: bool = False) -> np.ndarray:
    """0.8 draws pixel i of the run (i counted over all passes) at (floor(VdC(i) w), floor(Sobol2(i) h)),
    each scrambled by a random XOR; a pass is w*h draws, so pixels may repeat or be missed.
    With allow_repeats=False (default) a pass keeps the first visit of each pixel in that
    draw order and then visits the missed ones row-major: every pixel exactly once."""
    n = width * height
    s1, s2 = np.random.default_rng(seed).integers(0, 2**32, size=2, dtype=np.uint64).astype(np.uint32)
    i = np.arange(pass_index * n, (pass_index + 1) * n, dtype=np.uint64).astype(np.uint32)
    fx = (_radical_inverse2(i) ^ s1).astype(np.float64) / 2.0**32
    fy = (_sobol2(i) ^ s2).astype(np.float64) / 2.0**32
    x = np.minimum((fx * width).astype(np.int64), width - 1)
    y = np.minimum((fy * height).astype(np.int64), height - 1)
    draws = (y * width + x).astype(np.int32)
    if allow_repeats:
        return draws
    _, first = np.unique(draws, return_index=True)
    visited = draws[np.sort(first)]
    missed = np.setdiff1d(np.arange(n, dtype=np.int32), visited, assume_unique=True)
    return np.concatenate([visited, missed]).astype(np.int32)


# 0.8 falls back to linear for unknown names, "random" included (fact sheet §5.4)
PIXEL_SAMPLERS = ("linear", "vegas", "tile", "grid", "hilbert", "lowdiscrepancy", "random")


def pixel_order(name: str, sample_extent, seed: int = 0, pass_index: int = 0) -> np.ndarray:
    """The visit order of one pass for pixel sampler `name` over `sample_extent`
    (x0, x1, y0, y1; x1, y1 exclusive): int32 indices into the extent, row-major."""
    width, height = extent_size(sample_extent)
    if name == "vegas":
        return vegas_order(width, height, seed)
    if name in ("tile", "grid"):
        return tile_order(width, height)
    if name == "hilbert":
        return hilbert_order(width, height)
    if name == "lowdiscrepancy":
        return lowdiscrepancy_order(width, height, seed, pass_index)
    return linear_order(width, height)


def indices_to_xy(order: np.ndarray, sample_extent) -> np.ndarray:
    """(n, 2) int32 raster pixel coordinates (x, y) of extent indices."""
    x0, _, y0, _ = (int(v) for v in sample_extent)
    width, _ = extent_size(sample_extent)
    y, x = np.divmod(order.astype(np.int64), max(width, 1))
    return np.stack([x + x0, y + y0], axis=1).astype(np.int32)
