"""Checks of one Entity's parameters against its TypeSpec (`registry.validate`), and the
text table of `registry.describe`. In: an Entity (kind, type, ParamSet, loc, spec) and a
Diagnostics collector. Out: warnings/errors at each parameter's location; nothing is
dropped silently. Messages name the parameter as written and the type it belongs to."""

from __future__ import annotations

import math

import numpy as np

from ..lxs.errors import did_you_mean
from .registry_types import (NOT_APPLICABLE, SUBSTITUTED, SUPPORTED, TRIPLES, UNSUPPORTED,
                             ParamSpec, TypeSpec)

FLOAT32_MAX = 3.4028234663852886e38  # LuxRender stores numbers as 32-bit floats
_ERA_WORDS = {"1.x": "a LuxRender 1.x type", "pre-0.8": "a pre-0.8 LuxRender type",
              "other": "not a LuxRender type", "doc": "named only by the 0.8 documentation"}


def _owner(spec: TypeSpec) -> str:
    from .registry import category_word

    return f'{category_word(spec.category)} "{spec.name}"'


def _decl(p) -> str:
    return f'"{p.type} {p.name}"'


def check_entity(entity, diagnostics) -> None:
    from .registry import spec_for, unknown_type_message

    spec = spec_for(entity)
    if spec is None:
        diagnostics.error(entity.loc, unknown_type_message(entity.kind, entity.type))
        return
    tex_class = getattr(entity, "tex_class", None) if spec.category == "texture" else None
    if tex_class and spec.texture_classes and tex_class not in spec.texture_classes:
        classes = "/".join(spec.texture_classes)
        diagnostics.error(entity.loc, f'texture type "{spec.name}" cannot be declared as '
                                      f'"{tex_class}" (it is {classes} only)')
    _check_type(spec, entity.loc, diagnostics)
    # the parameters of a type rendered as something else are covered by its one warning
    quiet = spec.status != SUPPORTED
    for p in entity.params:
        _check_param(spec, p, tex_class, quiet, diagnostics)


def _check_type(spec: TypeSpec, loc, diagnostics) -> None:
    era = _ERA_WORDS.get(spec.era)
    what = _owner(spec) + (f" ({era})" if era and spec.era != "doc" else "")
    key = ("registry-type", spec.category, spec.name)
    if spec.status == SUBSTITUTED:
        note = f" ({spec.note})" if spec.note else ""
        diagnostics.warn_once(key, loc, f'{what} is not supported by luxwarp yet: '
                                        f'"{spec.substitute}" is used instead{note}')
    elif spec.status in (UNSUPPORTED, NOT_APPLICABLE):
        diagnostics.warn_once(key, loc, f"{what} is accepted but ignored: {spec.note}")
    elif spec.era == "doc":
        diagnostics.warn_once(key, loc, f'{what} is read as "{spec.canonical}" ({spec.note})')
    elif spec.warning:  # supported, with one warning that says how (it covers the era too)
        diagnostics.warn_once(spec.warning_key or key, loc, f"{_owner(spec)}: {spec.warning}")
    elif era:
        target = f' and read as "{spec.canonical}"' if spec.alias_of else ""
        diagnostics.warn_once(key, loc, f"{_owner(spec)} is {era}, not in LuxRender 0.8: "
                                        f"accepted{target}")


def _check_param(spec, p, tex_class, quiet, diagnostics) -> None:
    candidates = spec.params.candidates(p.name)
    if not candidates:
        hint = did_you_mean(p.name, spec.all_names()) or _elsewhere(spec, p.name)
        diagnostics.warning(p.loc, f"unknown parameter {_decl(p)} for {_owner(spec)}{hint}")
        return
    ps = next((c for c in candidates if c.accepts_type(p.type, tex_class)), None)
    if ps is None:
        diagnostics.warning(p.loc, f"{_decl(p)} is ignored: {_owner(spec)} reads "
                                   f"{_expected_type(candidates[0], p.name, tex_class)}")
        return
    if not _check_count(spec, ps, p, diagnostics):
        return
    _check_values(spec, ps, p, diagnostics)
    if quiet:
        return
    # one warning per (type, parameter) that luxwarp ignores, at its first use
    key = ("registry-param", spec.category, spec.name, ps.name)
    if ps.unread_by_08:
        diagnostics.warn_once(key, p.loc, f"{_decl(p)} of {_owner(spec)} is ignored: {ps.note}")
    elif ps.status in (UNSUPPORTED, NOT_APPLICABLE):
        why = "not supported by luxwarp yet" if ps.status == UNSUPPORTED else "not applicable"
        era = " (a LuxRender 1.x parameter)" if ps.lux_1x else ""
        note = f": {ps.status_note}" if ps.status_note else ""
        diagnostics.warn_once(key, p.loc, f"{_decl(p)} of {_owner(spec)}{era} is ignored ({why}{note})")
    elif ps.lux_1x:
        note = ps.note or "not a LuxRender 0.8 parameter"
        diagnostics.warn_once(key, p.loc, f"{_decl(p)} of {_owner(spec)}: {note}")


