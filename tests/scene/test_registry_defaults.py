"""The registry's tables: LuxRender 0.8 defaults (from luxrender-08-core.md / -scene.md;
where the 0.8 wiki document differs, the fact-sheet value is tested and the wiki value
noted), every type and parameter the format document names, aliases and Entity.get."""

import math
import re

import numpy as np
import pytest

from luxwarp.lxs.errors import FileLoc
from luxwarp.lxs.params import Param, ParamSet
from luxwarp.scene import registry
from luxwarp.scene.description import Entity
from tests.conftest import SHARED

SPEC = SHARED / "spec" / "lxs-scene-format-0.8.txt"
T = (1.0, 1.0, 1.0)

DEFAULTS = [
    # cameras (core §3.1, §3.3)
    ("camera", "perspective", "fov", 90.0),
    ("camera", "perspective", "lensradius", 0.0),  # wiki's perspective table: 0.00625
    ("camera", "perspective", "focaldistance", 1e30),  # wiki's perspective table: 0.0
    ("camera", "perspective", "blades", 0),  # wiki: 6
    ("camera", "perspective", "power", 3),  # wiki: 1
    ("camera", "perspective", "autofocus", False),
    ("camera", "perspective", "distribution", "uniform"),
    ("camera", "perspective", "hither", 1e-3),
    ("camera", "perspective", "yon", 1e30),
    ("camera", "perspective", "shutteropen", 0.0),
    ("camera", "perspective", "shutterclose", 1.0),
    ("camera", "perspective", "shutterdistribution", "uniform"),
    ("camera", "orthographic", "hither", 1e-3),
    ("camera", "environment", "yon", 1e30),
    ("camera", "realistic", "filmdistance", 70.0),
    ("camera", "realistic", "aperture_diameter", 1.0),
    ("camera", "realistic", "filmdiag", 35.0),
    # film (core §4.1)
    ("film", "fleximage", "xresolution", 800),
    ("film", "fleximage", "yresolution", 600),
    ("film", "fleximage", "gamma", 2.2),
    ("film", "fleximage", "reject_warmup", 64),  # wiki: 12
    ("film", "fleximage", "haltspp", -1),  # wiki: 0 (both mean off)
    ("film", "fleximage", "halttime", -1),  # wiki: 0
    ("film", "fleximage", "tonemapkernel", "reinhard"),
    ("film", "fleximage", "reinhard_prescale", 1.0),
    ("film", "fleximage", "reinhard_postscale", 1.0),
    ("film", "fleximage", "reinhard_burn", 6.0),
    ("film", "fleximage", "linear_sensitivity", 50.0),
    ("film", "fleximage", "linear_exposure", 1.0),
    ("film", "fleximage", "linear_fstop", 2.8),
    ("film", "fleximage", "linear_gamma", 1.0),
    ("film", "fleximage", "contrast_ywa", 1.0),
    ("film", "fleximage", "ldr_clamp_method", "lum"),
    ("film", "fleximage", "cropwindow", (0.0, 1.0, 0.0, 1.0)),
    ("film", "fleximage", "colorspace_red", (0.63, 0.34)),
    ("film", "fleximage", "colorspace_green", (0.31, 0.595)),
    ("film", "fleximage", "colorspace_blue", (0.155, 0.07)),
    ("film", "fleximage", "colorspace_white", (0.314275, 0.329411)),
    ("film", "fleximage", "filename", "luxout"),
    ("film", "fleximage", "write_png", True),
    ("film", "fleximage", "write_png_16bit", False),
    ("film", "fleximage", "write_tga", False),
    ("film", "fleximage", "write_exr", False),
    ("film", "fleximage", "write_exr_halftype", True),
    ("film", "fleximage", "write_exr_applyimaging", True),
    ("film", "fleximage", "write_exr_compressiontype", "PIZ (lossless)"),
    ("film", "fleximage", "write_exr_zbuf_normalizationtype", "None"),
    ("film", "fleximage", "write_png_zbuf_normalizationtype", "Min/Max"),
    ("film", "fleximage", "write_png_channels", "RGB"),
    ("film", "fleximage", "writeinterval", 60),
    ("film", "fleximage", "flmwriteinterval", None),  # = writeinterval
    ("film", "fleximage", "displayinterval", 12),
    ("film", "fleximage", "outlierrejection_k", 0),
    ("film", "fleximage", "filterquality", 4),
    ("film", "fleximage", "premultiplyalpha", False),
    ("film", "fleximage", "write_resume_flm", False),
    ("film", "fleximage", "restart_resume_flm", False),
    ("film", "fleximage", "cameraresponse", ""),
    ("film", "multiimage", "xresolution", 800),
    # samplers (core §5)
    ("sampler", "random", "pixelsamples", 4),
    ("sampler", "random", "pixelsampler", "vegas"),
    ("sampler", "lowdiscrepancy", "pixelsamples", 4),
    ("sampler", "lowdiscrepancy", "pixelsampler", "vegas"),
    ("sampler", "metropolis", "maxconsecrejects", 512),
    ("sampler", "metropolis", "largemutationprob", 0.4),
    ("sampler", "metropolis", "usevariance", False),
    ("sampler", "erpt", "chainlength", 100),  # wiki: 2000
    ("sampler", "erpt", "basesampler", "random"),
    # filters (core §4.4)
    ("filter", "box", "xwidth", 0.5),
    ("filter", "box", "ywidth", 0.5),
    ("filter", "triangle", "xwidth", 2.0),
    ("filter", "gaussian", "ywidth", 2.0),
    ("filter", "gaussian", "alpha", 2.0),
    ("filter", "mitchell", "xwidth", 2.0),
    ("filter", "mitchell", "B", 1.0 / 3.0),
    ("filter", "mitchell", "C", 1.0 / 3.0),
    ("filter", "mitchell", "supersample", False),
    ("filter", "sinc", "xwidth", 4.0),
    ("filter", "sinc", "tau", 3.0),
    ("filter", "blackmanharris", "xwidth", 4.0),  # LuxRender 1.x filters/blackmanharris.cpp
    # accelerators (wiki; accepted, not applicable)
    ("accelerator", "kdtree", "intersectcost", 80),
    ("accelerator", "kdtree", "traversalcost", 1),
    ("accelerator", "kdtree", "emptybonus", 0.5),
    ("accelerator", "kdtree", "maxprims", 1),
    ("accelerator", "kdtree", "maxdepth", -1),
    ("accelerator", "tabreckdtree", "intersectcost", 80),
    ("accelerator", "qbvh", "maxprimsperleaf", 4),
    ("accelerator", "qbvh", "skipfactor", 1),
    ("accelerator", "bvh", "treetype", 4),
    ("accelerator", "bvh", "traversalcost", 10),
    ("accelerator", "grid", "refineimmediately", False),
    # surface integrators (scene §5)
    ("surfaceintegrator", "path", "maxdepth", 16),
    ("surfaceintegrator", "path", "rrstrategy", "efficiency"),
    ("surfaceintegrator", "path", "rrcontinueprob", 0.65),
    ("surfaceintegrator", "path", "includeenvironment", True),
    ("surfaceintegrator", "path", "lightstrategy", "auto"),
    ("surfaceintegrator", "path", "shadowraycount", 1),
    ("surfaceintegrator", "directlighting", "maxdepth", 5),
    ("surfaceintegrator", "bidirectional", "eyedepth", 8),
    ("surfaceintegrator", "bidirectional", "lightdepth", 8),
    ("surfaceintegrator", "bidirectional", "eyerrthreshold", 0.0),
    ("surfaceintegrator", "bidirectional", "strategy", "auto"),
    ("surfaceintegrator", "distributedpath", "specularreflectdepth", 2),  # wiki: 3
    ("surfaceintegrator", "distributedpath", "diffusereflectdepth", 3),
    ("surfaceintegrator", "distributedpath", "glossyreflectdepth", 2),
    ("surfaceintegrator", "distributedpath", "diffusereflectreject_threshold", 10.0),  # wiki: integer
    ("surfaceintegrator", "exphotonmap", "causticphotons", 20000),
    ("surfaceintegrator", "exphotonmap", "indirectphotons", 200000),
    ("surfaceintegrator", "exphotonmap", "nphotonsused", 50),
    ("surfaceintegrator", "exphotonmap", "maxphotondist", 0.5),
    ("surfaceintegrator", "exphotonmap", "maxphotondepth", 10),
    ("surfaceintegrator", "exphotonmap", "finalgathersamples", 32),
    ("surfaceintegrator", "exphotonmap", "gatherangle", 10.0),
    ("surfaceintegrator", "exphotonmap", "renderingmode", "directlighting"),
    ("surfaceintegrator", "igi", "mindist", 0.1),
    ("volumeintegrator", "emission", "stepsize", 1.0),
    ("volumeintegrator", "single", "stepsize", 1.0),
    ("renderer", "hybridsampler", "opencl.platform.index", -1),  # wiki: 0
    ("renderer", "hybridsampler", "opencl.gpu.use", True),
    ("renderer", "hybridsampler", "opencl.gpu.workgroup.size", 0),
    # lights (scene §3)
    ("light", "point", "L", T),  # wiki calls it I
    ("light", "point", "from", (0.0, 0.0, 0.0)),
    ("light", "point", "gain", 1.0),
    ("light", "point", "importance", 1.0),
    ("light", "spot", "coneangle", 30.0),
    ("light", "spot", "conedeltaangle", 5.0),
    ("light", "spot", "to", (0.0, 0.0, 1.0)),
    ("light", "distant", "theta", 0.0),
    ("light", "distant", "to", (0.0, 0.0, 1.0)),
    ("light", "projection", "fov", 45.0),
    ("light", "infinite", "L", T),
    ("light", "infinite", "gamma", 1.0),
    ("light", "infinite", "mapping", ""),
    ("light", "infinitesample", "imapmaxresolution", 500),
    ("light", "sky", "gain", 1.0),  # wiki: 0.005
    ("light", "sky", "sundir", (0.0, 0.0, 1.0)),
    ("light", "sky", "turbidity", 2.0),
    ("light", "sky", "aconst", 1.0),
    ("light", "sun", "gain", 1.0),  # wiki: 0.005
    ("light", "sun", "sundir", (0.0, 0.0, -1.0)),
    ("light", "sun", "relsize", 1.0),
    ("arealight", "area", "power", 100.0),  # not in the wiki
    ("arealight", "area", "efficacy", 17.0),  # not in the wiki
    ("arealight", "area", "L", T),
    ("arealight", "area", "gain", 1.0),
    ("arealight", "area", "nsamples", 1),
    # shapes (scene §4)
    ("shape", "sphere", "radius", 1.0),
    ("shape", "sphere", "zmax", None),  # = +radius (wiki: "-radius")
    ("shape", "sphere", "phimax", 360.0),
    ("shape", "disk", "height", 0.0),
    ("shape", "disk", "innerradius", 0.0),
    ("shape", "cylinder", "zmin", -1.0),
    ("shape", "cylinder", "zmax", 1.0),
    ("shape", "cone", "radius2", 0.0),
    ("shape", "cone", "height", 1.0),
    ("shape", "paraboloid", "zmax", 1.0),
    ("shape", "hyperboloid", "p2", T),  # wiki: 0 0 0
    ("shape", "hyperboloid", "phimax", 360.0),  # wiki: "phi"
    ("shape", "torus", "minorradius", 0.25),
    ("shape", "lenscomponent", "aperture", 1.0),
    ("shape", "loopsubdiv", "nsubdivlevels", 0),  # wiki: nlevels 3
    ("shape", "mesh", "dmscale", 0.1),
    ("shape", "mesh", "dmnormalsmooth", True),
    ("shape", "mesh", "dmsharpboundary", False),
    ("shape", "mesh", "subdivscheme", "loop"),
    ("shape", "mesh", "tritype", "auto"),
    ("shape", "trianglemesh", "tritype", "auto"),  # wiki: defaults to bary
    ("shape", "barytrianglemesh", "tritype", "bary"),
    ("shape", "mesh", "acceltype", "auto"),
    ("shape", "plymesh", "smooth", False),
    ("shape", "plymesh", "nsubdivlevels", 0),
    # materials (scene §1)
    ("material", "matte", "Kd", (0.9, 0.9, 0.9)),  # wiki: 1.0
    ("material", "matte", "sigma", 0.0),
    ("material", "matte", "bumpmapsampledistance", 0.001),
    ("material", "matte", "compo_visible_material", True),
    ("material", "matte", "compo_override_alpha_value", 0.0),
    ("material", "glossy", "Kd", T),  # wiki: 0.5
    ("material", "glossy", "Ks", T),  # wiki: 0.5
    ("material", "glossy", "index", 0.0),
    ("material", "glossy", "uroughness", 0.1),
    ("material", "glossy", "multibounce", False),
    ("material", "glossy_lossy", "Kd", T),
    ("material", "substrate", "vroughness", 0.1),
    ("material", "glossytranslucent", "backface_Ks", (0.0, 0.0, 0.0)),  # wiki: 0.5
    ("material", "glossytranslucent", "backface_uroughness", 0.0),  # wiki: 0.1
    ("material", "glossytranslucent", "onesided", True),
    ("material", "glossytranslucent", "Kt", T),
    ("material", "mattetranslucent", "energyconserving", False),
    ("material", "metal", "uroughness", 0.1),  # wiki: 0.001
    ("material", "metal", "filename", ""),  # wiki: "name", default "1.0"
    ("material", "shinymetal", "vroughness", 0.1),  # wiki: 0.001
    ("material", "shinymetal", "filmindex", 1.5),
    ("material", "mirror", "Kr", T),
    ("material", "glass", "index", 1.5),
    ("material", "glass", "cauchyb", 0.0),
    ("material", "glass", "architectural", False),
    ("material", "glass2", "dispersion", False),
    ("material", "roughglass", "uroughness", 0.001),
    ("material", "velvet", "Kd", (0.3, 0.3, 0.3)),  # wiki: 1.0
    ("material", "velvet", "p2", 20.0),
    ("material", "velvet", "thickness", 0.1),
    ("material", "scatter", "Kd", (0.9, 0.9, 0.9)),  # wiki: 1.0
    ("material", "scatter", "g", (0.0, 0.0, 0.0)),  # wiki: a float
    ("material", "mix", "amount", 0.5),
    ("material", "carpaint", "name", ""),  # wiki: "ford f8"
    ("material", "carpaint", "M3", 0.013),
    # textures (scene §2)
    ("texture", "checkerboard", "dimension", 2),
    ("texture", "checkerboard", "aamode", "none"),  # wiki: closedform
    ("texture", "checkerboard", "tex1", 1.0),
    ("texture", "checkerboard", "tex2", 0.0),
    ("texture", "imagemap", "udelta", 0.0),  # wiki: 1
    ("texture", "imagemap", "uscale", 1.0),
    ("texture", "imagemap", "mapping", "uv"),
    ("texture", "imagemap", "gamma", 1.0),
    ("texture", "imagemap", "wrap", "repeat"),  # wiki: required
    ("texture", "imagemap", "filtertype", "bilinear"),
    ("texture", "imagemap", "channel", "mean"),
    ("texture", "imagemap", "maxanisotropy", 8.0),
    ("texture", "mix", "amount", 0.5),
    ("texture", "fbm", "octaves", 8),
    ("texture", "wrinkled", "roughness", 0.5),
    ("texture", "marble", "variation", 0.2),
    ("texture", "marble", "scale", 1.0),  # the float one; the 3D "vector scale" is "scale:vector"
    ("texture", "fbm", "scale", (1.0, 1.0, 1.0)),
    ("texture", "blackbody", "temperature", 6500.0),
    ("texture", "lampspectrum", "name", "Incandescent2"),
    ("texture", "brick", "brickwidth", 0.3),
    ("texture", "brick", "brickbond", "running"),
    ("texture", "blender_marble", "noisetype", "soft_noise"),  # wiki: hard_noise
    ("texture", "blender_marble", "noisebasis2", "sin"),
    ("texture", "blender_clouds", "noisesize", 0.25),
    ("texture", "blender_musgrave", "lacu", 2.0),
    ("texture", "cauchy", "index", -1.0),
    ("texture", "fbm", "coordinates", "global"),
    # volumes and media (scene §6)
    ("volume", "homogeneous", "p1", T),
    ("volume", "homogeneous", "g", 0.0),
    ("volume", "exponential", "updir", (0.0, 1.0, 0.0)),
    ("volume", "volumegrid", "nx", 1),
    ("medium", "clear", "fresnel", 1.5),
    ("medium", "homogeneous", "g", (0.0, 0.0, 0.0)),  # a colour for media
]


