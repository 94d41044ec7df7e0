"""Materials and colour textures -> the device MaterialTable (kernels/materials.py).

matte (Kd, sigma) is rendered as LuxRender 0.8 does; null passes rays through;
every other material type is rendered as matte from its Kd-like colour (capped at 0.9; one
warning per type) until the materials issue. Colour textures give their
constant value where they have one, else a neutral grey (one warning per type).
Also the small parameter readers the other host builders share.
"""

from __future__ import annotations

import math

import numpy as np

DEFAULT_KD = 0.9  # LuxRender's default material: matte Kd 0.9
NEUTRAL_GREY = 0.5
# colour slots tried, in order, for a material rendered as a matte stand-in
KD_LIKE = ("Kd", "Kr", "Ks", "Kt", "Ka")


def param(entity, name, default=None):
    """A parameter's value (registry-aware when the type is registered), else `default`.

    Texture references come back as the resolved Texture, or its name."""
    if entity is None:
        return default
    tex = _texture_of(entity, name)
    if tex is not None:
        return tex
    if entity.spec is not None and name in getattr(entity.spec, "params", {}):
        value = entity.get(name, default)
        return default if value is None else value
    for p in entity.params.by_name(name):
        p.used = True
        vals = p.values
        if p.type in ("string", "texture"):
            return vals[0] if len(vals) == 1 else list(vals)
        if p.type == "bool":
            return vals[0] == "true"
        arr = np.asarray(vals, dtype=np.float64)
        if p.type in ("point", "vector", "normal", "color"):
            return arr[:3] if len(arr) >= 3 else default
        if p.type == "integer":
            return int(arr[0]) if len(arr) else default
        return float(arr[0]) if len(arr) else default
    return default


def registry_warned(entity) -> bool:
    """True when the registry already warned about this entity's type at load time
    (substituted / unsupported types), so builders do not warn twice."""
    spec = getattr(entity, "spec", None)
    return spec is not None and getattr(spec, "status", "supported") != "supported"


def _texture_of(entity, name):
    tex = getattr(entity, "textures", {}).get(name)
    return tex if tex is not None and hasattr(tex, "tex_class") else None


def float_value(entity, name, default, diagnostics=None):
    """A float slot: the constant, a constant float texture's value, else default."""
    tex = _texture_of(entity, name)
    if tex is not None:
        v = texture_constant(tex, diagnostics)
        return float(np.mean(v)) if v is not None else float(default)
    v = param(entity, name, default)
    try:
        return float(v)
    except (TypeError, ValueError):
        return float(default)


def texture_constant(tex, diagnostics=None):
    """The constant (RGB array or float) a texture stands for, None when it has none.

    constant -> its value; scale -> product; mix -> lerp by amount; other types
    -> None (the caller substitutes and warns)."""
    kind = tex.type
    if kind == "constant":
        v = param(tex, "value", None)
        return None if v is None else np.broadcast_to(np.asarray(v, np.float64), (3,)).copy()
    if kind in ("scale", "mix"):
        a = _slot_constant(tex, "tex1", 1.0, diagnostics)
        b = _slot_constant(tex, "tex2", 1.0 if kind == "scale" else 0.0, diagnostics)
        if a is None or b is None:
            return None
        if kind == "scale":
            return a * b
        t = _slot_constant(tex, "amount", 0.5, diagnostics)
        return None if t is None else a * (1.0 - t) + b * t
    return None


def _slot_constant(entity, name, default, diagnostics):
    tex = _texture_of(entity, name)
    if tex is not None:
        return texture_constant(tex, diagnostics)
    v = param(entity, name, default)
    return np.broadcast_to(np.asarray(v, np.float64), (3,)).copy()


