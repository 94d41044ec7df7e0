"""The pyvista preview rendered offscreen: a scene with quadrics, a mesh, instances,
an area light and point/spot/distant lights gives a PNG with the materials' colours
and the emissive yellow of the area light; helpers give world-space tessellations."""

import numpy as np
import pytest

from luxwarp.scene.loader import load_string

SCENE = """
LookAt 0 -8 3  0 0 0.5  0 0 1
Camera "perspective" "float fov" [40]
Film "fleximage" "integer xresolution" [320] "integer yresolution" [200]
WorldBegin
AttributeBegin
  Material "matte" "color Kd" [0.8 0.05 0.05]
  Shape "sphere" "float radius" [1]
AttributeEnd
AttributeBegin
  Translate 0 0 -1
  Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-5 -5 0 5 -5 0 5 5 0 -5 5 0]
AttributeEnd
AttributeBegin
  Translate 0 0 4
  AreaLightSource "area" "color L" [1 1 1]
  ReverseOrientation
  Shape "disk" "float radius" [1]
AttributeEnd
LightSource "point" "point from" [-3 -2 3]
LightSource "spot" "point from" [3 -3 4] "point to" [0 0 0]
LightSource "distant" "point from" [0 0 10] "point to" [0 0 0]
ObjectBegin "cone"
  Material "matte" "color Kd" [0.05 0.1 0.9]
  Shape "cone" "float radius" [0.5] "float height" [1]
ObjectEnd
AttributeBegin
  Translate -2.5 0 -1
  ObjectInstance "cone"
AttributeEnd
AttributeBegin
  Translate -2.5 2 -1
  ObjectInstance "cone"
AttributeEnd
WorldEnd
"""


def _offscreen_works(tmp_path):
    try:
        import pyvista as pv

        pv.OFF_SCREEN = True
        p = pv.Plotter(off_screen=True, window_size=[64, 64])
        p.add_mesh(pv.Sphere())
        p.screenshot(str(tmp_path / "probe.png"))
        p.close()
        return True
    except Exception:  # noqa: BLE001 - no offscreen OpenGL here
        return False


def test_tessellate_scene_world_space():
    from luxwarp.preview import tessellate_scene

    desc = load_string(SCENE)
    parts = tessellate_scene(desc)
    assert len(parts) == 5  # sphere, floor, area disk, 2 cone instances
    cones = [p for p in parts if np.allclose(p[2], np.array([0.05, 0.1, 0.9]) ** (1 / 2.2))]
    assert len(cones) == 2
    centres = sorted(tuple(np.round(0.5 * (p[0].min(0) + p[0].max(0))[:2], 6)) for p in cones)
    assert centres[0][0] == pytest.approx(-2.5) and {c[1] for c in centres} == {0.0, 2.0}
    (disk,) = [p for p in parts if p[4]]
    assert np.allclose(disk[0][:, 2], 4.0)


def test_camera_frustum_uses_shorter_side():
    from luxwarp.preview import camera_frustum

    desc = load_string(SCENE)
    eye, corners, view, up, vfov = camera_frustum(desc, 1.0)
    np.testing.assert_allclose(eye, [0, -8, 3])
    assert vfov == pytest.approx(40.0)  # landscape film: fov spans the vertical
    width = np.linalg.norm(corners[1] - corners[0])
    height = np.linalg.norm(corners[2] - corners[1])
    assert width / height == pytest.approx(320 / 200)
    assert view @ (np.array([0, 0, 0.5]) - eye) > 0


def test_screenshot(tmp_path):
    if not _offscreen_works(tmp_path):
        pytest.skip("VTK cannot render offscreen here")
    Image = pytest.importorskip("PIL.Image")
    from luxwarp.preview import show

    desc = load_string(SCENE)
    counts = {}
    for view in ("camera", "overview"):
        out = tmp_path / f"preview_{view}.png"
        assert show(desc, screenshot=out, view=view) == str(out)
        img = np.asarray(Image.open(out).convert("RGB")).astype(int)
        assert img.shape[1] > img.shape[0]  # film aspect kept
        r, g, b = img[..., 0], img[..., 1], img[..., 2]
        counts[view] = dict(red=((r > 120) & (g < 60) & (b < 60)).sum(), blue=((b > 120) & (r < 80)).sum(),
                            yellow=((r > 200) & (g > 180) & (b < 80)).sum(), white=(img.min(-1) > 240).sum())
    assert counts["camera"]["red"] > 3000 and counts["camera"]["blue"] > 200
    # the overview also shows the light glyphs, the area light and the white frustum lines
    over = counts["overview"]
    assert over["red"] > 500 and over["blue"] > 100 and over["yellow"] > 200 and over["white"] > 200
    # looking through the camera, the sphere at the look-at point fills more of the frame
    assert counts["camera"]["red"] > 2 * over["red"]


def test_orthographic_frustum_is_a_box():
    from luxwarp.preview import _frustum_segments, camera_frustum

    desc = load_string(SCENE.replace('Camera "perspective" "float fov" [40]',
                                     'Camera "orthographic" "float screenwindow" [-2 2 -1 1]'))
    eye, corners, view, up, vfov = camera_frustum(desc, 3.0)
    assert vfov == 0.0
    width = np.linalg.norm(corners[1] - corners[0])
    height = np.linalg.norm(corners[2] - corners[1])
    assert (width, height) == (pytest.approx(4.0), pytest.approx(2.0))
    np.testing.assert_allclose((corners - eye) @ view, 3.0)
    assert len(_frustum_segments(desc, 3.0)) == 12
