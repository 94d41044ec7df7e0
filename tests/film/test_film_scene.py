"""The film of a parsed scene (luxwarp.scene.loader): settings typed as real
files type them, outputs named from `filename` next to the scene, periodic
writes, merging per-thread films and the white-point sanity values."""

import os

import numpy as np
import pytest

from luxwarp.film import Film
from luxwarp.film.pipeline import ColourSpace

SCENE = """Film "fleximage" "integer xresolution" [16] "integer yresolution" [12]
  "float cropwindow" [0 0.5 0.25 1] "string filename" ["out/shot.png"] "bool write_tga" ["true"]
  "integer writeinterval" [5] "integer haltspp" [8] "integer reject_warmup" [4]
  "string tonemapkernel" ["linear"] "float linear_sensitivity" [100]
PixelFilter "gaussian" "float xwidth" [1.5] "float ywidth" [1.5]
Camera "perspective" "float hither" [0.5] "float yon" [50]
WorldBegin
WorldEnd
"""


@pytest.fixture
def scene_film(tmp_path):
    from luxwarp.scene.loader import load_string

    desc = load_string(SCENE, path=str(tmp_path / "scene.lxs"))
    return Film.from_description(desc)


def test_scene_settings(scene_film, tmp_path):
    f = scene_film
    assert (f.xres, f.yres, f.width, f.height, f.x_start, f.y_start) == (16, 12, 8, 9, 0, 3)
    assert f.filter.type == "gaussian" and f.filter.xwidth == 1.5
    assert f.camera_clip == (0.5, 50.0)
    assert (f.halt_spp, f.write_interval, f.flm_write_interval) == (8, 5, 5)
    assert f.reject_warmup_contributions() == 4 * f.samples_per_pass
    assert f.settings.linear_sensitivity == 100.0
    assert f.output_base == str(tmp_path / "out" / "shot.png")
    f.counts[:] = 8 * f.samples_per_pass - 1
    assert not f.enough_samples()
    f.counts[:] += 1
    assert f.enough_samples() and f.spp == pytest.approx(8.0)


def test_outputs_next_to_scene_and_intervals(scene_film, tmp_path):
    f = scene_film
    f.weight[:] = 1.0
    f.xyza[..., 1] = 0.5
    assert f.write_periodic(now=f.last_image_write + 5) == []  # strictly more than writeinterval
    written = f.write_periodic(now=f.last_image_write + 5.5)
    assert written == [str(tmp_path / "out" / "shot.png.tga"), str(tmp_path / "out" / "shot.png.png")]
    assert all(os.path.exists(p) for p in written)


def test_merge_films(scene_film):
    from luxwarp.scene.loader import load_string

    other = Film.from_description(load_string(SCENE, path=scene_film.base_dir + "/b.lxs"))
    scene_film.weight[:] = 1.0
    other.weight[:] = 2.0
    other.counts[:] = 3
    scene_film.merge(other)
    assert scene_film.weight.max() == 3.0 and scene_film.counts[0] == 3


def test_white_sanity_values():
    cs = ColourSpace((0.63, 0.34), (0.31, 0.595), (0.155, 0.07), (0.314275, 0.329411))
    # fact sheet §7.4: an RGB(1,1,1) light seen directly, XYZ (0.9517, 1.0000, 1.0857)
    np.testing.assert_allclose(cs.to_rgb([0.9517, 1.0, 1.0857]), [0.990, 1.003, 1.004], atol=1.5e-3)


def test_bad_choices_are_reported_once(tmp_path):
    # the registry warns about string values outside their choices; the film, which
    # falls back the same way, must not say it a second time
    from luxwarp.lxs.errors import Diagnostics
    from luxwarp.scene.loader import load_string

    text = ('Film "fleximage" "integer xresolution" [4] "integer yresolution" [3]\n'
            '  "string tonemapkernel" ["filmic"] "string ldr_clamp_method" ["soft"]\n'
            '  "string write_png_channels" ["XYZ"] "bool write_tga" ["true"] "string write_tga_channels" ["YA"]\n'
            '  "bool write_exr" ["true"] "string write_exr_compressiontype" ["B44"]\n'
            'WorldBegin\nWorldEnd\n')
    diags = Diagnostics()
    desc = load_string(text, path=str(tmp_path / "scene.lxs"), diagnostics=diags)
    film = Film.from_description(desc, diagnostics=diags)
    film.write_outputs()
    assert (film.settings.tonemapkernel, film.settings.ldr_clamp_method) == ("reinhard", "lum")
    for word in ("filmic", "soft", '"XYZ"', "write_tga_channels", "B44"):
        assert sum(word in d.message for d in diags.warnings) == 1, [str(d) for d in diags.warnings]