def _same(value, expected):
    if expected is None or isinstance(expected, (str, bool)):
        return value == expected and type(value) is type(expected)
    if isinstance(expected, tuple):
        value = np.asarray(value, dtype=float)
        return value.shape == (len(expected),) and np.allclose(value, expected, rtol=1e-12, atol=0)
    return isinstance(value, type(expected)) and math.isclose(value, expected, rel_tol=1e-12)


@pytest.mark.parametrize("category,type_name,param,expected", DEFAULTS)
def test_default(category, type_name, param, expected):
    spec = registry.lookup(category, type_name)
    assert spec is not None, (category, type_name)
    assert param in spec.params, (category, type_name, param)
    assert _same(spec.params[param].default, expected), spec.params[param].default
    # Entity.get gives the same default when the file has no value
    entity = Entity(category, type_name, ParamSet(), FileLoc("t.lxs"), spec=spec)
    assert _same(entity.get(param), expected)


def _param(type_word, name, values):
    vals = list(values) if type_word in ("string", "texture", "bool") else \
        np.asarray(values, dtype=np.float64)
    return Param(type_word, name, vals, FileLoc("t.lxs", 1, 1))


def _entity(category, type_name, *params):
    ps = ParamSet()
    for p in params:
        ps.add(_param(*p))
    return Entity(category, type_name, ps, FileLoc("t.lxs"), spec=registry.lookup(category, type_name))