def _elsewhere(spec: TypeSpec, name: str) -> str:
    """' (a parameter of camera "perspective")' when other types of the category have it."""
    from .registry import category_word, lookup, types_of

    owners = []
    for t in types_of(spec.category):
        other = lookup(spec.category, t)
        if t != spec.name and other.alias_of is None and other.params.candidates(name):
            owners.append(t)
    if not owners:
        return ""
    shown = ", ".join(f'"{t}"' for t in owners[:3]) + (", ..." if len(owners) > 3 else "")
    return f" (a parameter of {category_word(spec.category)} {shown})"


def _expected_type(ps: ParamSpec, name: str, tex_class) -> str:
    words = ps.type_words(tex_class)
    if ps.texture_only:
        return f'{name} only as a texture reference ("texture {name}")'
    if len(words) > 1:
        alts = " or ".join(f'"{w} {name}"' for w in reversed(words))
        return f"{name} as {_article(words[-1])} or a texture ({alts})"
    return f'{name} as {_article(words[0])} ("{words[0]} {name}")'


def _article(word: str) -> str:
    return ("an " if word[0] in "aeiou" else "a ") + word


# -- counts ----------------------------------------------------------------------------------

def _count_words(n: int, type_word: str) -> str:
    if type_word in TRIPLES:
        return f"{n} {type_word}{'s' if n != 1 else ''} ({3 * n} numbers)"
    return f"{n} {type_word}{'s' if n != 1 else ''}"


def _check_count(spec, ps, p, diagnostics) -> bool:
    n = len(p.values)
    count = 1 if p.type == "texture" else ps.count
    if p.type in TRIPLES and n % 3 != 0:
        want = _count_words(ps.count, p.type) if ps.count else f"a multiple of 3 numbers ({p.type}s)"
    elif n == 0:
        diagnostics.error(p.loc, f"no values for {_where(spec, p)}")
        return False
    elif count is not None and p.count != count:
        want = _count_words(count, p.type)
    else:
        return True  # (the common case builds no message)
    got = f"{n} number{'s' if n != 1 else ''}" if p.type not in ("string", "texture", "bool") \
        else f"{n} value{'s' if n != 1 else ''}"
    diagnostics.error(p.loc, f"wrong number of values for {_where(spec, p)}: expected {want}, got {got}")
    return False


def _where(spec, p) -> str:
    return f"{_decl(p)} {p.describe_value()} of {_owner(spec)}"


# -- values ----------------------------------------------------------------------------------

def _check_values(spec, ps, p, diagnostics) -> None:
    if p.type == "bool":
        bad = [v for v in p.values if v not in ("true", "false")]
        if bad:
            diagnostics.warning(p.loc, f'{_decl(p)} of {_owner(spec)}: "{bad[0]}" is not "true" '
                                       f'or "false" (LuxRender 0.8 reads it as false)')
        return
    if p.type == "string":
        _check_choices(spec, ps, p, diagnostics)
        return
    if p.type == "texture":
        return
    try:
        vals = np.asarray(p.values, dtype=np.float64)
    except (TypeError, ValueError):
        diagnostics.error(p.loc, f"{_decl(p)} of {_owner(spec)}: expected numbers")
        return
    bad = vals[~np.isfinite(vals) | (np.abs(vals) > FLOAT32_MAX)]
    if bad.size:
        diagnostics.error(p.loc, f"{_decl(p)} of {_owner(spec)}: {bad[0]:g} is not a finite "
                                 f"(32-bit) number")
        return
    if ps.check:
        if p.type == "integer":
            vals = np.trunc(vals)
        for op, bound in _parse_check(ps.check):
            fails = vals[~_OPS[op](vals, bound)]
            if fails.size:
                if ps.check_severity == "error":
                    diagnostics.error(p.loc, f"{_decl(p)} of {_owner(spec)} must be {op} {bound:g}, "
                                             f"got {fails[0]:g}")
                else:
                    diagnostics.warning(p.loc, f"{_decl(p)} of {_owner(spec)} should be {op} "
                                               f"{bound:g}, got {fails[0]:g}")
                return


