"""make_camera on the host: 0.8 defaults and clamps, screen windows, warnings for what 0.8
ignores or lacks, the motion decomposition, and autofocus (0.8's off-centre target)."""

import math

import numpy as np
import pytest

from luxwarp.lxs.errors import Diagnostics
from luxwarp.render.camera import (apply_autofocus, autofocus_distance, autofocus_raster, decompose,
                                   default_screen_window, make_camera, pinhole_ray, wants_autofocus)
from tests.camera_helpers import camera, look_at


def test_default_screen_window_puts_the_shorter_side_on_unit_range():
    assert default_screen_window(2.0) == (-2.0, 2.0, -1.0, 1.0)
    assert default_screen_window(0.5) == (-1.0, 1.0, -2.0, 2.0)
    assert default_screen_window(1.0) == (-1.0, 1.0, -1.0, 1.0)


def test_defaults_match_0_8():
    cam = make_camera(None, 800, 600)
    assert cam.type == 0 and cam.tan_half_fov == pytest.approx(1.0)
    assert cam.hither == pytest.approx(1e-3) and cam.yon == pytest.approx(1e30, rel=1e-6)
    assert cam.lens_radius == 0.0 and cam.focal_distance == pytest.approx(1e30, rel=1e-6)
    assert cam.blades == 0 and cam.power == 3.0 and cam.distribution == 0
    assert (cam.shutter_open, cam.shutter_close, cam.motion) == (0.0, 1.0, 0)
    np.testing.assert_allclose(list(cam.screen), [-800 / 600, 800 / 600, -1, 1], rtol=1e-6)


def test_clip_clamps():
    cam = make_camera(camera(hither=1e-6, yon=1e-5), 10, 10)
    assert cam.hither == pytest.approx(1e-4) and cam.yon == pytest.approx(1e-4)  # yon >= hither
    cam = make_camera(camera("realistic", hither=1e-6), 10, 10, Diagnostics())
    assert cam.hither == pytest.approx(1e-6)  # realistic: no clamp


def test_screenwindow_needs_four_values():
    diag = Diagnostics()
    cam = make_camera(camera(screenwindow=[0.0, 1.0, 0.0]), 20, 10, diag)
    np.testing.assert_allclose(list(cam.screen), [-2, 2, -1, 1])
    assert any("screenwindow" in w.message for w in diag.warnings)


@pytest.mark.parametrize("type_,params,word", [
    ("orthographic", {"lensradius": 0.2}, "lensradius"),
    ("perspective", {"distribution": "triangular", "blades": 5}, "distribution"),
    ("perspective", {"shutterdistribution": "box"}, "shutterdistribution"),
    ("fisheye", {}, "unknown camera"),
    ("realistic", {}, "black"),
])
def test_warnings(type_, params, word):
    diag = Diagnostics()
    cam = make_camera(camera(type_, **params), 10, 10, diag)
    assert any(word in w.message for w in diag.warnings), [str(w) for w in diag.warnings]
    assert cam.lens_radius == 0.0 or type_ == "perspective"


def test_no_warnings_for_a_plain_camera():
    diag = Diagnostics()
    make_camera(camera(fov=35.0, lensradius=0.01, focaldistance=4.0, blades=6), 640, 480, diag)
    assert diag.items == []


@pytest.mark.parametrize("m", [
    look_at([1, 2, 3], [0, 0, 0], [0, 0, 1]),  # det -1
    np.array([[2.0, 0.3, 0, 1], [0, 1.5, 0, 2], [0.1, 0, 0.7, -3], [0, 0, 0, 1]]),
])
def test_decompose_round_trips(m):
    t, q, s = decompose(m)
    x, y, z, w = q
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    np.testing.assert_allclose(r @ s, m[:3, :3], atol=1e-9)
    np.testing.assert_allclose(t, m[:3, 3])
    np.testing.assert_allclose(s, s.T, atol=1e-9)  # polar: R proper, S symmetric
    assert np.linalg.det(r) == pytest.approx(1.0)


def test_autofocus_targets_0_8s_off_centre_point():
    # a plane y = 0 seen from y = -10; Mitchell extent [-2, 202) x [-2, 102) of a 200x100 film
    c = camera(world_from_camera=look_at([0, -10, 0], [0, 0, 0], [0, 0, 1]), lensradius=0.1, autofocus=True)
    assert wants_autofocus(c) and not wants_autofocus(camera())
    cam = make_camera(c, 200, 100)
    extent = (-2, 202, -2, 102)
    assert autofocus_raster(extent) == (102.0, 52.0)  # not (100, 50): 0.8 ignores the start offset
    # odd extent sizes: 0.8 halves them in integer arithmetic ((xend - xstart) / 2 on ints)
    assert autofocus_raster((-2, 203, -2, 100)) == (102.0, 51.0)
    seen = []

    def trace(o, d, tmin, tmax):
        seen.append((o, d, tmin))
        return -o[1] / d[1]

    dist = autofocus_distance(cam, extent, trace)
    o, d, tmin = seen[0]
    sx, sy = -2 + 102 / 200 * 4, 1 - 52 / 100 * 2  # screen point of raster (102, 52)
    want = np.array([sx, 1.0, sy]) / math.sqrt(sx * sx + 1 + sy * sy)
    np.testing.assert_allclose(d, want, atol=1e-12)
    assert dist == pytest.approx(10.0 / want[1] - 1e-3 / want[1])
    focused = make_camera(c, 200, 100, focal_distance=dist)
    assert focused.focal_distance == pytest.approx(dist)