def test_get_returns_file_values_with_their_lux_types():
    e = _entity("camera", "perspective", ("float", "fov", [30]), ("integer", "blades", [6.9]),
                ("bool", "autofocus", ["true"]), ("string", "distribution", ["gaussian"]),
                ("float", "screenwindow", [-1, 1, -0.75, 0.75]))
    assert e.get("fov") == 30.0 and e.get("blades") == 6 and e.get("autofocus") is True
    assert e.get("distribution") == "gaussian"
    assert np.allclose(e.get("screenwindow"), [-1, 1, -0.75, 0.75])
    # a type mismatch is not the parameter (LuxRender's typed lookup): default used
    e = _entity("film", "fleximage", ("float", "xresolution", [640]))
    assert e.get("xresolution") == 800


def test_get_reads_aliases_and_texture_slots():
    e = _entity("material", "metal", ("string", "name", ["gold"]))
    assert e.get("filename") == "gold"
    e = _entity("shape", "loopsubdiv", ("integer", "nlevels", [2]))
    assert e.get("nsubdivlevels") == 2
    e = _entity("light", "sky", ("float", "horizonbrightness", [3]))
    assert e.get("aconst") == 3.0
    e = _entity("material", "matte", ("texture", "Kd", ["checks"]), ("float", "sigma", [10]))
    assert e.get("Kd") == "checks" and e.get("sigma") == 10.0
    e = _entity("material", "matte", ("color", "Kd", [0.1, 0.2, 0.3]))
    assert np.allclose(e.get("Kd"), [0.1, 0.2, 0.3])


