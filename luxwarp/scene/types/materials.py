"""Material types (luxrender-08-scene.md §1). Fact sheet over wiki (§8.1): matte Kd 0.9,
glossy/glossytranslucent Kd = Ks = 1, backface_Ks 0 and backface roughness 0, metal reads
`filename` (alias `name`) and metal/shinymetal roughness is 0.1, scatter `g` is a colour,
velvet Kd 0.3. LuxRender 1.x and pre-0.8 materials found in real files are listed too."""

from ..registry_types import make_alias, make_type

NEW = {"lux_1x": True, "note": "a LuxRender 1.x parameter; LuxRender 0.8 ignores it"}
COMMON = [
    ("float tex", "bumpmap", None, {"texture_only": True,
                                    "note": "a float texture; a plain float is ignored by 0.8"}),
    ("float", "bumpmapsampledistance", 0.001),
    ("bool", "compo_visible_material", True),
    ("bool", "compo_visible_emission", True),
    ("bool", "compo_visible_indirect_material", True),
    ("bool", "compo_visible_indirect_emission", True),
    ("bool", "compo_override_alpha", False),
    ("float", "compo_override_alpha_value", 0.0),
    ("bool", "compo_use_key", False, {"note": "accepted but unused by LuxRender 0.8"}),
    ("color", "compo_key_color", 0.0, {"note": "accepted but unused by LuxRender 0.8"}),
    ("float tex", "normalmap", None, {"texture_only": True, **NEW}),
]
ROUGH = [("float tex", "uroughness", 0.1), ("float tex", "vroughness", 0.1)]
# pre-0.8 exporters write one "roughness"; LuxRender 0.8 reads only u/vroughness
OLD_ROUGH = [("float tex", "roughness", None, {
    "lux_1x": True, "unread_by_08": True,
    "note": "a pre-0.8 parameter; LuxRender 0.8 reads \"uroughness\" and \"vroughness\""})]
COATING = [
    ("color tex", "Kd", 1.0), ("color tex", "Ks", 1.0), ("color tex", "Ka", 0.0),
    ("float tex", "d", 0.0), ("float tex", "index", 0.0)] + ROUGH
FILM = [("float tex", "film", 0.0), ("float tex", "filmindex", 1.5)]
CARPAINT_NAMES = ("", "ford f8", "polaris silber", "opel titan", "bmw339", "2k acrylack",
                  "white", "blue", "blue matte")
METALS = ("amorphous carbon", "silver", "gold", "copper", "aluminium")


def mat(name, rows=(), common=True, **kw):
    return make_type("material", name, list(rows) + (COMMON if common else []), **kw)


