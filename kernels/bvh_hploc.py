"""One-launch quality BVH build: agglomerative clustering along the LBVH hierarchy, H-PLOC style
(Benthin et al. 2024; the cluster rule of AAC, Gu et al. 2013), with the traversal layout emitted
in the same pass.

One thread per Morton-sorted primitive climbs the implicit LBVH bottom-up as in Apetrei 2014: at
each level the thread whose sibling arrived first (atomic exchange of the range bound) goes on.
Every LBVH range keeps a short list of clusters (the roots of the subtrees built so far inside
it). Where the two children's lists together hold more than MAX_KEEP clusters, the best pairs
(smallest union box area, one at a time) merge until MIN_KEEP are left; at a segment's (mesh's)
range they merge down to one, its root. So clusters of different meshes never merge.

Each merge decides the SAH leaf collapse of its node, over two leaves only (a primitive or a collapsed
node: collapse is monotone, so nothing inside a collapsed subtree was emitted). A node that stays inner writes its record
(child boxes and references, bvh_common.py layout) at once: its children are final. A child that
is a primitive or a collapsed subtree becomes a leaf there: its primitives get consecutive slots
of the output order (one atomic per merge event). Node ids: 0..n-1 are the sorted primitives,
n + k the k-th inner node created; record k belongs to inner node n + k (collapsed nodes leave
their records unused). Node ids and slot positions depend on thread timing, the tree does not.
"""

import os

import warp as wp

from luxwarp.kernels.bvh_build import is_segment_range, segment_of
from luxwarp.kernels.bvh_common import (box_area, encode_ref, int_bits_as_float, load_float_coherent,
                                        load_int_coherent, load_vec3_coherent, memory_fence, sah_collapse)

wp.set_module_options({"enable_backward": False})

# LUXWARP_BVH_MAXREG=N caps the build kernel's registers on CUDA (occupancy experiments, benchmarks/bvh.py)
BUILD_OPTIONS = {"cuda_max_registers": int(os.environ["LUXWARP_BVH_MAXREG"])} if os.environ.get("LUXWARP_BVH_MAXREG") else {}

# clusters a range keeps at most (merging starts above), and keeps after a merge event below a mesh root;
# LUXWARP_BVH_KEEP="max,min" for experiments. One thread merges a range's lists, so the climb to the root is
# a serial tail whose cost grows with the lists: on an H100 (session 5, benchmarks/bvh.py) 8,4 built 10k / 1M
# triangles in 2.9 / 70 ms, 4,2 in 1.7 / 18 ms, with the same SAH (3.8-3.9 / 4.4); 2,1 was faster still but
# SAH 9-11. On the CPU 8,4 and 4,2 gave SAH 4.10 / 4.13 (100k).
_KEEP = [int(v) for v in os.environ.get("LUXWARP_BVH_KEEP", "4,2").split(",")]
if not 1 <= _KEEP[1] <= _KEEP[0] <= 16:
    raise ValueError(f"LUXWARP_BVH_KEEP={_KEEP}: need 1 <= min <= max <= 16 (the 32-bit masks of the merge buffer)")
MAX_KEEP = wp.constant(_KEEP[0])
MIN_KEEP = wp.constant(_KEEP[1])
LIST = 2 * _KEEP[0]  # the merge buffer holds both children's lists (at most 32: bit masks)
vec_li = wp.types.vector(length=LIST, dtype=wp.int32)
vec_lf = wp.types.vector(length=LIST, dtype=float)
vec_leaf = wp.types.vector(length=16, dtype=wp.int32)


# Uninitialised merge buffers: value-constructed vectors are zeroed, 12 x 16 stores per thread, most of
# which stop at their first level.
@wp.func_native(
    f"""
union Uninit {{ wp::vec_t<{LIST}, wp::int32> v; char c; CUDA_CALLABLE Uninit() {{}} }};
Uninit u;
return u.v;
"""
)
def new_list_i() -> vec_li: ...


@wp.func_native(
    f"""
union Uninit {{ wp::vec_t<{LIST}, wp::float32> v; char c; CUDA_CALLABLE Uninit() {{}} }};
Uninit u;
return u.v;
"""
)
def new_list_f() -> vec_lf: ...


@wp.func
def split_before(keys: wp.array(dtype=wp.uint64), i: int, j: int) -> int:
    """1 if the split between slots i, i+1 lies below the one between j, j+1 in the LBVH (fewer
    differing key bits). Equal keys compare by i ^ (i+1), then i: a strict order that splits runs of
    equal keys in balanced halves."""
    di = keys[i] ^ keys[i + 1]
    dj = keys[j] ^ keys[j + 1]
    if di != dj:
        return int(di < dj)
    ti = i ^ (i + 1)
    tj = j ^ (j + 1)
    if ti != tj:
        return int(ti < tj)
    return int(i < j)