def test_texture_specs_take_the_declared_class():
    colour = registry.lookup_texture("mix", "color")
    assert colour.params["tex1"].texture_class == "color"
    assert np.allclose(colour.params["tex1"].default, [0, 0, 0])
    assert np.allclose(colour.params["tex2"].default, [1, 1, 1])
    assert registry.lookup_texture("mix", "float").params["tex2"].default == 1.0
    const = registry.lookup_texture("constant", "color")
    assert const.params["value"].type == "color" and np.allclose(const.params["value"].default, 1)
    assert registry.lookup_texture("constant", "fresnel").params["value"].type == "float"
    band = registry.lookup_texture("band", "color")
    assert band.params.get("tex7") is band.params["tex"]
    marble = registry.lookup("texture", "marble").params
    assert marble["scale"].type == "float" and marble["scale:vector"].type == "vector"


def test_defaults_table():
    d = registry.defaults("filter", "mitchell")
    assert d == {"xwidth": 2.0, "ywidth": 2.0, "B": 1.0 / 3.0, "C": 1.0 / 3.0, "supersample": False}
    assert np.allclose(registry.defaults("texture", "scale", "color")["tex1"], 1.0)
    with pytest.raises(KeyError):
        registry.defaults("filter", "nope")


def test_classes_of_textures():
    cls = {n: registry.lookup("texture", n).texture_classes for n in registry.types_of("texture")}
    assert cls["checkerboard"] == ("float",) and cls["dots"] == ("float",)  # wiki: color/float
    assert cls["marble"] == ("color",) and cls["uv"] == ("color",)
    assert set(cls["constant"]) == {"float", "color", "fresnel"}
    assert cls["fresnelcolor"] == ("fresnel",) and registry.lookup("texture", "fresnelcolor").lux_1x


