"""LBVH construction, second half: bottom-up bounds with atomic counters (the second child to arrive
computes its parent), an SAH-driven leaf collapse decided in the same pass (a subtree becomes one leaf when
that is cheaper and it holds at most max_leaf primitives), then the traversal layout (child boxes stored
in the parent, see bvh_common.py) and the segment roots in (ref, cnt) form.
"""

import warp as wp

from luxwarp.kernels.bvh_common import (box_area, encode_ref, int_bits_as_float, load_float_coherent,
                                        load_vec3_coherent, memory_fence, sah_collapse)  # fmt: skip

wp.set_module_options({"enable_backward": False})


@wp.kernel
def propagate_bounds(
    order: wp.array(dtype=wp.int32),
    prim_lower: wp.array(dtype=wp.vec3),
    prim_upper: wp.array(dtype=wp.vec3),
    leaf_parent: wp.array(dtype=wp.int32),
    node_parent: wp.array(dtype=wp.int32),
    node_child: wp.array(dtype=wp.vec2i),
    node_range: wp.array(dtype=wp.vec2i),
    c_trav: float,
    c_isect: float,
    max_leaf: int,
    counters: wp.array(dtype=wp.int32),
    node_lo: wp.array(dtype=wp.vec3),
    node_hi: wp.array(dtype=wp.vec3),
    node_cost: wp.array(dtype=float),
    node_collapse: wp.array(dtype=wp.int32),
):
    """One thread per leaf slot walks up; costs are area-weighted (divide by the root area for the SAH)."""
    k = wp.tid()
    node = leaf_parent[k]
    while node >= 0:
        memory_fence()  # our writes below the counter must be visible before the sibling's thread reads them
        if wp.atomic_add(counters, node, 1) == 0:
            return
        memory_fence()
        ch = node_child[node]
        lo0 = wp.vec3()
        hi0 = wp.vec3()
        lo1 = wp.vec3()
        hi1 = wp.vec3()
        cost0 = float(0.0)
        cost1 = float(0.0)
        if ch[0] < 0:
            p = order[-ch[0] - 1]
            lo0 = prim_lower[p]
            hi0 = prim_upper[p]
            cost0 = c_isect * box_area(lo0, hi0)
        else:
            lo0 = load_vec3_coherent(node_lo, ch[0])
            hi0 = load_vec3_coherent(node_hi, ch[0])
            cost0 = load_float_coherent(node_cost, ch[0])
        if ch[1] < 0:
            p = order[-ch[1] - 1]
            lo1 = prim_lower[p]
            hi1 = prim_upper[p]
            cost1 = c_isect * box_area(lo1, hi1)
        else:
            lo1 = load_vec3_coherent(node_lo, ch[1])
            hi1 = load_vec3_coherent(node_hi, ch[1])
            cost1 = load_float_coherent(node_cost, ch[1])
        lo = wp.min(lo0, lo1)
        hi = wp.max(hi0, hi1)
        area = box_area(lo, hi)
        r = node_range[node]
        count = r[1] - r[0] + 1
        decision = sah_collapse(area, count, cost0, cost1, c_trav, c_isect, max_leaf)
        node_lo[node] = lo
        node_hi[node] = hi
        node_cost[node] = decision[0]
        node_collapse[node] = int(decision[1])
        node = node_parent[node]


@wp.func
def child_ref(c: int, node_range: wp.array(dtype=wp.vec2i), node_collapse: wp.array(dtype=wp.int32)) -> int:
    """Raw reference -> encoded reference of the traversal layout."""
    if c < 0:
        return encode_ref(-c - 1, 1)
    if node_collapse[c] == 1:
        r = node_range[c]
        return encode_ref(r[0], r[1] - r[0] + 1)
    return c


@wp.kernel
def write_nodes(
    order: wp.array(dtype=wp.int32),
    prim_lower: wp.array(dtype=wp.vec3),
    prim_upper: wp.array(dtype=wp.vec3),
    node_child: wp.array(dtype=wp.vec2i),
    node_range: wp.array(dtype=wp.vec2i),
    node_lo: wp.array(dtype=wp.vec3),
    node_hi: wp.array(dtype=wp.vec3),
    node_collapse: wp.array(dtype=wp.int32),
    nodes: wp.array(dtype=wp.vec4),
):
    i = wp.tid()
    ch = node_child[i]
    lo0 = wp.vec3()
    hi0 = wp.vec3()
    lo1 = wp.vec3()
    hi1 = wp.vec3()
    if ch[0] < 0:
        lo0 = prim_lower[order[-ch[0] - 1]]
        hi0 = prim_upper[order[-ch[0] - 1]]
    else:
        lo0 = node_lo[ch[0]]
        hi0 = node_hi[ch[0]]
    if ch[1] < 0:
        lo1 = prim_lower[order[-ch[1] - 1]]
        hi1 = prim_upper[order[-ch[1] - 1]]
    else:
        lo1 = node_lo[ch[1]]
        hi1 = node_hi[ch[1]]
    nodes[4 * i + 0] = wp.vec4(lo0[0], lo0[1], lo0[2], hi0[0])
    nodes[4 * i + 1] = wp.vec4(hi0[1], hi0[2], lo1[0], lo1[1])
    nodes[4 * i + 2] = wp.vec4(lo1[2], hi1[0], hi1[1], hi1[2])
    e0 = int_bits_as_float(child_ref(ch[0], node_range, node_collapse))
    e1 = int_bits_as_float(child_ref(ch[1], node_range, node_collapse))
    nodes[4 * i + 3] = wp.vec4(e0, e1, 0.0, 0.0)


@wp.kernel
def finalize_roots(
    seg_root_raw: wp.array(dtype=wp.int32),
    node_range: wp.array(dtype=wp.vec2i),
    node_collapse: wp.array(dtype=wp.int32),
    empty_marker: int,
    seg_root: wp.array(dtype=wp.int32),
):
    s = wp.tid()
    raw = seg_root_raw[s]
    if raw == empty_marker:
        seg_root[s] = -1
    else:
        seg_root[s] = child_ref(raw, node_range, node_collapse)
