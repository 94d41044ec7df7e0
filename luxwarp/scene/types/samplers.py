"""Samplers, pixel samplers (the values of a sampler's "pixelsampler") and pixel filters
(luxrender-08-core.md §5, §4.4). erpt's chainlength is 100 in the source (wiki: 2000)."""

from ..registry_types import make_alias, make_type

PIXELSAMPLERS = ("hilbert", "linear", "vegas", "lowdiscrepancy", "tile", "grid", "random")
NEW = {"lux_1x": True, "note": "a LuxRender 1.x parameter; LuxRender 0.8 ignores it"}

PIXEL = [
    ("integer", "pixelsamples", 4, {"check": ">=1", "check_severity": "warning"}),
    # unknown names (and "random") make LuxRender 0.8 visit pixels linearly
    ("string", "pixelsampler", "vegas", {"choices": PIXELSAMPLERS, "fallback": "linear"}),
    ("bool", "noiseaware", False, NEW),
]
DEPRECATED_XY = [
    ("integer", "xsamples", 2, {"note": "deprecated: pixelsamples = xsamples * ysamples"}),
    ("integer", "ysamples", 2, {"note": "deprecated: pixelsamples = xsamples * ysamples"}),
]

_tile = make_type("pixelsampler", "tile")
_linear = make_type("pixelsampler", "linear")

TYPES = [
    make_type("sampler", "random", PIXEL + DEPRECATED_XY),
    make_type("sampler", "lowdiscrepancy", PIXEL),  # pixelsamples rounded up to a power of 2
    make_type("sampler", "metropolis", [
        ("integer", "maxconsecrejects", 512, {"check": ">=0"}),
        ("float", "largemutationprob", 0.4, {"check": ">=0,<=1"}),
        ("float", "mutationrange", None, {"note": "(w + h)/32 of the sample extent, in pixels"}),
        ("bool", "usevariance", False),
        ("bool", "usecooldown", True, NEW),
        ("bool", "noiseaware", False, NEW),
    ]),
    make_type("sampler", "erpt", PIXEL + [
        ("integer", "chainlength", 100, {"check": ">=1"}),
        ("float", "mutationrange", None, {"note": "(w + h)/50 of the sample extent, in pixels"}),
        ("string", "basesampler", "random", {"choices": ("random", "lowdiscrepancy")}),
        ("integer", "initsamples", 100000,
         {"unread_by_08": True, "note": "in the 0.8 documentation only; the 0.8 source does not read it"}),
    ]),
    make_type("pixelsampler", "hilbert"),
    _linear,
    make_type("pixelsampler", "vegas"),
    make_type("pixelsampler", "lowdiscrepancy"),
    _tile,
    make_alias(_tile, "grid"),
    make_alias(_linear, "random",
               note="LuxRender 0.8 has no random pixel sampler: it falls back to linear"),
]

WIDTH = {"check": ">0"}


def _widths(w):
    return [("float", "xwidth", w, WIDTH), ("float", "ywidth", w, WIDTH)]


TYPES += [
    make_type("filter", "box", _widths(0.5)),
    make_type("filter", "triangle", _widths(2.0)),
    make_type("filter", "gaussian", _widths(2.0) + [("float", "alpha", 2.0)]),
    make_type("filter", "mitchell", _widths(2.0) + [
        ("float", "B", 1.0 / 3.0), ("float", "C", 1.0 / 3.0), ("bool", "supersample", False)]),
    make_type("filter", "sinc", _widths(4.0) + [("float", "tau", 3.0)]),
    # LuxRender 1.x (filters/blackmanharris.cpp): half-widths 4
    make_type("filter", "blackmanharris", _widths(4.0), lux_1x=True, era="1.x"),
]
