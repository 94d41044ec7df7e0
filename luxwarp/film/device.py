"""Host glue for the device film (kernels/film.py): a Film in, a FilmDevice struct
with zeroed buffers on a Warp device out; reading its raw sums back as numpy and
clearing them. Imports Warp only when called.
"""

from __future__ import annotations

import numpy as np


OUTLIER_POINT_BUDGET = 2_000_000  # remembered rejected points per film and device (24 MB)


def outlier_grid(film):
    """(rows, cols, slots) of the outlier-rejection store: cells of 2w x 2w pixels
    over the sample extent, slots per cell within OUTLIER_POINT_BUDGET."""
    k = film.outlier_k()
    if k == 0:
        return 1, 1, 1
    wx, wy = film.filter_table.wx, film.filter_table.wy
    _, x1, _, y1 = film.sample_extent
    cols = int(np.floor((x1 - 0.5 + wx) / (2 * wx))) + 1
    rows = int(np.floor((y1 - 0.5 + wy) / (2 * wy))) + 1
    slots = int(min(64, max(2 * k, 4, OUTLIER_POINT_BUDGET // (rows * cols))))
    return rows, cols, slots


def _shared_reject_state(film, device, wp):
    """Rejection state shared by every device film of `film` on one device, so that
    threads together see one warm-up max (of reject_warmup x samplesPerPass
    contributions, counted on the host: see set_warmup_done) and one store of
    rejected outliers, as 0.8's single film does."""
    state = film._reject_state.get(str(device))
    if state is None:
        rows, cols, slots = outlier_grid(film)
        state = (wp.zeros(1, dtype=wp.float32, device=device),
                 wp.zeros((rows, cols, slots), dtype=wp.vec3, device=device),
                 wp.zeros((rows, cols), dtype=wp.int32, device=device))
        film._reject_state[str(device)] = state
    return state


def make_device_film(film, device="cpu"):
    import warp as wp

    from luxwarp.kernels.film import REJECT_NONE, REJECT_OUTLIERS, REJECT_WARMUP_MAX_Y, FilmDevice

    g, h, w = len(film.groups), film.height, film.width
    zh, zw = (h, w) if film.use_zbuf else (1, 1)
    table = film.filter_table
    d = FilmDevice()
    d.xyza = wp.zeros((g, h, w), dtype=wp.vec4, device=device)
    d.weight = wp.zeros((g, h, w), dtype=wp.float32, device=device)
    d.screen_xyza = wp.zeros((g, h, w), dtype=wp.vec4, device=device)
    d.screen_weight = wp.zeros((g, h, w), dtype=wp.float32, device=device)
    d.zsum = wp.zeros((zh, zw), dtype=wp.float32, device=device)
    d.zcount = wp.zeros((zh, zw), dtype=wp.float32, device=device)
    d.samples = wp.zeros(g, dtype=wp.int64, device=device)
    d.filter_weights = wp.array(table.weights, dtype=wp.float32, device=device)
    d.filter_inv_sum = wp.array(table.inv_sum, dtype=wp.float32, device=device)
    d.filter_res = table.res
    d.filter_lim_x = table.weights.shape[1] - 1
    d.filter_lim_y = table.weights.shape[0] - 1
    d.x_start, d.y_start, d.width, d.height, d.groups = film.x_start, film.y_start, w, h, g
    d.use_zbuf = 1 if film.use_zbuf else 0
    d.premultiply_alpha = 1 if film.settings.premultiplyalpha else 0
    warmup = film.reject_warmup_contributions()
    k = film.outlier_k()
    d.reject_mode = REJECT_OUTLIERS if k > 0 else (REJECT_WARMUP_MAX_Y if warmup > 0 else REJECT_NONE)
    d.reject_warmup = warmup
    d.reject_warmup_done = 0  # the launcher sets 1 after the first `warmup` contributions
    d.reject_max_y, d.outlier_points, d.outlier_count = _shared_reject_state(film, device, wp)
    d.outlier_k = k
    d.outlier_half_w, d.outlier_half_h = float(table.wx), float(table.wy)
    d.outlier_inv_cell_w, d.outlier_inv_cell_h = 1.0 / (2.0 * table.wx), 1.0 / (2.0 * table.wy)
    return d


def set_warmup_done(d, done: bool):
    """Mark a device film's following launches as after (True) or within (False) the
    max-Y warm-up. The host, which knows how many contributions each launch makes,
    decides; the device never counts (a counter bumped by every GPU thread made the
    warm-up set depend on scheduling)."""
    d.reject_warmup_done = 1 if done else 0


def read_device_film(d, use_zbuf=True):
    """Raw sums as float64 numpy: (xyza, weight, screen_xyza, screen_weight, zsum|None,
    zcount|None, counts)."""
    z = (d.zsum.numpy().astype(np.float64), d.zcount.numpy().astype(np.float64)) if use_zbuf else (None, None)
    return (d.xyza.numpy().astype(np.float64), d.weight.numpy().astype(np.float64),
            d.screen_xyza.numpy().astype(np.float64), d.screen_weight.numpy().astype(np.float64),
            z[0], z[1], d.samples.numpy().astype(np.float64))


def clear_device_film(d):
    """Zero the accumulation buffers and counters (the warm-up state is kept)."""
    for a in (d.xyza, d.weight, d.screen_xyza, d.screen_weight, d.zsum, d.zcount, d.samples):
        a.zero_()


def merge_device_films(films, use_zbuf=True):
    """Sum of several FilmDevices' raw sums (one per CPU thread), as read_device_film."""
    total = None
    for d in films:
        part = read_device_film(d, use_zbuf)
        total = part if total is None else tuple(
            None if a is None else a + b for a, b in zip(total, part))
    return total
