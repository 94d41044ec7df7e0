"""PLOC quality builder (Meister & Bittner 2018): starting from the Morton-sorted primitives, each round every
cluster finds its nearest neighbour (smallest union box area) among RADIUS clusters on each side; mutual
nearest pairs merge into new nodes, and the cluster list is compacted with two scans. Clusters of different
segments (meshes) never merge. The SAH leaf-collapse decision is taken at merge time.
Node ids: 0..n-1 are the leaves (sorted slots), n + k is the k-th inner node created (the root last).
"""

import warp as wp

from luxwarp.kernels.bvh_common import box_area, encode_ref, int_bits_as_float, sah_collapse

wp.set_module_options({"enable_backward": False})


@wp.func
def union_area(alo: wp.vec3, ahi: wp.vec3, blo: wp.vec3, bhi: wp.vec3) -> float:
    e = wp.max(ahi, bhi) - wp.min(alo, blo)
    return e[0] * e[1] + e[1] * e[2] + e[2] * e[0]


@wp.kernel
def init_leaves(
    order: wp.array(dtype=wp.int32),
    prim_lower: wp.array(dtype=wp.vec3),
    prim_upper: wp.array(dtype=wp.vec3),
    prim_seg: wp.array(dtype=wp.int32),
    c_isect: float,
    node_lo: wp.array(dtype=wp.vec3),
    node_hi: wp.array(dtype=wp.vec3),
    node_cost: wp.array(dtype=float),
    node_count: wp.array(dtype=wp.int32),
    node_seg: wp.array(dtype=wp.int32),
    clusters: wp.array(dtype=wp.int32),
):
    k = wp.tid()
    p = order[k]
    lo = prim_lower[p]
    hi = prim_upper[p]
    node_lo[k] = lo
    node_hi[k] = hi
    node_cost[k] = c_isect * box_area(lo, hi)
    node_count[k] = 1
    node_seg[k] = prim_seg[p]
    clusters[k] = k


@wp.kernel
def find_nearest(
    clusters: wp.array(dtype=wp.int32),
    state: wp.array(dtype=wp.int32),
    radius: int,
    node_lo: wp.array(dtype=wp.vec3),
    node_hi: wp.array(dtype=wp.vec3),
    node_seg: wp.array(dtype=wp.int32),
    nn: wp.array(dtype=wp.int32),
):
    """Ties (equal union areas, e.g. coincident boxes) go to the nearer list position, then to the pair that
    starts at an even position, so equal neighbours pair up (0,1), (2,3), ... instead of forming a chain."""
    i = wp.tid()
    n_cur = state[0]
    if i >= n_cur:
        return
    c = clusters[i]
    lo = node_lo[c]
    hi = node_hi[c]
    s = node_seg[c]
    best = float(3.0e38)
    best_rank = int(2147483647)
    best_j = int(-1)
    for j in range(wp.max(i - radius, 0), wp.min(i + radius + 1, n_cur)):
        if j != i:
            cj = clusters[j]
            if node_seg[cj] == s:
                a = union_area(lo, hi, node_lo[cj], node_hi[cj])
                rank = 2 * wp.abs(i - j) + (wp.min(i, j) & 1)
                if a < best or (a == best and rank < best_rank):
                    best = a
                    best_rank = rank
                    best_j = j
    nn[i] = best_j


@wp.kernel
def mark_merges(nn: wp.array(dtype=wp.int32), state: wp.array(dtype=wp.int32), merge_flag: wp.array(dtype=wp.int32),
                keep_flag: wp.array(dtype=wp.int32)):  # fmt: skip
    """merge: i is the lower index of a mutual pair (creates the node); keep: i survives compaction.
    Both are 0 past the live clusters (the launch covers a host-side upper bound)."""
    i = wp.tid()
    if i >= state[0]:
        merge_flag[i] = 0
        keep_flag[i] = 0
        return
    j = nn[i]
    mutual = int(0)
    if j >= 0:
        if nn[j] == i:
            mutual = 1
    merge_flag[i] = wp.where(mutual == 1 and i < j, 1, 0)
    keep_flag[i] = wp.where(mutual == 1 and i > j, 0, 1)