DOC_TYPES = {
    "renderer": ["sampler", "hybridsampler", "hybridsppm"],
    "camera": ["perspective", "environment", "orthographic", "realistic"],
    "sampler": ["random", "lowdiscrepancy", "metropolis", "erpt"],
    "pixelsampler": ["hilbert", "linear", "vegas", "lowdiscrepancy", "tile", "random"],
    "film": ["fleximage"],
    "filter": ["box", "triangle", "gaussian", "mitchell", "sinc"],
    "accelerator": ["kdtree", "tabreckdtree", "qbvh", "grid", "unsafekdtree", "bvh", "none"],
    "surfaceintegrator": ["bidirectional", "path", "exphotonmap", "directlighting", "distributedpath"],
    "volumeintegrator": ["emission", "single", "multi"],
    "light": ["area", "distant", "goniometric", "infinite", "point", "projection", "sky", "spot",
              "sun", "sunsky"],
    "arealight": ["area"],
    "shape": ["cone", "cylinder", "disk", "heightfield", "hyperboloid", "lenscomponent", "loopsubdiv",
              "nurbs", "paraboloid", "plymesh", "sphere", "trianglemesh", "mesh", "barytrianglemesh",
              "waldtrianglemesh"],
    "material": ["carpaint", "glass", "glass2", "glossy", "glossytranslucent", "glossy_lossy", "matte",
                 "mattetranslucent", "metal", "mirror", "mix", "null", "roughglass", "shinymetal",
                 "scatter", "velvet"],
    "texture": ["band", "bilerp", "blackbody", "brick", "checkerboard", "constant", "dots", "fbm",
                "harlequin", "imagemap", "marble", "mix", "multimix", "scale", "uv", "windy",
                "wrinkled", "blender_clouds", "blender_musgrave", "blender_marble", "blender_wood"],
    "volume": ["exponential", "homogenous", "homogeneous", "volumegrid"],
}
REAL_1X = [("filter", "blackmanharris"), ("material", "metal2"), ("light", "sunsky2"),
           ("renderer", "sppm"), ("texture", "fresnelcolor"), ("volumeintegrator", "none")]


