"""Loop subdivision of triangle meshes (with boundary rules), vectorised in NumPy.

In: positions (N,3), triangles (M,3), optional per-vertex uv (N,2), a level count.
Out: the refined (positions, triangles, uvs); each level splits every triangle in
four, and the result is pushed to the limit surface. Rules follow the Loop scheme as
LuxRender 0.8 uses it (`shapes/loopsubdiv.cpp`, pbrt-style): interior vertex weight
beta = 3/16 (valence 3) or 3/(8k); boundary vertices 3/4 + 1/8 + 1/8 along the
boundary; limit masks gamma = 1/(k + 3/(8 beta)) and 3/5 + 1/5 + 1/5;
`sharp_boundary` keeps boundary vertices fixed.
"""

from __future__ import annotations

import numpy as np


def _edges(tris: np.ndarray):
    """Unique undirected edges, the edge of each triangle side, and faces per edge."""
    sides = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])  # side s of face f at s*M+f
    key = np.sort(sides, axis=1)
    edges, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    return edges, inverse.reshape(-1), counts


def loop_beta(valence: np.ndarray) -> np.ndarray:
    k = np.maximum(valence, 1).astype(np.float64)
    return np.where(valence == 3, 3.0 / 16.0, 3.0 / (8.0 * k))


def loop_gamma(valence: np.ndarray) -> np.ndarray:
    """Weight of each one-ring neighbour in the limit-position mask."""
    k = np.maximum(valence, 1).astype(np.float64)
    return 1.0 / (k + 3.0 / (8.0 * loop_beta(valence)))


def _vertex_rule(attr, edges, boundary_edge, n_verts, sharp_boundary, limit=False):
    """New positions (or uvs) of the original vertices; with limit=True, their
    positions on the limit surface (interior weight gamma, boundary 3/5, 1/5, 1/5)."""
    a, b = edges[:, 0], edges[:, 1]
    dim = attr.shape[1]
    ring = np.zeros((n_verts, dim))
    valence = np.zeros(n_verts, np.int64)
    np.add.at(ring, a, attr[b])
    np.add.at(ring, b, attr[a])
    np.add.at(valence, a, 1)
    np.add.at(valence, b, 1)
    beta = (loop_gamma(valence) if limit else loop_beta(valence))[:, None]
    out = (1.0 - valence[:, None] * beta) * attr + beta * ring
    out[valence == 0] = attr[valence == 0]
    # boundary vertices: only their two boundary neighbours count
    ba, bb = a[boundary_edge], b[boundary_edge]
    bring = np.zeros((n_verts, dim))
    bcount = np.zeros(n_verts, np.int64)
    np.add.at(bring, ba, attr[bb])
    np.add.at(bring, bb, attr[ba])
    np.add.at(bcount, ba, 1)
    np.add.at(bcount, bb, 1)
    on_boundary = bcount > 0
    regular = bcount == 2
    w = 0.2 if limit else 0.125
    out[regular] = (1.0 - 2.0 * w) * attr[regular] + w * bring[regular]
    fixed = on_boundary & (~regular | sharp_boundary)  # corners of non-manifold fans stay put
    out[fixed] = attr[fixed]
    return out


def _edge_rule(attr, tris, edges, side_edge, counts):
    """Positions (or uvs) of the new edge vertices."""
    opposite = np.concatenate([tris[:, 2], tris[:, 0], tris[:, 1]])  # vertex facing each side
    opp_sum = np.zeros((len(edges), attr.shape[1]))
    np.add.at(opp_sum, side_edge, attr[opposite])
    mid = attr[edges[:, 0]] + attr[edges[:, 1]]
    interior = counts == 2
    out = 0.5 * mid
    out[interior] = 0.375 * mid[interior] + 0.125 * opp_sum[interior]
    return out


def consistent_winding(tris) -> bool:
    """False when some edge is used twice in the same direction (LuxRender then
    refuses to subdivide: "Inconsistent vertex winding in mesh")."""
    t = np.asarray(tris, np.int64)
    if len(t) == 0:
        return True
    sides = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    return len(np.unique(sides, axis=0)) == len(sides)


def push_to_limit(positions, tris, uvs=None, sharp_boundary: bool = False):
    """Move every vertex to its position on the Loop limit surface (uv alike)."""
    pos = np.asarray(positions, np.float64)
    edges, _, counts = _edges(np.asarray(tris, np.int64))
    boundary_edge = counts != 2
    pos = _vertex_rule(pos, edges, boundary_edge, len(pos), sharp_boundary, limit=True)
    if uvs is not None:
        uvs = _vertex_rule(np.asarray(uvs, np.float64), edges, boundary_edge, len(pos), sharp_boundary, limit=True)
    return pos, uvs


def loop_subdivide(positions, tris, uvs=None, levels: int = 1, sharp_boundary: bool = False, limit: bool = True):
    """Apply `levels` Loop steps, then (limit=True, as LuxRender does) push the
    vertices to the limit surface; returns (positions, triangles, uvs|None)."""
    pos = np.asarray(positions, np.float64)
    tri = np.asarray(tris, np.int64)
    uv = None if uvs is None else np.asarray(uvs, np.float64)
    levels = max(int(levels), 0)
    for _ in range(levels):
        if len(tri) == 0:
            break
        n = len(pos)
        m = len(tri)
        edges, side_edge, counts = _edges(tri)
        boundary_edge = counts != 2  # open edges (and non-manifold ones) follow the crease rule
        new_pos = [_vertex_rule(pos, edges, boundary_edge, n, sharp_boundary),
                   _edge_rule(pos, tri, edges, side_edge, counts)]
        if uv is not None:
            # uv is interpolated with the same masks (LuxRender does the same)
            uv = np.concatenate([_vertex_rule(uv, edges, boundary_edge, n, sharp_boundary),
                                 _edge_rule(uv, tri, edges, side_edge, counts)])
        pos = np.concatenate(new_pos)
        e = side_edge.reshape(3, m) + n  # new vertex index of sides (01, 12, 20)
        e01, e12, e20 = e
        v0, v1, v2 = tri[:, 0], tri[:, 1], tri[:, 2]
        tri = np.concatenate([np.stack([v0, e01, e20], 1), np.stack([e01, v1, e12], 1),
                              np.stack([e20, e12, v2], 1), np.stack([e01, e12, e20], 1)])
    if limit and levels > 0 and len(tri):
        pos, uv = push_to_limit(pos, tri, uv, sharp_boundary)
    return pos, tri.astype(np.int32), uv


def vertex_normals(positions, tris, weighted: bool = True) -> np.ndarray:
    """Smooth per-vertex normals from the faces around each vertex.

    weighted=True: area-weighted (our stand-in for Loop limit normals);
    weighted=False: average of unit face normals (LuxRender's plymesh `smooth`)."""
    p = np.asarray(positions, np.float64)
    t = np.asarray(tris, np.int64)
    fn = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    if not weighted:
        length = np.linalg.norm(fn, axis=1, keepdims=True)
        fn = np.divide(fn, length, out=np.zeros_like(fn), where=length > 0)
    vn = np.zeros_like(p)
    for k in range(3):
        np.add.at(vn, t[:, k], fn)
    length = np.linalg.norm(vn, axis=1, keepdims=True)
    return np.divide(vn, length, out=np.zeros_like(vn), where=length > 0)
