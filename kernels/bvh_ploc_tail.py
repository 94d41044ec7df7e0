"""PLOC's last rounds in one launch of one thread block: when few clusters are left, each round is tiny
and launching it from the host would cost more than the work. Every thread searches all live clusters
(exact nearest neighbours), mutual pairs merge, and the list is compacted with atomics; block barriers
separate the phases. On the CPU the same kernel runs as a single thread (nthreads = 1).
"""

import warp as wp

from luxwarp.kernels.bvh_ploc import create_node, place_children, union_area

wp.set_module_options({"enable_backward": False})


@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
__syncthreads();
#endif
"""
)
def block_barrier(): ...


@wp.func
def nearest_in_list(i: int, n_cur: int, clusters: wp.array(dtype=wp.int32), node_lo: wp.array(dtype=wp.vec3),
                    node_hi: wp.array(dtype=wp.vec3), node_seg: wp.array(dtype=wp.int32)) -> int:  # fmt: skip
    """Same metric and tie rule as bvh_ploc.find_nearest, over the whole list."""
    c = clusters[i]
    lo = node_lo[c]
    hi = node_hi[c]
    s = node_seg[c]
    best = float(3.0e38)
    best_rank = int(2147483647)
    best_j = int(-1)
    for j in range(n_cur):
        if j != i:
            cj = clusters[j]
            if node_seg[cj] == s:
                a = union_area(lo, hi, node_lo[cj], node_hi[cj])
                rank = 2 * wp.abs(i - j) + (wp.min(i, j) & 1)
                if a < best or (a == best and rank < best_rank):
                    best = a
                    best_rank = rank
                    best_j = j
    return best_j


@wp.kernel
def ploc_tail(
    clusters: wp.array(dtype=wp.int32),
    scratch: wp.array(dtype=wp.int32),
    nn: wp.array(dtype=wp.int32),
    first_round: int,
    n_leaves: int,
    nthreads: int,
    c_trav: float,
    c_isect: float,
    max_leaf: int,
    state: wp.array(dtype=wp.int32),
    node_lo: wp.array(dtype=wp.vec3),
    node_hi: wp.array(dtype=wp.vec3),
    node_cost: wp.array(dtype=float),
    node_count: wp.array(dtype=wp.int32),
    node_seg: wp.array(dtype=wp.int32),
    node_child: wp.array(dtype=wp.vec2i),
    node_collapse: wp.array(dtype=wp.int32),
    round_info: wp.array(dtype=wp.vec2i),
    node_offset: wp.array(dtype=wp.int32),
    node_depth: wp.array(dtype=wp.int32),
    max_depth: wp.array(dtype=wp.int32),
):
    """state = (clusters left, inner nodes so far, merges of the last round, compaction counter, rounds).
    After the rounds, the roots (one per segment) and the tail's nodes get their slot ranges top-down;
    the host then places the earlier rounds."""
    tid = wp.tid()
    r = first_round
    while True:
        n_cur = state[0]
        for i in range(tid, n_cur, nthreads):
            nn[i] = nearest_in_list(i, n_cur, clusters, node_lo, node_hi, node_seg)
        block_barrier()
        for i in range(tid, n_cur, nthreads):
            j = nn[i]
            mutual = int(0)
            if j >= 0:
                if nn[j] == i:
                    mutual = 1
            if mutual == 1 and i < j:
                node = n_leaves + wp.atomic_add(state, 1, 1)
                create_node(clusters[i], clusters[j], node, n_leaves, c_trav, c_isect, max_leaf, node_lo, node_hi,
                            node_cost, node_count, node_seg, node_child, node_collapse)  # fmt: skip
                scratch[wp.atomic_add(state, 3, 1)] = node
            elif mutual == 0:
                scratch[wp.atomic_add(state, 3, 1)] = clusters[i]
        block_barrier()
        n_next = state[3]
        merges = n_cur - n_next
        for i in range(tid, n_next, nthreads):
            clusters[i] = scratch[i]
        block_barrier()
        if tid == 0:
            round_info[r] = wp.vec2i(n_leaves + state[1] - merges, merges)
            state[0] = n_next
            state[2] = merges
            state[3] = 0
            state[4] = r + 1
        block_barrier()
        if merges == 0:
            break
        r += 1
    if tid == 0:
        off = int(0)
        for i in range(state[0]):
            c = clusters[i]
            node_offset[c] = off
            node_depth[c] = 1
            off += node_count[c]
    block_barrier()
    while r >= first_round:
        info = round_info[r]
        for k in range(tid, info[1], nthreads):
            place_children(info[0] + k, n_leaves, node_child, node_count, node_offset, node_depth, max_depth)
        block_barrier()
        r -= 1
