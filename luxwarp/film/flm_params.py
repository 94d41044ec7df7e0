"""Film settings <-> FLM parameters (Appendix B ids). Settings and light-group
controls in, the 53 film + 7 per-group FlmParams of a 0.8 resume file out; and
back: the tone-mapping / colour-space / CRF values a loaded FLM overrides.
"""

from __future__ import annotations

from .flm import (CLAMP_CODES, FILM_PARAM_IDS, GROUP_PARAM_IDS, GUI_DEFAULTS, PARAM_FLOAT,
                  PARAM_STRING, STRING_IDS, TONEMAPPER_CODES, FlmParam)

# id -> film setting name (scalars)
_SCALAR = {1: "reinhard_prescale", 2: "reinhard_postscale", 3: "reinhard_burn",
           4: "linear_sensitivity", 5: "linear_exposure", 6: "linear_fstop", 7: "linear_gamma",
           8: "contrast_ywa", 17: "gamma"}
# id -> (colorspace setting, component)
_CHROMA = {9: ("colorspace_white", 0), 10: ("colorspace_white", 1), 11: ("colorspace_red", 0),
           12: ("colorspace_red", 1), 13: ("colorspace_green", 0), 14: ("colorspace_green", 1),
           15: ("colorspace_blue", 0), 16: ("colorspace_blue", 1)}


def film_params(values: dict, groups: list, gui: dict | None = None) -> list:
    """values: FilmSettings.values; groups: list of dicts (name, enable, scale, rgb_scale,
    temperature); gui: id -> value for the GUI-only controls (kept from a loaded file)."""
    gui = {**GUI_DEFAULTS, **(gui or {})}
    out = []
    for pid in FILM_PARAM_IDS:
        if pid in STRING_IDS:
            out.append(FlmParam(PARAM_STRING, pid, 0, values.get("cameraresponse", "") or ""))
        else:
            out.append(FlmParam(PARAM_FLOAT, pid, 0, float(_film_value(pid, values, gui))))
    for index, g in enumerate(groups):
        rgb = g.get("rgb_scale", (1.0, 1.0, 1.0))
        vals = {53: g.get("scale", 1.0), 51: 1.0 if g.get("enable", True) else 0.0, 54: rgb[0],
                56: rgb[1], 55: rgb[2], 57: g.get("temperature", 0.0)}
        for pid in GROUP_PARAM_IDS:
            if pid == 52:
                out.append(FlmParam(PARAM_STRING, pid, index, g.get("name", f"lightgroup #{index + 1}")))
            else:
                out.append(FlmParam(PARAM_FLOAT, pid, index, float(vals[pid])))
    return out


def _film_value(pid, values, gui):
    if pid == 0:
        return TONEMAPPER_CODES.index(values["tonemapkernel"])
    if pid == 64:
        return CLAMP_CODES.index(values["ldr_clamp_method"])
    if pid in _SCALAR:
        return values[_SCALAR[pid]]
    if pid in _CHROMA:
        name, k = _CHROMA[pid]
        return values[name][k]
    if pid == 62:
        return 1.0 if values.get("cameraresponse") else 0.0
    return gui.get(pid, 0.0)


def apply_film_params(params: list, values: dict, groups: list) -> dict:
    """Override `values` (in place) and the group dicts from loaded FlmParams;
    returns the GUI-only id -> value pairs to keep."""
    gui = {}
    crf_enabled = None
    for p in params:
        if p.index and p.id not in GROUP_PARAM_IDS:
            continue
        if p.id == 0 and 0 <= int(p.value) < len(TONEMAPPER_CODES):
            values["tonemapkernel"] = TONEMAPPER_CODES[int(p.value)]
        elif p.id == 64 and 0 <= int(p.value) < len(CLAMP_CODES):
            values["ldr_clamp_method"] = CLAMP_CODES[int(p.value)]
        elif p.id in _SCALAR:
            values[_SCALAR[p.id]] = float(p.value)
        elif p.id in _CHROMA:
            name, k = _CHROMA[p.id]
            xy = list(values[name])
            xy[k] = float(p.value)
            values[name] = tuple(xy)
        elif p.id == 62:
            crf_enabled = bool(p.value)
        elif p.id == 63:
            values["cameraresponse"] = str(p.value)
        elif p.id in GROUP_PARAM_IDS:
            _apply_group(p, groups)
        else:
            gui[p.id] = p.value
    if crf_enabled is False:
        values["cameraresponse"] = ""
    return gui


def _apply_group(p, groups):
    if p.index >= len(groups):
        return
    g = groups[p.index]
    rgb = list(g.get("rgb_scale", (1.0, 1.0, 1.0)))
    if p.id == 52:
        g["name"] = str(p.value)
    elif p.id == 53:
        g["scale"] = float(p.value)
    elif p.id == 51:
        g["enable"] = bool(p.value)
    elif p.id in (54, 56, 55):
        rgb[{54: 0, 56: 1, 55: 2}[p.id]] = float(p.value)
        g["rgb_scale"] = tuple(rgb)
    elif p.id == 57:
        g["temperature"] = float(p.value)
