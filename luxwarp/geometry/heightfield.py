"""The `heightfield` shape: a grid of heights refined to triangles.

In: a Shape with `nu`, `nv`, `Pz` float[nu*nv]. Out: a TriangleMesh with vertices
(i/(nu-1), j/(nv-1), Pz[i + j*nu]), uv = (x, y) and +z-facing triangles
(LuxRender 0.8 `shapes/heightfield.cpp`, fact sheet §4.3).
"""

from __future__ import annotations

import numpy as np

from .meshes import _loc, finish_mesh
from .quadrics_host import grid_triangles


def build_heightfield(shape, diagnostics):
    ps = shape.params
    nu, nv = ps.find_int("nu"), ps.find_int("nv")
    pz = ps.find_floats("Pz")
    if nu is None or nv is None or pz is None:
        diagnostics.error(shape.loc, 'Shape "heightfield" needs "integer nu", "integer nv" and "float Pz"; '
                                     "shape ignored")
        return None
    if nu < 2 or nv < 2:
        diagnostics.error(_loc(shape, "nu" if nu < 2 else "nv", "integer"),
                          "heightfield needs nu >= 2 and nv >= 2; shape ignored")
        return None
    if len(pz) != nu * nv:
        diagnostics.error(_loc(shape, "Pz", "float"),
                          f'"float Pz" has {len(pz)} values, nu*nv = {nu * nv}; shape ignored')
        return None
    x, y = np.meshgrid(np.arange(nu) / (nu - 1), np.arange(nv) / (nv - 1), indexing="xy")  # (nv, nu)
    pos = np.stack([x.ravel(), y.ravel(), pz], axis=1)  # vertex i + j*nu
    uv = pos[:, :2].copy()
    # grid_triangles numbers vertices a*(nb+1)+b with a the slow index: here a = j (v), b = i (u),
    # and its winding follows d/da x d/db = y x x = -z, so swap two corners to face +z
    tri = grid_triangles(nv - 1, nu - 1)[:, [0, 2, 1]]
    return finish_mesh(pos, tri, None, uv, shape.world_from_object)
