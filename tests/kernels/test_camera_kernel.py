"""generate_camera_ray on the device: which world direction lands on which pixel (both ways),
fov across the shorter side, screen window, orthographic extent, clipping, thin-lens focus,
polygonal apertures and their radius distributions, the 0.8 environment mapping, shutter
times and camera motion. Expected values are derived from the fact sheet's formulas."""

import math

import numpy as np
import pytest

from luxwarp.lxs.errors import Diagnostics
from luxwarp.render.camera import make_camera
from tests.camera_helpers import camera, look_at


def rays(cam, raster, device, lens=None, time=None):
    """Launch generate_camera_rays; returns (o, d, tmin, tmax, time, weight, valid) as numpy."""
    import warp as wp

    from luxwarp.kernels import camera as kc

    raster = np.atleast_2d(np.asarray(raster, np.float32))
    n = len(raster)
    lens = np.full((n, 2), 0.5, np.float32) if lens is None else np.atleast_2d(np.asarray(lens, np.float32))
    time = np.zeros(n, np.float32) if time is None else np.asarray(time, np.float32)
    a = [wp.array(raster, dtype=wp.vec2, device=device), wp.array(lens, dtype=wp.vec2, device=device),
         wp.array(time, dtype=float, device=device)]
    out = [wp.zeros(n, dtype=wp.vec3, device=device), wp.zeros(n, dtype=wp.vec3, device=device),
           wp.zeros(n, dtype=wp.vec4, device=device), wp.zeros(n, dtype=int, device=device)]
    wp.launch(kc.generate_camera_rays, n, [cam] + a + out, device=device)
    o, d, extra, valid = (x.numpy() for x in out)
    return o, d, extra[:, 0], extra[:, 1], extra[:, 2], extra[:, 3], valid


def angle_deg(a, b):
    return math.degrees(math.acos(np.clip(np.dot(a, b) / np.linalg.norm(a) / np.linalg.norm(b), -1, 1)))


def world_to_raster(world_dir, world_from_camera, xres, yres, fov):
    """Oracle for the inverse mapping: project a world direction with the default window."""
    c = np.linalg.inv(world_from_camera)[:3, :3] @ world_dir
    t = math.tan(math.radians(fov) / 2)
    f = xres / yres
    x0, x1, y0, y1 = (-f, f, -1, 1) if f > 1 else (-1, 1, -1 / f, 1 / f)
    sx, sy = c[0] / c[2] / t, c[1] / c[2] / t
    return (sx - x0) / (x1 - x0) * xres, (y1 - sy) / (y1 - y0) * yres


def test_lookat_world_axes_land_right_and_up(device):
    w = look_at([0, -10, 0], [0, 0, 0], [0, 0, 1])
    cam = make_camera(camera(world_from_camera=w), 200, 100)
    o, d, *_ = rays(cam, [[100, 50], [200, 50], [0, 50], [100, 0], [100, 100]], device)
    np.testing.assert_allclose(o, [[0, -10, 0]] * 5, atol=1e-5)
    np.testing.assert_allclose(d[0], [0, 1, 0], atol=1e-6)
    assert d[1][0] > 0.5 and d[2][0] < -0.5  # world +x on the right, not mirrored
    assert d[3][2] > 0.5 and d[4][2] < -0.5  # world +z at the top
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1, atol=1e-6)


def test_world_direction_to_pixel_and_back(device):
    w = look_at([1, -8, 2], [0.3, 0.5, -0.4], [0, 0, 1])
    cam = make_camera(camera(world_from_camera=w, fov=40.0), 320, 240)
    rng = np.random.default_rng(1)
    targets = rng.uniform(-1, 1, (16, 3)) + [0.3, 0.5, -0.4]
    dirs = targets - [1, -8, 2]
    px = np.array([world_to_raster(v, w, 320, 240, 40.0) for v in dirs])
    assert np.all((px > 0) & (px < [320, 240]))
    _, d, *_ = rays(cam, px, device)
    np.testing.assert_allclose(d, dirs / np.linalg.norm(dirs, axis=1)[:, None], atol=2e-6)


