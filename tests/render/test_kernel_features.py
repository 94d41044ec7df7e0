"""Kernel features (kernels/features.py): the mask the launcher picks for a scene, and a kernel
compiled for a scene's exact mask renders it as the kernel with every feature does."""

import numpy as np
import pytest
from _h7_render import render_text

from luxwarp.kernels import features as F
from luxwarp.lxs.errors import Diagnostics
from luxwarp.render import integrators as I

SCENE = """WorldBegin
AttributeBegin
Material "matte" "color Kd" [0.6 0.5 0.4]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-3 -3 0  3 -3 0  3 3 0  -3 3 0]
AttributeEnd
AttributeBegin
Translate 0.3 0.2 1.2
Material "matte" "color Kd" [0.2 0.7 0.3]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-0.5 -0.5 0  0.5 -0.5 0  0.5 0.5 0  -0.5 0.5 0]
AttributeEnd
AttributeBegin
AreaLightSource "area" "color L" [4 4 4]
Shape "trianglemesh" "integer indices" [0 2 1 0 3 2] "point P" [-1 -1 4  1 -1 4  1 1 4  -1 1 4]
AttributeEnd
WorldEnd
"""


def _camera_and_sampler(text, tmp_path):
    from luxwarp.film import Film
    from luxwarp.render.camera import make_camera
    from luxwarp.render.samplers import make_sampler
    from luxwarp.scene.loader import load_string

    diag = Diagnostics()
    desc = load_string(text + 'Film "fleximage" "integer xresolution" [8] "integer yresolution" [8]\n' + SCENE,
                       path=str(tmp_path / "scene.lxs"), diagnostics=diag)
    film = Film.from_description(desc, diagnostics=diag)
    return make_camera(desc.camera, film, diag), make_sampler(desc.sampler, diag, seed=1).device_params()


@pytest.mark.parametrize("text, expected", [
    ('Camera "perspective"\n', F.KF_RANDOM),
    ('Camera "perspective" "float lensradius" [0.1]\n', F.KF_CAMERA | F.KF_RANDOM),
    ('Camera "orthographic"\n', F.KF_CAMERA | F.KF_RANDOM),
    ('Camera "environment"\n', F.KF_CAMERA | F.KF_RANDOM),
    ('Camera "perspective" "float shutteropen" [0] "float shutterclose" [1] "string shutterdistribution" '
     '["gaussian"]\n', F.KF_CAMERA | F.KF_RANDOM),
    ('Camera "perspective"\nSampler "lowdiscrepancy"\n', F.KF_LOWDISCREPANCY),
])
def test_mask_holds_what_the_scene_uses(text, expected, tmp_path, monkeypatch):
    cam, sampler = _camera_and_sampler("LookAt 0 0 8  0 0 0  0 1 0\n" + text, tmp_path)
    monkeypatch.setattr(I, "SPECIALIZE", "1")
    assert I.kernel_features(cam, sampler, False, "cpu") == int(expected)
    assert I.kernel_features(cam, sampler, True, "cpu") == int(expected) | int(F.KF_OUTLIERS)
    monkeypatch.setattr(I, "SPECIALIZE", "auto")  # the CPU keeps one kernel for every scene
    assert I.kernel_features(cam, sampler, False, "cpu") == int(F.KF_ALL)


def test_moving_camera_needs_the_camera_feature(tmp_path, monkeypatch):
    cam, sampler = _camera_and_sampler("LookAt 0 0 8  0 0 0  0 1 0\n"
                                       'Camera "perspective" "float shutteropen" [0] "float shutterclose" [1]\n',
                                       tmp_path)
    monkeypatch.setattr(I, "SPECIALIZE", "1")
    assert not I.kernel_features(cam, sampler, False, "cpu") & int(F.KF_CAMERA)
    cam.motion = 1  # what make_camera sets for a camera transform that moves over the shutter
    assert I.kernel_features(cam, sampler, False, "cpu") & int(F.KF_CAMERA)


@pytest.mark.parametrize("camera, sampler", [
    ('Camera "perspective" "float fov" [50]\n', "random"),
    ('Camera "perspective" "float fov" [50] "float lensradius" [0.2] "float focaldistance" [7]\n',
     "lowdiscrepancy"),
])
def test_scene_kernel_renders_as_the_general_one(camera, sampler, tmp_path, device, monkeypatch):
    text = "LookAt 0.5 -1 8  0 0 0  0 1 0\n" + camera + 'SurfaceIntegrator "path" "integer maxdepth" [4]\n' + SCENE
    images = {}
    for mode in ("0", "1"):
        monkeypatch.setattr(I, "SPECIALIZE", mode)
        img, alpha, _ = render_text(text, tmp_path, device, width=12, height=10, spp=8, sampler=sampler)
        images[mode] = (img["default"], alpha)
    assert images["1"][0].max() > 0.01  # lit
    np.testing.assert_allclose(images["1"][0], images["0"][0], rtol=1e-5, atol=1e-6)
    np.testing.assert_array_equal(images["1"][1], images["0"][1])
