"""Film and pixel-filter settings: the `Film "fleximage"` and `PixelFilter` entities
of a SceneDescription in, two plain dataclasses (FilmSettings, FilterSettings) out.

Values come from `Entity.get` (file value or the registry's 0.8 default). Where the
registry does not know a parameter, `_DEFAULTS` below (the fact sheet's 0.8 defaults,
luxrender-08-core.md §4.1/§4.4) is the one fallback; the file value is then read
straight from the ParamSet.
"""

from __future__ import annotations

from dataclasses import dataclass, field

# name -> (Lux type words accepted, 0.8 default). The only copy of these defaults
# in luxwarp/film; used when the registry has no ParamSpec for the name.
_DEFAULTS = {
    "xresolution": (("integer",), 800), "yresolution": (("integer",), 600),
    "cropwindow": (("float",), (0.0, 1.0, 0.0, 1.0)),
    "filterquality": (("integer",), 4), "premultiplyalpha": (("bool",), False),
    "filename": (("string",), "luxout"),
    "write_png": (("bool",), True), "write_png_channels": (("string",), "RGB"),
    "write_png_16bit": (("bool",), False), "write_png_gamutclamp": (("bool",), True),
    "write_png_ZBuf": (("bool",), False), "write_png_zbuf_normalizationtype": (("string",), "Min/Max"),
    "write_tga": (("bool",), False), "write_tga_channels": (("string",), "RGB"),
    "write_tga_gamutclamp": (("bool",), True), "write_tga_ZBuf": (("bool",), False),
    "write_tga_zbuf_normalizationtype": (("string",), "Min/Max"),
    "write_exr": (("bool",), False), "write_exr_channels": (("string",), "RGB"),
    "write_exr_halftype": (("bool",), True), "write_exr_compressiontype": (("string",), "PIZ (lossless)"),
    "write_exr_applyimaging": (("bool",), True), "write_exr_straightcolors": (("bool",), False),
    "write_exr_gamutclamp": (("bool",), True), "write_exr_ZBuf": (("bool",), False),
    "write_exr_zbuf_normalizationtype": (("string",), "None"),
    "write_resume_flm": (("bool",), False), "restart_resume_flm": (("bool",), False),
    "writeinterval": (("integer", "float"), 60), "flmwriteinterval": (("integer", "float"), None),
    "displayinterval": (("integer", "float"), 12),
    "haltspp": (("integer", "float"), -1), "halttime": (("integer", "float"), -1),
    "reject_warmup": (("float", "integer"), 64.0), "outlierrejection_k": (("integer", "float"), 0),
    "debug": (("bool",), False),
    "colorspace_red": (("float",), (0.63, 0.34)), "colorspace_green": (("float",), (0.31, 0.595)),
    "colorspace_blue": (("float",), (0.155, 0.07)), "colorspace_white": (("float",), (0.314275, 0.329411)),
    "tonemapkernel": (("string",), "reinhard"),
    "reinhard_prescale": (("float",), 1.0), "reinhard_postscale": (("float",), 1.0),
    "reinhard_burn": (("float",), 6.0),
    "linear_sensitivity": (("float",), 50.0), "linear_exposure": (("float",), 1.0),
    "linear_fstop": (("float",), 2.8), "linear_gamma": (("float",), 1.0),
    "contrast_ywa": (("float",), 1.0), "ldr_clamp_method": (("string",), "lum"),
    "gamma": (("float",), 2.2), "cameraresponse": (("string",), ""),
    # PixelFilter (defaults depend on the type; see _FILTER_DEFAULTS)
    "xwidth": (("float",), None), "ywidth": (("float",), None), "alpha": (("float",), 2.0),
    "B": (("float",), 1.0 / 3.0), "C": (("float",), 1.0 / 3.0), "supersample": (("bool",), False),
    "tau": (("float",), 3.0),
}
# half-widths by filter type (fact sheet §4.4; blackmanharris is LuxRender 1.x)
_FILTER_DEFAULTS = {"box": 0.5, "triangle": 2.0, "gaussian": 2.0, "mitchell": 2.0, "sinc": 4.0,
                    "blackmanharris": 2.0}
TONEMAPPERS = ("reinhard", "linear", "contrast", "maxwhite", "autolinear")
CLAMP_METHODS = ("lum", "hue", "cut")


def _raw(entity, name, types):
    """A value straight from the ParamSet (registry fallback), or None."""
    for t in types:
        p = entity.params.get(name, t)
        if p is None:
            continue
        vals = list(p.values)
        if t == "bool":
            vals = [v == "true" for v in vals]
        elif t == "integer":
            vals = [int(float(v)) for v in vals]
        elif t == "float":
            vals = [float(v) for v in vals]
        return vals[0] if len(vals) == 1 else tuple(vals)
    return None


def _reported(entity, values, diagnostics) -> frozenset:
    """String parameters whose value already has a warning at the parameter's own place
    (the registry's "is not one of" check when the scene was loaded)."""
    if entity is None or diagnostics is None:
        return frozenset()
    names = set()
    for name, value in values.items():
        p = entity.params.get(name, "string") if isinstance(value, str) else None
        if p is not None and any(d.loc == p.loc and f'"{value}"' in d.message for d in diagnostics.items):
            names.add(name)
    return frozenset(names)


def param(entity, name, default=None):
    """One film/filter parameter: the file value, else the 0.8 default."""
    types, fallback = _DEFAULTS.get(name, ((), None))
    if default is None:
        default = fallback
    if entity is None:
        return default
    spec = getattr(entity, "spec", None)
    if spec is not None and name in getattr(spec, "params", {}):
        value = entity.get(name)
        return default if value is None else _plain(value)
    value = _raw(entity, name, types)
    return default if value is None else value


