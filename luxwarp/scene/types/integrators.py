"""Accelerators, surface and volume integrators and renderers (luxrender-08-scene.md §5-6,
-core.md §6). Fact sheet over wiki: distributedpath specularreflectdepth 2 (wiki 3), its
*_threshold parameters are floats, exphotonmap distancethreshold is a float, the
hybridsampler OpenCL platform index defaults to -1 (wiki 0)."""

from ..registry_types import make_alias, make_type

NEW = {"lux_1x": True, "note": "a LuxRender 1.x parameter; LuxRender 0.8 ignores it"}
UNREAD = {"unread_by_08": True, "note": "in the 0.8 documentation only; the 0.8 source does not read it"}

KDTREE = [
    ("integer", "intersectcost", 80), ("integer", "traversalcost", 1), ("float", "emptybonus", 0.5),
    ("integer", "maxprims", 1), ("integer", "maxdepth", -1),
]
QBVH = [
    ("integer", "maxprimsperleaf", 4),
    ("integer", "fullsweepthreshold", None, {"note": "4 * maxprimsperleaf"}),
    ("integer", "skipfactor", 1),
]
_kdtree = make_type("accelerator", "kdtree", KDTREE)
TYPES = [
    _kdtree,
    make_alias(_kdtree, "tabreckdtree"),
    make_type("accelerator", "unsafekdtree", KDTREE),
    make_type("accelerator", "qbvh", QBVH),
    make_type("accelerator", "sqbvh", QBVH, lux_1x=True, era="1.x"),
    make_type("accelerator", "grid", [("bool", "refineimmediately", False)]),
    make_type("accelerator", "bvh", [
        ("integer", "treetype", 4), ("integer", "costsamples", 0),
        ("integer", "intersectcost", 80), ("integer", "traversalcost", 10),
        ("float", "emptybonus", 0.5)]),
    make_type("accelerator", "none"),
]

LIGHTSTRATEGIES = ("one", "all", "auto", "importance", "powerimp", "allpowerimp", "logpowerimp")
LIGHT = [
    ("string", "lightstrategy", "auto", {"choices": LIGHTSTRATEGIES, "aliases": ("strategy",),
                                         "fallback": "auto"}),
    ("integer", "shadowraycount", 1, {"check": ">=1", "check_severity": "warning"}),
]
RR = [
    ("string", "rrstrategy", "efficiency", {"choices": ("efficiency", "probability", "none")}),
    ("float", "rrcontinueprob", 0.65, {"check": ">=0,<=1", "check_severity": "warning"}),
]
ONE_ALL_AUTO = ("one", "all", "auto")

