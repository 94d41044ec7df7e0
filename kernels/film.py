"""The device film: a FilmDevice struct of accumulation buffers, and the @wp.func
calls integrators use to deposit contributions (XYZ, alpha, depth) at continuous
raster positions. Output: raw weighted sums, read and tone-mapped on the host
(luxwarp.film). Buffers are indexed [light group, crop row, crop column].

film_add_sample: 0.8's filtered per-pixel buffer (per-sample normalised weights
over the whole footprint, positions quantised to 1/res pixel, fact sheet §4.3).
film_splat / film_splat_filtered: the per-screen buffer (light tracing, MLT),
read out as sum * pixels / samples. Rejection on the device: non-finite
(any of X, Y, Z; 0.8 checks Y only) or negative Y/alpha/weight, and the
max-luminance warm-up rule (§4.5; the host launches the first reject_warmup
contributions with reject_warmup_done = 0, which only raise the max, the rest
with 1, which compare with the frozen max: deterministic on any device) or, with
outlierrejection_k > 0, the density test (rejected points kept per cell in a
fixed number of slots: once a cell's slots are full, later rejected points are
not remembered). That state is shared by all device films of one Film on a
device (Warp's CPU atomics are plain adds, so concurrent CPU threads may lose the
odd update). Depth: the unweighted mean z of the samples whose footprint covers a pixel.
"""

import warp as wp

from .features import KF_ALL, KF_OUTLIERS, has

wp.set_module_options({"enable_backward": False})

REJECT_NONE = wp.constant(0)
REJECT_WARMUP_MAX_Y = wp.constant(1)
REJECT_OUTLIERS = wp.constant(2)
OUTLIER_MAX_K = 16
vec_k = wp.types.vector(length=OUTLIER_MAX_K, dtype=float)


@wp.struct
class FilmDevice:
    xyza: wp.array3d(dtype=wp.vec4)  # per-pixel buffer: sum f*v*(X, Y, Z, alpha)
    weight: wp.array3d(dtype=float)  # per-pixel buffer: sum f*v
    screen_xyza: wp.array3d(dtype=wp.vec4)  # per-screen buffer (splats)
    screen_weight: wp.array3d(dtype=float)
    zsum: wp.array2d(dtype=float)  # depth sum / count over the samples covering a pixel
    zcount: wp.array2d(dtype=float)
    samples: wp.array(dtype=wp.int64)  # per group, from film_count_samples
    filter_weights: wp.array2d(dtype=float)  # f(|dy|/res, |dx|/res)
    filter_inv_sum: wp.array2d(dtype=float)  # 1 / footprint sum per sub-pixel (sy, sx)
    filter_res: int
    filter_lim_x: int  # floor(w_x * res)
    filter_lim_y: int
    x_start: int  # crop window origin in raster pixels
    y_start: int
    width: int  # crop pixel counts
    height: int
    groups: int
    use_zbuf: int
    premultiply_alpha: int
    reject_mode: int
    reject_warmup: int  # contributions watched before the max-Y rule starts (the host counts them)
    reject_warmup_done: int  # set by the host per launch: 0 = warm-up launch, 1 = max-Y rule on
    reject_max_y: wp.array(dtype=float)  # brightest Y seen during the warm-up (frozen once done)
    # outlierrejection_k > 0: rejected points (X', Y', ln(1 + Y)) per cell of 2w x 2w pixels
    outlier_k: int
    outlier_points: wp.array3d(dtype=wp.vec3)  # [cell row, cell col, slot]
    outlier_count: wp.array2d(dtype=int)
    outlier_inv_cell_w: float  # 1 / (2 w_x)
    outlier_inv_cell_h: float
    outlier_half_w: float  # w_x
    outlier_half_h: float


@wp.func
def _finite(v: float) -> int:
    if wp.isnan(v) or wp.isinf(v):
        return 0
    return 1