@pytest.mark.parametrize("category", sorted(DOC_TYPES))
def test_every_documented_type_is_registered(category):
    missing = [t for t in DOC_TYPES[category] if registry.lookup(category, t) is None]
    assert not missing


@pytest.mark.parametrize("category,type_name", REAL_1X)
def test_lux_1x_names_are_accepted_and_marked(category, type_name):
    spec = registry.lookup(category, type_name)
    assert spec is not None and spec.lux_1x
    assert not registry.lookup("material", "matte").lux_1x


def test_aliases_point_at_their_types():
    pairs = [("film", "multiimage", "fleximage"), ("material", "substrate", "glossy_lossy"),
             ("material", "plastic", "glossy_lossy"), ("accelerator", "tabreckdtree", "kdtree"),
             ("shape", "loopsubdiv", "mesh"), ("light", "goniometric", "point"),
             ("pixelsampler", "grid", "tile"), ("pixelsampler", "random", "linear"),
             ("renderer", "hybrid", "hybridsampler"), ("volume", "homogenous", "homogeneous")]
    for category, name, target in pairs:
        spec = registry.lookup(category, name)
        assert spec.alias_of == target and spec.canonical == target
        assert spec.params is registry.lookup(category, target).params
    assert not registry.lookup("film", "multiimage").lux_1x  # 0.8 still accepts the old name


