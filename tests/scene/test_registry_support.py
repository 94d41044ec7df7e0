"""What luxwarp.scene.support says about types the renderer handles specially: one
warning each at load (`--check`), no "substituted"/"skipped" claim that the renderer
contradicts, and a render sharing the Diagnostics not repeating it."""

from luxwarp.geometry.shapes import PLANE_HALF_SIZE, build_shape
from luxwarp.lxs.errors import Diagnostics
from luxwarp.scene import registry
from luxwarp.scene.loader import load_string
from luxwarp.scene.registry_types import SUPPORTED


def _load(text):
    d = Diagnostics()
    desc = load_string(text, path="s.lxs", diagnostics=d)
    return desc, d


def test_realistic_camera_renders_black_as_08_not_substituted():
    _, d = _load('Camera "realistic" "float filmdistance" [50]\nWorldBegin\nWorldEnd')
    assert [str(w) for w in d.warnings] == [
        's.lxs:1:1: warning: camera "realistic": LuxRender 0.8\'s realistic camera is not functional '
        '(every camera ray is rejected): luxwarp renders it black as 0.8 does; use "perspective"']
    spec = registry.lookup("camera", "realistic")
    assert spec.status == SUPPORTED and spec.substitute is None
    assert "substituted" not in registry.describe("camera")


def test_box_is_a_supported_extra_and_built():
    desc, d = _load('WorldBegin\nShape "box" "float width" [2]\nShape "box"\nWorldEnd')
    assert [str(w) for w in d.warnings] == [
        's.lxs:2:1: warning: shape "box": not a LuxRender shape (written by the skolz-cg exporter): '
        'accepted as an axis-aligned box of width x height x depth centred at the origin']
    parts = build_shape(desc.shapes[0], desc.base_dir, d)
    assert len(d.warnings) == 1
    assert parts[0].triangle_count == 12
    assert parts[0].positions[:, 0].max() == 1.0  # width 2 -> x in [-1, 1]


def test_plane_warns_once_at_load_and_not_again_when_built():
    desc, d = _load('WorldBegin\nShape "plane" "normal N" [0 0 1]\nShape "plane"\nWorldEnd')
    assert [str(w) for w in d.warnings] == [
        's.lxs:2:1: warning: shape "plane": not a LuxRender 0.8 shape (written by the yet-another-tracer '
        'and skolz-cg exporters): rendered as a square of half-size 10000']
    assert f"{PLANE_HALF_SIZE:g}" == "10000"  # the note states the geometry's size
    for shape in desc.shapes:
        assert build_shape(shape, desc.base_dir, d)[0].triangle_count == 2
    assert len(d.warnings) == 1  # geometry's own warning shares the key


def test_torus_warns_once_at_load_and_not_again_when_built():
    desc, d = _load('WorldBegin\nShape "torus"\nWorldEnd')
    assert [str(w) for w in d.warnings] == [
        's.lxs:2:1: warning: shape "torus": rendered as a fine triangle mesh']
    assert build_shape(desc.shapes[0], desc.base_dir, d)
    assert len(d.warnings) == 1


def test_no_type_is_both_substituted_and_noted():
    for spec in registry.all_specs():
        assert not (spec.warning and spec.status != SUPPORTED), spec.name
    assert all(registry.lookup("shape", n).status == SUPPORTED for n in ("box", "plane", "torus"))


def test_an_ignored_parameter_warns_once_per_type_and_name():
    _, d = _load('WorldBegin\nTexture "b" "float" "constant" "float value" [1]\n'
                 'Material "matte" "texture bumpmap" "b"\nShape "sphere"\n'
                 'Material "matte" "texture bumpmap" "b"\nShape "sphere"\n'
                 'Shape "sphere" "bool generatetangents" ["true"]\n'
                 'Shape "sphere" "bool generatetangents" ["true"]\nWorldEnd')
    assert [str(w) for w in d.warnings] == [
        's.lxs:3:18: warning: "texture bumpmap" of material "matte" is ignored (not supported by luxwarp yet: '
        'bump mapping comes with the materials issue)',
        's.lxs:7:16: warning: "bool generatetangents" of shape "sphere" (a LuxRender 1.x parameter) is ignored '
        '(not supported by luxwarp yet: normal maps (LuxRender 1.x) are not supported)']


def test_a_substituted_choice_warns_once_per_value():
    _, d = _load('SurfaceIntegrator "path" "string lightstrategy" ["powerimp"]\nWorldBegin\nWorldEnd\n'
                 'SurfaceIntegrator "path" "string lightstrategy" ["powerimp"]\nWorldBegin\nWorldEnd')
    assert [str(w) for w in d.warnings] == [
        's.lxs:1:26: warning: "string lightstrategy" "powerimp" of surface integrator "path" is not '
        'supported by luxwarp yet: "auto" is used instead']


def test_light_statuses_match_what_the_light_builder_builds():
    """support.py's claim for every light type against luxwarp.render.lights: a substituted
    or supported type adds at least one light, an unsupported ("ignored") one adds none."""
    from luxwarp.data.spectra import SpdTable
    from luxwarp.render.lights import LightBuilder

    for name in registry.types_of("light"):
        spec = registry.lookup("light", name)
        desc, d = _load(f'WorldBegin\nLightSource "{name}"\nWorldEnd')
        builder = LightBuilder(SpdTable(), ["default"], d)
        for light in desc.lights:
            builder.add_light(light)
        built = len(builder.rows) > 0
        assert built == (spec.status != "unsupported"), (name, spec.status, len(builder.rows))


def test_list_says_why_a_type_is_ignored():
    lines = registry.describe("light").splitlines()
    assert '  "sunsky2" [1.x] -- unsupported (no light is added until the lights issue)' in lines
    assert ('  "area" [doc] -- unsupported (LuxRender 0.8 has no LightSource "area": use AreaLightSource "area" '
            'before a Shape; skipped)') in lines
    _, d = _load('WorldBegin\nLightSource "area"\nWorldEnd')
    assert [str(w) for w in d.warnings] == [
        's.lxs:2:1: warning: light "area" is accepted but ignored: LuxRender 0.8 has no LightSource "area": '
        'use AreaLightSource "area" before a Shape; skipped']
