"""Triangle meshes from Shape parameters: trianglemesh / waldtrianglemesh /
barytrianglemesh / mesh / loopsubdiv, plus the refinement shared with plymesh
(Loop subdivision, displacement, smooth normals).

In: a Shape (or arrays read from a PLY file) and Diagnostics. Out: a
`TriangleMesh` in OBJECT space. Index and count problems are reported at the
parameter's FileLoc, following LuxRender 0.8 (`shapes/mesh.cpp`, fact sheet §4.2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .subdivision import consistent_winding, loop_subdivide, vertex_normals

MAX_SUBDIV_TRIANGLES = 1 << 25  # Loop levels are capped so that a mesh stays below ~33M triangles


@dataclass
class TriangleMesh:
    """Object-space triangles. The front is counter-clockwise (right-hand rule) in
    object space; flip it iff shape.reverse_orientation. `normals` are object-space
    shading normals as given (transform with the inverse transpose; LuxRender negates
    them iff the raw ReverseOrientation flag is set). uvs None means (0.5, 0.5)."""

    positions: np.ndarray  # (N, 3) float32
    indices: np.ndarray  # (M, 3) int32
    normals: np.ndarray | None = None  # (N, 3) float32
    uvs: np.ndarray | None = None  # (N, 2) float32

    @property
    def triangle_count(self) -> int:
        return len(self.indices)


def _loc(shape, name, type_word):
    p = shape.params.params.get((type_word, name))
    return p.loc if p is not None else shape.loc


def finish_mesh(positions, tris, normals, uvs, world_from_object=None) -> TriangleMesh:
    """Drop zero-area triangles, apply LuxRender's "N disagrees on all three corners:
    swap vertices 1 and 2" rule (in world space), cast to the device dtypes."""
    pos = np.asarray(positions, np.float64)
    tri = np.asarray(tris, np.int64).reshape(-1, 3)
    if len(tri):
        ng = np.cross(pos[tri[:, 1]] - pos[tri[:, 0]], pos[tri[:, 2]] - pos[tri[:, 0]])
        area2 = np.linalg.norm(ng, axis=1)
        keep = np.isfinite(area2) & (area2 > 0.0)
        tri, ng = tri[keep], ng[keep]
        if normals is not None and len(tri):
            m = np.eye(3) if world_from_object is None else np.asarray(world_from_object, float)[:3, :3]
            try:
                inv_t = np.linalg.inv(m).T  # normals (and the geometric normal) transform by M^-T
            except np.linalg.LinAlgError:
                inv_t = np.eye(3)
            n = np.asarray(normals, np.float64) @ inv_t.T
            g = ng @ inv_t.T
            dots = np.einsum("fkc,fc->fk", n[tri], g)
            flip = np.all(dots < 0.0, axis=1)
            tri[flip] = tri[flip][:, [0, 2, 1]]
    return TriangleMesh(
        pos.astype(np.float32), tri.astype(np.int32),
        None if normals is None else np.asarray(normals, np.float32),
        None if uvs is None else np.asarray(uvs, np.float32),
    )


def _read_vertex_data(shape, diagnostics):
    """P, N, uv of a mesh-type shape with LuxRender's count rules; None on error."""
    ps = shape.params
    P = ps.find_points("P")
    if P is None or len(P) == 0:
        diagnostics.error(shape.loc, f'Shape "{shape.type}" needs "point P"; shape ignored')
        return None
    n = len(P)
    N = ps.find_normals("N")
    if N is not None and len(N) != n:
        diagnostics.warning(_loc(shape, "N", "normal"),
                            f'"normal N" has {len(N)} normals for {n} points; normals ignored')
        N = None
    uv = None
    for name in ("uv", "st"):
        vals = ps.find_floats(name)
        if vals is None:
            continue
        if len(vals) != 2 * n:
            diagnostics.warning(_loc(shape, name, "float"),
                                f'"float {name}" has {len(vals)} values for {n} points (need {2 * n}); ignored')
        else:
            uv = vals.reshape(n, 2)
        break
    if not np.all(np.isfinite(P)):
        diagnostics.error(_loc(shape, "P", "point"), '"point P" contains NaN or infinity; shape ignored')
        return None
    return P, N, uv


