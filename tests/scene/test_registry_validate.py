"""registry.validate: the exact warnings and errors (with locations) for unknown,
misspelled, mistyped, miscounted, out-of-range and unsupported parameters and types,
checked on ParamSets built directly."""

import numpy as np
import pytest

from luxwarp.lxs.errors import Diagnostics, FileLoc
from luxwarp.lxs.params import Param, ParamSet
from luxwarp.scene import registry
from luxwarp.scene.description import Entity, Texture


def entity(kind, type_name, *params, cls=Entity, **kw):
    """An entity at s.lxs:2:1 whose n-th parameter sits at s.lxs:(3+n):5."""
    ps = ParamSet()
    for i, (type_word, name, values) in enumerate(params):
        vals = list(values) if type_word in ("string", "texture", "bool") else \
            np.asarray(values, dtype=np.float64)
        ps.add(Param(type_word, name, vals, FileLoc("s.lxs", 3 + i, 5)))
    return cls(kind, type_name, ps, FileLoc("s.lxs", 2, 1), **kw)


def check(e, diagnostics=None):
    d = diagnostics if diagnostics is not None else Diagnostics()
    before = len(d.items)
    registry.validate(e, d)
    return [str(x) for x in d.items[before:]]


def test_valid_parameters_give_nothing():
    e = entity("camera", "perspective", ("float", "fov", [30]), ("float", "screenwindow", [-1, 1, -1, 1]),
               ("bool", "autofocus", ["false"]), ("string", "distribution", ["gaussian"]))
    assert check(e) == []
    e = entity("material", "matte", ("texture", "Kd", ["t"]), ("float", "sigma", [0]))
    assert check(e) == []


def test_unknown_parameter_with_did_you_mean():
    e = entity("camera", "perspective", ("float", "fvo", [30]), ("float", "zzz", [1]))
    assert check(e) == [
        's.lxs:3:5: warning: unknown parameter "float fvo" for camera "perspective" (did you mean "fov"?)',
        's.lxs:4:5: warning: unknown parameter "float zzz" for camera "perspective"',
    ]


def test_unknown_parameter_names_the_types_that_have_it():
    e = entity("camera", "orthographic", ("float", "fov", [30]))
    assert check(e) == ['s.lxs:3:5: warning: unknown parameter "float fov" for camera "orthographic" '
                        '(a parameter of camera "perspective")']


def test_did_you_mean_uses_aliases_and_the_types_own_names():
    e = entity("surfaceintegrator", "path", ("integer", "maxdeph", [5]))
    assert check(e) == ['s.lxs:3:5: warning: unknown parameter "integer maxdeph" for surface '
                        'integrator "path" (did you mean "maxdepth"?)']
    # "I" is a wiki name LuxRender 0.8 ignores on point lights: known, and says so
    e = entity("light", "point", ("color", "I", [1, 1, 1]))
    assert check(e) == ['s.lxs:3:5: warning: "color I" of light "point" is ignored: the 0.8 '
                        'documentation\'s name; LuxRender 0.8 reads "L"']


def test_wrong_type_word_names_the_expected_type():
    e = entity("film", "fleximage", ("float", "xresolution", [640]))
    assert check(e) == ['s.lxs:3:5: warning: "float xresolution" is ignored: film "fleximage" reads '
                        'xresolution as an integer ("integer xresolution")']
    e = entity("material", "matte", ("float", "Kd", [0.5]), ("float", "bumpmap", [0]))
    assert check(e) == [
        's.lxs:3:5: warning: "float Kd" is ignored: material "matte" reads Kd as a color or a texture '
        '("color Kd" or "texture Kd")',
        's.lxs:4:5: warning: "float bumpmap" is ignored: material "matte" reads bumpmap only as a '
        'texture reference ("texture bumpmap")',
    ]


def test_wrong_count_is_an_error():
    e = entity("light", "spot", ("point", "from", [0, 0]), ("float", "screenwindow", [1]),
               ("float", "coneangle", [30, 40]))
    assert check(e) == [
        's.lxs:3:5: error: wrong number of values for "point from" [0 0] of light "spot": expected '
        '1 point (3 numbers), got 2 numbers',
        's.lxs:4:5: warning: unknown parameter "float screenwindow" for light "spot"',
        's.lxs:5:5: error: wrong number of values for "float coneangle" [30 40] of light "spot": '
        'expected 1 float, got 2 numbers',
    ]
    e = entity("camera", "perspective", ("float", "screenwindow", [-1, 1, -1]))
    assert check(e) == ['s.lxs:3:5: error: wrong number of values for "float screenwindow" [-1 1 -1] '
                        'of camera "perspective": expected 4 floats, got 3 numbers']
    e = entity("shape", "trianglemesh", ("point", "P", [0, 0, 0, 1, 1, 1, 2]))
    assert check(e) == ['s.lxs:3:5: error: wrong number of values for "point P" [0 0 0 1 1 1 ...] of '
                        'shape "trianglemesh": expected a multiple of 3 numbers (points), got 7 numbers']


