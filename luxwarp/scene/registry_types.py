"""The registry's vocabulary: `TypeSpec` (one plugin type) and `ParamSpec`.

The tables themselves are in `luxwarp.scene.registry`. A `ParamSpec` knows its
Lux type word, its LuxRender 0.8 default and how many values it takes, so it
can both check a parsed `Param` and look a value up with the right getter.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..lxs.params import ParamSet

# status of a type or parameter in luxwarp
SUPPORTED = "supported"
SUBSTITUTED = "substituted"  # accepted, rendered with a stand-in (warns once)
UNSUPPORTED = "unsupported"  # accepted, ignored (warns)
NOT_APPLICABLE = "not_applicable"  # accepted, meaningless for luxwarp (e.g. kd-tree tuning)


@dataclass
class ParamSpec:
    name: str
    type: str  # Lux type word; "texture" slots list the value type in `value_type`
    default: object = None  # LuxRender 0.8 default (None: no default / computed)
    # Number of elements (triples for point/vector/normal/color): 1 for a scalar,
    # None for "any number" (arrays such as P, indices, knots)
    count: int | None = 1
    # For texture slots: the class of texture expected ("float", "color", "fresnel")
    # and the constant type that may stand in for it ("float" or "color").
    texture_class: str | None = None
    status: str = SUPPORTED
    note: str = ""  # shown with unsupported / not-applicable warnings
    choices: tuple = ()  # allowed string values, if a closed set

    def accepts_type(self, type_word: str) -> bool:
        if type_word == self.type:
            return True
        # a texture slot takes either a texture reference or a constant of its value type
        if self.texture_class is not None:
            constant = "float" if self.texture_class == "float" else "color"
            return type_word in ("texture", constant)
        return False

    def lookup(self, params: ParamSet, name: str | None = None):
        """The value given in `params` for this spec (marked used), or None."""
        name = name or self.name
        types = [self.type]
        if self.texture_class is not None:
            types = ["texture", "float" if self.texture_class == "float" else "color"]
        for type_word in types:
            p = params.params.get((type_word, name))
            if p is None:
                continue
            p.used = True
            return _value_of(p, self.count)
        return None


def _value_of(p, count):
    import numpy as np

    if p.type in ("string", "texture"):
        return p.values[0] if count == 1 and len(p.values) == 1 else list(p.values)
    if p.type == "bool":
        return p.values[0] == "true" if count == 1 else [v == "true" for v in p.values]
    arr = np.asarray(p.values, dtype=np.float64)
    if p.type in ("point", "vector", "normal", "color"):
        n = len(arr) // 3
        arr = arr[: 3 * n].reshape(n, 3)
        return arr[0] if count == 1 and n == 1 else arr
    if p.type == "integer":
        arr = np.trunc(arr).astype(np.int64)
        return int(arr[0]) if count == 1 and len(arr) == 1 else arr
    return float(arr[0]) if count == 1 and len(arr) == 1 else arr


@dataclass
class TypeSpec:
    category: str  # camera, film, sampler, pixelsampler, filter, accelerator, surfaceintegrator,
    #                volumeintegrator, renderer, light, arealight, shape, material, texture, volume
    name: str
    params: dict = field(default_factory=dict)  # name -> ParamSpec
    status: str = SUPPORTED
    lux_1x: bool = False  # a LuxRender 1.x type, not in 0.8
    alias_of: str | None = None  # e.g. multiimage -> fleximage
    substitute: str | None = None  # what luxwarp renders instead, when status is SUBSTITUTED
    note: str = ""
    texture_classes: tuple = ()  # textures: the classes ("float", "color", "fresnel") it may be declared as
    doc: str = ""
