"""What luxwarp renders of each registry type and parameter: the one place to flip.

Everything not listed here is SUPPORTED. A later issue that implements, say, glass
removes "glass" from SUBSTITUTED_TYPES (and adds UNSUPPORTED_PARAMS for whatever of it
is still missing). `registry` applies these tables to the TypeSpecs/ParamSpecs at import;
`registry.validate` turns them into warnings.
"""

from __future__ import annotations

from .registry_types import NOT_APPLICABLE, SUBSTITUTED, UNSUPPORTED

_MATERIALS_LATER = "until the materials issue"
_LIGHTS_LATER = "until the lights issue"

# (category, type) -> (substitute, note): accepted, rendered with the substitute (warns once)
SUBSTITUTED_TYPES = {
    ("sampler", "metropolis"): ("random", "until the Metropolis sampler issue"),
    ("sampler", "erpt"): ("random", "until the Metropolis sampler issue"),
    ("surfaceintegrator", "bidirectional"): ("path", "until the bidirectional integrator issue"),
    ("surfaceintegrator", "distributedpath"): ("path", "until its own issue"),
    ("surfaceintegrator", "exphotonmap"): ("path", "until its own issue"),
    ("surfaceintegrator", "igi"): ("path", "until its own issue"),
    ("surfaceintegrator", "sppm"): ("path", "until its own issue"),
    ("volumeintegrator", "emission"): ("none", "participating media and volume regions are "
                                               "ignored until the volumes issue"),
    ("volumeintegrator", "single"): ("none", "participating media and volume regions are "
                                             "ignored until the volumes issue"),
    ("volumeintegrator", "multi"): ("none", "participating media and volume regions are "
                                            "ignored until the volumes issue"),
    ("renderer", "hybridsampler"): ("sampler", "luxwarp has one renderer (its own GPU/CPU kernels)"),
    ("renderer", "hybrid"): ("sampler", "luxwarp has one renderer (its own GPU/CPU kernels)"),
    ("renderer", "hybridsppm"): ("sampler", "luxwarp has one renderer (its own GPU/CPU kernels)"),
    ("renderer", "sppm"): ("sampler", "luxwarp has one renderer (its own GPU/CPU kernels)"),
    ("renderer", "slg"): ("sampler", "luxwarp has one renderer (its own GPU/CPU kernels)"),
    ("light", "goniometric"): ("point", "the goniometric profile is ignored " + _LIGHTS_LATER),
    ("light", "projection"): ("spot", _LIGHTS_LATER),
    ("light", "infinitesample"): ("infinite", "constant colour L, no map, " + _LIGHTS_LATER),
    ("light", "sky"): ("infinite", _LIGHTS_LATER),
    ("light", "sun"): ("distant", _LIGHTS_LATER),
    ("light", "sunsky"): ("distant + infinite", _LIGHTS_LATER),
}
_MATTE_TOO = ("mattetranslucent", "glossy", "glossy_lossy", "substrate", "plastic",
              "glossytranslucent", "metal", "shinymetal", "mirror", "glass", "glass2", "roughglass",
              "carpaint", "velvet", "scatter", "mix", "metal2", "glossycoating", "doubleside",
              "layered", "cloth", "clay", "felt", "primer", "skin", "bluepaint", "brushedmetal")
for _name in _MATTE_TOO:
    SUBSTITUTED_TYPES[("material", _name)] = ("matte", _MATERIALS_LATER)
_TEXTURES_DONE = ("constant", "blackbody")
_TEXTURES_LATER = "rendered as a neutral grey or its constant value until the textures issue"

# (category, type) -> note: accepted into the description, not rendered (warns once)
UNSUPPORTED_TYPES = {
    ("light", "area"): "skipped",  # (its TypeSpec note says what to write instead)
    # luxwarp.render.lights builds sun/sky/sunsky stand-ins but not these two 1.x names (yet)
    ("light", "sky2"): "no light is added " + _LIGHTS_LATER,
    ("light", "sunsky2"): "no light is added " + _LIGHTS_LATER,
    ("volume", "homogeneous"): "volume regions are ignored until the volumes issue",
    ("volume", "homogenous"): "volume regions are ignored until the volumes issue",
    ("volume", "exponential"): "volume regions are ignored until the volumes issue",
    ("volume", "volumegrid"): "volume regions are ignored until the volumes issue",
    ("volume", "cloud"): "volume regions are ignored until the volumes issue",
    ("medium", "clear"): "media are ignored until the volumes issue",
    ("medium", "homogeneous"): "media are ignored until the volumes issue",
    ("medium", "heterogeneous"): "media are ignored until the volumes issue",
}

# (category, type) -> (note, warning key): supported, but rendered in a way the user should
# know of (warns once). The key is the one the renderer's own warning uses (camera.py,
# geometry/shapes.py), so that a render sharing the Diagnostics says it once.
NOTED_TYPES = {
    ("camera", "realistic"): ("LuxRender 0.8's realistic camera is not functional (every camera ray is "
                              "rejected): luxwarp renders it black as 0.8 does; use \"perspective\"", None),
    # PLANE_HALF_SIZE of luxwarp.geometry.shapes (tests/scene/test_registry_support.py checks it)
    ("shape", "plane"): ("not a LuxRender 0.8 shape (written by the yet-another-tracer and skolz-cg "
                         "exporters): rendered as a square of half-size 10000", ("plane",)),
    ("shape", "box"): ("not a LuxRender shape (written by the skolz-cg exporter): accepted as an "
                       "axis-aligned box of width x height x depth centred at the origin", None),
    ("shape", "torus"): ("rendered as a fine triangle mesh", ("torus",)),
}

