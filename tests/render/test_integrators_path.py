"""path and directlighting (luxrender-08-scene.md 5.1, 5.3): where they must
agree, maxdepth counting, Russian roulette strategies, light strategies and
groups, null pass-through, fixed-seed reproducibility, settings/substitutes."""

import numpy as np
import pytest
from _h7_render import render_text

from luxwarp.lxs.errors import Diagnostics
from luxwarp.render.integrators import integrator_settings
from luxwarp.scene.loader import load_string

CAMERA = 'LookAt 0 -4 3  0 0 0.5  0 0 1\nCamera "perspective" "float fov" [50]\n'
# a floor, a box-ish occluder, a point light and a small area light: direct + indirect light
WORLD = """WorldBegin
LightSource "point" "point from" [1 -1 3] "color L" [1 0.8 0.6] "float gain" [60]
{extra}
AttributeBegin
Translate 0 0 2.5
ReverseOrientation
AreaLightSource "area" "color L" [0.6 0.8 1] "float power" [20]
Shape "disk" "float radius" [0.4]
AttributeEnd
AttributeBegin
Material "matte" "color Kd" [0.7 0.7 0.7]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-5 -5 0 5 -5 0 5 5 0 -5 5 0]
AttributeEnd
AttributeBegin
Material "matte" "color Kd" [0.8 0.3 0.2] "float sigma" [15]
Translate 0 0 0.5
Shape "sphere" "float radius" [0.5]
AttributeEnd
WorldEnd
"""


def scene(integrator, extra=""):
    return CAMERA + integrator + "\n" + WORLD.format(extra=extra)


def test_path_maxdepth_1_equals_directlighting(tmp_path, device):
    """Camera-ray emission + direct light at the first vertex, same samples: the same image."""
    a, alpha_a, _ = render_text(scene('SurfaceIntegrator "path" "integer maxdepth" [1]'), tmp_path, device)
    b, alpha_b, _ = render_text(scene('SurfaceIntegrator "directlighting" "integer maxdepth" [5]'), tmp_path,
                                device)
    np.testing.assert_allclose(a["default"], b["default"], rtol=1e-5, atol=1e-7)
    np.testing.assert_array_equal(alpha_a, alpha_b)
    assert a["default"][..., 1].mean() > 0.0


def test_more_depth_adds_indirect_light(tmp_path, device):
    y = [render_text(scene(f'SurfaceIntegrator "path" "integer maxdepth" [{d}]'), tmp_path, device,
                     spp=16)[0]["default"][..., 1].mean() for d in (0, 1, 4)]
    # maxdepth 0: emission seen by camera rays only, and the camera sees the disk's back
    assert 0.0 == y[0] < y[1] < y[2]


def test_fixed_seed_reproducible(tmp_path, device):
    text = scene('SurfaceIntegrator "path" "integer maxdepth" [6]')
    a = render_text(text, tmp_path, device, seed=7)[0]["default"]
    b = render_text(text, tmp_path, device, seed=7)[0]["default"]
    c = render_text(text, tmp_path, device, seed=8)[0]["default"]
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c).max() > 0.0



@pytest.mark.parametrize("integrator", ['"path" "integer maxdepth" [6]', '"directlighting"'])
def test_samples_per_cpu_thread_do_not_change_the_image(tmp_path, monkeypatch, integrator):
    """cpu kernel threads render CPU_SAMPLES_PER_THREAD samples in turn (serial order kept):
    the same film bit for bit as one sample per thread, also with a partial last thread
    (7 x 5 pixels x 3 spp = 105 samples)."""
    import luxwarp.render.integrators as integrators

    text = scene(f"SurfaceIntegrator {integrator}")
    monkeypatch.setattr(integrators, "CPU_SAMPLES_PER_THREAD", 16)
    a = render_text(text, tmp_path, "cpu", width=7, height=5, spp=3)[0]["default"]
    monkeypatch.setattr(integrators, "CPU_SAMPLES_PER_THREAD", 1)
    b = render_text(text, tmp_path, "cpu", width=7, height=5, spp=3)[0]["default"]
    np.testing.assert_array_equal(a, b)
    assert a[..., 1].mean() > 0.0

