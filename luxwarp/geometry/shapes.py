"""Shape entities -> geometry parts, for every shape type luxwarp knows.

In: a `Shape` (its ParamSet, type and FileLoc), the scene's base folder for
relative file names, and Diagnostics. Out: a list of parts in OBJECT space, each
a `TriangleMesh` or an analytic `Quadric`; the caller applies
shape.world_from_object and flips the front iff shape.reverse_orientation.
Problems become diagnostics at the offending parameter; a bad shape gives [].
"""

from __future__ import annotations

import math
import os

import numpy as np

from .heightfield import build_heightfield
from .meshes import TriangleMesh, _loc, build_triangle_mesh, finish_mesh, refine_mesh
from .nurbs import build_nurbs
from .ply import PlyError, read_ply
from ..scene.assets import resolve_asset
from .quadrics_host import QUADRIC_TYPES, Quadric, grid_triangles, pack_quadrics, quadric_area, quadric_bounds, \
    quadric_from_shape, tessellate_quadric
from .subdivision import vertex_normals

MESH_TYPES = frozenset({"trianglemesh", "waldtrianglemesh", "barytrianglemesh", "mesh", "loopsubdiv"})
PLANE_HALF_SIZE = 1.0e4  # the 1.x-era infinite `plane`, as a large square

__all__ = ["TriangleMesh", "Quadric", "build_shape", "shape_area", "tessellate_part", "SHAPE_TYPES",
           "quadric_bounds", "quadric_area", "pack_quadrics"]


def build_plymesh(shape, base_dir, diagnostics):
    ps = shape.params
    name = ps.find_string("filename")
    loc = _loc(shape, "filename", "string")
    if not name:
        diagnostics.error(shape.loc, 'Shape "plymesh" needs "string filename"; shape ignored')
        return None
    try:
        ply = read_ply(_resolve(base_dir, name))
    except PlyError as e:
        diagnostics.error(loc, f"{e}; shape ignored")
        return None
    if ply.skipped_faces:
        diagnostics.warning(loc, f"{ply.skipped_faces} faces of {name} are neither triangles nor quads; skipped")
    normals = ply.normals
    if ps.find_bool("smooth", False) or normals is None:
        # LuxRender recomputes: the plain average of the unit normals of the incident triangles
        normals = vertex_normals(ply.positions, ply.faces, weighted=False)
    levels = ps.find_int("nsubdivlevels", 0)  # plymesh has no `nlevels` alias
    return refine_mesh(shape, diagnostics, ply.positions, ply.faces, normals, ply.uvs, levels)


def _resolve(base_dir, name):
    """As LuxRender finds it (main folder, else the bare name there); when absent, the
    plain path, so the reader's error names the file the scene asked for."""
    found = resolve_asset(base_dir, name)
    if found is not None:
        return found
    return name if os.path.isabs(name) else os.path.join(base_dir or ".", name)


def build_stlmesh(shape, base_dir, diagnostics):
    """`stlmesh` (in 0.8's source, undocumented): welded STL triangles, optional recentring."""
    from .stl import StlError, read_stl

    name = shape.params.find_string("filename")
    if not name:
        diagnostics.error(shape.loc, 'Shape "stlmesh" needs "string filename"; shape ignored')
        return None
    try:
        pos, tris = read_stl(_resolve(base_dir, name))
    except StlError as e:
        diagnostics.error(_loc(shape, "filename", "string"), f"{e}; shape ignored")
        return None
    if shape.params.find_bool("recenter_mesh", False) and len(pos):
        pos = pos - 0.5 * (pos.min(0) + pos.max(0))  # bounding-box centre to the origin
    levels = shape.params.find_int("nsubdivlevels", 0)
    return refine_mesh(shape, diagnostics, pos, tris, None, None, levels)


def build_box(shape):
    """1.x-era `box`: an axis-aligned box of width (x), height (y), depth (z) centred at the origin."""
    ps = shape.params
    half = 0.5 * np.array([ps.find_float("width", 1.0), ps.find_float("height", 1.0), ps.find_float("depth", 1.0)])
    corners = np.array([[x, y, z] for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)], float) * half
    quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]  # outward
    tris = [t for q in quads for t in ([q[0], q[1], q[2]], [q[0], q[2], q[3]])]
    return finish_mesh(corners, tris, None, None)