@wp.func
def create_node(
    a: int,
    b: int,
    node: int,
    n_leaves: int,
    c_trav: float,
    c_isect: float,
    max_leaf: int,
    node_lo: wp.array(dtype=wp.vec3),
    node_hi: wp.array(dtype=wp.vec3),
    node_cost: wp.array(dtype=float),
    node_count: wp.array(dtype=wp.int32),
    node_seg: wp.array(dtype=wp.int32),
    node_child: wp.array(dtype=wp.vec2i),
    node_collapse: wp.array(dtype=wp.int32),
):
    """Inner node `node` over clusters a, b: box, primitive count, and the SAH leaf-collapse decision."""
    lo = wp.min(node_lo[a], node_lo[b])
    hi = wp.max(node_hi[a], node_hi[b])
    count = node_count[a] + node_count[b]
    decision = sah_collapse(box_area(lo, hi), count, node_cost[a], node_cost[b], c_trav, c_isect, max_leaf)
    node_lo[node] = lo
    node_hi[node] = hi
    node_cost[node] = decision[0]
    node_count[node] = count
    node_seg[node] = node_seg[a]
    node_child[node - n_leaves] = wp.vec2i(a, b)
    node_collapse[node - n_leaves] = int(decision[1])


@wp.kernel
def merge_and_compact(
    clusters: wp.array(dtype=wp.int32),
    nn: wp.array(dtype=wp.int32),
    merge_flag: wp.array(dtype=wp.int32),
    keep_flag: wp.array(dtype=wp.int32),
    keep_scan: wp.array(dtype=wp.int32),
    state: wp.array(dtype=wp.int32),
    round_index: int,
    n_leaves: int,
    c_trav: float,
    c_isect: float,
    max_leaf: int,
    node_lo: wp.array(dtype=wp.vec3),
    node_hi: wp.array(dtype=wp.vec3),
    node_cost: wp.array(dtype=float),
    node_count: wp.array(dtype=wp.int32),
    node_seg: wp.array(dtype=wp.int32),
    node_child: wp.array(dtype=wp.vec2i),
    node_collapse: wp.array(dtype=wp.int32),
    clusters_out: wp.array(dtype=wp.int32),
    state_out: wp.array(dtype=wp.int32),
    round_info: wp.array(dtype=wp.vec2i),
):
    """Also, by the last live thread: state_out = (clusters left, inner nodes so far, merges of this round)
    and round_info[r] = (first node id, nodes created) for the top-down pass. The state is double-buffered
    (the other threads read `state` meanwhile), so rounds need no host synchronisation."""
    i = wp.tid()
    n_cur = state[0]
    if i == n_cur - 1:
        n_next = keep_scan[i] + keep_flag[i]
        merges = n_cur - n_next
        round_info[round_index] = wp.vec2i(n_leaves + state[1], merges)
        state_out[0] = n_next
        state_out[1] = state[1] + merges
        state_out[2] = merges
        state_out[3] = 0
        state_out[4] = round_index + 1
    if i >= n_cur or keep_flag[i] == 0:
        return
    first_new_id = n_leaves + state[1]
    c = clusters[i]
    if merge_flag[i] == 1:
        j = nn[i]
        a = c
        b = clusters[j]
        node = first_new_id + (j - keep_scan[j])  # removed partners are numbered densely by the keep scan
        create_node(a, b, node, n_leaves, c_trav, c_isect, max_leaf, node_lo, node_hi, node_cost, node_count, node_seg,
                    node_child, node_collapse)  # fmt: skip
        c = node
    clusters_out[keep_scan[i]] = c


@wp.kernel
def place_roots(
    clusters: wp.array(dtype=wp.int32),
    n_roots: int,
    node_count: wp.array(dtype=wp.int32),
    node_offset: wp.array(dtype=wp.int32),
    node_depth: wp.array(dtype=wp.int32),
):
    """The remaining clusters are the segment roots, in segment order: consecutive slot ranges."""
    off = int(0)
    for i in range(n_roots):
        c = clusters[i]
        node_offset[c] = off
        node_depth[c] = 1
        off += node_count[c]


