"""Texture types and the classes each may be declared as (luxrender-08-scene.md §2).
"same" slots take the class of the declaring texture (mix "tex1" of a colour mix is a
colour). Fact sheet over wiki: checkerboard and dots are float only, aamode "none",
udelta/vdelta 0, imagemap wrap "repeat" and gamma 1, blender_marble noisetype soft_noise."""

from ..registry_types import make_type

F, C, FR = "float", "color", "fresnel"
NEW = {"lux_1x": True, "note": "a LuxRender 1.x parameter; LuxRender 0.8 ignores it"}
MAP2D = [
    ("string", "mapping", "uv", {"choices": ("uv", "spherical", "cylindrical", "planar"),
                                 "fallback": "uv"}),
    ("float", "uscale", 1.0), ("float", "vscale", 1.0),
    ("float", "udelta", 0.0), ("float", "vdelta", 0.0),
    ("vector", "v1", (1.0, 0.0, 0.0)), ("vector", "v2", (0.0, 1.0, 0.0)),
]
MAP3D = [
    ("string", "coordinates", "global",
     {"choices": ("global", "local", "uv", "globalnormal", "localnormal"), "fallback": "global"}),
    ("vector", "translate", 0.0), ("vector", "rotate", 0.0), ("vector", "scale", 1.0),
]
NOISE = [("integer", "octaves", 8), ("float", "roughness", 0.5)]
BASES = ("blender_original", "original_perlin", "improved_perlin", "voronoi_f1", "voronoi_f2",
         "voronoi_f3", "voronoi_f4", "voronoi_f2f1", "voronoi_crackle", "cell_noise")
B_COMMON = MAP3D + [("float tex", "tex1", 0.0), ("float tex", "tex2", 1.0),
                    ("float", "bright", 1.0), ("float", "contrast", 1.0)]
NOISETYPE = ("string", "noisetype", "soft_noise", {"choices": ("soft_noise", "hard_noise")})
NOISEBASIS = ("string", "noisebasis", "blender_original", {"choices": BASES})
NOISEBASIS2 = ("string", "noisebasis2", "sin", {"choices": ("sin", "saw", "tri")})
NOISESIZE = ("float", "noisesize", 0.25)
NOISEDEPTH = ("integer", "noisedepth", 2)
TURB = ("float", "turbulence", 5.0)
IMAGEMAP = [
    ("string", "filename", "", {"note": "required"}),
    ("float", "gamma", 1.0), ("float", "gain", 1.0),
    ("string", "wrap", "repeat", {"choices": ("repeat", "black", "white", "clamp"), "fallback": "repeat"}),
    ("string", "filtertype", "bilinear",
     {"choices": ("bilinear", "nearest", "mipmap_trilinear", "mipmap_ewa"), "fallback": "bilinear"}),
    ("float", "maxanisotropy", 8.0),
    ("integer", "discardmipmaps", 0),
    ("string", "channel", "mean", {"choices": ("mean", "colored_mean", "red", "green", "blue", "alpha"),
                                   "fallback": "mean", "note": "float imagemaps only"}),
    ("bool", "trilinear", False, {"unread_by_08": True,
                                  "note": "in the 0.8 documentation only; use \"filtertype\""}),
] + MAP2D
BRICKBONDS = ("running", "stacked", "flemish", "english", "herringbone", "basket", "chain link")


def tex(name, classes, rows=(), **kw):
    return make_type("texture", name, rows, texture_classes=tuple(classes), **kw)


def blender(name, rows):
    return tex(name, (F,), B_COMMON + rows)