def build_plane(shape):
    """1.x-era infinite `plane` through the origin with normal N (or n): a large square."""
    ps = shape.params
    n = ps.find_normal("N")
    if n is None:
        n = ps.find_normal("n", np.array([0.0, 0.0, 1.0]))
    n = np.asarray(n, float) / (np.linalg.norm(n) or 1.0)
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    s = np.cross(n, a)
    s /= np.linalg.norm(s)
    t = np.cross(n, s)  # (s, t, n) right-handed: s x t = n, so (0,1,2) winds toward n
    h = PLANE_HALF_SIZE
    pos = np.array([-s - t, s - t, s + t, -s + t]) * h
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    return finish_mesh(pos, [[0, 1, 2], [0, 2, 3]], None, uv)


def build_torus(shape, nu=96, nv=48):
    """`torus` (in 0.8's source, not its docs): tessellated, with exact normals."""
    ps = shape.params
    R, r = ps.find_float("majorradius", 1.0), ps.find_float("minorradius", 0.25)
    th0 = math.radians(ps.find_float("thetamin", 0.0))
    th1 = math.radians(ps.find_float("thetamax", 360.0))
    phimax = math.radians(min(max(ps.find_float("phimax", 360.0), 0.0), 360.0))
    u, v = np.meshgrid(np.linspace(0, 1, nu + 1), np.linspace(0, 1, nv + 1), indexing="ij")
    phi, th = u.ravel() * phimax, th0 + v.ravel() * (th1 - th0)
    ring = R + r * np.cos(th)
    pos = np.stack([np.cos(phi) * ring, np.sin(phi) * ring, r * np.sin(th)], 1)
    nrm = np.stack([np.cos(phi) * np.cos(th), np.sin(phi) * np.cos(th), np.sin(th)], 1)
    return finish_mesh(pos, grid_triangles(nu, nv), nrm, np.stack([u.ravel(), v.ravel()], 1))


def build_shape(shape, base_dir, diagnostics) -> list:
    """The object-space parts of one Shape ([] when it is rejected or not geometry)."""
    kind = shape.type
    if kind in QUADRIC_TYPES:
        q = quadric_from_shape(shape, diagnostics)
        return [] if q is None else [q]
    if kind in MESH_TYPES:
        part = build_triangle_mesh(shape, diagnostics)
    elif kind == "plymesh":
        part = build_plymesh(shape, base_dir, diagnostics)
    elif kind == "stlmesh":
        part = build_stlmesh(shape, base_dir, diagnostics)
    elif kind == "heightfield":
        part = build_heightfield(shape, diagnostics)
    elif kind == "nurbs":
        part = build_nurbs(shape, diagnostics)
    elif kind == "torus":
        diagnostics.warn_once(("torus",), shape.loc, 'Shape "torus" is rendered as a fine triangle mesh')
        part = build_torus(shape)
    elif kind == "box":
        part = build_box(shape)
    elif kind == "plane":
        diagnostics.warn_once(("plane",), shape.loc,
                              f'Shape "plane" (not LuxRender 0.8) is rendered as a square of half-size '
                              f"{PLANE_HALF_SIZE:g}")
        part = build_plane(shape)
    else:
        diagnostics.warning(shape.loc, f'Shape "{kind}" is not supported by luxwarp; shape ignored')
        return []
    if part is None:
        return []
    if part.triangle_count == 0:
        diagnostics.warning(shape.loc, f'Shape "{kind}" has no non-degenerate triangles; shape ignored')
        return []
    return [part]


SHAPE_TYPES = tuple(sorted(QUADRIC_TYPES | MESH_TYPES | {"plymesh", "stlmesh", "heightfield", "nurbs", "torus",
                                                         "box", "plane"}))


def tessellate_part(part, nu: int = 48, nv: int = 24):
    """(positions (N,3) float32, triangles (M,3) int32) of a part, object space."""
    if isinstance(part, Quadric):
        return tessellate_quadric(part, nu, nv)
    return part.positions, part.indices


def shape_area(parts, world_from_object=None) -> float:
    """Total surface area of a shape's parts in world space (LuxRender's area-light A).

    A quadric's area is exact in object space; under a non-uniform transform it is
    taken from a fine tessellation."""
    m = np.eye(4) if world_from_object is None else np.asarray(world_from_object, float)
    lin = m[:3, :3]
    total = 0.0
    for part in parts:
        if isinstance(part, Quadric):
            sv = np.linalg.svd(lin, compute_uv=False)
            if np.allclose(sv, sv[0], rtol=1e-9):
                total += quadric_area(part) * sv[0] ** 2
                continue
            pos, tri = tessellate_quadric(part, 256, 128)
        else:
            pos, tri = part.positions, part.indices
        p = np.asarray(pos, float) @ lin.T
        t = np.asarray(tri)
        total += 0.5 * np.linalg.norm(np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]]), axis=1).sum()
    return float(total)