def color_value(entity, name, default, diagnostics=None, what="material"):
    """An RGB for a colour slot: the constant, a texture's constant, or neutral grey."""
    tex = _texture_of(entity, name)
    if tex is not None:
        v = texture_constant(tex, diagnostics)
        if v is not None:
            return v
        if diagnostics is not None and not registry_warned(tex):
            diagnostics.warn_once(("texture-grey", tex.type), tex.loc,
                                  f'texture type "{tex.type}" is not supported yet; '
                                  f"using a neutral grey ({NEUTRAL_GREY}) in {what} slots")
        return np.full(3, NEUTRAL_GREY)
    v = param(entity, name, default)
    if isinstance(v, str):  # an unresolved texture name
        return np.full(3, NEUTRAL_GREY)
    return np.broadcast_to(np.asarray(v, np.float64), (3,)).copy()


class MaterialBuilder:
    """Collects material rows: row 0 is the default matte (Kd 0.9)."""

    MATTE, NULL = 0, 1

    def __init__(self, spd_table, diagnostics):
        self.spd = spd_table
        self.diagnostics = diagnostics
        self.kind, self.kd, self.ab = [], [], []
        self._rows = {}
        self._add(self.MATTE, np.full(3, DEFAULT_KD), 0.0)

    def _add(self, kind, rgb, sigma_deg):
        self.kind.append(kind)
        self.kd.append(self.spd.add_rgb(rgb, illuminant=False))
        self.ab.append(oren_nayar_ab(sigma_deg))
        return len(self.kind) - 1

    def row(self, material) -> int:
        """The row of a description.Material (None: the default matte)."""
        if material is None:
            return 0
        key = id(material)
        if key not in self._rows:
            self._rows[key] = self._build(material)
        return self._rows[key]

    def _build(self, m) -> int:
        if m.type == "null":
            return self._add(self.NULL, np.zeros(3), 0.0)
        if m.type == "matte":
            rgb = color_value(m, "Kd", DEFAULT_KD, self.diagnostics)
            return self._add(self.MATTE, rgb, float_value(m, "sigma", 0.0, self.diagnostics))
        rgb = self.standin_color(m)
        if not registry_warned(m):
            self.diagnostics.warn_once(("material-matte", m.type), m.loc,
                                       f'material "{m.type}" is not supported yet; rendered as '
                                       "matte from its Kd-like colour")
        return self._add(self.MATTE, rgb, 0.0)

    def standin_color(self, m, depth=0):
        if m.type == "mix" and depth < 8:
            subs = [s for s in (m.submaterials.get("namedmaterial1"), m.submaterials.get("namedmaterial2"))]
            cols = [self.standin_color(s, depth + 1) if s is not None else np.full(3, DEFAULT_KD) for s in subs]
            t = float_value(m, "amount", 0.5, self.diagnostics)
            return cols[0] * (1.0 - t) + cols[1] * t
        for name in KD_LIKE:
            if param(m, name, None) is not None:
                # capped at 0.9: mirrors and glass (Kr = Kt = 1) must not become lossless diffusers
                return np.clip(color_value(m, name, DEFAULT_KD, self.diagnostics), 0.0, DEFAULT_KD)
        return np.full(3, DEFAULT_KD)

    @property
    def has_null(self) -> bool:
        return self.NULL in self.kind

    def device_table(self, device):
        import warp as wp

        from luxwarp.kernels.materials import MaterialTable

        t = MaterialTable()
        t.kind = wp.array(np.array(self.kind, np.int32), dtype=int, device=device)
        t.kd = wp.array(np.array(self.kd, np.int32), dtype=int, device=device)
        t.on_ab = wp.array(np.array(self.ab, np.float32), dtype=wp.vec2, device=device)
        return t


def oren_nayar_ab(sigma_deg: float):
    """(A, B) of 0.8's Oren-Nayar; sigma in degrees clamped to [0, 90]; (1, 0) = Lambert."""
    s = math.radians(min(max(float(sigma_deg), 0.0), 90.0)) ** 2
    if s == 0.0:
        return (1.0, 0.0)
    return (1.0 - s / (2.0 * (s + 0.33)), 0.45 * s / (s + 0.09))
