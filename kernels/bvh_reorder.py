"""Depth-first relabel of a built tree (CPU builds): records in pre-order, each record's leaf children
taking the next slots, so that a traversal walks memory mostly forwards. The builders' own orders
follow their merge timing (hploc's node ids are the order of its merges); on the CPU, whose caches
decide traversal speed, the relabel took the benchmark mesh's 100k-triangle trace from 0.44 / 2.01 /
0.53 to 0.57 / 2.45 / 0.68 Mrays/s (incoherent / primary / shadow; wp.Mesh SAH 0.49 / 1.77 / 0.54).

dfs_relabel (one thread: the walk is sequential) assigns the new record indices and slots;
apply_relabel moves the records (references rewritten) and permute_slots the slots' primitives.
"""

import warp as wp

from luxwarp.kernels.bvh_common import encode_ref, float_bits_as_int, int_bits_as_float

wp.set_module_options({"enable_backward": False})


@wp.func
def leaf_code(ref: int) -> int:
    return -ref - 1


@wp.func
def take_slots(code: int, slots: int, slot_map: wp.array(dtype=wp.int32)) -> int:
    """The leaf of code's slots take new slots slots, slots + 1, ...; returns how many."""
    cnt = code & 15
    for j in range(cnt):
        slot_map[slots + j] = (code >> 4) + j
    return cnt


@wp.kernel
def dfs_relabel(
    nodes: wp.array(dtype=wp.vec4),
    roots: wp.array(dtype=wp.int32),
    n_seg: int,
    stack: wp.array(dtype=wp.int32),  # as long as the records (a pre-order walk pushes each once)
    new_index: wp.array(dtype=wp.int32),  # per old record: its new index (-1: not reached)
    leaf_first: wp.array(dtype=wp.vec2i),  # per old record: the new first slot of each leaf child
    slot_map: wp.array(dtype=wp.int32),  # per new slot: the old slot
    new_roots: wp.array(dtype=wp.int32),
):
    k = int(0)
    slots = int(0)
    for s in range(n_seg):
        r = roots[s]
        if r == -1:
            new_roots[s] = -1
            continue
        if r < 0:  # the segment is one leaf
            cnt = take_slots(leaf_code(r), slots, slot_map)
            new_roots[s] = encode_ref(slots, cnt)
            slots += cnt
            continue
        new_roots[s] = k
        stack[0] = r
        top = int(1)
        while top > 0:
            top -= 1
            x = stack[top]
            new_index[x] = k
            k += 1
            b3 = nodes[4 * x + 3]
            c0 = float_bits_as_int(b3[0])
            c1 = float_bits_as_int(b3[1])
            first = wp.vec2i(0, 0)
            for c in range(2):
                ref = wp.where(c == 0, c0, c1)
                if ref < 0:
                    first[c] = slots
                    slots += take_slots(leaf_code(ref), slots, slot_map)
            leaf_first[x] = first
            if c1 >= 0:  # right pushed first: the left child is walked next
                stack[top] = c1
                top += 1
            if c0 >= 0:
                stack[top] = c0
                top += 1


@wp.kernel
def apply_relabel(nodes: wp.array(dtype=wp.vec4), new_index: wp.array(dtype=wp.int32),
                  leaf_first: wp.array(dtype=wp.vec2i), out: wp.array(dtype=wp.vec4)):  # fmt: skip
    """Record r to its new place, its child references rewritten (records that were not reached stay zero)."""
    r = wp.tid()
    k = new_index[r]
    if k < 0:
        return
    b3 = nodes[4 * r + 3]
    e = wp.vec2i(float_bits_as_int(b3[0]), float_bits_as_int(b3[1]))
    first = leaf_first[r]
    for c in range(2):
        if e[c] >= 0:
            e[c] = new_index[e[c]]
        else:
            e[c] = encode_ref(first[c], leaf_code(e[c]) & 15)
    out[4 * k + 0] = nodes[4 * r + 0]
    out[4 * k + 1] = nodes[4 * r + 1]
    out[4 * k + 2] = nodes[4 * r + 2]
    out[4 * k + 3] = wp.vec4(int_bits_as_float(e[0]), int_bits_as_float(e[1]), 0.0, 0.0)


@wp.kernel
def permute_slots(order: wp.array(dtype=wp.int32), slot_map: wp.array(dtype=wp.int32),
                  out: wp.array(dtype=wp.int32)):  # fmt: skip
    k = wp.tid()
    out[k] = order[slot_map[k]]
