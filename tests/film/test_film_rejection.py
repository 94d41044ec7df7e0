"""outlierrejection_k: the device film's density test against a sequential Python
reference of the rule (cells of 2w x 2w pixels, points (X', Y', ln(1 + Y)),
reject and remember unless the k nearest remembered points of the cell have a
summed squared distance <= their number); and the depth buffer."""

import numpy as np
import pytest

from conftest import deposit


def _reference(xs, ys, lums, k, w, rows, cols):
    cells = {}
    accepted = []
    for x, y, lum in zip(xs, ys, lums):
        q = np.array([(x - 0.5 + w) / (2 * w), (y - 0.5 + w) / (2 * w), np.log1p(lum)])
        oy = min(max(int(np.floor(q[1])), 0), rows - 1)
        ox = min(max(int(np.floor(q[0])), 0), cols - 1)
        pts = cells.get((oy, ox), [])
        d = sorted(float(((p - q) ** 2).sum()) for p in pts)[:k]
        if d and sum(d) <= len(d):
            accepted.append(True)
            continue
        accepted.append(False)
        for r in range(max(oy - 1, 0), min(oy + 1, rows - 1) + 1):
            for c in range(max(ox - 1, 0), min(ox + 1, cols - 1) + 1):
                cells.setdefault((r, c), []).append(q)
    return np.array(accepted)


@pytest.mark.parametrize("k", [1, 3])
def test_density_test_matches_reference(make_film, k):
    from luxwarp.film.device import outlier_grid

    film = make_film({"xresolution": 12, "yresolution": 8, "outlierrejection_k": k}, "triangle",
                     {"xwidth": 1.0, "ywidth": 1.0})
    assert film.outlier_k() == k and film.reject_warmup_contributions() == 0  # replaces the max-Y rule
    rows, cols, slots = outlier_grid(film)
    df = film.device_film("cpu")
    rng = np.random.default_rng(4)
    n = 400  # few enough that no cell fills its slots
    x0, x1, y0, y1 = film.sample_extent
    xs, ys = rng.uniform(x0, x1, n).astype(np.float32), rng.uniform(y0, y1, n).astype(np.float32)
    lums = np.where(rng.uniform(size=n) < 0.1, 50.0, rng.uniform(0.2, 0.4, n)).astype(np.float32)
    xyz = np.stack([np.zeros(n), lums, np.zeros(n)], -1)
    expected = _reference(xs.astype(float), ys.astype(float), lums.astype(float), k, 1.0, rows, cols)
    assert 0 < expected.sum() < n and df.outlier_count.numpy().max() == 0
    # one launch per sample keeps 0.8's sequential order on any device
    for i in range(n):
        deposit(df, "cpu", xs[i:i + 1], ys[i:i + 1], xyz[i])
    assert df.outlier_count.numpy().max() <= slots
    film.accumulate_from_device()
    # exactly the accepted samples reach the film
    np.testing.assert_allclose(film.weight[0], _weights(film, xs[expected], ys[expected]), atol=1e-5)


def _weights(film, xs, ys):
    from luxwarp.film import filters

    out = np.zeros((film.height, film.width))
    for x, y in zip(xs, ys):
        px, py, w = filters.splat_weights(film.filter_table, float(x), float(y))
        for j, r in enumerate(py - film.y_start):
            for i, c in enumerate(px - film.x_start):
                if 0 <= r < film.height and 0 <= c < film.width:
                    out[r, c] += w[j, i]
    return out


def test_first_sample_per_cell_is_rejected(make_film, device):
    film = make_film({"xresolution": 8, "yresolution": 8, "outlierrejection_k": 2}, "box")
    df = film.device_film(device)
    deposit(df, device, [3.5], [3.5], np.array([0.0, 1.0, 0.0]))  # nothing remembered: rejected
    deposit(df, device, [3.5], [3.5], np.array([0.0, 1.0, 0.0]))  # one neighbour at distance 0: kept
    deposit(df, device, [3.5], [3.5], np.array([0.0, 400.0, 0.0]))  # (ln 401 - ln 2)^2 > 1: rejected
    film.accumulate_from_device()
    assert film.weight[0, 3, 3] == pytest.approx(1.0)
    assert film.xyza[0, 3, 3, 1] == pytest.approx(1.0)


def test_depth_buffer(make_film, device):
    film = make_film({"xresolution": 6, "yresolution": 6, "write_exr_ZBuf": True}, "box")
    df = film.device_film(device)
    deposit(df, device, [2.5, 2.5, 4.5], [2.5, 2.5, 1.5], np.array([1.0, 1.0, 1.0]), z=[2.0, 4.0, 0.0])
    film.accumulate_from_device()
    z = film.depth()
    assert z[2, 2] == pytest.approx(3.0) and z[1, 4] == 0.0 and z.sum() == pytest.approx(3.0)


def test_clear_and_count_kernels(make_film, device):
    import warp as wp

    from luxwarp.kernels.film import clear_film

    film = make_film({"xresolution": 4, "yresolution": 3, "write_png_ZBuf": True}, light_groups=["a", "b"])
    df = film.device_film(device)
    deposit(df, device, [1.5, 2.5], [1.5, 0.5], np.array([1.0, 2.0, 3.0]), z=[1.0, 2.0], group=1)
    deposit(df, device, np.zeros(5), np.zeros(5), np.zeros(3), group=1, mode=3)
    assert df.samples.numpy().tolist() == [0, 5] and df.weight.numpy()[1].sum() > 0
    wp.launch(clear_film, dim=(2, 3, 4), inputs=[df], device=device)
    for a in (df.xyza, df.weight, df.zsum, df.zcount, df.samples):
        assert not np.any(a.numpy())
