"""Volume regions (`Volume "type"`, category "volume") and media (`MakeNamedVolume`,
category "medium"), luxrender-08-scene.md §6. The two share the name "homogeneous" with
different parameters (the medium's `g` is a colour texture, the region's a float). The
wiki's spelling "homogenous" is accepted for the region and read as "homogeneous"."""

from ..registry_types import make_alias, make_type

REGION = [
    ("color", "sigma_a", 0.0), ("color", "sigma_s", 0.0), ("float", "g", 0.0),
    ("color", "Le", 0.0), ("point", "p0", 0.0), ("point", "p1", 1.0),
]
_homogeneous = make_type("volume", "homogeneous", REGION)
MEDIUM = [("fresnel tex", "fresnel", 1.5, {"note": "a fresnel texture or an index of refraction"})]
STEP_1X = ("float", "stepsize", 1.0, {"lux_1x": True, "note": "a LuxRender 1.x parameter"})

TYPES = [
    _homogeneous,
    make_alias(_homogeneous, "homogenous", era="doc",
               note='the 0.8 documentation\'s spelling; LuxRender 0.8 knows only "homogeneous"'),
    make_type("volume", "exponential", REGION + [
        ("float", "a", 1.0), ("float", "b", 1.0), ("vector", "updir", (0.0, 1.0, 0.0))]),
    make_type("volume", "volumegrid", REGION + [
        ("integer", "nx", 1, {"check": ">=1"}), ("integer", "ny", 1, {"check": ">=1"}),
        ("integer", "nz", 1, {"check": ">=1"}),
        ("float[]", "density", None, {"note": "nx*ny*nz values, x fastest"})]),
    make_type("volume", "cloud", REGION + [
        ("float", "radius", 0.5), ("float", "noisescale", 0.5), ("float", "turbulence", 0.01),
        ("float", "sharpness", 6.0), ("float", "noiseoffset", 0.0), ("integer", "spheres", 0),
        ("integer", "octaves", 1), ("float", "omega", 0.75), ("float", "variability", 0.9),
        ("float", "baseflatness", 0.8), ("float", "spheresize", 0.15)]),
    make_type("medium", "clear", MEDIUM + [("color tex", "absorption", 0.0)]),
    make_type("medium", "homogeneous", MEDIUM + [
        ("color tex", "sigma_a", 0.0), ("color tex", "sigma_s", 0.0), ("color tex", "g", 0.0)]),
    make_type("medium", "heterogeneous", MEDIUM + [
        ("color tex", "sigma_a", 0.0), ("color tex", "sigma_s", 0.0), ("color tex", "g", 0.0),
        STEP_1X], lux_1x=True, era="1.x"),
]