def test_autofocus_miss_warns_and_keeps_the_value():
    diag = Diagnostics()
    cam = make_camera(camera(lensradius=0.1, autofocus=True, focaldistance=3.0), 10, 10)
    assert autofocus_distance(cam, (0, 10, 0, 10), lambda *a: None, diag) is None
    assert any("autofocus" in w.message for w in diag.warnings)


def test_host_pinhole_ray_is_the_centre_ray():
    cam = make_camera(camera(world_from_camera=look_at([1, 2, 3], [4, 6, 3], [0, 0, 1]), hither=0.5), 64, 48)
    o, d, tmin, tmax = pinhole_ray(cam, 32, 24)
    np.testing.assert_allclose(o, [1, 2, 3])
    np.testing.assert_allclose(d, [0.6, 0.8, 0], atol=1e-7)
    assert tmin == pytest.approx(0.5)


def test_apply_autofocus_sets_the_distance_only_with_a_lens():
    c = camera(world_from_camera=look_at([0, -10, 0], [0, 0, 0], [0, 0, 1]), lensradius=0.1, autofocus=True)
    cam = make_camera(c, 100, 100)
    assert apply_autofocus(cam, c, (0, 100, 0, 100), lambda o, d, a, b: 7.0)
    assert cam.focal_distance == pytest.approx(7.0 - 1e-3)
    pinhole = camera(autofocus=True)
    cam = make_camera(pinhole, 100, 100)
    assert not apply_autofocus(cam, pinhole, (0, 100, 0, 100), lambda *a: 7.0)


def test_camera_from_a_scene_file():
    loader = pytest.importorskip("luxwarp.scene.loader")
    text = ('LookAt 0 -10 0  0 0 0  0 0 1\n'
            'Camera "perspective" "float fov" [30] "float screenwindow" [-1 1 -0.5 0.5]\n'
            'Film "fleximage" "integer xresolution" [200] "integer yresolution" [100]\n'
            'WorldBegin\nWorldEnd\n')
    try:
        desc = loader.load_string(text)
    except ImportError as e:  # the front end is still being assembled
        pytest.skip(f"loader incomplete: {e}")
    cam = make_camera(desc.camera, 200, 100)
    t = math.tan(math.radians(15))
    _, right, _, _ = pinhole_ray(cam, 200, 50)
    _, top, _, _ = pinhole_ray(cam, 100, 0)
    np.testing.assert_allclose(right, np.array([t, 1, 0]) / math.hypot(t, 1), atol=1e-9)  # world +x on the right
    np.testing.assert_allclose(top, np.array([0, 1, 0.5 * t]) / math.hypot(0.5 * t, 1), atol=1e-9)  # +z up


@pytest.mark.parametrize("camera_line, word", [
    ('Camera "realistic"', "realistic"),
    ('Camera "perspective" "integer blades" [5] "string distribution" ["triangular"]', "triangular"),
    ('Camera "perspective" "string shutterdistribution" ["box"]', "box"),
    ('Camera "perspective" "string endtransform" ["nowhere"]', "nowhere"),
])
def test_loaded_camera_is_not_warned_about_twice(camera_line, word):
    # the registry / scene builder already warn about these; make_camera must not repeat it
    from luxwarp.scene.loader import load_string

    diag = Diagnostics()
    desc = load_string(camera_line + "\nWorldBegin\nWorldEnd\n", diagnostics=diag)
    before = sum(word in w.message for w in diag.warnings)
    make_camera(desc.camera, 20, 10, diag)
    assert before == 1 and sum(word in w.message for w in diag.warnings) == 1, [str(w) for w in diag.warnings]


def test_make_camera_takes_a_film_object():
    class FakeFilm:  # luxwarp.film.Film's full-resolution attributes
        xres, yres = 300, 100

    diag = Diagnostics()
    cam = make_camera(camera("realistic"), FakeFilm(), diag)
    assert (cam.xres, cam.yres) == (300.0, 100.0) and diag.warnings
    np.testing.assert_allclose(list(make_camera(camera(), FakeFilm()).screen), [-3, 3, -1, 1])
