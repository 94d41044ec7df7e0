"""Camera types (luxrender-08-core.md §3; the wiki's perspective lens defaults are wrong:
lensradius 0, focaldistance 1e30, blades 0, power 3 per the fact sheet)."""

from ..registry_types import make_type

COMMON = [
    ("float", "hither", 1e-3, {"check": ">=0"}),
    ("float", "yon", 1e30, {"check": ">=0"}),
    ("float", "shutteropen", 0.0),
    ("float", "shutterclose", 1.0),
    ("string", "shutterdistribution", "uniform", {"choices": ("uniform", "gaussian")}),
    ("float", "frameaspectratio", None, {"note": "xresolution/yresolution of the full film",
                                         "check": ">0"}),
    ("float[4]", "screenwindow", None,
     {"note": "(-f, f, -1, 1) if the aspect f > 1, else (-1, 1, -1/f, 1/f)"}),
    ("string", "endtransform", "", {"note": "named coordinate system at shutter close"}),
]
LENS = [
    ("float", "lensradius", 0.0, {"check": ">=0"}),
    ("float", "focaldistance", 1e30, {"check": ">=0"}),
    ("bool", "autofocus", False),
]
DISTRIBUTIONS = ("uniform", "exponential", "inverse exponential", "gaussian", "inverse gaussian")

TYPES = [
    make_type("camera", "perspective", COMMON + LENS + [
        # out of (0, 180) LuxRender still renders (tan of the half angle): a warning
        ("float", "fov", 90.0, {"check": ">0,<180", "check_severity": "warning"}),
        ("integer", "blades", 0),  # < 3: circular lens
        ("string", "distribution", "uniform", {"choices": DISTRIBUTIONS}),
        ("integer", "power", 3),
    ]),
    # lens parameters are parsed but 0.8 implements no depth of field here
    make_type("camera", "orthographic", COMMON + LENS),
    make_type("camera", "environment", COMMON + LENS),
    make_type("camera", "realistic", COMMON + LENS + [
        ("string", "specfile", ""),
        ("float", "filmdistance", 70.0),
        ("float", "aperture_diameter", 1.0),
        ("float", "filmdiag", 35.0),
    ]),
]