def test_volume_regions_and_media_are_separate():
    region, medium = registry.lookup("volume", "homogeneous"), registry.lookup("medium", "homogeneous")
    assert region.params["g"].type == "float" and medium.params["g"].texture_class == "color"
    assert registry.lookup("volume", "clear") is registry.lookup("medium", "clear")


def test_status_reflects_the_plan():
    S = registry.SUPPORTED
    for category, name in [("camera", "perspective"), ("camera", "environment"), ("film", "fleximage"),
                           ("sampler", "lowdiscrepancy"), ("filter", "blackmanharris"),
                           ("surfaceintegrator", "path"), ("light", "spot"), ("arealight", "area"),
                           ("material", "matte"), ("material", "null"), ("shape", "nurbs")]:
        assert registry.lookup(category, name).status == S, (category, name)
    assert registry.lookup("material", "glass").substitute == "matte"
    assert registry.lookup("sampler", "metropolis").substitute == "random"
    assert registry.lookup("surfaceintegrator", "bidirectional").substitute == "path"
    assert registry.lookup("texture", "imagemap").status == registry.SUBSTITUTED
    assert registry.lookup("accelerator", "qbvh").params["skipfactor"].status == "not_applicable"
    assert registry.lookup("light", "infinite").params["mapname"].status == "unsupported"


def test_describe_lists_types_and_parameters():
    text = registry.describe("filter")
    assert '"mitchell" -- supported' in text
    assert re.search(r"float\s+B\s+0.333333", text)
    assert '"blackmanharris" [1.x] -- supported' in text
    full = registry.describe()
    for category in registry.CATEGORIES:
        assert f"[{category}]" in full
    assert '"glass" -- substituted by matte' in full


# -- against the format document itself -----------------------------------------------------

needs_spec = pytest.mark.skipif(not SPEC.exists(), reason="shared/spec not present")
# wiki names the fact sheets correct (luxrender-08-scene.md §8.1) or typos in the wiki
DOC_EXCEPTIONS = {("glasss2", "dispersion"), ("volumeintegrator none", "stepsize")}