@wp.func
def _outlier(film: FilmDevice, x: float, y: float, lum: float) -> int:
    """0.8's density test: 1 (reject, and remember the point) unless the k nearest
    remembered points of this cell have a summed squared distance <= their number."""
    fx = (x - 0.5 + film.outlier_half_w) * film.outlier_inv_cell_w
    fy = (y - 0.5 + film.outlier_half_h) * film.outlier_inv_cell_h
    q = wp.vec3(fx, fy, wp.log(1.0 + lum))
    rows = film.outlier_count.shape[0]
    cols = film.outlier_count.shape[1]
    cap = film.outlier_points.shape[2]
    oy = wp.clamp(int(wp.floor(fy)), 0, rows - 1)
    ox = wp.clamp(int(wp.floor(fx)), 0, cols - 1)
    n = wp.min(film.outlier_count[oy, ox], cap)
    k = film.outlier_k
    best = vec_k()  # the k smallest squared distances so far, ascending
    found = int(0)
    for s in range(n):
        d = wp.length_sq(film.outlier_points[oy, ox, s] - q)
        take = int(0)
        if found < k:
            take = 1
        elif d < best[k - 1]:
            take = 1
        if take == 1:  # insertion into the ascending list, dropping the largest when full
            pos = wp.min(found, k - 1)
            while pos > 0 and best[wp.max(pos - 1, 0)] > d:
                best[pos] = best[pos - 1]
                pos = pos - 1
            best[pos] = d
            if found < k:
                found = found + 1
    total = float(0.0)
    for i in range(found):
        total += best[i]
    if found >= 1 and total <= float(found):
        return 0
    for r in range(wp.max(oy - 1, 0), wp.min(oy + 1, rows - 1) + 1):
        for c in range(wp.max(ox - 1, 0), wp.min(ox + 1, cols - 1) + 1):
            slot = wp.atomic_add(film.outlier_count, r, c, 1)
            if slot < cap:
                film.outlier_points[r, c, slot] = q
    return 1


@wp.func
def film_accept(film: FilmDevice, x: float, y: float, xyz: wp.vec3, alpha: float, weight: float,
                kf: int) -> int:
    """1 if a contribution survives 0.8's checks (bad values, then the max-Y warm-up
    rule or, with outlierrejection_k > 0, the density test: only in kernels whose
    features kf hold KF_OUTLIERS)."""
    lum = xyz[1]
    if _finite(xyz[0]) == 0 or _finite(lum) == 0 or _finite(xyz[2]) == 0:
        return 0
    if _finite(alpha) == 0 or _finite(weight) == 0:
        return 0
    if lum < 0.0 or alpha < 0.0 or weight < 0.0:
        return 0
    if film.reject_mode == REJECT_WARMUP_MAX_Y:
        if film.reject_warmup_done == 0:
            # a max is order independent: the same warm-up set gives the same max however
            # it is spread over threads; the read first skips most atomics (no hot address)
            if lum > film.reject_max_y[0]:
                wp.atomic_max(film.reject_max_y, 0, lum)
            return 1
        if lum > film.reject_max_y[0]:
            return 0
    elif has(kf, KF_OUTLIERS) != 0 and film.reject_mode == REJECT_OUTLIERS:
        if _outlier(film, x, y, lum) != 0:
            return 0
    return 1


@wp.func
def _floor_div(q: int, res: int) -> wp.vec2i:
    """(q // res, q mod res) with floor semantics for negative q."""
    p = q / res
    s = q - p * res
    if s < 0:
        s = s + res
        p = p - 1
    return wp.vec2i(p, s)


@wp.func
def _deposit_filtered(film: FilmDevice, group: int, x: float, y: float, value: wp.vec4,
                      weight: float, z: float, screen: int):
    res = film.filter_res
    qx = _floor_div(int(wp.floor(x * float(res) + 0.5)), res)  # (pixel, sub-pixel position)
    qy = _floor_div(int(wp.floor(y * float(res) + 0.5)), res)
    norm = film.filter_inv_sum[qy[1], qx[1]] * weight
    half = res / 2
    # footprint: offsets d = j*res + res/2 - sub with |d| <= lim, i.e. j in [j0, j1]
    j0 = -_floor_div(film.filter_lim_y + half - qy[1], res)[0]
    j1 = _floor_div(film.filter_lim_y - half + qy[1], res)[0]
    i0 = -_floor_div(film.filter_lim_x + half - qx[1], res)[0]
    i1 = _floor_div(film.filter_lim_x - half + qx[1], res)[0]
    # clip to the crop window
    j0 = wp.max(j0, film.y_start - qy[0])
    j1 = wp.min(j1, film.y_start + film.height - 1 - qy[0])
    i0 = wp.max(i0, film.x_start - qx[0])
    i1 = wp.min(i1, film.x_start + film.width - 1 - qx[0])
    for j in range(j0, j1 + 1):
        dy = wp.abs(j * res + half - qy[1])
        row = qy[0] + j - film.y_start
        for i in range(i0, i1 + 1):
            dx = wp.abs(i * res + half - qx[1])
            col = qx[0] + i - film.x_start
            f = film.filter_weights[dy, dx] * norm
            if screen == 0:
                wp.atomic_add(film.xyza, group, row, col, value * f)
                wp.atomic_add(film.weight, group, row, col, f)
                if z > 0.0 and film.use_zbuf != 0:  # unweighted mean over covering samples
                    wp.atomic_add(film.zsum, row, col, z)
                    wp.atomic_add(film.zcount, row, col, 1.0)
            else:
                wp.atomic_add(film.screen_xyza, group, row, col, value * f)
                wp.atomic_add(film.screen_weight, group, row, col, f)


