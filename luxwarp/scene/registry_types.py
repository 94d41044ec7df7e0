"""The registry's vocabulary: `TypeSpec` (one plugin type) and `ParamSpec`.

The tables are in `luxwarp.scene.types` (one module per category group), the
support status in `luxwarp.scene.support`, the lookups in `registry`. A
`ParamSpec` knows its Lux type word, its LuxRender 0.8 default and how many
values it takes, so it can both check a parsed `Param` and look a value up.
`spec_rows()` turns the compact row tables of the type modules into ParamSpecs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..lxs.params import ParamSet

# status of a type or parameter in luxwarp
SUPPORTED = "supported"
SUBSTITUTED = "substituted"  # accepted, rendered with a stand-in (warns once)
UNSUPPORTED = "unsupported"  # accepted, ignored (warns)
NOT_APPLICABLE = "not_applicable"  # accepted, meaningless for luxwarp (e.g. kd-tree tuning)
STATUSES = (SUPPORTED, SUBSTITUTED, UNSUPPORTED, NOT_APPLICABLE)

TRIPLES = ("point", "vector", "normal", "color")
# the constant type word that may stand in for a texture slot of each class
# (a fresnel slot takes a float: the index of a constant fresnel texture)
SLOT_CONSTANT = {"float": "float", "color": "color", "fresnel": "float"}
SAME = "same"  # texture slot of the class the texture itself is declared as (mix tex1 ...)


@dataclass
class ParamSpec:
    name: str
    type: str  # Lux type word; texture slots give the slot's class in `texture_class`
    default: object = None  # LuxRender 0.8 default (None: no default / computed, see `note`)
    # Number of elements (triples for point/vector/normal/color): 1 for a scalar, n for a
    # fixed-size array (screenwindow 4), None for "any number" (P, indices, knots)
    count: int | None = 1
    # For texture slots: the class of texture expected ("float", "color", "fresnel", or
    # "same" = the declaring texture's class); a constant of SLOT_CONSTANT[class] may stand in.
    texture_class: str | None = None
    status: str = SUPPORTED  # set from luxwarp.scene.support, not in the type tables
    status_note: str = ""  # why, from luxwarp.scene.support
    note: str = ""  # shown with unsupported / not-applicable warnings; what a None default means
    choices: tuple = ()  # allowed string values, if a closed set
    fallback: object = None  # what LuxRender uses for a string not in `choices` (None: default)
    aliases: tuple = ()  # other names LuxRender also reads (metal "name" for "filename")
    lux_1x: bool = False  # a LuxRender 1.x (or pre-0.8) parameter, ignored by 0.8
    texture_only: bool = False  # slot read only as a texture ("float bumpmap" [0] is ignored)
    unread_by_08: bool = False  # named by the 0.8 documentation, but the 0.8 source never reads it
    numbered: bool = False  # stands for name1, name2, ... (band / multimix "tex1".."texN")
    check: str = ""  # value constraint: ">0", ">=0", ">=1", ">0,<180" (see registry.validate)
    check_severity: str = "error"  # "error" or "warning" (LuxRender clamps instead of failing)

    @property
    def names(self) -> tuple:
        return (self.name,) + tuple(self.aliases)

    def type_words(self, tex_class: str | None = None) -> tuple:
        """The declaration types this parameter accepts, in lookup order."""
        if self.type == SAME:  # a plain value of the texture's own class (constant "value")
            return (SLOT_CONSTANT[tex_class],) if tex_class in SLOT_CONSTANT else ("float", "color")
        if self.texture_class is None:
            return (self.type,)
        cls = tex_class if self.texture_class == SAME else self.texture_class
        if self.texture_only:
            return ("texture",)
        if cls is None:  # "same" slot without a known class: either constant
            return ("texture", "float", "color")
        return ("texture", SLOT_CONSTANT.get(cls, "color"))

    def accepts_type(self, type_word: str, tex_class: str | None = None) -> bool:
        return type_word in self.type_words(tex_class)

    def find(self, params: ParamSet, name: str | None = None, tex_class: str | None = None):
        """The Param given for this spec (under its name or an alias), or None.

        As LuxRender's typed lookups: only the right type word, and for fixed-size
        parameters only the right number of elements (`"float fov" [30 40]` is not fov;
        registry.validate reports it).
        """
        names = (name,) if name is not None and name != self.name else self.names
        for n in names:
            for type_word in self.type_words(tex_class):
                p = params.params.get((type_word, n))
                if p is not None and self._count_ok(p):
                    return p
        return None

    def _count_ok(self, p) -> bool:
        count = 1 if p.type == "texture" else self.count
        if count is None:
            return True
        if p.type in TRIPLES and len(p.values) != 3 * count:
            return False
        return p.count == count

    def lookup(self, params: ParamSet, name: str | None = None, tex_class: str | None = None):
        """The value given in `params` for this spec (marked used), or None."""
        p = self.find(params, name, tex_class)
        if p is None:
            return None
        p.used = True
        return value_of(p, self.count)

    def default_for(self, tex_class: str | None = None):
        """The default, broadcast to a colour triple for colour slots of "same" class."""
        same = self.texture_class == SAME or self.type == SAME
        if same and tex_class == "color" and np.ndim(self.default) == 0 \
                and self.default is not None:
            return _frozen(np.full(3, float(self.default)))
        return self.default

    def type_label(self) -> str:
        """How `describe` prints the type: "float", "float[4]", "point[]", "color texture"."""
        if self.type == SAME:
            return "float|color"
        if self.texture_class is not None:
            cls = "float|color" if self.texture_class == SAME else self.texture_class
            return f"{cls} texture" + ("" if not self.texture_only else " (reference only)")
        if self.count == 1:
            return self.type
        return f"{self.type}[{'' if self.count is None else self.count}]"


def value_of(p, count):
    """A Param's values as Entity.get returns them (scalars, triples, arrays, strings)."""
    if p.type in ("string", "texture"):
        return p.values[0] if count == 1 and len(p.values) == 1 else list(p.values)
    if p.type == "bool":
        vals = [v == "true" for v in p.values]
        return vals[0] if count == 1 and len(vals) == 1 else vals
    arr = np.asarray(p.values, dtype=np.float64)
    if p.type in TRIPLES:
        n = len(arr) // 3
        arr = arr[: 3 * n].reshape(n, 3)
        return arr[0] if count == 1 and n == 1 else arr
    if p.type == "integer":
        with np.errstate(invalid="ignore"):
            arr = np.trunc(np.nan_to_num(arr)).astype(np.int64)
        return int(arr[0]) if count == 1 and len(arr) == 1 else arr
    return float(arr[0]) if count == 1 and len(arr) == 1 else arr


