"""Typed parameter lists: `"type name" value` pairs as parsed, with lookups.

A `ParamSet` keeps each parameter's declared type, name, values and source
location. Lookups match on name *and* type as LuxRender 0.8 does
(`core/paramset.cpp`): `"float fov" [30 40]` does not satisfy a one-value
float lookup, and `"float xresolution"` is not the integer `xresolution`.
Each lookup marks the parameter used, so a caller can report the rest.

Numeric values are float64 NumPy arrays (LuxRender reads every number as a
float; `integer` values are truncated toward zero on lookup). String, bool
and texture values are lists of str.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import FileLoc

# The nine type words of LuxRender 0.8, in the order its prefix matching tries them.
TYPE_WORDS = ("float", "integer", "bool", "point", "vector", "normal", "string", "texture", "color")
NUMERIC_TYPES = frozenset({"float", "integer", "point", "vector", "normal", "color"})
STRING_TYPES = frozenset({"string", "texture", "bool"})
TRIPLE_TYPES = frozenset({"point", "vector", "normal", "color"})


@dataclass
class Param:
    type: str  # one of TYPE_WORDS
    name: str
    values: object  # np.ndarray (numeric types) or list[str]
    loc: FileLoc  # of the "type name" string
    bracketed: bool = True
    used: bool = False

    def __len__(self) -> int:
        return len(self.values)

    @property
    def count(self) -> int:
        """Number of elements: triples for point/vector/normal/color."""
        n = len(self.values)
        return n // 3 if self.type in TRIPLE_TYPES else n

    def describe_value(self, limit: int = 6) -> str:
        vals = list(self.values[:limit])
        text = " ".join(f'"{v}"' if isinstance(v, str) else f"{float(v):g}" for v in vals)
        if len(self.values) > limit:
            text += " ..."
        return f"[{text}]"


@dataclass
class ParamSet:
    """The parameters of one statement, keyed by (type, name)."""

    params: dict = field(default_factory=dict)  # (type, name) -> Param

    # -- building -------------------------------------------------------------
    def add(self, param: Param) -> Param | None:
        """Add a parameter; returns the one it replaced (same type and name), if any."""
        key = (param.type, param.name)
        old = self.params.get(key)
        self.params[key] = param
        return old

    def remove(self, type_word: str, name: str) -> Param | None:
        return self.params.pop((type_word, name), None)

    def copy(self) -> "ParamSet":
        return ParamSet({k: Param(p.type, p.name, p.values, p.loc, p.bracketed, p.used)
                         for k, p in self.params.items()})

    def __iter__(self):
        return iter(self.params.values())

    def __len__(self) -> int:
        return len(self.params)

    def __contains__(self, name: str) -> bool:
        return any(p.name == name for p in self.params.values())

    # -- raw access -----------------------------------------------------------
    def get(self, name: str, type_word: str) -> Param | None:
        """The parameter of this name and type (marked used), or None."""
        p = self.params.get((type_word, name))
        if p is not None:
            p.used = True
        return p

    def by_name(self, name: str) -> list[Param]:
        return [p for p in self.params.values() if p.name == name]

    def unused(self) -> list[Param]:
        return [p for p in self.params.values() if not p.used]

    # -- single values (exactly one element, else the default) ----------------
    def _one(self, name, type_word):
        p = self.get(name, type_word)
        if p is None or p.count != 1:
            return None
        return p

    def find_float(self, name: str, default=None):
        p = self._one(name, "float")
        return default if p is None else float(p.values[0])

    def find_int(self, name: str, default=None):
        p = self._one(name, "integer")
        return default if p is None else int(p.values[0])  # int() truncates toward zero

    def find_bool(self, name: str, default=None):
        p = self._one(name, "bool")
        return default if p is None else p.values[0] == "true"

    def find_string(self, name: str, default=None):
        p = self._one(name, "string")
        return default if p is None else p.values[0]

    def find_texture(self, name: str):
        """The texture name given by `"texture name"`, or None."""
        p = self._one(name, "texture")
        return None if p is None else p.values[0]

    def _triple(self, name, type_word, default):
        p = self._one(name, type_word)
        return default if p is None else np.asarray(p.values[:3], dtype=np.float64)

    def find_point(self, name: str, default=None):
        return self._triple(name, "point", default)

    def find_vector(self, name: str, default=None):
        return self._triple(name, "vector", default)

    def find_normal(self, name: str, default=None):
        return self._triple(name, "normal", default)

    def find_color(self, name: str, default=None):
        return self._triple(name, "color", default)

    # -- arrays (None when absent) --------------------------------------------
    def find_floats(self, name: str):
        p = self.get(name, "float")
        return None if p is None else np.asarray(p.values, dtype=np.float64)

    def find_ints(self, name: str):
        p = self.get(name, "integer")
        return None if p is None else np.trunc(np.asarray(p.values, dtype=np.float64)).astype(np.int64)

    def find_strings(self, name: str):
        p = self.get(name, "string")
        return None if p is None else list(p.values)

    def _triples(self, name, type_word):
        p = self.get(name, type_word)
        if p is None:
            return None
        v = np.asarray(p.values, dtype=np.float64)
        n = len(v) // 3  # LuxRender takes floor(n/3) triples, excess ignored
        return v[: 3 * n].reshape(n, 3)

    def find_points(self, name: str):
        return self._triples(name, "point")

    def find_vectors(self, name: str):
        return self._triples(name, "vector")

    def find_normals(self, name: str):
        return self._triples(name, "normal")

    def find_colors(self, name: str):
        return self._triples(name, "color")
