"""Registry of every plugin type of the LuxRender 0.8 scene format (plus the
1.x names found in real files): type string -> TypeSpec with its parameters,
Lux types and 0.8 defaults. (Interface stub; the tables are being written.)"""

from __future__ import annotations

from ..lxs.errors import Diagnostics
from .registry_types import TypeSpec

CATEGORIES = ("camera", "film", "sampler", "pixelsampler", "filter", "accelerator",
              "surfaceintegrator", "volumeintegrator", "renderer", "light", "arealight",
              "shape", "material", "texture", "volume")

_TABLE: dict = {}  # (category, name) -> TypeSpec


def lookup(category: str, type_name: str) -> TypeSpec | None:
    """The TypeSpec for `type_name` in `category`, or None if unknown."""
    return _TABLE.get((category, type_name))


def types_of(category: str) -> list[str]:
    return sorted(name for (cat, name) in _TABLE if cat == category)


def validate(entity, diagnostics: Diagnostics) -> None:
    """Check an Entity's ParamSet against its TypeSpec; record warnings/errors."""