# kept for callers of the skeleton's private name
_value_of = value_of


def _frozen(arr):
    arr = np.array(arr, dtype=np.float64)
    arr.flags.writeable = False
    return arr


class ParamTable(dict):
    """name -> ParamSpec; `get`/`[]` also resolve aliases ("name" -> metal "filename") and
    numbered names ("tex3" -> band "tex"), so Entity.get works for every name LuxRender reads.
    A second spec of the same name and another type (marble's float "scale" next to the
    3D "vector scale") is stored under "name:type"."""

    def __missing__(self, key):
        spec = self._resolve(key)
        if spec is None:
            raise KeyError(key)
        return spec

    def get(self, key, default=None):
        spec = dict.get(self, key)
        return spec if spec is not None else (self._resolve(key) or default)

    def __contains__(self, key):
        return dict.__contains__(self, key) or self._resolve(key) is not None

    def _resolve(self, key):
        if not isinstance(key, str):
            return None
        for spec in self.values():
            if key in spec.aliases:
                return spec
        stem = key.rstrip("0123456789")
        if stem != key:
            spec = dict.get(self, stem)
            if spec is not None and spec.numbered:
                return spec
        return None

    def __setitem__(self, key, value):
        self.__dict__.pop("_candidates", None)  # (tables are filled once; this keeps the cache honest)
        dict.__setitem__(self, key, value)

    def candidates(self, name: str) -> list:
        """Every spec LuxRender would consult for a parameter called `name` (cached: this runs
        for every parameter of every statement)."""
        cache = self.__dict__.setdefault("_candidates", {})
        out = cache.get(name)
        if out is None:
            out = [spec for spec in self.values() if spec.name == name or name in spec.aliases]
            if not out:
                spec = self._resolve(name)
                out = [spec] if spec is not None else []
            cache[name] = out
        return list(out)