def test_bad_values_are_errors():
    e = entity("film", "fleximage", ("integer", "xresolution", [0]), ("integer", "yresolution", [-600]))
    assert check(e) == [
        's.lxs:3:5: error: "integer xresolution" of film "fleximage" must be >= 1, got 0',
        's.lxs:4:5: error: "integer yresolution" of film "fleximage" must be >= 1, got -600',
    ]
    e = entity("camera", "perspective", ("float", "fov", [np.nan]), ("float", "hither", [1e39]))
    assert check(e) == [
        's.lxs:3:5: error: "float fov" of camera "perspective": nan is not a finite (32-bit) number',
        's.lxs:4:5: error: "float hither" of camera "perspective": 1e+39 is not a finite (32-bit) number',
    ]
    e = entity("shape", "sphere", ("float", "radius", [-1]))
    assert check(e) == ['s.lxs:3:5: error: "float radius" of shape "sphere" must be >= 0, got -1']
    e = entity("filter", "gaussian", ("float", "xwidth", [0]))
    assert check(e) == ['s.lxs:3:5: error: "float xwidth" of pixel filter "gaussian" must be > 0, got 0']
    # LuxRender clamps pixelsamples to 1: a warning
    e = entity("sampler", "random", ("integer", "pixelsamples", [0]))
    assert check(e) == ['s.lxs:3:5: warning: "integer pixelsamples" of sampler "random" should be >= 1, '
                        'got 0']
    # LuxRender renders any fov (a real scene has 700): a warning
    e = entity("camera", "perspective", ("float", "fov", [700]))
    assert check(e) == ['s.lxs:3:5: warning: "float fov" of camera "perspective" should be < 180, got 700']


def test_string_not_in_choices_warns_with_what_luxrender_uses():
    e = entity("film", "fleximage", ("string", "tonemapkernel", ["reinhart"]))
    assert check(e) == ['s.lxs:3:5: warning: "string tonemapkernel" "reinhart" of film "fleximage" is '
                        'not one of "reinhard", "linear", "contrast", "maxwhite", "autolinear": '
                        'LuxRender 0.8 uses "reinhard" (did you mean "reinhard"?)']
    # an unknown pixel sampler falls back to linear, not to the default vegas
    e = entity("sampler", "lowdiscrepancy", ("string", "pixelsampler", ["hilbrt"]))
    (msg,) = check(e)
    assert msg.endswith('LuxRender 0.8 uses "linear" (did you mean "hilbert"?)')


def test_bool_values_other_than_true_false():
    e = entity("film", "fleximage", ("bool", "write_png", ["yes"]))
    assert check(e) == ['s.lxs:3:5: warning: "bool write_png" of film "fleximage": "yes" is not "true" '
                        'or "false" (LuxRender 0.8 reads it as false)']


def test_unsupported_and_not_applicable_parameters_say_so():
    e = entity("light", "infinite", ("string", "mapname", ["sky.exr"]), ("color", "L", [1, 1, 1]))
    assert check(e) == ['s.lxs:3:5: warning: "string mapname" of light "infinite" is ignored (not '
                        'supported by luxwarp yet: environment maps come with the lights issue: the '
                        'constant colour L is used)']
    e = entity("accelerator", "kdtree", ("integer", "maxprims", [1]))
    assert check(e) == ['s.lxs:3:5: warning: "integer maxprims" of accelerator "kdtree" is ignored (not '
                        'applicable: all accelerators map to luxwarp\'s BVH)']
    e = entity("surfaceintegrator", "path", ("string", "lightstrategy", ["powerimp"]))
    assert check(e) == ['s.lxs:3:5: warning: "string lightstrategy" "powerimp" of surface integrator '
                        '"path" is not supported by luxwarp yet: "auto" is used instead']


def test_substituted_type_warns_once_and_skips_its_parameters():
    d = Diagnostics()
    e = entity("material", "glass", ("float", "index", [1.5]), ("float", "indx", [1]))
    first = check(e, d)
    assert first == [
        's.lxs:2:1: warning: material "glass" is not supported by luxwarp yet: "matte" is used instead '
        '(until the materials issue)',
        's.lxs:4:5: warning: unknown parameter "float indx" for material "glass" (did you mean "index"?)',
    ]
    assert check(entity("material", "glass"), d) == []  # no second type warning
    e = entity("material", "metal2", ("float", "uroughness", [0.1]))
    assert check(e) == ['s.lxs:2:1: warning: material "metal2" (a LuxRender 1.x type) is not supported '
                        'by luxwarp yet: "matte" is used instead (until the materials issue)']