def _read_indices(shape, diagnostics, n):
    """Triangles from indices/triindices and quadindices (split (0,1,2),(0,2,3)); None on error."""
    ps = shape.params
    parts = []
    for name in ("indices", "triindices"):
        idx = ps.find_ints(name)
        if idx is None:
            continue
        if len(idx) % 3:
            diagnostics.error(_loc(shape, name, "integer"),
                              f'"integer {name}" has {len(idx)} values, not a multiple of 3; shape ignored')
            return None
        parts.append((name, idx.reshape(-1, 3)))
        break
    quads = ps.find_ints("quadindices")
    if quads is not None:
        if len(quads) % 4:
            diagnostics.error(_loc(shape, "quadindices", "integer"),
                              f'"integer quadindices" has {len(quads)} values, not a multiple of 4; shape ignored')
            return None
        q = quads.reshape(-1, 4)
        parts.append(("quadindices", np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]])))
    if not parts:
        diagnostics.error(shape.loc, f'Shape "{shape.type}" needs "integer indices"; shape ignored')
        return None
    for name, t in parts:
        if len(t) and (t.min() < 0 or t.max() >= n):
            bad = int(t.max()) if t.max() >= n else int(t.min())
            diagnostics.error(_loc(shape, name, "integer"),
                              f'"integer {name}" refers to vertex {bad} but "point P" has {n} points; shape ignored')
            return None
    return np.concatenate([t for _, t in parts])


def build_triangle_mesh(shape, diagnostics) -> TriangleMesh | None:
    """trianglemesh / waldtrianglemesh / barytrianglemesh / mesh / loopsubdiv."""
    data = _read_vertex_data(shape, diagnostics)
    if data is None:
        return None
    P, N, uv = data
    tris = _read_indices(shape, diagnostics, len(P))
    if tris is None:
        return None
    ps = shape.params
    levels = ps.find_int("nsubdivlevels")
    if levels is None:
        levels = ps.find_int("nlevels", 0)
    return refine_mesh(shape, diagnostics, P, tris, N, uv, levels)


def refine_mesh(shape, diagnostics, P, tris, N, uv, levels) -> TriangleMesh:
    """Subdivision + displacement as LuxRender's mesh/plymesh do, then finish_mesh."""
    ps = shape.params
    scheme = ps.find_string("subdivscheme", "loop")
    dmap = ps.find_string("displacementmap", "")
    if scheme not in ("loop", "microdisplacement"):
        diagnostics.warning(_loc(shape, "subdivscheme", "string"),
                            f'unknown subdivscheme "{scheme}"; using "loop"')
    if scheme == "microdisplacement" and (levels > 0 or dmap):
        diagnostics.warn_once(("microdisplacement",), _loc(shape, "subdivscheme", "string"),
                              'subdivscheme "microdisplacement" is approximated by Loop subdivision '
                              'followed by vertex displacement')
    if scheme == "microdisplacement" and levels > 2:
        levels = 2  # its nsubdivlevels sets a per-triangle micro-grid, not Loop steps
    cap = levels
    while cap > 0 and len(tris) * 4**cap > MAX_SUBDIV_TRIANGLES:
        cap -= 1
    if cap < levels:
        diagnostics.warning(_loc(shape, "nsubdivlevels", "integer"),
                            f"nsubdivlevels {levels} would make {len(tris) * 4**levels} triangles; using {cap}")
        levels = cap
    if dmap and levels < 1:
        # LuxRender's Refine returns early below one level: the map is never applied
        diagnostics.warning(_loc(shape, "displacementmap", "string"),
                            "displacementmap needs nsubdivlevels >= 1 (as in LuxRender 0.8); not applied")
    if levels > 0 and not consistent_winding(tris):
        diagnostics.warning(shape.loc, "inconsistent vertex winding in mesh: not subdivided (as LuxRender)")
        levels = 0
    if levels > 0:
        sharp = bool(ps.find_bool("dmsharpboundary", False))
        P, tris, uv = loop_subdivide(P, tris, uv, levels, sharp_boundary=sharp)
        N = None  # cage normals do not survive refinement
        if dmap:
            P = _displace(shape, diagnostics, dmap, P, tris, uv)
        if ps.find_bool("dmnormalsmooth", True):
            N = vertex_normals(P, tris)
    return finish_mesh(P, tris, N, uv, shape.world_from_object)


def _displace(shape, diagnostics, dmap, P, tris, uv):
    """P <- P - (dmscale * D + dmoffset) * n (fact sheet §4.2), D evaluated on the host."""
    from .textures_host import evaluate_float_texture

    tex = shape.textures.get("displacementmap") if getattr(shape, "textures", None) else None
    loc = _loc(shape, "displacementmap", "string")
    if tex is None:
        diagnostics.warning(loc, f'displacement map texture "{dmap}" was not found; no displacement')
        return P
    world = (np.c_[P, np.ones(len(P))] @ np.asarray(shape.world_from_object).T)[:, :3]
    # LuxRender evaluates the map at the vertex's world point with its uv, or (x, y) of that point
    D = evaluate_float_texture(tex, world, uv if uv is not None else world[:, :2])
    if D is None:
        diagnostics.warning(loc, f'displacement map "{dmap}" (texture type "{tex.type}") cannot be evaluated '
                                 'on the host; no displacement')
        return P
    scale = shape.params.find_float("dmscale", 0.1)
    offset = shape.params.find_float("dmoffset", 0.0)
    n = vertex_normals(P, tris)
    return P - (scale * np.asarray(D, float) + offset)[:, None] * n