@dataclass
class TypeSpec:
    category: str  # camera, film, sampler, pixelsampler, filter, accelerator, surfaceintegrator,
    #                volumeintegrator, renderer, light, arealight, shape, material, texture,
    #                volume (Volume regions), medium (MakeNamedVolume types)
    name: str
    params: dict = field(default_factory=ParamTable)  # name -> ParamSpec (see ParamTable)
    status: str = SUPPORTED  # set from luxwarp.scene.support
    lux_1x: bool = False  # not a LuxRender 0.8 type (a 1.x name, or pre-0.8 / non-Lux, see `era`)
    alias_of: str | None = None  # e.g. multiimage -> fleximage
    substitute: str | None = None  # what luxwarp renders instead, when status is SUBSTITUTED
    note: str = ""
    texture_classes: tuple = ()  # textures: the classes ("float", "color", "fresnel") it may be declared as
    doc: str = ""
    era: str = "0.8"  # "0.8", "1.x", "pre-0.8" (LuxRender 0.1-0.7 names) or "other" (non-Lux exporters)
    warning: str = ""  # supported, but warned about once (luxwarp.scene.support.NOTED_TYPES)
    warning_key: tuple | None = None  # the key of that warn_once (None: one per registry type)

    @property
    def canonical(self) -> str:
        """The type luxwarp implements this one as (the alias target, else itself)."""
        return self.alias_of or self.name

    def param(self, name: str) -> ParamSpec | None:
        """The ParamSpec for `name` or one of its aliases."""
        spec = self.params.get(name)
        if spec is not None:
            return spec
        for spec in self.params.values():
            if name in spec.aliases:
                return spec
        return None

    def all_names(self) -> list:
        """Every parameter name this type reads, aliases included (for did-you-mean)."""
        out = []
        for spec in self.params.values():
            out.extend(spec.names)
        return out


# -- compact tables --------------------------------------------------------------------------

def spec_rows(rows) -> dict:
    """ParamSpecs from rows `(typeword, name, default[, options])`.

    typeword: a Lux type word, optionally with a count ("float[4]", "point[]" = any number),
    or a texture slot "<class> tex" with class float/color/fresnel/same. Defaults of triple
    types given as a scalar are broadcast to 3 numbers; arrays are stored read-only.
    options: any ParamSpec field (choices, aliases, lux_1x, check, note, ...).
    """
    out = ParamTable()
    for row in rows:
        word, name, default = row[:3]
        opts = dict(row[3]) if len(row) > 3 else {}
        spec = _make_spec(word, name, default, opts)
        key = name if not dict.__contains__(out, name) else f"{name}:{spec.type}"
        out[key] = spec
    return out


def _make_spec(word: str, name: str, default, opts: dict) -> ParamSpec:
    texture_class = None
    count = 1
    if word.endswith(" tex"):
        texture_class = word[:-4]
        type_word = "texture"
    elif "[" in word:
        type_word, n = word[:-1].split("[")
        count = int(n) if n else None
    else:
        type_word = word
    if "choices" in opts:
        opts["choices"] = tuple(opts["choices"])
    if "aliases" in opts and isinstance(opts["aliases"], str):
        opts["aliases"] = (opts["aliases"],)
    default = _normalise_default(type_word, texture_class, count, default)
    return ParamSpec(name=name, type=type_word, default=default, count=count,
                     texture_class=texture_class, **opts)


def _normalise_default(type_word, texture_class, count, default):
    if default is None:
        return None
    triple = type_word in TRIPLES or texture_class == "color"
    if triple and count == 1:
        arr = np.asarray(default, dtype=np.float64)
        return _frozen(np.full(3, float(arr)) if arr.ndim == 0 else arr)
    if count != 1 and not isinstance(default, str):
        return _frozen(default) if type_word != "string" else tuple(default)
    if type_word in ("float", SAME) or texture_class in ("float", "fresnel", SAME):
        return float(default)
    if type_word == "integer":
        return int(default)
    return default


def make_type(category: str, name: str, rows=(), **kw) -> TypeSpec:
    """A TypeSpec from a row table (see `spec_rows`)."""
    params = spec_rows(rows)
    return TypeSpec(category=category, name=name, params=params, **kw)


def make_alias(target: TypeSpec, name: str, **kw) -> TypeSpec:
    """Another name for `target`, sharing its parameter table (multiimage -> fleximage)."""
    kw.setdefault("texture_classes", target.texture_classes)
    return TypeSpec(category=target.category, name=name, params=target.params,
                    alias_of=target.name, **kw)
