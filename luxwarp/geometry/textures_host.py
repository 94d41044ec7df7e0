"""Host-side evaluation of the float textures geometry needs (mesh displacement,
preview colours): constant, scale, mix and multimix trees of them.

In: a `Texture` entity, world points (N,3) and uv (N,2). Out: float64 (N,) values,
or None when the tree holds a texture we cannot evaluate here (callers warn).
"""

from __future__ import annotations

import numpy as np


def _operand(tex, name, default, world, uv):
    """A texture slot: a resolved sub-texture, or a constant float, or the default."""
    sub = tex.textures.get(name) if getattr(tex, "textures", None) else None
    if sub is not None:
        return evaluate_float_texture(sub, world, uv)
    v = tex.params.find_float(name)
    if v is None:
        return np.full(len(world), float(default))
    return np.full(len(world), v)


def evaluate_float_texture(tex, world, uv):
    n = len(world)
    kind = tex.type
    if kind == "constant":
        v = tex.params.find_float("value", 1.0)
        return np.full(n, v)
    if kind == "scale":
        a = _operand(tex, "tex1", 1.0, world, uv)
        b = _operand(tex, "tex2", 1.0, world, uv)
        return None if a is None or b is None else a * b
    if kind == "mix":
        a = _operand(tex, "tex1", 0.0, world, uv)
        b = _operand(tex, "tex2", 1.0, world, uv)
        t = _operand(tex, "amount", 0.5, world, uv)
        return None if a is None or b is None or t is None else (1 - t) * a + t * b
    if kind == "multimix":
        w = tex.params.find_floats("weights")
        if w is None:
            return np.zeros(n)
        out = np.zeros(n)
        for i, wi in enumerate(w):
            v = _operand(tex, f"tex{i + 1}", 0.0, world, uv)
            if v is None:
                return None
            out += wi * v
        return out
    return None


def constant_color(entity, names=("Kd",)):
    """The first of `names` given as a constant colour (or a constant texture) of an
    entity, as an RGB triple; None when textured or absent. (Preview colours.)"""
    for name in names:
        c = entity.params.find_color(name) if hasattr(entity.params, "find_color") else None
        if c is not None:
            return np.asarray(c, float)
        tex = entity.textures.get(name) if getattr(entity, "textures", None) else None
        if tex is not None:
            if tex.type == "constant":
                v = tex.params.find_color("value")
                if v is not None:
                    return np.asarray(v, float)
                f = tex.params.find_float("value")
                if f is not None:
                    return np.full(3, f)
            return None
        f = entity.params.find_float(name)
        if f is not None:
            return np.full(3, f)
    return None
