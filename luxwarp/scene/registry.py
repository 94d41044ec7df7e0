"""Registry of every plugin type of the LuxRender 0.8 scene format (plus the 1.x and older
names found in real files): (category, type string) -> TypeSpec with its parameters, Lux
types and 0.8 defaults (tables in `luxwarp.scene.types`, support status from
`luxwarp.scene.support`). `validate` checks an Entity's ParamSet against its TypeSpec and
records warnings/errors; `describe` is the table `--check --list` prints."""

from __future__ import annotations

import copy

from ..lxs.errors import Diagnostics, did_you_mean
from . import support
from .registry_types import SAME, SLOT_CONSTANT, SUBSTITUTED, SUPPORTED, ParamTable, TypeSpec

CATEGORIES = ("camera", "film", "sampler", "pixelsampler", "filter", "accelerator",
              "surfaceintegrator", "volumeintegrator", "renderer", "light", "arealight",
              "shape", "material", "texture", "volume", "medium")

# how messages name a category ("unknown parameter ... for surface integrator "path"")
CATEGORY_WORDS = {"filter": "pixel filter", "pixelsampler": "pixel sampler",
                  "surfaceintegrator": "surface integrator", "volumeintegrator": "volume integrator",
                  "arealight": "area light", "medium": "volume"}

_TABLE: dict = {}  # (category, name) -> TypeSpec
_TEXTURE_SPECS: dict = {}  # (name, class) -> TypeSpec specialised to a texture class


def _build() -> None:
    from .types import all_types

    for spec in all_types():
        key = (spec.category, spec.name)
        assert key not in _TABLE, f"duplicate registry entry {key}"
        spec.lux_1x = spec.lux_1x or spec.era != "0.8"
        _TABLE[key] = spec
    for spec in _TABLE.values():
        _apply_support(spec)


def _apply_support(spec: TypeSpec) -> None:
    st = support.type_status(spec.category, spec.name)
    if st is None and spec.alias_of:
        st = support.type_status(spec.category, spec.alias_of)
    if st is not None:
        spec.status, spec.substitute, note = st
        spec.note = f"{spec.note}; {note}" if spec.note else note
    noted = support.type_warning(spec.category, spec.name)
    if noted is not None:
        spec.warning, spec.warning_key = noted
    for p in spec.params.values():  # aliases share their target's ParamSpecs
        ps = support.param_status(spec.category, spec.canonical, p.name)
        if ps is not None:
            p.status, p.status_note = ps


def lookup(category: str, type_name: str) -> TypeSpec | None:
    """The TypeSpec for `type_name` in `category`, or None if unknown.

    `MakeNamedVolume` types are category "medium"; `lookup("volume", "clear")` also finds the
    medium when no volume region of that name exists (regions and media share the word).
    """
    spec = _TABLE.get((category, type_name))
    if spec is None and category == "volume":
        spec = _TABLE.get(("medium", type_name))
    return spec


def lookup_texture(type_name: str, tex_class: str) -> TypeSpec | None:
    """The texture TypeSpec with its "same class" slots made concrete for `tex_class`
    (a colour mix's tex1 is a colour slot with default (0,0,0)); None if unknown."""
    key = (type_name, tex_class)
    if key not in _TEXTURE_SPECS:
        generic = _TABLE.get(("texture", type_name))
        if generic is None:
            return None
        _TEXTURE_SPECS[key] = _specialise(generic, tex_class)
    return _TEXTURE_SPECS[key]


def _specialise(generic: TypeSpec, tex_class: str) -> TypeSpec:
    spec = copy.copy(generic)
    spec.params = ParamTable()
    for key, p in generic.params.items():
        if p.texture_class == SAME or p.type == SAME:
            q = copy.copy(p)
            q.default = p.default_for(tex_class)
            if p.type == SAME:
                q.type = SLOT_CONSTANT.get(tex_class, "float")
            else:
                q.texture_class = tex_class
            p = q
        spec.params[key] = p
    return spec


def defaults(category: str, type_name: str, tex_class: str | None = None) -> dict:
    """{parameter name: LuxRender 0.8 default} of a type (None where computed; see the note)."""
    spec = lookup_texture(type_name, tex_class) if category == "texture" and tex_class else \
        lookup(category, type_name)
    if spec is None:
        raise KeyError(f"{category} {type_name}")
    return {key: p.default for key, p in spec.params.items()}


def types_of(category: str) -> list[str]:
    return sorted(name for (cat, name) in _TABLE if cat == category)


def all_specs() -> list[TypeSpec]:
    return list(_TABLE.values())


def category_word(category: str) -> str:
    return CATEGORY_WORDS.get(category, category)


def unknown_type_message(category: str, type_name: str) -> str:
    """'unknown camera type "perspectve" (did you mean "perspective"?)'."""
    return (f'unknown {category_word(category)} type "{type_name}"'
            + did_you_mean(type_name, types_of(category)))


def validate(entity, diagnostics: Diagnostics) -> None:
    """Check an Entity's ParamSet against its TypeSpec; record warnings/errors.

    Uses `entity.spec` when the builder attached one (else looks the type up; textures by
    their declared class). Reports an unknown type as an error, a substituted, unsupported
    or non-0.8 type once per type, and every parameter that is unknown, of the wrong type
    or count, out of range, not one of its choices, or known but not used by luxwarp.
    """
    from .registry_validate import check_entity

    check_entity(entity, diagnostics)


def describe(category: str | None = None) -> str:
    """The registry as text: every type (status, aliases) and its parameters with their
    types and 0.8 defaults (what `--check --list` prints)."""
    from .registry_validate import describe_types

    cats = [category] if category is not None else list(CATEGORIES)
    return describe_types([s for c in cats for s in (_TABLE.get((c, n)) for n in types_of(c))])


def spec_for(entity) -> TypeSpec | None:
    """The TypeSpec an entity is checked against (its own, else a lookup)."""
    spec = getattr(entity, "spec", None)
    if spec is not None:
        return spec
    if entity.kind == "texture" and getattr(entity, "tex_class", None):
        return lookup_texture(entity.type, entity.tex_class)
    return lookup(entity.kind, entity.type)


__all__ = ["CATEGORIES", "SUPPORTED", "SUBSTITUTED", "lookup", "lookup_texture", "types_of", "defaults",
           "validate", "describe", "all_specs", "unknown_type_message", "spec_for"]

_build()