@pytest.mark.parametrize("rr", ["probability", "none"])
def test_russian_roulette_strategies_agree_with_efficiency(tmp_path, device, rr):
    """Unbiased RR: the same mean as the default strategy (deep paths, bright floor)."""
    def mean(strategy):
        text = scene(f'SurfaceIntegrator "path" "integer maxdepth" [10] "string rrstrategy" ["{strategy}"] '
                     '"float rrcontinueprob" [0.5]')
        return render_text(text, tmp_path, device, width=8, height=8, spp=64)[0]["default"].reshape(-1, 3).mean(0)

    np.testing.assert_allclose(mean(rr), mean("efficiency"), rtol=0.03)


def test_light_strategy_one_matches_all(tmp_path, device):
    def mean(strategy, rays):
        text = scene(f'SurfaceIntegrator "directlighting" "string lightstrategy" ["{strategy}"] '
                     f'"integer shadowraycount" [{rays}]')
        return render_text(text, tmp_path, device, width=8, height=8, spp=64)[0]["default"].reshape(-1, 3).mean(0)

    ref = mean("all", 1)
    np.testing.assert_allclose(mean("one", 2), ref, rtol=0.03)
    np.testing.assert_allclose(mean("all", 3), ref, rtol=0.03)


def test_light_groups_split_the_image(tmp_path, device):
    single = render_text(scene('SurfaceIntegrator "directlighting"'), tmp_path, device)[0]
    grouped_text = scene('SurfaceIntegrator "directlighting"').replace(
        'LightSource "point"', 'LightGroup "key"\nLightSource "point"').replace(
        'AttributeBegin\nTranslate 0 0 2.5', 'AttributeBegin\nLightGroup "fill"\nTranslate 0 0 2.5')
    groups = render_text(grouped_text, tmp_path, device)[0]
    assert set(groups) == {"key", "fill"}
    assert groups["key"][..., 1].mean() > 0 and groups["fill"][..., 1].mean() > 0
    np.testing.assert_allclose(groups["key"] + groups["fill"], single["default"], rtol=1e-4, atol=1e-6)


def test_null_material_passes_camera_and_shadow_rays(tmp_path, device):
    """A null sphere around the area light changes nothing (directlighting, same samples)
    but counts towards path's maxdepth."""
    null = 'AttributeBegin\nMaterial "null"\nTranslate 1 -1 3\nShape "sphere" "float radius" [0.3]\nAttributeEnd'
    base = render_text(scene('SurfaceIntegrator "directlighting"'), tmp_path, device)[0]["default"]
    with_null = render_text(scene('SurfaceIntegrator "directlighting"', null), tmp_path, device)[0]["default"]
    np.testing.assert_allclose(with_null, base, rtol=1e-4, atol=1e-6)
    blocker = null.replace('Material "null"', 'Material "matte"')
    blocked = render_text(scene('SurfaceIntegrator "directlighting"', blocker), tmp_path, device)[0]["default"]
    assert blocked[..., 1].mean() < 0.8 * base[..., 1].mean()  # the point light is now shadowed


def _settings(text):
    diag = Diagnostics()
    desc = load_string(text + "WorldBegin\nWorldEnd\n", diagnostics=diag)
    return integrator_settings(desc, diag), diag


def test_integrator_settings_and_substitutes():
    s, _ = _settings('SurfaceIntegrator "path" "integer maxdepth" [7] "string rrstrategy" ["none"] '
                     '"bool includeenvironment" ["false"] "string strategy" ["one"] "integer shadowraycount" [3]')
    assert (s.type, s.maxdepth, s.rrstrategy, s.includeenvironment, s.lightstrategy, s.shadowraycount) == \
        ("path", 7, "none", False, "one", 3)
    d, _ = _settings('SurfaceIntegrator "directlighting"')
    assert (d.type, d.maxdepth) == ("directlighting", 5)
    default, _ = _settings("")
    assert (default.type, default.maxdepth, default.rrstrategy, default.rrcontinueprob) == \
        ("path", 16, "efficiency", 0.65)
    for other in ("bidirectional", "distributedpath", "exphotonmap"):
        s, diag = _settings(f'SurfaceIntegrator "{other}"')
        assert s.type == "path" and s.requested == other
        assert sum(other in w.message for w in diag.warnings) == 1
    s, _ = _settings('SurfaceIntegrator "bidirectional" "integer eyedepth" [6] "string strategy" ["one"]')
    assert (s.maxdepth, s.lightstrategy) == (6, "one")
    assert _settings('SurfaceIntegrator "distributedpath"')[0].maxdepth == 5
    s, diag = _settings('SurfaceIntegrator "path" "string lightstrategy" ["powerimp"]')
    assert s.lightstrategy == "auto"


