"""Film types: fleximage (luxrender-08-core.md §4.1) and its old name multiimage.

The wiki and the source disagree on reject_warmup (12 vs 64) and haltspp/halttime
(0 vs -1, both "off"); the source values are used. The pre-0.8 multiimage parameters
that old exporters still write are listed too (LuxRender 0.8 ignores them)."""

from ..registry_types import make_alias, make_type

CHANNELS = ("Y", "YA", "RGB", "RGBA")
ZBUF_NORM = ("None", "Camera Start/End clip", "Min/Max")
EXR_COMPRESSION = ("RLE (lossless)", "PIZ (lossless)", "ZIP (lossless)", "Pxr24 (lossy)", "None")
TONEMAPS = ("reinhard", "linear", "contrast", "maxwhite", "autolinear")

OLD = {"lux_1x": True, "note": "a pre-0.8 multiimage parameter; LuxRender 0.8 ignores it"}
NEW = {"lux_1x": True, "note": "a LuxRender 1.x parameter; LuxRender 0.8 ignores it"}

FLEXIMAGE = [
    ("integer", "xresolution", 800, {"check": ">=1"}),
    ("integer", "yresolution", 600, {"check": ">=1"}),
    ("float[4]", "cropwindow", (0.0, 1.0, 0.0, 1.0)),
    ("integer", "filterquality", 4),
    ("bool", "premultiplyalpha", False),
    ("string", "filename", "luxout"),
    ("bool", "write_png", True),
    ("string", "write_png_channels", "RGB", {"choices": CHANNELS}),
    ("bool", "write_png_16bit", False),
    ("bool", "write_png_gamutclamp", True, {"note": "no effect in LuxRender 0.8"}),
    ("bool", "write_png_ZBuf", False),
    ("string", "write_png_zbuf_normalizationtype", "Min/Max", {"choices": ZBUF_NORM}),
    ("bool", "write_tga", False),
    ("string", "write_tga_channels", "RGB", {"choices": ("Y", "RGB", "RGBA")}),
    ("bool", "write_tga_gamutclamp", True, {"note": "no effect in LuxRender 0.8"}),
    ("bool", "write_tga_ZBuf", False),
    ("string", "write_tga_zbuf_normalizationtype", "Min/Max", {"choices": ZBUF_NORM}),
    ("string", "write_tga_zbuf_normalization", "None",
     {"unread_by_08": True, "note": "the 0.8 documentation's name; LuxRender 0.8 reads "
                                    "\"write_tga_zbuf_normalizationtype\""}),
    ("bool", "write_exr", False),
    ("string", "write_exr_channels", "RGB", {"choices": CHANNELS}),
    ("bool", "write_exr_halftype", True),
    ("string", "write_exr_compressiontype", "PIZ (lossless)", {"choices": EXR_COMPRESSION}),
    ("bool", "write_exr_applyimaging", True),
    ("bool", "write_exr_straightcolors", False),
    ("bool", "write_exr_gamutclamp", True, {"note": "no effect in LuxRender 0.8"}),
    ("bool", "write_exr_ZBuf", False),
    ("string", "write_exr_zbuf_normalizationtype", "None", {"choices": ZBUF_NORM}),
    ("bool", "write_resume_flm", False),
    ("bool", "restart_resume_flm", False),
    ("integer", "writeinterval", 60),
    ("integer", "flmwriteinterval", None, {"note": "= writeinterval"}),
    ("integer", "displayinterval", 12),
    ("integer", "haltspp", -1, {"note": "<= 0: off"}),
    ("integer", "halttime", -1, {"note": "<= 0: off (seconds)"}),
    ("integer", "reject_warmup", 64),
    ("integer", "outlierrejection_k", 0, {"check": ">=0"}),
    ("bool", "debug", False),
    ("float[2]", "colorspace_red", (0.63, 0.34)),
    ("float[2]", "colorspace_green", (0.31, 0.595)),
    ("float[2]", "colorspace_blue", (0.155, 0.07)),
    ("float[2]", "colorspace_white", (0.314275, 0.329411)),
    ("string", "tonemapkernel", "reinhard", {"choices": TONEMAPS}),
    ("float", "reinhard_prescale", 1.0),
    ("float", "reinhard_postscale", 1.0),
    ("float", "reinhard_burn", 6.0),
    ("float", "linear_sensitivity", 50.0),
    ("float", "linear_exposure", 1.0),
    ("float", "linear_fstop", 2.8),
    ("float", "linear_gamma", 1.0),
    ("float", "contrast_ywa", 1.0),
    ("string", "ldr_clamp_method", "lum", {"choices": ("lum", "hue", "cut")}),
    ("float", "gamma", 2.2),
    ("string", "cameraresponse", ""),
    # LuxRender 1.x
    ("bool", "write_flm_direct", False, NEW),
    ("integer", "tilecount", 0, NEW),
    # pre-0.8 multiimage
    ("string", "tonemapper", "reinhard", OLD),
    ("string", "hdr_filename", "", OLD),
    ("string", "ldr_filename", "", OLD),
    ("string", "igi_filename", "", OLD),
    ("integer", "hdr_writeinterval", 120, OLD),
    ("integer", "ldr_writeinterval", 120, OLD),
    ("integer", "igi_writeinterval", 120, OLD),
    ("integer", "ldr_displayinterval", 12, OLD),
    ("float", "dither", 0.0, OLD),
    ("float", "bloomwidth", 0.0, OLD),
    ("float", "bloomradius", 0.0, OLD),
]

_flex = make_type("film", "fleximage", FLEXIMAGE)
TYPES = [
    _flex,
    make_alias(_flex, "multiimage",
               note="the pre-0.8 name of fleximage, still accepted by LuxRender 0.8"),
]