@wp.func
def _value(film: FilmDevice, xyz: wp.vec3, alpha: float) -> wp.vec4:
    if film.premultiply_alpha != 0:
        return wp.vec4(xyz[0] * alpha, xyz[1] * alpha, xyz[2] * alpha, alpha)
    return wp.vec4(xyz[0], xyz[1], xyz[2], alpha)


@wp.func
def film_add_sample_weighted(film: FilmDevice, group: int, x: float, y: float, xyz: wp.vec3,
                             alpha: float, z: float, weight: float, kf: int):
    """An eye-path contribution with sampler weight v (MLT/ERPT); raster coordinates."""
    if film_accept(film, x, y, xyz, alpha, weight, kf) == 0:
        return
    if _finite(z) == 0:
        z = 0.0
    _deposit_filtered(film, group, x, y, _value(film, xyz, alpha), weight, z, 0)


@wp.func
def film_add_sample(film: FilmDevice, group: int, x: float, y: float, xyz: wp.vec3,
                    alpha: float, z: float, kf: int):
    """An eye-path contribution (weight 1) at raster (x, y); z = camera depth, 0 = none."""
    film_add_sample_weighted(film, group, x, y, xyz, alpha, z, 1.0, kf)


@wp.func
def film_splat_filtered(film: FilmDevice, group: int, x: float, y: float, xyz: wp.vec3,
                        weight: float, kf: int):
    """A light-path contribution into the per-screen buffer, filtered as 0.8 does."""
    if film_accept(film, x, y, xyz, 1.0, weight, kf) == 0:
        return
    _deposit_filtered(film, group, x, y, _value(film, xyz, 1.0), weight, 0.0, 1)


@wp.func
def film_splat(film: FilmDevice, group: int, x: float, y: float, xyz: wp.vec3, weight: float, kf: int):
    """An unfiltered light-path contribution: the one pixel containing (x, y)."""
    if film_accept(film, x, y, xyz, 1.0, weight, kf) == 0:
        return
    row = int(wp.floor(y)) - film.y_start
    col = int(wp.floor(x)) - film.x_start
    if row >= 0 and row < film.height and col >= 0 and col < film.width:
        wp.atomic_add(film.screen_xyza, group, row, col, _value(film, xyz, 1.0) * weight)
        wp.atomic_add(film.screen_weight, group, row, col, weight)


@wp.func
def film_count_samples(film: FilmDevice, group: int, n: int):
    """Count n samples for a group (haltspp, per-screen normalisation)."""
    wp.atomic_add(film.samples, group, wp.int64(n))


@wp.kernel
def clear_film(film: FilmDevice):
    g, row, col = wp.tid()
    film.xyza[g, row, col] = wp.vec4(0.0)
    film.weight[g, row, col] = 0.0
    film.screen_xyza[g, row, col] = wp.vec4(0.0)
    film.screen_weight[g, row, col] = 0.0
    if g == 0 and film.use_zbuf != 0:
        film.zsum[row, col] = 0.0
        film.zcount[row, col] = 0.0
    if row == 0 and col == 0:
        film.samples[g] = wp.int64(0)


@wp.kernel
def add_samples_at(film: FilmDevice, group: int, xs: wp.array(dtype=float), ys: wp.array(dtype=float),
                   xyz: wp.array(dtype=wp.vec3), alpha: wp.array(dtype=float), z: wp.array(dtype=float),
                   weight: wp.array(dtype=float), mode: int):
    """Deposit a list of contributions (tests, host-made splats): mode 0 add_sample,
    1 splat_filtered, 2 splat (unfiltered), 3 only count one sample per entry."""
    i = wp.tid()
    if mode == 3:
        film_count_samples(film, group, 1)
    elif mode == 0:
        film_add_sample_weighted(film, group, xs[i], ys[i], xyz[i], alpha[i], z[i], weight[i], KF_ALL)
    elif mode == 1:
        film_splat_filtered(film, group, xs[i], ys[i], xyz[i], weight[i], KF_ALL)
    else:
        film_splat(film, group, xs[i], ys[i], xyz[i], weight[i], KF_ALL)