_glossy_lossy = mat("glossy_lossy", COATING + OLD_ROUGH)
TYPES = [
    mat("matte", [("color tex", "Kd", 0.9), ("float tex", "sigma", 0.0)]),
    mat("mattetranslucent", [
        ("color tex", "Kr", 1.0), ("color tex", "Kt", 1.0), ("float tex", "sigma", 0.0),
        ("bool", "energyconserving", False)]),
    mat("glossy", COATING + [
        ("bool", "multibounce", False),
        ("float tex", "sigma", 0.0, NEW), ("bool", "separable", True, NEW)]),
    _glossy_lossy,
    make_alias(_glossy_lossy, "substrate"),
    make_alias(_glossy_lossy, "plastic"),
    mat("glossytranslucent", COATING + [
        ("color tex", "Kt", 1.0), ("bool", "multibounce", False),
        ("bool", "onesided", True),
        ("color tex", "backface_Ks", 0.0), ("color tex", "backface_Ka", 0.0),
        ("float tex", "backface_d", 0.0), ("float tex", "backface_index", 0.0),
        ("float tex", "backface_uroughness", 0.0), ("float tex", "backface_vroughness", 0.0),
        ("bool", "backface_multibounce", False)]),
    mat("metal", [
        # a file name, else a built-in metal name; "" and unknown names give aluminium
        ("string", "filename", "", {"aliases": ("name",), "note": "\"\" = aluminium; built-ins: "
                                    + ", ".join(METALS)})] + ROUGH + OLD_ROUGH),
    mat("shinymetal", [("color tex", "Ks", 1.0), ("color tex", "Kr", 1.0)] + ROUGH + FILM + OLD_ROUGH),
    mat("mirror", [("color tex", "Kr", 1.0)] + FILM),
    mat("glass", [
        ("color tex", "Kr", 1.0), ("color tex", "Kt", 1.0), ("float tex", "index", 1.5),
        ("float tex", "cauchyb", 0.0)] + FILM + [("bool", "architectural", False)]),
    mat("glass2", [("bool", "architectural", False), ("bool", "dispersion", False)]),
    mat("roughglass", [
        ("color tex", "Kr", 1.0), ("color tex", "Kt", 1.0),
        # 0.001 is clamped up to 0.006 by LuxRender 0.8
        ("float tex", "uroughness", 0.001), ("float tex", "vroughness", 0.001),
        ("float tex", "index", 1.5), ("float tex", "cauchyb", 0.0)]),
    mat("carpaint", [
        ("string", "name", "", {"choices": CARPAINT_NAMES,
                                "note": "a preset replaces Kd, Ks1-3, R1-3, M1-3"}),
        # "ford f8" values
        ("color tex", "Kd", (0.0012, 0.0015, 0.0018)),
        ("color tex", "Ks1", (0.0049, 0.0076, 0.0120)),
        ("color tex", "Ks2", (0.0100, 0.0130, 0.0180)),
        ("color tex", "Ks3", (0.0070, 0.0065, 0.0077)),
        ("float tex", "R1", 0.15), ("float tex", "R2", 0.087), ("float tex", "R3", 0.90),
        ("float tex", "M1", 0.32), ("float tex", "M2", 0.11), ("float tex", "M3", 0.013),
        ("color tex", "Ka", 0.0), ("float tex", "d", 0.0)]),
    mat("velvet", [
        ("color tex", "Kd", 0.3), ("float tex", "p1", -2.0), ("float tex", "p2", 20.0),
        ("float tex", "p3", 2.0), ("float tex", "thickness", 0.1)]),
    mat("scatter", [("color tex", "Kd", 0.9), ("color tex", "g", 0.0)]),
    mat("mix", [
        ("string", "namedmaterial1", "", {"note": "required: a named material"}),
        ("string", "namedmaterial2", "", {"note": "required: a named material"}),
        ("float tex", "amount", 0.5)]),
    mat("null", common=False),
]

# LuxRender 1.x materials seen in real files or common exporters (defaults read from the 1.x
# sources where available; glossycoating's are those of glossy)
X = {"lux_1x": True, "era": "1.x"}
TYPES += [
    # materials/metal2.cpp: a constant fresnel index 5 when absent
    mat("metal2", [("fresnel tex", "fresnel", 5.0, {"note": "a fresnel texture or an index"})]
        + ROUGH, **X),
    mat("glossycoating", [
        ("string", "basematerial", "", {"note": "a named material"}),
        ("color tex", "Ks", 1.0), ("color tex", "Ka", 0.0), ("float tex", "d", 0.0),
        ("float tex", "index", 0.0)] + ROUGH + [("bool", "multibounce", False)], **X),
    mat("doubleside", [
        ("string", "frontnamedmaterial", ""), ("string", "backnamedmaterial", ""),
        ("bool", "alwaysfront", True)], **X),
    mat("layered", [("string", f"namedmaterial{i}", "") for i in range(1, 5)]
        + [("float tex", f"opacity{i}", 1.0) for i in range(1, 5)], **X),
    mat("cloth", [
        ("string", "presetname", "denim", {"choices": (
            "denim", "silk_charmeuse", "cotton_twill", "wool_gabardine", "polyester_lining_cloth",
            "silk_shantung"), "fallback": "denim"}),
        ("color tex", "warp_Kd", 0.0), ("color tex", "warp_Ks", 0.0),
        ("color tex", "weft_Kd", 0.0), ("color tex", "weft_Ks", 0.0),
        ("float", "repeat_u", 100.0), ("float", "repeat_v", 100.0)], **X),
]
# measured BRDFs of LuxRender 0.1-0.5 (pbrt-v1 heritage), gone in 0.8
OLD = {"lux_1x": True, "era": "pre-0.8"}
TYPES += [mat(n, **OLD) for n in ("clay", "felt", "primer", "skin", "bluepaint", "brushedmetal")]