@pytest.mark.parametrize("xres,yres", [(200, 100), (100, 200)])
def test_fov_spans_the_shorter_side(device, xres, yres):
    cam = make_camera(camera(fov=60.0), xres, yres)
    short_edge = [xres / 2, 0] if xres > yres else [0, yres / 2]
    long_edge = [0, yres / 2] if xres > yres else [xres / 2, 0]
    _, d, *_ = rays(cam, [[xres / 2, yres / 2], short_edge, long_edge], device)
    assert angle_deg(d[0], d[1]) == pytest.approx(30.0, abs=1e-3)
    assert angle_deg(d[0], d[2]) == pytest.approx(math.degrees(math.atan(2 * math.tan(math.radians(30)))), abs=1e-3)


def test_screenwindow_maps_raster_corners(device):
    cam = make_camera(camera(fov=90.0, screenwindow=[0.0, 1.0, 0.0, 0.5]), 64, 64)
    _, d, *_ = rays(cam, [[0, 0], [64, 64], [32, 32]], device)
    for got, s in zip(d, [(0, 0.5), (1, 0), (0.5, 0.25)]):
        want = np.array([s[0], s[1], 1.0])  # tan(45 deg) = 1
        np.testing.assert_allclose(got, want / np.linalg.norm(want), atol=1e-6)


def test_frameaspectratio_stretches(device):
    cam = make_camera(camera(fov=90.0, frameaspectratio=1.0), 200, 100)  # window [-1,1]^2
    _, d, *_ = rays(cam, [[200, 50], [100, 0]], device)
    np.testing.assert_allclose(d, [[1 / math.sqrt(2), 0, 1 / math.sqrt(2)], [0, 1 / math.sqrt(2), 1 / math.sqrt(2)]],
                               atol=1e-6)


def test_perspective_clipping_is_planar(device):
    cam = make_camera(camera(hither=0.5, yon=20.0, fov=90.0), 100, 100)
    _, d, tmin, tmax, *_ = rays(cam, [[50, 50], [100, 100]], device)
    np.testing.assert_allclose(tmin * d[:, 2], 0.5, rtol=1e-5)
    np.testing.assert_allclose(tmax * d[:, 2], 20.0, rtol=1e-5)
    assert tmin[1] == pytest.approx(0.5 * math.sqrt(3), rel=1e-5)


def test_orthographic_extent(device):
    w = look_at([0, -10, 0], [0, 0, 0], [0, 0, 1])
    cam = make_camera(camera("orthographic", world_from_camera=w, hither=0.25), 200, 100)
    o, d, tmin, *_ = rays(cam, [[0, 0], [200, 100], [100, 50], [150, 25]], device)
    # default window [-2,2]x[-1,1] camera units: the view is 2 units across the shorter side
    np.testing.assert_allclose(o, [[-2, -10, 1], [2, -10, -1], [0, -10, 0], [1, -10, 0.5]], atol=1e-5)
    np.testing.assert_allclose(d, [[0, 1, 0]] * 4, atol=1e-6)
    np.testing.assert_allclose(tmin, 0.25, rtol=1e-6)


def test_thin_lens_rays_converge_on_the_focal_plane(device):
    cam = make_camera(camera(lensradius=0.5, focaldistance=5.0, fov=50.0), 80, 60)
    lens = np.random.default_rng(2).uniform(0, 1, (32, 2))
    raster = np.tile([[61.0, 17.0]], (32, 1))
    o, d, *_ = rays(cam, raster, device, lens=lens)
    _, d_pin, *_ = rays(cam, raster[:1], device, lens=[[0.5, 0.5]])  # centre of the disk
    t = (5.0 - o[:, 2]) / d[:, 2]
    hits = o + t[:, None] * d
    focus = d_pin[0] * 5.0 / d_pin[0][2]
    np.testing.assert_allclose(hits, np.tile(focus, (32, 1)), atol=1e-4)
    assert np.all(np.hypot(o[:, 0], o[:, 1]) <= 0.5 + 1e-6) and np.ptp(o[:, 0]) > 0.3
    np.testing.assert_allclose(o[:, 2], 0, atol=1e-7)