@wp.func
def pair_area(xa: vec_lf, ya: vec_lf, za: vec_lf, xb: vec_lf, yb: vec_lf, zb: vec_lf, i: int, j: int) -> float:
    """Half the surface area of the union box of list entries i and j (lower corners xa.., upper xb..)."""
    ex = wp.max(xb[i], xb[j]) - wp.min(xa[i], xa[j])
    ey = wp.max(yb[i], yb[j]) - wp.min(ya[i], ya[j])
    ez = wp.max(zb[i], zb[j]) - wp.min(za[i], za[j])
    return ex * ey + ey * ez + ez * ex


@wp.func
def load_child_coherent(a: wp.array(dtype=wp.vec4i), i: int) -> wp.vec2i:
    return wp.vec2i(load_info_coherent(a, i, 0), load_info_coherent(a, i, 1))


@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
return __ldcg((const int*)(a.data) + 4 * i + k);
#else
return a.data[i][k];
#endif
"""
)
def load_info_coherent(a: wp.array(dtype=wp.vec4i), i: int, k: int) -> int: ...


@wp.func
def leaf_slots(c: int, n: int, first: int, order: wp.array(dtype=wp.int32), node_info: wp.array(dtype=wp.vec4i),
               order_out: wp.array(dtype=wp.int32)):
    """Write the primitives of cluster c (a primitive, or a collapsed subtree of <= 15) to slots
    first, first+1, ... in depth-first order."""
    if c < n:
        order_out[first] = order[c]
        return
    stack = vec_leaf()  # a collapsed subtree has at most MAX_LEAF_SIZE (15) leaves
    stack[0] = c
    top = int(1)
    k = int(0)
    while top > 0:
        top -= 1
        x = stack[top]
        if x < n:
            order_out[first + k] = order[x]
            k += 1
        else:
            ch = load_child_coherent(node_info, x - n)
            stack[top] = ch[1]
            stack[top + 1] = ch[0]
            top += 2


@wp.func
def leaf_size(c: int, n: int, node_info: wp.array(dtype=wp.vec4i)) -> int:
    """Slots cluster c takes as a leaf: 1 for a primitive, its count for a collapsed node, 0 for an
    inner node (which has its own record)."""
    if c < n:
        return 1
    if load_info_coherent(node_info, c - n, 3) & 1 == 1:
        return load_info_coherent(node_info, c - n, 2)
    return 0


@wp.func
def cluster_ref(c: int, n: int, slot: int, order: wp.array(dtype=wp.int32), node_info: wp.array(dtype=wp.vec4i),
                order_out: wp.array(dtype=wp.int32)) -> int:
    """The encoded reference to cluster c; a leaf's primitives go to slots slot, slot + 1, ..."""
    size = leaf_size(c, n, node_info)
    if size == 0:
        return c - n
    leaf_slots(c, n, slot, order, node_info, order_out)
    return encode_ref(slot, size)


@wp.func
def cluster_lo(c: int, n: int, order: wp.array(dtype=wp.int32), prim_lower: wp.array(dtype=wp.vec3),
               node_box: wp.array(dtype=wp.vec3)) -> wp.vec3:
    if c < n:
        return prim_lower[order[c]]
    return load_vec3_coherent(node_box, c - n)


@wp.func
def cluster_hi(c: int, n: int, order: wp.array(dtype=wp.int32), prim_upper: wp.array(dtype=wp.vec3),
               node_box: wp.array(dtype=wp.vec3)) -> wp.vec3:
    if c < n:
        return prim_upper[order[c]]
    return load_vec3_coherent(node_box, c - 1)  # upper corners at [n - 1 ..): index (c - n) + (n - 1)