@wp.func
def place_children(
    node: int,
    n_leaves: int,
    node_child: wp.array(dtype=wp.vec2i),
    node_count: wp.array(dtype=wp.int32),
    node_offset: wp.array(dtype=wp.int32),
    node_depth: wp.array(dtype=wp.int32),
    max_depth: wp.array(dtype=wp.int32),
):
    """Children take consecutive slot ranges of their parent's range (the parent is placed already)."""
    ch = node_child[node - n_leaves]
    off = node_offset[node]
    dep = node_depth[node] + 1
    node_offset[ch[0]] = off
    node_offset[ch[1]] = off + node_count[ch[0]]
    node_depth[ch[0]] = dep
    node_depth[ch[1]] = dep
    wp.atomic_max(max_depth, 0, dep)


@wp.kernel
def assign_offsets(
    first_id: int,
    n_leaves: int,
    node_child: wp.array(dtype=wp.vec2i),
    node_count: wp.array(dtype=wp.int32),
    node_offset: wp.array(dtype=wp.int32),
    node_depth: wp.array(dtype=wp.int32),
    max_depth: wp.array(dtype=wp.int32),
):
    """Top-down, one launch per round in reverse order of creation."""
    place_children(first_id + wp.tid(), n_leaves, node_child, node_count, node_offset, node_depth, max_depth)


@wp.func
def layout_ref(
    c: int,
    n_leaves: int,
    node_count: wp.array(dtype=wp.int32),
    node_offset: wp.array(dtype=wp.int32),
    node_collapse: wp.array(dtype=wp.int32),
) -> int:
    if c < n_leaves:
        return encode_ref(node_offset[c], 1)
    if node_collapse[c - n_leaves] == 1:
        return encode_ref(node_offset[c], node_count[c])
    return c - n_leaves


@wp.kernel
def write_layout(
    n_leaves: int,
    node_child: wp.array(dtype=wp.vec2i),
    node_lo: wp.array(dtype=wp.vec3),
    node_hi: wp.array(dtype=wp.vec3),
    node_count: wp.array(dtype=wp.int32),
    node_offset: wp.array(dtype=wp.int32),
    node_collapse: wp.array(dtype=wp.int32),
    nodes: wp.array(dtype=wp.vec4),
):
    k = wp.tid()
    ch = node_child[k]
    lo0 = node_lo[ch[0]]
    hi0 = node_hi[ch[0]]
    lo1 = node_lo[ch[1]]
    hi1 = node_hi[ch[1]]
    nodes[4 * k + 0] = wp.vec4(lo0[0], lo0[1], lo0[2], hi0[0])
    nodes[4 * k + 1] = wp.vec4(hi0[1], hi0[2], lo1[0], lo1[1])
    nodes[4 * k + 2] = wp.vec4(lo1[2], hi1[0], hi1[1], hi1[2])
    e0 = int_bits_as_float(layout_ref(ch[0], n_leaves, node_count, node_offset, node_collapse))
    e1 = int_bits_as_float(layout_ref(ch[1], n_leaves, node_count, node_offset, node_collapse))
    nodes[4 * k + 3] = wp.vec4(e0, e1, 0.0, 0.0)


@wp.kernel
def write_roots_and_order(
    clusters: wp.array(dtype=wp.int32),
    n_roots: int,
    n_leaves: int,
    order_in: wp.array(dtype=wp.int32),
    node_count: wp.array(dtype=wp.int32),
    node_offset: wp.array(dtype=wp.int32),
    node_collapse: wp.array(dtype=wp.int32),
    node_seg: wp.array(dtype=wp.int32),
    order_out: wp.array(dtype=wp.int32),
    seg_root: wp.array(dtype=wp.int32),
):
    """Leaves move to their final slots (launch over n_leaves); thread i < n_roots also writes root i."""
    k = wp.tid()
    order_out[node_offset[k]] = order_in[k]
    if k < n_roots:
        c = clusters[k]
        seg_root[node_seg[c]] = layout_ref(c, n_leaves, node_count, node_offset, node_collapse)