def test_concentric_disk_lens(device):
    cam = make_camera(camera(lensradius=1.0, focaldistance=3.0), 10, 10)
    o, *_ = rays(cam, [[5, 5]] * 3, device, lens=[[1.0, 0.5], [0.5, 1.0], [0.5, 0.5]])
    np.testing.assert_allclose(o[:, :2], [[1, 0], [0, 1], [0, 0]], atol=1e-6)


@pytest.mark.parametrize("blades", [3, 6])
def test_blade_aperture_samples_lie_in_the_polygon(device, blades):
    cam = make_camera(camera(lensradius=2.0, focaldistance=3.0, blades=blades), 10, 10)
    u = np.random.default_rng(3).uniform(0, 1, (400, 2))
    u[:20, 0] = 1.0 - 1e-7  # on the boundary
    o, *_ = rays(cam, np.full((400, 2), 5.0), device, lens=u)
    h = math.pi / blades
    normals = np.array([[math.cos(2 * h * m), math.sin(2 * h * m)] for m in range(blades)])
    support = o[:, :2] @ normals.T  # edge midpoints at angles 2 pi m / n, distance 2 cos h
    assert np.all(support <= 2.0 * math.cos(h) * (1 + 1e-5))
    assert np.allclose(support[:20].max(axis=1), 2.0 * math.cos(h), rtol=1e-4)
    # the vertex direction (2m+1) pi / n reaches the full radius
    o_v, *_ = rays(cam, [[5, 5]], device, lens=[[1.0 - 1e-7, (h - 1e-6) / (2 * math.pi)]])
    assert np.hypot(*o_v[0, :2]) == pytest.approx(2.0, rel=1e-4)


@pytest.mark.parametrize("distribution,u,g", [
    ("uniform", 0.25, 0.25),
    ("exponential", math.exp(-1.5), 0.5),  # -ln(u)/power with power 3
    ("inverse exponential", math.exp(-1.5), 0.5),  # 1 + ln(u)/power
    ("gaussian", 0.8413447460685429, 1.0),  # Phi^-1 = 1
    ("inverse gaussian", 0.6914624612740131, 0.5),  # 1 - Phi^-1, Phi^-1 = 0.5
])
def test_lens_distributions(device, distribution, u, g):
    cam = make_camera(camera(lensradius=1.0, focaldistance=3.0, blades=5, distribution=distribution), 10, 10)
    o, *_ = rays(cam, [[5, 5]], device, lens=[[u, 0.0]])  # theta = 0: an edge midpoint
    np.testing.assert_allclose(o[0, :2], [math.cos(math.pi / 5) * math.sqrt(g), 0], atol=2e-5)


def test_environment_mapping_is_0_8s(device):
    w = look_at([0, 0, 0], [0, 1, 0], [0, 0, 1])  # camera +z = world +y, camera +y = world +z
    raster = [[64, 32], [32, 32], [96, 32], [0, 32], [10, 0], [64, 16]]
    for env_1x, plus_x in [(False, 1), (True, 2)]:
        cam = make_camera(camera("environment", world_from_camera=w), 128, 64, environment_1x=env_1x)
        _, d, *_ = rays(cam, raster, device)
        np.testing.assert_allclose(d[0], [0, 1, 0], atol=1e-6)  # centre: view direction
        # 0.8: camera +x (world +x here) at u = 1/4 (mirrored w.r.t. perspective); 1.x at 3/4
        np.testing.assert_allclose(d[plus_x], [1, 0, 0], atol=1e-6)
        np.testing.assert_allclose(d[3], [0, -1, 0], atol=1e-6)  # left edge: behind
        np.testing.assert_allclose(d[4], [0, 0, 1], atol=1e-6)  # top row: camera +y
        np.testing.assert_allclose(d[5], [0, 1 / math.sqrt(2), 1 / math.sqrt(2)], atol=1e-6)