def _doc_table_rows():
    """(category, type or "*", name, type word) of the wiki's option-block tables."""
    names = {}
    for c in ("camera", "film", "sampler", "filter", "accelerator", "surfaceintegrator",
              "volumeintegrator", "renderer"):
        for t in registry.types_of(c):
            names.setdefault(t, c)
    cur, rows = None, []
    for line in SPEC.read_text().splitlines():
        s = line.strip()
        if s == "Common Camera Parameters":
            cur = ("camera", "*")
        elif s == "Common Surface Integrator Parameters":
            cur = ("surfaceintegrator", "*")
        elif s == "Common Volume Parameters":
            cur = ("volumeintegrator", "*") if cur and cur[0] == "surfaceintegrator" else None
        elif s == "Scene specific information":
            cur = None
        elif s and not s.startswith("|") and s.split(" ")[0] in names and len(s.split()) <= 2:
            cur = (names[s.split(" ")[0]], s.split(" ")[0])
        m = re.match(r"\| ([A-Za-z_][\w.]*) \| (integer|float|bool|string|float\[\d\]) \|", s)
        if m and cur:
            rows.append((cur[0], cur[1], m.group(1), m.group(2)))
    return rows


@needs_spec
def test_every_documented_option_parameter_is_registered():
    rows = _doc_table_rows()
    assert len(rows) > 150
    missing = []
    for category, type_name, name, _ in rows:
        types = registry.types_of(category) if type_name == "*" else [type_name]
        if type_name == "*" and category == "surfaceintegrator":
            types = ["path", "directlighting", "exphotonmap"]  # the others read "strategy"
        for t in types:
            spec = registry.lookup(category, t)
            if spec.era == "0.8" and name not in spec.params:
                missing.append((category, t, name))
    assert not missing


@needs_spec
def test_documented_types_of_option_parameters_match_except_fact_sheet_fixes():
    fixed = {"distancethreshold", "diffusereflectreject_threshold", "diffuserefractreject_threshold",
             "glossyreflectreject_threshold", "glossyrefractreject_threshold"}  # floats (scene §5.4/§8.1)
    for category, type_name, name, word in _doc_table_rows():
        if type_name == "*" or name in fixed:
            continue
        spec = registry.lookup(category, type_name).params[name]
        assert spec.type_label().split()[0] == word, (type_name, name)


@needs_spec
def test_every_documented_scene_parameter_is_registered():
    text = SPEC.read_text()
    rows = re.findall(r"^\| ([a-z0-9_]+)::?([A-Za-z0-9_/*]+(?:/[a-z]+::[A-Za-z0-9_]+)?) \|", text, re.M)
    assert len(rows) > 190
    missing = []
    for type_name, names in rows:
        for name in (n.split("::")[-1].rstrip("*") for n in names.split("/")):
            specs = [registry.lookup(c, type_name) for c in
                     ("light", "arealight", "shape", "material", "texture", "volume", "medium")]
            if not any(s is not None and name in s.params for s in specs) and \
                    (type_name, name) not in DOC_EXCEPTIONS:
                missing.append((type_name, name))
    assert not missing


def test_support_table_names_only_registered_types_and_parameters():
    """luxwarp/scene/support.py is edited by later issues: a typo there must fail here."""
    from luxwarp.scene import support

    for category, name in list(support.SUBSTITUTED_TYPES) + list(support.UNSUPPORTED_TYPES):
        assert registry.lookup(category, name) is not None, (category, name)
    for category, type_name, param in list(support.PARAM_STATUS) + list(support.CHOICE_SUBSTITUTES):
        types = registry.types_of(category) if type_name == "*" else [type_name]
        assert any(param in registry.lookup(category, t).params for t in types), (category, type_name, param)
    for (category, type_name, param), table in support.CHOICE_SUBSTITUTES.items():
        types = registry.types_of(category) if type_name == "*" else [type_name]
        for t in types:
            spec = registry.lookup(category, t).params.get(param)
            if spec is not None and spec.choices:
                assert set(table) <= set(spec.choices) and set(table.values()) <= set(spec.choices)