@wp.kernel(**BUILD_OPTIONS)
def hploc_build(
    keys: wp.array(dtype=wp.uint64),
    order: wp.array(dtype=wp.int32),
    prim_lower: wp.array(dtype=wp.vec3),
    prim_upper: wp.array(dtype=wp.vec3),
    n: int,
    seg_shift: int,
    c_trav: float,
    c_isect: float,
    max_leaf: int,
    other: wp.array(dtype=wp.int32),  # n - 1, zeroed: range bound + 1 left by the first child to arrive
    lists: wp.array(dtype=wp.int32),  # 2n: a range [L, R] keeps its clusters at lists[L ..], their number at lists[n + L]
    counters: wp.array(dtype=wp.int32),  # zeroed: inner nodes created, slots used, depth
    node_box: wp.array(dtype=wp.vec3),  # inner node n + k: lower corner at k, upper at n - 1 + k
    node_cost: wp.array(dtype=float),  # n - 1
    node_info: wp.array(dtype=wp.vec4i),  # n - 1: (child 0, child 1, primitives, 2 depth + collapse); depth:
    # inner levels of the subtree (0: a leaf), collapse: 1 if the subtree is one leaf
    nodes: wp.array(dtype=wp.vec4),  # the traversal records, 4 per inner node
    order_out: wp.array(dtype=wp.int32),
    roots: wp.array(dtype=wp.int32),  # per segment: encoded root reference
):
    i = wp.tid()
    lo_i = int(i)
    hi_i = int(i)
    # the merge buffer: cluster id, box, cost, primitive count, depth, nearest neighbour
    ids = new_list_i()
    cnt = new_list_i()
    dep = new_list_i()
    xa = new_list_f()
    ya = new_list_f()
    za = new_list_f()
    xb = new_list_f()
    yb = new_list_f()
    zb = new_list_f()
    cost = new_list_f()
    nn = new_list_i()
    nd = new_list_f()
    # the leaf itself
    p = order[i]
    lo = prim_lower[p]
    hi = prim_upper[p]
    ids[0] = i
    cnt[0] = 1
    dep[0] = 0
    xa[0] = lo[0]
    ya[0] = lo[1]
    za[0] = lo[2]
    xb[0] = hi[0]
    yb[0] = hi[1]
    zb[0] = hi[2]
    cost[0] = c_isect * box_area(lo, hi)
    k = int(1)
    while True:
        root = is_segment_range(keys, n, lo_i, hi_i, seg_shift)  # ranges never straddle meshes
        target = int(k)
        if root == 1:
            target = 1
        elif k > MAX_KEEP:
            target = MIN_KEEP
        first_node = int(0)
        made = int(0)
        if target < k:
            # ---- a merge event: k - target merges, best pair first ----
            first_node = wp.atomic_add(counters, 0, k - target)
            stale = int(-1)  # bit j: entry j's nearest neighbour is to be found (all, at first; k may be 32)
            fresh = int(-1)  # the entry the last merge made (the others only compare with it)
            while k > target:
                for j in range(k):
                    if (stale >> j) & 1 == 1:
                        bj = wp.where(j == 0, 1, 0)  # a real neighbour from the start: boxes of
                        best = pair_area(xa, ya, za, xb, yb, zb, j, bj)  # area >= 3e38 (or inf) still pair
                        for q in range(k):
                            if q != j:
                                d = pair_area(xa, ya, za, xb, yb, zb, j, q)
                                if d < best:
                                    best = d
                                    bj = q
                        nn[j] = bj
                        nd[j] = best
                    elif fresh >= 0:
                        d = pair_area(xa, ya, za, xb, yb, zb, j, fresh)
                        if d < nd[j]:
                            nn[j] = fresh
                            nd[j] = d
                # the best pair (a mutual nearest pair), merged into entry a; entry b leaves
                a = int(0)
                for j in range(1, k):
                    if nd[j] < nd[a]:
                        a = j
                b = nn[a]
                if b < a:
                    t = a
                    a = b
                    b = t
                x = first_node + made  # record index; node id n + x
                made += 1
                nlo = wp.vec3(wp.min(xa[a], xa[b]), wp.min(ya[a], ya[b]), wp.min(za[a], za[b]))
                nhi = wp.vec3(wp.max(xb[a], xb[b]), wp.max(yb[a], yb[b]), wp.max(zb[a], zb[b]))
                c = cnt[a] + cnt[b]
                # collapse only over leaves (primitives, collapsed nodes: depth 0), so that no node inside a
                # collapsed subtree has emitted its record and leaves already
                limit = int(0)
                if dep[a] == 0 and dep[b] == 0:
                    limit = max_leaf
                dec = sah_collapse(box_area(nlo, nhi), c, cost[a], cost[b], c_trav, c_isect, limit)
                collapse = int(dec[1])
                depth = int(0)
                if collapse == 0:
                    depth = 1 + wp.max(dep[a], dep[b])
                node_box[x] = nlo
                node_box[n - 1 + x] = nhi
                node_cost[x] = dec[0]
                node_info[x] = wp.vec4i(ids[a], ids[b], c, 2 * depth + collapse)
                ids[a] = n + x
                cnt[a] = c
                dep[a] = depth
                cost[a] = dec[0]
                xa[a] = nlo[0]
                ya[a] = nlo[1]
                za[a] = nlo[2]
                xb[a] = nhi[0]
                yb[a] = nhi[1]
                zb[a] = nhi[2]
                stale = 1 << a
                for j in range(k):
                    if nn[j] == a or nn[j] == b:
                        stale = stale | (1 << j)
                last = k - 1
                if b != last:  # the last entry moves into b's place
                    ids[b] = ids[last]
                    cnt[b] = cnt[last]
                    dep[b] = dep[last]
                    cost[b] = cost[last]
                    xa[b] = xa[last]
                    ya[b] = ya[last]
                    za[b] = za[last]
                    xb[b] = xb[last]
                    yb[b] = yb[last]
                    zb[b] = zb[last]
                    nn[b] = nn[last]
                    nd[b] = nd[last]
                    stale = (stale & ~(1 << b)) | (((stale >> last) & 1) << b)
                    for j in range(last):
                        if nn[j] == last:
                            nn[j] = b
                k = last
                fresh = a
        if made > 0 or root == 1:
            # ---- emit the records of this event's inner nodes; their leaf children (and a leaf root) get slots ----
            need = int(0)
            for m in range(made):
                x = first_node + m
                if node_info[x][3] & 1 == 0:
                    need += leaf_size(node_info[x][0], n, node_info) + leaf_size(node_info[x][1], n, node_info)
            if root == 1:
                need += leaf_size(ids[0], n, node_info)
            slot = int(0)
            if need > 0:
                slot = wp.atomic_add(counters, 1, need)
            for m in range(made):
                x = first_node + m
                if node_info[x][3] & 1 == 0:
                    ch = wp.vec2i(node_info[x][0], node_info[x][1])
                    e0 = cluster_ref(ch[0], n, slot, order, node_info, order_out)
                    slot += leaf_size(ch[0], n, node_info)
                    e1 = cluster_ref(ch[1], n, slot, order, node_info, order_out)
                    slot += leaf_size(ch[1], n, node_info)
                    lo0 = cluster_lo(ch[0], n, order, prim_lower, node_box)
                    hi0 = cluster_hi(ch[0], n, order, prim_upper, node_box)
                    lo1 = cluster_lo(ch[1], n, order, prim_lower, node_box)
                    hi1 = cluster_hi(ch[1], n, order, prim_upper, node_box)
                    nodes[4 * x + 0] = wp.vec4(lo0[0], lo0[1], lo0[2], hi0[0])
                    nodes[4 * x + 1] = wp.vec4(hi0[1], hi0[2], lo1[0], lo1[1])
                    nodes[4 * x + 2] = wp.vec4(lo1[2], hi1[0], hi1[1], hi1[2])
                    nodes[4 * x + 3] = wp.vec4(int_bits_as_float(e0), int_bits_as_float(e1), 0.0, 0.0)
            if root == 1:
                roots[segment_of(keys, lo_i, seg_shift)] = cluster_ref(ids[0], n, slot, order, node_info, order_out)
                wp.atomic_max(counters, 2, dep[0] + 1)
                return
        # ---- publish this range's clusters and climb (Apetrei: the second child to arrive goes on) ----
        for j in range(k):
            lists[lo_i + j] = ids[j]
        lists[n + lo_i] = k
        parent = int(0)
        left = int(0)
        if lo_i == 0:
            left = 1
        elif hi_i != n - 1:
            left = split_before(keys, hi_i, lo_i - 1)
        if left == 1:
            parent = hi_i
        else:
            parent = lo_i - 1
        memory_fence()  # our lists and nodes before the bound the sibling's thread will see
        prev = int(0)
        if left == 1:
            prev = wp.atomic_exch(other, parent, lo_i + 1)
        else:
            prev = wp.atomic_exch(other, parent, hi_i + 1)
        if prev == 0:
            return
        memory_fence()
        split = parent
        if left == 1:
            hi_i = prev - 1
        else:
            lo_i = prev - 1
        # the merged range [lo_i, hi_i]: left list at lo_i, right list at split + 1
        k = int(0)
        for side in range(2):
            start = lo_i
            if side == 1:
                start = split + 1
            m = load_int_coherent(lists, n + start)
            for j in range(m):
                c = load_int_coherent(lists, start + j)
                ids[k] = c
                blo = cluster_lo(c, n, order, prim_lower, node_box)
                bhi = cluster_hi(c, n, order, prim_upper, node_box)
                if c < n:
                    cnt[k] = 1
                    dep[k] = 0
                    cost[k] = c_isect * box_area(blo, bhi)
                else:
                    cnt[k] = load_info_coherent(node_info, c - n, 2)
                    dep[k] = load_info_coherent(node_info, c - n, 3) >> 1
                    cost[k] = load_float_coherent(node_cost, c - n)
                xa[k] = blo[0]
                ya[k] = blo[1]
                za[k] = blo[2]
                xb[k] = bhi[0]
                yb[k] = bhi[1]
                zb[k] = bhi[2]
                k += 1