# (category, type or "*", param) -> (status, note); "*" = every type of the category
PARAM_STATUS = {
    ("light", "point", "mapname"): (UNSUPPORTED, "goniometric profiles come with the lights issue"),
    ("light", "point", "iesname"): (UNSUPPORTED, "IES profiles come with the lights issue"),
    ("light", "point", "flipz"): (UNSUPPORTED, "IES profiles come with the lights issue"),
    ("light", "*", "power"): (UNSUPPORTED, "the 1.x power normalisation of point/spot lights"),
    ("light", "*", "efficacy"): (UNSUPPORTED, "the 1.x power normalisation of point/spot lights"),
    ("light", "infinite", "mapname"): (UNSUPPORTED, "environment maps come with the lights issue: "
                                                    "the constant colour L is used"),
    ("light", "infinite", "mapping"): (UNSUPPORTED, "environment maps come with the lights issue"),
    ("light", "infinite", "gamma"): (UNSUPPORTED, "environment maps come with the lights issue"),
    ("arealight", "area", "mapname"): (UNSUPPORTED, "goniometric area lights come with the lights issue"),
    ("arealight", "area", "iesname"): (UNSUPPORTED, "IES area lights come with the lights issue"),
    ("arealight", "area", "flipz"): (UNSUPPORTED, "IES area lights come with the lights issue"),
    ("material", "matte", "bumpmap"): (UNSUPPORTED, "bump mapping comes with the materials issue"),
    ("material", "matte", "normalmap"): (UNSUPPORTED, "normal maps (LuxRender 1.x) are not supported"),
    ("camera", "environment", "lensradius"): (NOT_APPLICABLE, "the environment camera has no lens"),
    ("camera", "environment", "focaldistance"): (NOT_APPLICABLE, "the environment camera has no lens"),
    ("camera", "environment", "autofocus"): (NOT_APPLICABLE, "the environment camera has no lens"),
    ("camera", "orthographic", "lensradius"): (NOT_APPLICABLE, "LuxRender 0.8 has no depth of field "
                                                               "for the orthographic camera"),
    ("camera", "orthographic", "focaldistance"): (NOT_APPLICABLE, "LuxRender 0.8 has no depth of field "
                                                                  "for the orthographic camera"),
    ("camera", "orthographic", "autofocus"): (NOT_APPLICABLE, "LuxRender 0.8 has no depth of field "
                                                              "for the orthographic camera"),
    ("shape", "*", "tritype"): (NOT_APPLICABLE, "luxwarp uses one watertight triangle test"),
    ("shape", "*", "quadtype"): (NOT_APPLICABLE, "quads are split into triangles"),
    ("shape", "*", "acceltype"): (NOT_APPLICABLE, "all geometry goes into luxwarp's BVH"),
    ("shape", "*", "generatetangents"): (UNSUPPORTED, "normal maps (LuxRender 1.x) are not supported"),
    ("surfaceintegrator", "path", "directlightsampling"): (UNSUPPORTED, "LuxRender 1.x switch; "
                                                                        "direct light is always sampled"),
    ("sampler", "*", "noiseaware"): (UNSUPPORTED, "LuxRender 1.x noise-aware sampling"),
    ("film", "fleximage", "write_flm_direct"): (UNSUPPORTED, "a LuxRender 1.x option"),
    ("film", "fleximage", "tilecount"): (UNSUPPORTED, "a LuxRender 1.x option"),
}
_ACCEL_NOTE = "all accelerators map to luxwarp's BVH"

# (category, type or "*", param) -> {value: substitute}: accepted choices luxwarp replaces
CHOICE_SUBSTITUTES = {
    ("surfaceintegrator", "*", "lightstrategy"): {
        v: "auto" for v in ("importance", "powerimp", "allpowerimp", "logpowerimp")},
}


def type_status(category: str, name: str):
    """(status, substitute, note) for a type, or None when it is supported."""
    if (category, name) in SUBSTITUTED_TYPES:
        substitute, note = SUBSTITUTED_TYPES[(category, name)]
        return SUBSTITUTED, substitute, note
    if category == "texture" and name not in _TEXTURES_DONE:
        return SUBSTITUTED, "constant", _TEXTURES_LATER
    if (category, name) in UNSUPPORTED_TYPES:
        return UNSUPPORTED, None, UNSUPPORTED_TYPES[(category, name)]
    return None


def type_warning(category: str, name: str):
    """(note, warning key or None) for a supported type that warns, or None."""
    return NOTED_TYPES.get((category, name))


def param_status(category: str, type_name: str, param: str):
    """(status, note) for a parameter, or None when it is supported."""
    if category == "accelerator":
        return NOT_APPLICABLE, _ACCEL_NOTE
    return PARAM_STATUS.get((category, type_name, param)) or PARAM_STATUS.get((category, "*", param))


def choice_substitute(category: str, type_name: str, param: str, value: str):
    """What luxwarp uses instead of an accepted string value, or None."""
    table = CHOICE_SUBSTITUTES.get((category, type_name, param)) or \
        CHOICE_SUBSTITUTES.get((category, "*", param)) or {}
    return table.get(value)
