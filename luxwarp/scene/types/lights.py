"""LightSource and AreaLightSource types (luxrender-08-scene.md §3). Fact sheet over wiki:
the colour is `L` (the wiki's `I` is not read), sky/sun gain 1 (wiki 0.005), area lights
have power 100 W and efficacy 17 lm/W, and `area` is not a LightSource type in 0.8."""

from ..registry_types import make_alias, make_type

NEW = {"lux_1x": True, "note": "a LuxRender 1.x parameter; LuxRender 0.8 ignores it"}
WIKI_I = ("color", "I", 1.0, {"unread_by_08": True,
                              "note": "the 0.8 documentation's name; LuxRender 0.8 reads \"L\""})
COMMON = [
    ("float", "gain", 1.0),
    ("float", "importance", 1.0, {"check": ">=0", "check_severity": "warning"}),
    ("integer", "nsamples", 1, {"note": "parsed but unused by LuxRender 0.8 (see shadowraycount)"}),
]
L = ("color tex", "L", 1.0)
GONIO = [
    ("string", "mapname", ""),
    ("string", "iesname", ""),
    ("bool", "flipz", False),
]
POWER_1X = [("float", "power", 0.0, NEW), ("float", "efficacy", 0.0, NEW)]
FROM_TO = [("point", "from", 0.0), ("point", "to", (0.0, 0.0, 1.0))]
SKY = [
    ("vector", "sundir", (0.0, 0.0, 1.0)),
    ("float", "turbidity", 2.0),
    ("float", "aconst", 1.0, {"aliases": "horizonbrightness"}),
    ("float", "bconst", 1.0, {"aliases": "horizonsize"}),
    ("float", "cconst", 1.0, {"aliases": "sunhalobrightness"}),
    ("float", "dconst", 1.0, {"aliases": "sunhalosize"}),
    ("float", "econst", 1.0, {"aliases": "backscattering"}),
]
SUN = [
    ("vector", "sundir", (0.0, 0.0, -1.0)),
    ("float", "turbidity", 2.0),
    ("float", "relsize", 1.0, {"check": ">=0"}),
]
INFINITE = [
    ("color", "L", 1.0),  # a plain colour: no texture for infinite lights
    ("string", "mapname", ""),
    ("string", "mapping", "", {"choices": ("", "latlong", "angular", "vcross")}),
    ("float", "gamma", 1.0),
]

_point = make_type("light", "point", COMMON + [L, ("point", "from", 0.0)] + GONIO + POWER_1X + [WIKI_I])
TYPES = [
    _point,
    make_alias(_point, "goniometric"),
    make_type("light", "spot", COMMON + [L] + FROM_TO + [
        ("float", "coneangle", 30.0), ("float", "conedeltaangle", 5.0)] + POWER_1X + [WIKI_I]),
    make_type("light", "distant", COMMON + [L] + FROM_TO + [("float", "theta", 0.0)]),
    make_type("light", "projection", COMMON + [
        L, ("float", "fov", 45.0, {"check": ">0,<180", "check_severity": "warning"}), ("string", "mapname", ""), WIKI_I]),
    make_type("light", "infinite", COMMON + INFINITE),
    make_type("light", "infinitesample", COMMON + INFINITE + [("integer", "imapmaxresolution", 500)]),
    make_type("light", "sky", COMMON + SKY),
    make_type("light", "sun", COMMON + SUN),
    # sun + sky from one parameter list; sundir defaults differ (sun's shown), give it explicitly
    make_type("light", "sunsky", COMMON + SUN + SKY[2:]),
    # Hosek-Wilkie sky of LuxRender 1.1+
    make_type("light", "sky2", COMMON + SKY[:2], lux_1x=True, era="1.x"),
    make_type("light", "sunsky2", COMMON + SUN, lux_1x=True, era="1.x"),
    # named by the 0.8 documentation, but only AreaLightSource "area" exists
    make_type("light", "area", COMMON + [L], era="doc",
              note='LuxRender 0.8 has no LightSource "area": use AreaLightSource "area" before a Shape'),
    make_type("arealight", "area", COMMON + [
        L, ("float", "power", 100.0), ("float", "efficacy", 17.0)] + GONIO),
]