def test_shutter_times(device):
    cam = make_camera(camera(shutteropen=2.0, shutterclose=4.0), 10, 10)
    *_, t, _, _ = rays(cam, [[5, 5]] * 3, device, time=[0.0, 0.5, 0.75])
    np.testing.assert_allclose(t, [2.0, 3.0, 3.5], atol=1e-6)
    cam = make_camera(camera(shutteropen=2.0, shutterclose=4.0, shutterdistribution="gaussian"), 10, 10)
    *_, t, _, _ = rays(cam, [[5, 5]] * 3, device, time=[0.5, 0.8413447460685429, 0.99])
    # |Phi^-1(0.99)| > 2: 0.8 re-draws Phi^-1(0.5 + u - round(u)) = Phi^-1(0.49) = -0.0250689
    np.testing.assert_allclose(t, [3.0, 3.5, 2 + 2 * (-0.0250689 / 4 + 0.5)], atol=1e-5)


def test_camera_motion_interpolates_over_the_shutter(device):
    start = look_at([0, 0, 0], [0, 1, 0], [0, 0, 1])
    end = look_at([2, 0, 0], [3, 0, 0], [0, 0, 1])  # moved and turned 90 degrees about z
    c = camera(world_from_camera=start)
    c.world_from_camera_end = end
    cam = make_camera(c, 10, 10)
    o, d, *_ = rays(cam, [[5, 5]] * 3, device, time=[0.0, 0.5, 1.0])
    np.testing.assert_allclose(o[[0, 2]], [[0, 0, 0], [2, 0, 0]], atol=1e-5)
    np.testing.assert_allclose(d[[0, 2]], [[0, 1, 0], [1, 0, 0]], atol=1e-5)
    # camera_from_world is interpolated (0.8), so the eye follows the rotated translation
    np.testing.assert_allclose(d[1], [1 / math.sqrt(2), 1 / math.sqrt(2), 0], atol=1e-5)
    assert abs(o[1][2]) < 1e-5 and np.linalg.norm(o[1]) > 0.5


def test_realistic_camera_renders_black(device):
    diag = Diagnostics()
    cam = make_camera(camera("realistic"), 10, 10, diag)
    *_, weight, valid = rays(cam, [[5, 5]], device)
    assert valid[0] == 0 and weight[0] == 0
    assert any("realistic" in w.message for w in diag.warnings)


def test_translating_camera_moves_linearly_in_shutter_time(device):
    start = look_at([0, 0, 0], [0, 1, 0], [0, 0, 1])
    end = look_at([2, 0, 1], [2, 1, 1], [0, 0, 1])
    c = camera(world_from_camera=start, shutteropen=1.0, shutterclose=3.0)
    c.world_from_camera_end = end
    cam = make_camera(c, 10, 10)
    assert cam.motion == 1
    o, d, *_, t, _, _ = rays(cam, [[5, 5]] * 3, device, time=[0.0, 0.25, 0.5])
    np.testing.assert_allclose(t, [1.0, 1.5, 2.0], atol=1e-6)
    np.testing.assert_allclose(o, [[0, 0, 0], [0.5, 0, 0.25], [1, 0, 0.5]], atol=1e-5)
    np.testing.assert_allclose(d, [[0, 1, 0]] * 3, atol=1e-5)
    static = camera(world_from_camera=start)
    static.world_from_camera_end = start.copy()
    assert make_camera(static, 10, 10).motion == 0  # same decomposition: no motion (0.8)


def test_device_ray_matches_the_host_pinhole_ray(device):
    from luxwarp.render.camera import pinhole_ray

    w = look_at([3, -2, 1], [0, 0.5, 0.2], [0, 0, 1]) @ np.diag([2.0, 2.0, 2.0, 1.0])  # scaled camera
    cam = make_camera(camera(world_from_camera=w, fov=70.0, hither=0.1, yon=50.0), 90, 40)
    px = [[3.5, 7.25], [80.0, 39.0], [45.0, 20.0]]
    o, d, tmin, tmax, *_ = rays(cam, px, device)
    for i, (x, y) in enumerate(px):
        ho, hd, hmin, hmax = pinhole_ray(cam, x, y)
        np.testing.assert_allclose(o[i], ho, atol=1e-5)
        np.testing.assert_allclose(d[i], hd, atol=1e-6)
        np.testing.assert_allclose([tmin[i], tmax[i]], [hmin, hmax], rtol=1e-5)
    # scaling the camera keeps the clip planes at hither/yon camera units along the view axis
    np.testing.assert_allclose(tmin[2] * d[2] @ (w[:3, 2] / 2.0), 0.2, rtol=1e-5)