def _plain(value):
    import numpy as np

    if isinstance(value, np.ndarray):
        return tuple(float(v) for v in value.ravel()) if value.size != 1 else float(value.ravel()[0])
    if isinstance(value, list) and len(value) == 1:
        return value[0]
    return value


@dataclass
class FilterSettings:
    type: str = "mitchell"
    xwidth: float = 2.0
    ywidth: float = 2.0
    alpha: float = 2.0  # gaussian
    B: float = 1.0 / 3.0  # mitchell
    C: float = 1.0 / 3.0
    supersample: bool = False
    tau: float = 3.0  # sinc

    @classmethod
    def from_entity(cls, entity, diagnostics=None):
        ftype = entity.type if entity is not None else "mitchell"
        loc = getattr(entity, "loc", None)
        if ftype not in _FILTER_DEFAULTS:
            if diagnostics is not None:
                diagnostics.warning(loc, f'unknown PixelFilter "{ftype}": using "mitchell"')
            ftype, entity = "mitchell", None
        w = _FILTER_DEFAULTS[ftype]
        s = cls(type=ftype,
                xwidth=float(param(entity, "xwidth", w)), ywidth=float(param(entity, "ywidth", w)),
                alpha=float(param(entity, "alpha")), B=float(param(entity, "B")),
                C=float(param(entity, "C")), supersample=bool(param(entity, "supersample")),
                tau=float(param(entity, "tau")))
        if s.xwidth <= 0 or s.ywidth <= 0:
            if diagnostics is not None:
                diagnostics.warning(loc, f"PixelFilter widths must be > 0: using {w}")
            s.xwidth = s.ywidth = w
        return s


@dataclass
class FilmSettings:
    """Every fleximage parameter of 0.8 with its value (names as in the file)."""

    values: dict = field(default_factory=dict)
    filter: FilterSettings = field(default_factory=FilterSettings)
    # names whose (string) value the loader's registry check already warned about: the
    # film falls back the same way without saying it again
    reported: frozenset = frozenset()

    def __getattr__(self, name):
        values = self.__dict__.get("values", {})
        if name in values:
            return values[name]
        raise AttributeError(name)

    @classmethod
    def from_entities(cls, film_entity, filter_entity=None, diagnostics=None):
        film_names = [n for n in _DEFAULTS if n not in ("xwidth", "ywidth", "alpha", "B", "C",
                                                         "supersample", "tau")]
        values = {n: param(film_entity, n) for n in film_names}
        if film_entity is not None and values["write_tga_zbuf_normalizationtype"] == "Min/Max":
            # LuxBlend writes the TGA name misspelt; accept it too
            alt = _raw(film_entity, "write_tga_zbuf_normalizaziontype", ("string",)) or _raw(
                film_entity, "write_tga_zbuf_normalization", ("string",))
            if alt is not None:
                values["write_tga_zbuf_normalizationtype"] = alt
        if values["flmwriteinterval"] is None:
            values["flmwriteinterval"] = values["writeinterval"]
        s = cls(values=values, filter=FilterSettings.from_entity(filter_entity, diagnostics),
                reported=_reported(film_entity, values, diagnostics))
        s._check(getattr(film_entity, "loc", None), diagnostics)
        return s

    def _check(self, loc, diagnostics):
        v = self.values
        warn = (lambda m: diagnostics.warning(loc, m)) if diagnostics is not None else (lambda m: None)
        if v["tonemapkernel"] not in TONEMAPPERS:
            if "tonemapkernel" not in self.reported:
                warn(f'unknown tonemapkernel "{v["tonemapkernel"]}": using "reinhard"')
            v["tonemapkernel"] = "reinhard"
        if v["ldr_clamp_method"] not in CLAMP_METHODS:
            if "ldr_clamp_method" not in self.reported:
                warn(f'unknown ldr_clamp_method "{v["ldr_clamp_method"]}": using "lum"')
            v["ldr_clamp_method"] = "lum"
        crop = tuple(float(c) for c in (v["cropwindow"] if isinstance(v["cropwindow"], tuple)
                                        else (0.0, 1.0, 0.0, 1.0)))
        if len(crop) != 4:
            warn("cropwindow needs 4 values: ignored")
            crop = (0.0, 1.0, 0.0, 1.0)
        # sorted per axis and clamped to [0, 1] (fact sheet §4.1)
        x0, x1 = sorted(min(max(c, 0.0), 1.0) for c in crop[:2])
        y0, y1 = sorted(min(max(c, 0.0), 1.0) for c in crop[2:])
        v["cropwindow"] = (x0, x1, y0, y1)
        for k in ("colorspace_red", "colorspace_green", "colorspace_blue", "colorspace_white"):
            if not isinstance(v[k], tuple) or len(v[k]) != 2:
                warn(f"{k} needs 2 values: using the default")
                v[k] = _DEFAULTS[k][1]
        for k in ("xresolution", "yresolution", "filterquality", "writeinterval", "flmwriteinterval",
                  "displayinterval", "haltspp", "halttime", "outlierrejection_k"):
            v[k] = int(v[k])
        v["reject_warmup"] = float(v["reject_warmup"])

    def names(self):
        return list(self.values)


__all__ = ["FilmSettings", "FilterSettings", "param", "TONEMAPPERS", "CLAMP_METHODS"]