def test_lux_1x_names_warn_once():
    assert check(entity("filter", "blackmanharris")) == [
        's.lxs:2:1: warning: pixel filter "blackmanharris" is a LuxRender 1.x type, not in LuxRender '
        '0.8: accepted']
    d = Diagnostics()
    e = entity("shape", "sphere", ("string", "name", ["ball"]))
    msgs = check(e, d) + check(e, d)
    assert msgs == ['s.lxs:3:5: warning: "string name" of shape "sphere": a LuxRender 1.x parameter; '
                    'LuxRender 0.8 ignores it']
    assert check(entity("volume", "homogenous")) == [
        's.lxs:2:1: warning: volume "homogenous" is accepted but ignored: the 0.8 documentation\'s '
        'spelling; LuxRender 0.8 knows only "homogeneous"; volume regions are ignored until the '
        'volumes issue']


def test_unknown_type_is_an_error_with_did_you_mean():
    assert check(entity("shape", "sphre")) == [
        's.lxs:2:1: error: unknown shape type "sphre" (did you mean "sphere"?)']
    assert check(entity("surfaceintegrator", "pathh")) == [
        's.lxs:2:1: error: unknown surface integrator type "pathh" (did you mean "path"?)']


def test_textures_are_checked_against_their_declared_class():
    e = entity("texture", "mix", ("color", "tex1", [1, 0, 0]), ("float", "tex2", [1]),
               cls=Texture, name="m", tex_class="color")
    assert check(e)[1:] == ['s.lxs:4:5: warning: "float tex2" is ignored: texture "mix" reads tex2 as a '
                            'color or a texture ("color tex2" or "texture tex2")']
    e = entity("texture", "checkerboard", cls=Texture, name="c", tex_class="color")
    assert check(e)[0] == ('s.lxs:2:1: error: texture type "checkerboard" cannot be declared as "color" '
                           '(it is float only)')
    e = entity("texture", "constant", ("float", "value", [0.5]), cls=Texture, name="k", tex_class="float")
    assert check(e) == []
    e = entity("texture", "band", ("float", "tex3", [0.5]), ("float[]", "offsets", [0]),
               cls=Texture, name="b", tex_class="float")
    assert not any("tex3" in m for m in check(e))


@pytest.mark.parametrize("category", registry.CATEGORIES)
def test_every_type_validates_its_own_defaults(category):
    """A ParamSet holding every parameter at its default is clean (apart from status notes)."""
    for name in registry.types_of(category):
        spec = registry.lookup(category, name)
        if spec.category != category:
            continue
        tex_class = spec.texture_classes[0] if spec.texture_classes else None
        if tex_class:
            spec = registry.lookup_texture(name, tex_class)
        params = []
        for ps in spec.params.values():
            if ps.default is None:
                continue
            word = ps.type_words(tex_class)[-1]
            value = ps.default
            if word == "bool":
                value = ["true" if value else "false"]
            elif word == "string":
                value = [value]
            else:
                value = np.ravel(np.asarray(value, dtype=float))
                if word == "color" and value.size == 1:
                    value = np.repeat(value, 3)
            params.append((word, ps.name, value))
        e = entity(category, name, *params, cls=Texture if tex_class else Entity,
                   **({"name": "t", "tex_class": tex_class} if tex_class else {}))
        for msg in check(e):
            assert "error" not in msg and "unknown" not in msg and "not one of" not in msg, msg


def test_wrong_count_is_reported_and_not_used():
    """As LuxRender's one-value lookups: "float fov" [30 40] is not fov (error, default used)."""
    e = entity("camera", "perspective", ("float", "fov", [30, 40]), ("point", "screenwindow", [0, 0, 0]))
    e.spec = registry.lookup("camera", "perspective")
    msgs = check(e)
    assert msgs[0] == ('s.lxs:3:5: error: wrong number of values for "float fov" [30 40] of camera '
                       '"perspective": expected 1 float, got 2 numbers')
    assert e.get("fov") == 90.0


def test_validate_never_raises_on_odd_values():
    """Random parameters of every type word on every registered type: only diagnostics."""
    rng = np.random.default_rng(3)
    words = ("float", "integer", "bool", "point", "vector", "normal", "string", "texture", "color")
    numbers = np.array([0, 1, -1, 0.5, 700, 1e40, np.nan, np.inf])
    for spec in registry.all_specs():
        names = list(spec.params.keys())[:6] + ["zz"]
        params = []
        for _ in range(4):
            word, n = words[rng.integers(len(words))], int(rng.integers(0, 7))
            name = names[rng.integers(len(names))].split(":")[0]
            vals = ["true", "x", ""][: n] if word in ("string", "texture", "bool") else \
                numbers[rng.integers(len(numbers), size=n)]
            params.append((word, name, vals))
        kw = {"cls": Texture, "name": "t", "tex_class": "color"} if spec.category == "texture" else {}
        e = entity(spec.category, spec.name, *params, **kw)
        check(e)
        e.spec = registry.spec_for(e)
        for ps in spec.params.values():
            e.get(ps.name)