def test_include_environment_false_hides_the_sky(tmp_path, device):
    text = CAMERA + 'SurfaceIntegrator "path" "bool includeenvironment" ["{}"]\n' + \
        'WorldBegin\nLightSource "infinite" "color L" [1 1 1]\nWorldEnd\n'
    on = render_text(text.format("true"), tmp_path, device, spp=1)[0]["default"]
    off, alpha, _ = render_text(text.format("false"), tmp_path, device, spp=1)
    assert on[..., 1].mean() > 0.5 and off["default"].max() == 0.0 and alpha.max() == 0.0


MESH_WORLD = """WorldBegin
AttributeBegin
AreaLightSource "area" "color L" [0.6 0.8 1] "float power" [20]
Shape "trianglemesh" "integer indices" [0 2 1 0 3 2] "point P" [-0.5 -0.5 2.5 0.5 -0.5 2.5 0.5 0.5 2.5 -0.5 0.5 2.5]
AttributeEnd
AttributeBegin
Material "matte" "color Kd" [0.7 0.7 0.7]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-5 -5 0 5 -5 0 5 5 0 -5 5 0]
AttributeEnd
AttributeBegin
Material "matte" "color Kd" [0.8 0.3 0.2]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3 0 3 1 1 3 2] "point P" [0 0 1.2 0.6 0 0 -0.3 0.5 0 -0.3 -0.5 0]
AttributeEnd
WorldEnd
"""


def assert_same_film(a, b, device):
    """Bit for bit on the CPU; on CUDA the variants' generated code contracts multiply-adds
    differently (last-bit differences, 2e-7 seen on an H100)."""
    if str(device).startswith("cpu"):
        np.testing.assert_array_equal(a, b)
    else:
        np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("integrator", ['"path" "integer maxdepth" [5]', '"directlighting"'])
def test_kernel_variants_render_the_same_image(tmp_path, device, monkeypatch, integrator):
    """The renderer compiles a lighter kernel for scenes of world meshes only (flat traversal) and for
    one light group: the same samples, the same film, as the general kernel (quadrics, motion and eight
    groups compiled in)."""
    import luxwarp.render.integrators as integrators

    text = CAMERA + f"SurfaceIntegrator {integrator}\n" + MESH_WORLD
    ref = render_text(text, tmp_path, device, trace_mode=1)[0]["default"]
    assert ref[..., 1].mean() > 0.0
    for mode in (None, 0, 2):  # None: what the renderer picks (flat here)
        assert_same_film(render_text(text, tmp_path, device, trace_mode=mode)[0]["default"], ref, device)
    monkeypatch.setattr(integrators, "contributions_per_sample", lambda scene: 8)  # the 8-group variant
    assert_same_film(render_text(text, tmp_path, device, trace_mode=None)[0]["default"], ref, device)


@pytest.mark.parametrize("integrator", ['"path" "integer maxdepth" [4]', '"directlighting"'])
def test_static_quadric_variant_renders_as_the_general_one(tmp_path, device, integrator):
    """A scene of static meshes and quadrics (a sphere, a disk area light) gets the kernel without motion
    code (MODE_STATIC): the same film as the general kernel."""
    text = scene(f"SurfaceIntegrator {integrator}")
    ref = render_text(text, tmp_path, device, trace_mode=1)[0]["default"]
    assert ref[..., 1].mean() > 0.0
    for mode in (None, 3):  # None: what the renderer picks (static here)
        assert_same_film(render_text(text, tmp_path, device, trace_mode=mode)[0]["default"], ref, device)
