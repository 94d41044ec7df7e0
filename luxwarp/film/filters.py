"""Pixel filters of LuxRender 0.8 (box, triangle, gaussian, mitchell with
supersample, sinc) and 1.x blackmanharris: weight functions f(dx, dy) on numpy
arrays, and the lookup tables the device film uses (fact sheet §4.3-4.4).

Positions are quantised to 1/res pixel (res = 2^filterquality clamped to [2, 64])
as 0.8's LUT does, so a weight only ever needs f at offsets (i/res, j/res): the
table holds those, and a second table holds 1/sum of the footprint per sub-pixel
position (the per-sample normalisation over the whole footprint).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .settings import FilterSettings


def _mitchell_1d(t, B, C):
    """0.8's Mitchell polynomial in t = |x|/w in [0, 1); 0 beyond."""
    t = np.abs(t)
    u = 2.0 * t
    outer = ((-B / 6.0 - C) * u**3 + (B + 5.0 * C) * u**2 + (-2.0 * B - 8.0 * C) * u
             + (4.0 * B / 3.0 + 4.0 * C))
    inner = (2.0 - 1.5 * B - C) * u**3 + (-3.0 + 2.0 * B + C) * u**2 + (1.0 - B / 3.0)
    return np.where(t >= 1.0, 0.0, np.where(u > 1.0, outer, inner))


def _sinc(z):
    return np.where(np.abs(z) < 1e-12, 1.0, np.sin(z) / np.where(z == 0, 1.0, z))


def _lanczos(t, tau):
    t = np.abs(t)
    v = _sinc(np.pi * t * tau) * _sinc(np.pi * t)
    return np.where(t > 1.0, 0.0, np.where(t < 1e-5, 1.0, v))


def _blackman_harris(t):
    # the standard 4-term Blackman-Harris window over t in [-1, 1] (LuxRender 1.x filter)
    a0, a1, a2, a3 = 0.35875, -0.48829, 0.14128, -0.01168
    s = np.pi * (np.asarray(t, dtype=np.float64) + 1.0) * 0.5
    v = a0 + a1 * np.cos(2 * s) + a2 * np.cos(4 * s) + a3 * np.cos(6 * s)
    return np.where(np.abs(t) > 1.0, 0.0, v)


def half_widths(f: FilterSettings) -> tuple[float, float]:
    """Effective half-widths (Mitchell supersample enlarges them by 5/3)."""
    if f.type == "mitchell" and f.supersample:
        return f.xwidth * 5.0 / 3.0, f.ywidth * 5.0 / 3.0
    return f.xwidth, f.ywidth


def evaluate(f: FilterSettings, dx, dy):
    """Filter weight at offsets (dx, dy) pixels from the sample (arrays broadcast)."""
    dx = np.abs(np.asarray(dx, dtype=np.float64))
    dy = np.abs(np.asarray(dy, dtype=np.float64))
    wx, wy = half_widths(f)
    inside = (dx <= wx) & (dy <= wy)
    if f.type == "box":
        v = np.ones(np.broadcast(dx, dy).shape)
    elif f.type == "triangle":
        v = np.maximum(0.0, wx - dx) * np.maximum(0.0, wy - dy)
    elif f.type == "gaussian":
        g = lambda d, w: np.maximum(0.0, np.exp(-f.alpha * d * d) - np.exp(-f.alpha * w * w))  # noqa: E731
        v = g(dx, wx) * g(dy, wy)
    elif f.type == "mitchell":
        r = np.sqrt((dx / wx) ** 2 + (dy / wy) ** 2)
        if f.supersample:
            a0 = (76.0 - 16.0 * f.B + 8.0 * f.C) / 81.0
            a1 = (1.0 - a0) / 2.0
            d = r / 0.6
            m = lambda t: _mitchell_1d(t, f.B, f.C)  # noqa: E731
            v = a1 * m(d - 2.0 / 3.0) + a0 * m(d) + a1 * m(d + 2.0 / 3.0)
        else:
            v = _mitchell_1d(r, f.B, f.C)
    elif f.type == "sinc":
        v = _lanczos(dx / wx, f.tau) * _lanczos(dy / wy, f.tau)
    elif f.type == "blackmanharris":
        v = _blackman_harris(dx / wx) * _blackman_harris(dy / wy)
    else:
        raise ValueError(f"unknown filter {f.type!r}")
    return np.where(inside, v, 0.0)


def lut_resolution(filterquality: int) -> int:
    """Sub-pixel positions per pixel: 2^max(q, 1), clamped to [2, 64]."""
    return int(min(max(2 ** max(int(filterquality), 1), 2), 64))


@dataclass
class FilterTable:
    """What the device film needs: f at (i/res, j/res) and 1/footprint sum per sub-pixel."""

    res: int
    wx: float
    wy: float
    weights: np.ndarray  # (ny, nx) float32: f(i/res, j/res) for |offset| <= w
    inv_sum: np.ndarray  # (res, res) float32: 1 / sum over the footprint, 0 if the sum is ~0


def footprint(x: float, w: float) -> tuple[int, int]:
    """First and last integer pixel p with |p + 1/2 - x| <= w."""
    return int(np.ceil(x - 0.5 - w)), int(np.floor(x - 0.5 + w))


def build_table(f: FilterSettings, filterquality: int = 4) -> FilterTable:
    res = lut_resolution(filterquality)
    wx, wy = half_widths(f)
    nx, ny = int(np.floor(wx * res + 1e-9)) + 1, int(np.floor(wy * res + 1e-9)) + 1
    ix, iy = np.arange(nx) / res, np.arange(ny) / res
    weights = evaluate(f, ix[None, :], iy[:, None])
    inv = np.zeros((res, res))
    for sy in range(res):
        for sx in range(res):
            total = _footprint_sum(weights, res, wx, wy, sx, sy)
            inv[sy, sx] = 0.0 if abs(total) < 1e-12 else 1.0 / total
    return FilterTable(res, wx, wy, weights.astype(np.float32), inv.astype(np.float32))


def _offsets(sub: int, res: int, w: float):
    """Integer offsets (in 1/res units) from a sample at sub/res of a pixel to the centres
    of its footprint pixels: (p*res + res/2 - sub) for |.| <= w*res."""
    lim = int(np.floor(w * res + 1e-9))
    p = np.arange(-int(np.ceil(w)) - 1, int(np.ceil(w)) + 2)
    d = p * res + res // 2 - sub
    return d[np.abs(d) <= lim]


def _footprint_sum(weights, res, wx, wy, sx, sy):
    dx = np.abs(_offsets(sx, res, wx))
    dy = np.abs(_offsets(sy, res, wy))
    return float(weights[np.ix_(dy, dx)].sum())


def splat_weights(table: FilterTable, x: float, y: float):
    """Host reference of the device splat: (pixel xs, pixel ys, normalised weights 2-D)."""
    res = table.res
    qx, qy = int(np.floor(x * res + 0.5)), int(np.floor(y * res + 0.5))
    px0, sx = divmod(qx, res)
    py0, sy = divmod(qy, res)
    ox, oy = _offsets(sx, res, table.wx), _offsets(sy, res, table.wy)
    # pixel index for an offset d: p = px0 + (d - res/2 + sx)/res
    xs = px0 + (ox - res // 2 + sx) // res
    ys = py0 + (oy - res // 2 + sy) // res
    w = table.weights[np.ix_(np.abs(oy), np.abs(ox))] * table.inv_sum[sy, sx]
    return xs, ys, w


__all__ = ["evaluate", "half_widths", "build_table", "FilterTable", "footprint", "splat_weights",
           "lut_resolution"]