TYPES = [
    tex("constant", (F, C, FR), [("same", "value", 1.0)]),
    tex("scale", (F, C), [("same tex", "tex1", 1.0), ("same tex", "tex2", 1.0)]),
    tex("mix", (F, C), [("same tex", "tex1", 0.0), ("same tex", "tex2", 1.0),
                        ("float tex", "amount", 0.5)]),
    tex("bilerp", (F, C), [("same", "v00", 0.0), ("same", "v01", 1.0), ("same", "v10", 0.0),
                           ("same", "v11", 1.0)] + MAP2D),
    tex("checkerboard", (F,), [
        ("integer", "dimension", 2, {"check": ">=2,<=3"}),
        ("float tex", "tex1", 1.0), ("float tex", "tex2", 0.0),
        ("string", "aamode", "none", {"choices": ("none", "closedform", "supersample")}),
    ] + MAP2D + MAP3D),
    tex("dots", (F,), [("float tex", "inside", 1.0), ("float tex", "outside", 0.0)] + MAP2D),
    tex("fbm", (F,), NOISE + MAP3D),
    tex("wrinkled", (F,), NOISE + MAP3D),
    tex("windy", (F,), MAP3D),
    # marble has both a float "scale" (noise input) and the 3D "vector scale"
    tex("marble", (C,), NOISE + [("float", "scale", 1.0), ("float", "variation", 0.2)] + MAP3D),
    tex("brick", (F, C), [
        ("same tex", "bricktex", 1.0), ("same tex", "mortartex", 0.2), ("same tex", "brickmodtex", 1.0),
        ("float", "brickwidth", 0.3), ("float", "brickheight", 0.1), ("float", "brickdepth", 0.15),
        ("float", "mortarsize", 0.01), ("float", "brickrun", 0.5), ("float", "brickbevel", 0.0),
        ("string", "brickbond", "running", {"choices": BRICKBONDS, "fallback": "running"}),
    ] + MAP3D),
    tex("band", (F, C), [("float[]", "offsets", None, {"note": "ascending, required"}),
                         ("same tex", "tex", 0.0, {"numbered": True}),
                         ("float tex", "amount", 0.0)]),
    tex("multimix", (F, C), [("float[]", "weights", None),
                             ("same tex", "tex", 0.0, {"numbered": True})]),
    tex("imagemap", (F, C), IMAGEMAP),
    tex("uv", (C,), MAP2D),
    tex("uvmask", (F,), [("float tex", "innertex", 1.0), ("float tex", "outertex", 0.0)] + MAP2D),
    tex("harlequin", (C,)),
    tex("blackbody", (C,), [("float", "temperature", 6500.0, {"check": ">0"})]),
    tex("gaussian", (C,), [("float", "wavelength", 550.0), ("float", "width", 50.0),
                           ("float", "energy", 1.0)]),
    tex("equalenergy", (C,), [("float", "energy", 1.0)]),
    tex("frequency", (C,), [("float", "freq", 0.03), ("float", "phase", 0.5), ("float", "energy", 1.0)]),
    tex("regulardata", (C,), [("float", "start", 380.0), ("float", "end", 720.0),
                              ("float[]", "data", None)]),
    tex("irregulardata", (C,), [("float[]", "wavelengths", None), ("float[]", "data", None)]),
    tex("tabulateddata", (C,), [("string", "filename", "")]),
    tex("lampspectrum", (C,), [("string", "name", "Incandescent2")]),
    # fresnel class
    tex("cauchy", (FR,), [("float", "cauchyb", 0.0), ("float", "index", -1.0),
                          ("float", "cauchya", None, {"note": "from index (or 1.5) if absent"})]),
    tex("sellmeier", (FR,), [("float", "A", 1.0), ("float[]", "B", None), ("float[]", "C", None)]),
    tex("preset", (FR,), [("string", "name", "", {"note": "a built-in metal; \"\" = aluminium"})]),
    tex("sopra", (FR,), [("string", "filename", "")]),
    tex("luxpop", (FR,), [("string", "filename", "")]),
    # blender procedurals (float)
    blender("blender_blend", [
        ("string", "type", "lin", {"choices": ("lin", "quad", "ease", "diag", "sphere", "halo", "radial")}),
        ("bool", "flipxy", False)]),
    blender("blender_clouds", [("string", "type", "default", {"choices": ("default", "color")}),
                               NOISETYPE, NOISEBASIS, NOISESIZE, NOISEDEPTH]),
    blender("blender_distortednoise", [("string", "type", "blender_original", {"choices": BASES}),
                                       NOISEBASIS, NOISESIZE, ("float", "distamount", 1.0),
                                       ("float", "nabla", 0.025)]),
    blender("blender_magic", [NOISEDEPTH, TURB]),
    blender("blender_marble", [("string", "type", "soft", {"choices": ("soft", "sharp", "sharper")}),
                               NOISETYPE, NOISEBASIS, NOISEBASIS2, NOISESIZE, NOISEDEPTH, TURB]),
    blender("blender_musgrave", [
        ("string", "type", "multifractal", {"choices": ("multifractal", "ridged_multifractal",
                                                        "hybrid_multifractal", "hetero_terrain", "fbm")}),
        NOISEBASIS, ("float", "h", 1.0), ("float", "lacu", 2.0), ("float", "octs", 2.0),
        ("float", "gain", 1.0), ("float", "offset", 1.0), NOISESIZE, ("float", "outscale", 1.0)]),
    blender("blender_noise", [NOISEDEPTH]),
    blender("blender_stucci", [("string", "type", "plastic", {"choices": ("plastic", "wall_in", "wall_out")}),
                               NOISETYPE, NOISEBASIS, NOISESIZE, TURB]),
    blender("blender_voronoi", [
        ("string", "distmetric", "actual_distance",
         {"choices": ("actual_distance", "distance_squared", "manhattan", "chebychev",
                      "minkovsky_half", "minkovsky_four", "minkovsky")}),
        ("integer", "coltype", 0), ("float", "minkovsky_exp", 2.5), ("float", "outscale", 1.0),
        NOISESIZE, ("float", "nabla", 0.025),
        ("float", "w1", 1.0), ("float", "w2", 0.0), ("float", "w3", 0.0), ("float", "w4", 0.0)]),
    blender("blender_wood", [("string", "type", "bands",
                              {"choices": ("bands", "rings", "bandnoise", "ringnoise")}),
                             NOISETYPE, NOISEBASIS, NOISEBASIS2, NOISESIZE, TURB]),
]

# LuxRender 1.x textures found in real files (defaults from 1.x)
X = {"lux_1x": True, "era": "1.x"}
TYPES += [
    # textures/fresnelcolor.cpp reads "color"; LuxBlend-era exporters write "Kr"
    tex("fresnelcolor", (FR,), [("color tex", "color", 0.5, {"aliases": ("Kr",)})], **X),
    tex("fresnelname", (FR,), [("string", "name", "aluminium"), ("string", "filename", "")], **X),
    tex("add", (F, C), [("same tex", "tex1", 1.0), ("same tex", "tex2", 1.0)], **X),
    tex("subtract", (F, C), [("same tex", "tex1", 1.0), ("same tex", "tex2", 1.0)], **X),
    tex("colordepth", (C,), [("float", "depth", 1.0), ("color tex", "Kt", 0.0)], **X),
    tex("normalmap", (F,), IMAGEMAP, **X),
]
