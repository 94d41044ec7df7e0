"""Host driver of the LBVH build (Warp launches only, no host round trip): primitive boxes (+ segment id
per primitive, grouped by segment) -> Tree (traversal layout of bvh_common.py, slot order, one root per
segment, per-segment box). Used for both levels: triangles of all meshes, and instances.
"""

from dataclasses import dataclass

import numpy as np
import warp as wp

from luxwarp.kernels import bvh_build, bvh_refit
from luxwarp.kernels.bvh_common import MAX_LEAF_SIZE, MAX_SLOTS

EMPTY_RAW = 2**31 - 1  # raw segment root before emission: segment has no primitive


@dataclass
class Tree:
    bounds: wp.array  # vec4, 3 per node: the two child boxes
    child: wp.array  # vec2i per node: encoded child references
    order: wp.array  # int32 per slot: primitive index
    roots: wp.array  # int32 per segment: encoded root reference (-1 = empty)
    seg_lower: wp.array  # vec3 per segment: box of its primitives
    seg_upper: wp.array
    n_prims: int
    n_nodes: int


def _morton_bits(n_seg):
    seg_bits = max(0, (n_seg - 1).bit_length())
    bits = min(21, (63 - seg_bits) // 3)
    if bits < 4:
        raise ValueError(f"build_tree: too many segments ({n_seg}) for the Morton key")
    return bits, seg_bits


def build_tree(lower, upper, seg, n_seg, device, max_leaf=8, c_trav=1.0, c_isect=1.0):
    """lower/upper: wp.array(vec3) primitive boxes; seg: wp.array(int32) nondecreasing segment ids."""
    n = lower.shape[0]
    if n >= MAX_SLOTS:
        raise ValueError(f"build_tree: {n} primitives exceed the limit of {MAX_SLOTS - 1}")
    max_leaf = max(1, min(int(max_leaf), MAX_LEAF_SIZE))
    seg_clo = wp.full(n_seg, wp.vec3(3.0e38), dtype=wp.vec3, device=device)
    seg_chi = wp.full(n_seg, wp.vec3(-3.0e38), dtype=wp.vec3, device=device)
    seg_blo = wp.full(n_seg, wp.vec3(3.0e38), dtype=wp.vec3, device=device)
    seg_bhi = wp.full(n_seg, wp.vec3(-3.0e38), dtype=wp.vec3, device=device)
    if n == 0:
        empty = wp.full(n_seg, -1, dtype=wp.int32, device=device)
        return Tree(wp.zeros(3, dtype=wp.vec4, device=device), wp.zeros(1, dtype=wp.vec2i, device=device),
                    wp.zeros(1, dtype=wp.int32, device=device), empty, seg_blo, seg_bhi, 0, 0)
    chunks = (n + bvh_build.REDUCE_CHUNK - 1) // bvh_build.REDUCE_CHUNK
    wp.launch(bvh_build.reduce_segment_bounds, chunks, inputs=[lower, upper, seg, n],
              outputs=[seg_clo, seg_chi, seg_blo, seg_bhi], device=device)
    bits, seg_bits = _morton_bits(n_seg)
    keys = wp.empty(2 * n, dtype=wp.uint64, device=device)
    order = wp.empty(2 * n, dtype=wp.int32, device=device)
    wp.launch(bvh_build.compute_morton_codes, n, inputs=[lower, upper, seg, seg_clo, seg_chi, bits],
              outputs=[keys, order], device=device)
    wp.utils.radix_sort_pairs(keys, order, n, 0, 3 * bits + seg_bits)
    m = max(n - 1, 1)
    seg_raw = wp.full(n_seg, EMPTY_RAW, dtype=wp.int32, device=device)
    node_child = wp.empty(m, dtype=wp.vec2i, device=device)
    node_range = wp.empty(m, dtype=wp.vec2i, device=device)
    node_parent = wp.empty(m, dtype=wp.int32, device=device)
    leaf_parent = wp.empty(n, dtype=wp.int32, device=device)
    bounds = wp.zeros(3 * m, dtype=wp.vec4, device=device)
    child = wp.zeros(m, dtype=wp.vec2i, device=device)
    roots = wp.empty(n_seg, dtype=wp.int32, device=device)
    if n == 1:
        leaf_parent.fill_(-1)
        node_collapse = wp.zeros(m, dtype=wp.int32, device=device)
        node_range.fill_(wp.vec2i(0, 0))
    else:
        wp.launch(bvh_build.emit_hierarchy, n - 1, inputs=[keys, n, 3 * bits],
                  outputs=[node_child, node_range, node_parent, leaf_parent, seg_raw], device=device)
        counters = wp.zeros(m, dtype=wp.int32, device=device)
        node_lo = wp.empty(m, dtype=wp.vec3, device=device)
        node_hi = wp.empty(m, dtype=wp.vec3, device=device)
        node_cost = wp.empty(m, dtype=float, device=device)
        node_collapse = wp.empty(m, dtype=wp.int32, device=device)
        wp.launch(bvh_refit.propagate_bounds, n,
                  inputs=[order, lower, upper, leaf_parent, node_parent, node_child, node_range,
                          float(c_trav), float(c_isect), max_leaf],
                  outputs=[counters, node_lo, node_hi, node_cost, node_collapse], device=device)
        wp.launch(bvh_refit.write_nodes, n - 1,
                  inputs=[order, lower, upper, node_child, node_range, node_lo, node_hi, node_collapse],
                  outputs=[bounds, child], device=device)
    wp.launch(bvh_build.find_single_leaf_roots, n, inputs=[keys, n, 3 * bits], outputs=[seg_raw], device=device)
    wp.launch(bvh_refit.finalize_roots, n_seg, inputs=[seg_raw, node_range, node_collapse, EMPTY_RAW],
              outputs=[roots], device=device)
    return Tree(bounds, child, order, roots, seg_blo, seg_bhi, n, n - 1)


def tree_to_numpy(tree):
    """(bounds (m,2,2,3): child, lo/hi, xyz; child refs (m,2); roots) on the host, for statistics and tests."""
    b = tree.bounds.numpy().reshape(-1, 12)
    lo0, hi0 = b[:, 0:3], b[:, 3:6]
    lo1, hi1 = b[:, 6:9], b[:, 9:12]
    boxes = np.stack([np.stack([lo0, hi0], 1), np.stack([lo1, hi1], 1)], 1)
    return boxes, tree.child.numpy().reshape(-1, 2), tree.roots.numpy()


def tree_stats(tree, root):
    """depth (levels of inner nodes + 1), nodes, leaves, SAH cost (c_trav = c_isect = 1) below `root`."""
    if root == -1:
        return {"depth": 0, "nodes": 0, "leaves": 0, "sah": 0.0}
    boxes, child, _ = tree_to_numpy(tree)
    ext = np.maximum(boxes[:, :, 1] - boxes[:, :, 0], 0.0).astype(np.float64)
    area = 2.0 * (ext[..., 0] * ext[..., 1] + ext[..., 1] * ext[..., 2] + ext[..., 2] * ext[..., 0])
    if root < 0:
        return {"depth": 1, "nodes": 0, "leaves": 1, "sah": float(((-root - 1) & 15))}
    lo = np.minimum(boxes[root, 0, 0], boxes[root, 1, 0])
    hi = np.maximum(boxes[root, 0, 1], boxes[root, 1, 1])
    e = np.maximum(hi - lo, 0.0).astype(np.float64)
    root_area = max(2.0 * (e[0] * e[1] + e[1] * e[2] + e[2] * e[0]), 1e-30)
    frontier = np.array([root])
    depth, nodes, leaves, cost = 0, 0, 0, root_area  # the root box is always entered
    while frontier.size:
        depth += 1
        nodes += frontier.size
        refs = child[frontier]  # (k, 2)
        a = area[frontier]
        is_leaf = refs < 0
        cnt = np.where(is_leaf, (-refs - 1) & 15, 0)
        leaves += int(is_leaf.sum())
        cost += float((a * cnt).sum()) + float(a[~is_leaf].sum())
        frontier = refs[~is_leaf]
    return {"depth": depth + 1, "nodes": nodes, "leaves": leaves, "sah": cost / root_area}