_OPS = {">": np.greater, ">=": np.greater_equal, "<": np.less, "<=": np.less_equal}


def _parse_check(text: str):
    out = []
    for part in text.split(","):
        part = part.strip()
        op = part[:2] if part[:2] in (">=", "<=") else part[:1]
        out.append((op, float(part[len(op):])))
    return out


def _check_choices(spec, ps, p, diagnostics) -> None:
    from . import support

    for value in p.values:
        value = str(value)
        if ps.choices and value not in ps.choices:
            fallback = ps.fallback if ps.fallback is not None else ps.default
            shown = ", ".join(f'"{c}"' for c in ps.choices)
            diagnostics.warning(p.loc, f'{_decl(p)} "{value}" of {_owner(spec)} is not one of '
                                       f'{shown}: LuxRender 0.8 uses "{fallback}"'
                                       + did_you_mean(value, [c for c in ps.choices if c]))
            continue
        sub = support.choice_substitute(spec.category, spec.canonical, ps.name, value)
        if sub is not None and spec.status == SUPPORTED:
            diagnostics.warn_once(("registry-choice", spec.category, spec.name, ps.name, value), p.loc, f'{_decl(p)} "{value}" of {_owner(spec)} is not supported '
                                       f'by luxwarp yet: "{sub}" is used instead')


# -- describe --------------------------------------------------------------------------------

def describe_types(specs) -> str:
    lines = []
    category = None
    for spec in specs:
        if spec.category != category:
            category = spec.category
            lines.append(f"[{category}]")
        lines.append("  " + _type_line(spec))
        if spec.alias_of:
            continue
        for ps in spec.params.values():
            lines.append("      " + _param_line(ps))
    return "\n".join(lines) + "\n"


def _type_line(spec: TypeSpec) -> str:
    bits = [f'"{spec.name}"']
    if spec.alias_of:
        bits.append(f'= "{spec.alias_of}"')
    if spec.texture_classes:
        bits.append("(" + "/".join(spec.texture_classes) + ")")
    if spec.era != "0.8":
        bits.append(f"[{spec.era}]")
    status = spec.status if spec.status != SUBSTITUTED else f"substituted by {spec.substitute}"
    why = spec.warning or (spec.note if spec.status in (UNSUPPORTED, NOT_APPLICABLE) else "")
    bits.append(f"-- {status}" + (f" ({why})" if why else ""))
    return " ".join(bits)


def _param_line(ps: ParamSpec) -> str:
    text = f"{ps.type_label():<20} {ps.name + ('N' if ps.numbered else ''):<32} {_fmt(ps.default, ps)}"
    extra = []
    if ps.aliases:
        extra.append("alias " + ", ".join(ps.aliases))
    if ps.choices:
        extra.append("one of " + "|".join(str(c) for c in ps.choices))
    if ps.unread_by_08:
        extra.append("not read by 0.8")
    elif ps.lux_1x:
        extra.append("not in 0.8")
    if ps.status != SUPPORTED:
        extra.append(ps.status.replace("_", " "))
    if ps.note and ps.default is None:
        extra.append(ps.note)
    return text + (f"  ({'; '.join(extra)})" if extra else "")


def _fmt(value, ps) -> str:
    if value is None:
        return "-"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (np.ndarray, tuple, list)):
        return "[" + " ".join(_num(v) for v in np.ravel(value)) + "]"
    return _num(value)


def _num(v) -> str:
    v = float(v)
    if v == int(v) and abs(v) < 1e15:
        return str(int(v))
    return f"{v:.6g}" if not math.isinf(v) else str(v)