TYPES += [
    make_type("surfaceintegrator", "path", [("integer", "maxdepth", 16, {"check": ">=0"})] + RR + [
        ("bool", "includeenvironment", True)] + LIGHT + [
        ("bool", "directlightsampling", True, NEW)]),
    make_type("surfaceintegrator", "directlighting",
              [("integer", "maxdepth", 5, {"check": ">=0"})] + LIGHT),
    make_type("surfaceintegrator", "bidirectional", [
        ("integer", "eyedepth", 8), ("integer", "lightdepth", 8),
        ("float", "eyerrthreshold", 0.0), ("float", "lightrrthreshold", 0.0),
        ("string", "strategy", "auto", {"choices": ONE_ALL_AUTO}),
        ("bool", "debug", False),
        ("string", "lightstrategy", "auto", {"choices": LIGHTSTRATEGIES, **NEW}),
        ("integer", "shadowraycount", 1, NEW),
        ("string", "lightpathstrategy", "auto", {"choices": LIGHTSTRATEGIES, **NEW}),
        ("integer", "lightraycount", 1, NEW),
    ]),
    make_type("surfaceintegrator", "distributedpath", [
        ("string", "strategy", "auto", {"choices": ONE_ALL_AUTO}),
        ("integer", "directsamples", 1), ("integer", "indirectsamples", 1),
        ("bool", "directsampleall", True, {"note": "parsed, ignored by 0.8"}),
        ("bool", "directdiffuse", True, {"note": "parsed, ignored by 0.8"}),
        ("bool", "directglossy", True, {"note": "parsed, ignored by 0.8"}),
        ("bool", "indirectsampleall", False, {"note": "parsed, ignored by 0.8"}),
        ("bool", "indirectdiffuse", True, {"note": "parsed, ignored by 0.8"}),
        ("bool", "indirectglossy", True, {"note": "parsed, ignored by 0.8"}),
        ("integer", "diffusereflectdepth", 3), ("integer", "diffusereflectsamples", 1),
        ("integer", "diffuserefractdepth", 5), ("integer", "diffuserefractsamples", 1),
        ("integer", "glossyreflectdepth", 2), ("integer", "glossyreflectsamples", 1),
        ("integer", "glossyrefractdepth", 5), ("integer", "glossyrefractsamples", 1),
        ("integer", "specularreflectdepth", 2), ("integer", "specularrefractdepth", 5),
        ("bool", "diffusereflectreject", False), ("bool", "diffuserefractreject", False),
        ("bool", "glossyreflectreject", False), ("bool", "glossyrefractreject", False),
        ("float", "diffusereflectreject_threshold", 10.0),
        ("float", "diffuserefractreject_threshold", 10.0),
        ("float", "glossyreflectreject_threshold", 10.0),
        ("float", "glossyrefractreject_threshold", 10.0),
        ("string", "renderingmode", "directlighting", UNREAD),
    ]),
    make_type("surfaceintegrator", "exphotonmap", [
        ("string", "renderingmode", "directlighting", {"choices": ("directlighting", "path"),
                                                       "fallback": "path"}),
        ("integer", "directphotons", 200000), ("integer", "causticphotons", 20000),
        ("integer", "indirectphotons", 200000), ("integer", "radiancephotons", 200000),
        ("integer", "nphotonsused", 50), ("float", "maxphotondist", 0.5),
        ("integer", "maxdepth", 5), ("integer", "maxphotondepth", 10),
        ("bool", "finalgather", True), ("integer", "finalgathersamples", 32),
        ("float", "gatherangle", 10.0)] + RR + [
        ("float", "distancethreshold", None, {"note": "1.25 * maxphotondist"}),
        ("string", "photonmapsfile", "")] + LIGHT + [
        ("bool", "dbg_enabledirect", True), ("bool", "dbg_enableradiancemap", False),
        ("bool", "dbg_enableindircaustic", True), ("bool", "dbg_enableindirdiffuse", True),
        ("bool", "dbg_enableindirspecular", True),
    ]),
    make_type("surfaceintegrator", "igi", [
        ("integer", "nlights", 64), ("integer", "nsets", 4), ("integer", "maxdepth", 5),
        ("float", "mindist", 0.1)]),
    # 0.8 registers sppm with hard-coded settings; the parameters are the 1.x ones
    make_type("surfaceintegrator", "sppm", [
        ("string", "photonsampler", "halton", NEW), ("string", "lookupaccel", "hybridhashgrid", NEW),
        ("string", "pixelsampler", "hilbert", NEW), ("integer", "maxeyedepth", 16, NEW),
        ("float", "alpha", 0.7, NEW), ("float", "startradius", 2.0, NEW),
        ("integer", "maxphotondepth", 16, NEW), ("integer", "photonperpass", 1000000, NEW),
        ("bool", "includeenvironment", True, NEW), ("bool", "directlightsampling", True, NEW),
        ("bool", "storeglossy", False, NEW)]),
]

STEP = [("float", "stepsize", 1.0, {"check": ">0"})]
TYPES += [
    make_type("volumeintegrator", "emission", STEP),
    make_type("volumeintegrator", "single", STEP),
    make_type("volumeintegrator", "multi", STEP),
    make_type("volumeintegrator", "none", lux_1x=True, era="1.x"),
]

_hybrid = make_type("renderer", "hybridsampler", [
    ("string", "configfile", ""),
    ("integer", "opencl.platform.index", -1),
    ("bool", "opencl.gpu.use", True),
    ("integer", "opencl.gpu.workgroup.size", 0),
])
TYPES += [
    make_type("renderer", "sampler"),
    _hybrid,
    make_alias(_hybrid, "hybrid"),
    make_type("renderer", "hybridsppm"),
    make_type("renderer", "sppm", lux_1x=True, era="1.x"),
    # SLG renderer of LuxRender 0.8.x/1.x builds (LuxMark): options as "key = value" strings
    make_type("renderer", "slg", [("string[]", "config", None)], lux_1x=True, era="1.x"),
]
