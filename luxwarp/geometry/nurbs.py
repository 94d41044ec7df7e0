"""The `nurbs` shape: a (rational) B-spline patch diced into a 30 x 30 vertex grid.

In: a Shape with nu, uorder, uknots[nu+uorder], u0, u1 (same for v) and `P`
point[nu*nv] or rational `Pw` float[4*nu*nv] (control point index u + v*nu).
Out: a TriangleMesh with uv = the evaluated parameters and normals dP/du x dP/dv
(LuxRender 0.8 `shapes/nurbs.cpp`, fact sheet §4.3).
"""

from __future__ import annotations

import numpy as np

from .meshes import _loc, finish_mesh
from .quadrics_host import grid_triangles

DICE = 30


def bspline_basis(knots, order, t):
    """Basis values N_i,order(t) and their derivatives, for all i: two (len(t), n) arrays."""
    knots = np.asarray(knots, float)
    t = np.asarray(t, float)
    n = len(knots) - order
    # degree 0: the half-open span containing t (the last non-empty span is closed)
    last = np.nonzero(knots[:-1] < knots[1:])[0][-1]
    b = np.zeros((len(t), len(knots) - 1))
    for i in range(len(knots) - 1):
        inside = (knots[i] <= t) & (t < knots[i + 1])
        if i == last:
            inside |= t == knots[i + 1]
        b[:, i] = inside
    db = np.zeros_like(b)
    for k in range(2, order + 1):
        m = len(knots) - k
        nb = np.zeros((len(t), m))
        nd = np.zeros((len(t), m))
        for i in range(m):
            d1 = knots[i + k - 1] - knots[i]
            d2 = knots[i + k] - knots[i + 1]
            if d1 > 0:
                nb[:, i] += (t - knots[i]) / d1 * b[:, i]
                nd[:, i] += (k - 1) / d1 * b[:, i]
            if d2 > 0:
                nb[:, i] += (knots[i + k] - t) / d2 * b[:, i + 1]
                nd[:, i] -= (k - 1) / d2 * b[:, i + 1]
        b, db = nb, nd
    return b[:, :n], db[:, :n]


def evaluate_nurbs(cps_w, nu, nv, uorder, vorder, uknots, vknots, us, vs):
    """Points and partials on the (us x vs) parameter grid; cps_w is (nv, nu, 4) homogeneous."""
    bu, dbu = bspline_basis(uknots, uorder, us)
    bv, dbv = bspline_basis(vknots, vorder, vs)
    S = np.einsum("ai,bj,jic->abc", bu, bv, cps_w)  # (len(us), len(vs), 4)
    Su = np.einsum("ai,bj,jic->abc", dbu, bv, cps_w)
    Sv = np.einsum("ai,bj,jic->abc", bu, dbv, cps_w)
    w = S[..., 3:4]
    p = S[..., :3] / w
    pu = (Su[..., :3] - p * Su[..., 3:4]) / w
    pv = (Sv[..., :3] - p * Sv[..., 3:4]) / w
    return p, pu, pv


def _knots(shape, diagnostics, axis):
    ps = shape.params
    n, order, knots = ps.find_int(f"n{axis}"), ps.find_int(f"{axis}order"), ps.find_floats(f"{axis}knots")
    if n is None or order is None or knots is None:
        diagnostics.error(shape.loc, f'Shape "nurbs" needs "integer n{axis}", "integer {axis}order" and '
                                     f'"float {axis}knots"; shape ignored')
        return None
    if order < 2 or n < order:
        diagnostics.error(_loc(shape, f"{axis}order", "integer"),
                          f"nurbs needs 2 <= {axis}order <= n{axis}; shape ignored")
        return None
    if len(knots) != n + order or np.any(np.diff(knots) < 0):
        diagnostics.error(_loc(shape, f"{axis}knots", "float"),
                          f'"float {axis}knots" needs {n + order} non-decreasing values (has {len(knots)}); '
                          "shape ignored")
        return None
    t0 = ps.find_float(f"{axis}0", knots[order - 1])
    t1 = ps.find_float(f"{axis}1", knots[n])
    return n, order, knots, t0, t1


def build_nurbs(shape, diagnostics):
    ku, kv = _knots(shape, diagnostics, "u"), _knots(shape, diagnostics, "v")
    if ku is None or kv is None:
        return None
    nu, uorder, uknots, u0, u1 = ku
    nv, vorder, vknots, v0, v1 = kv
    ps = shape.params
    P = ps.find_points("P")
    Pw = ps.find_floats("Pw")
    if P is not None:
        if len(P) != nu * nv:
            diagnostics.error(_loc(shape, "P", "point"), f'"point P" has {len(P)} points, nu*nv = {nu * nv}; '
                                                         "shape ignored")
            return None
        cps = np.c_[P, np.ones(len(P))]
    elif Pw is not None:
        if len(Pw) != 4 * nu * nv:
            diagnostics.error(_loc(shape, "Pw", "float"), f'"float Pw" has {len(Pw)} values, 4*nu*nv = '
                                                          f"{4 * nu * nv}; shape ignored")
            return None
        cps = Pw.reshape(-1, 4).copy()
        if np.any(cps[:, 3] <= 0):
            diagnostics.error(_loc(shape, "Pw", "float"), "nurbs weights must be > 0; shape ignored")
            return None
        # Pw holds homogeneous (w x, w y, w z, w): P = sum N Pw.xyz / sum N w
    else:
        diagnostics.error(shape.loc, 'Shape "nurbs" needs "point P" or "float Pw"; shape ignored')
        return None
    cps = cps.reshape(nv, nu, 4)
    us = np.linspace(u0, u1, DICE)
    vs = np.linspace(v0, v1, DICE)
    p, pu, pv = evaluate_nurbs(cps, nu, nv, uorder, vorder, uknots, vknots, us, vs)
    n = np.cross(pu, pv)
    ln = np.linalg.norm(n, axis=-1, keepdims=True)
    n = np.divide(n, ln, out=np.zeros_like(n), where=ln > 0)
    uu, vv = np.meshgrid(us, vs, indexing="ij")
    # vertex (a, b) = (u index, v index) at a*DICE + b; grid_triangles winds along dP/du x dP/dv
    return finish_mesh(p.reshape(-1, 3), grid_triangles(DICE - 1, DICE - 1), n.reshape(-1, 3),
                       np.stack([uu.ravel(), vv.ravel()], 1), shape.world_from_object)
