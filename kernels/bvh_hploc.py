"""Quality BVH build in a few launches: agglomerative clustering along the LBVH hierarchy, H-PLOC
style (Benthin et al. 2024; the cluster rule of AAC, Gu et al. 2013), then a parallel layout pass.

hploc_build: a climb from each Morton-sorted primitive (one thread each, or persistent threads taking
leaf after leaf) goes up the implicit LBVH bottom-up as in Apetrei 2014: at each level the thread whose
sibling arrived first (atomic exchange of the range bound) goes on. Every LBVH range keeps a short list
of clusters (the roots of the subtrees built so far inside it), published with each cluster's box, id
and leaf size, so that the thread going on loads both children's lists in one batch of independent
loads: the climb is a chain of dependent memory accesses (the top of the tree is a serial tail), and
this keeps it to a fence, an atomic and one batch of loads a level. The merge buffer lives in registers
(constant indices only). Where the two lists together hold more than MAX_KEEP clusters, the best pairs
(smallest union box area) merge until MIN_KEEP are left; at a segment's (mesh's) range they merge down
to one, its root. So clusters of different meshes never merge.

Each merge decides the SAH leaf collapse of its node, over two leaves only (a primitive or a collapsed
node: collapse is monotone, so a node with an inner child stays inner and its cost never matters).

Nodes whose range lies within one thread block's leaves can meet in shared memory instead (the block-local
climb, LUXWARP_BVH_LOCAL below).

hploc_layout: the climb writes each record's child boxes as it merges (it holds them in registers) and
each node's child leaf sizes; one thread per created node then adds the child references of each node
that stays inner (bvh_common.py layout): a child that is a primitive or a collapsed subtree becomes a
leaf there, and its primitives get consecutive slots of the output order (from a scan of the slots each
record needs in large builds, else one atomic per record: a single counter that half a million records
contend for costs more than the scan), and, for triangle meshes, their vertex data (no gather pass).
Node ids: 0..n-1 are the sorted primitives, n + k an inner node made by a merge that took id k, one of
the splits of its LBVH range (ID_POOL below); record k belongs to inner node n + k (collapsed nodes and
the splits between meshes write zero records). Slot positions depend on thread timing, the tree does not.
"""


import os
from typing import Any

import warp as wp

from luxwarp.kernels.bvh_build import empty_segment_box, gather_triangle, is_segment_range, segment_of
from luxwarp.kernels.bvh_common import (box_area, encode_ref, float_bits_as_int, int_bits_as_float,
                                        sah_collapse)

wp.set_module_options({"enable_backward": False})

# The climb's registers on CUDA: 128 (LUXWARP_BVH_MAXREG=N for experiments). It needs 203, which leaves one
# block of 256 threads per SM; on an H100 (session 6, keep 3,2) the cap took its time at 1M / 5.8M triangles
# from 1.63 / 8.99 to 1.13 / 6.13 ms (some spills, twice the occupancy) and left 10k (the serial tail: 0.090
# -> 0.094 ms) as it was. Session 6's climb with the buffer in local memory (runtime indices, entries moved
# on each merge; 95 registers and a 448-byte frame) took 0.241 / 7.39 ms at 10k / 1M, against 0.132 / 2.54
# for this one (both keep 4,2, uncapped), and was removed.
_MAXREG = os.environ.get("LUXWARP_BVH_MAXREG")
BUILD_OPTIONS = {"cuda_max_registers": int(_MAXREG) if _MAXREG else 128}
# threads per block of the climb: a block keeps its registers until its last thread's climb ends, and most
# stop at their first node, so smaller blocks free them sooner (H100, session 13, block-local climb, against
# 256 in the same sweeps: 1.00 / 0.99 / 0.975 / 0.975 at 10k / 100k / 1M / 5.8M triangles; 64: 0.97 / 1.01 /
# 0.99 / 0.98; 512: 1.03 / 1.09 / 1.07 / 1.07)
BUILD_BLOCK = int(os.environ.get("LUXWARP_BVH_BLOCK", "128"))
# LUXWARP_BVH_PERSIST=N (experiments): launch N climb threads per SM on CUDA, each taking leaf after leaf
# (its next as soon as a climb stops), instead of one thread per leaf (0); hploc_build's stride. Slower on an
# H100 (session 10, ms at 1M / 5.8M: 512 per SM 2.46 / 14.1, 384 per SM at 168 registers and 128-thread
# blocks 2.49 / 13.4, against 2.14 / 10.35 with one thread per leaf), so off by default.
PERSIST_PER_SM = int(os.environ.get("LUXWARP_BVH_PERSIST", "0"))


def climb_threads(n, device) -> int:
    """Threads to launch hploc_build with for n leaves."""
    d = wp.get_device(device)
    if PERSIST_PER_SM <= 0 or not d.is_cuda:
        return n
    return max(1, min(n, PERSIST_PER_SM * d.sm_count))

# The build's counters: [0] record ids taken (LUXWARP_BVH_IDS=counter), [1] leaf slots taken (the layout
# without the scan), [2] depth, [3] merges the block-local climb let span more than their block, [4] primitives
# under the mesh roots the climb wrote (n unless a climb was lost; bvh_tree.resolve_depth checks [3] and [4]).
COUNTERS = 5

# How a climbing thread publishes its list and takes its sibling's (LUXWARP_BVH_FENCE, experiments):
# "sc": __threadfence() before and after the exchange; "acqrel": fence.acq_rel.gpu before and after;
# "atom": the exchange itself is atom.acq_rel.gpu, no separate fence (both need sm_70 or later). Each is
# a release before the exchange and an acquire after it (without the acquire, nothing orders the
# sibling's list loads after the exchange: the right list's address is known before it). H100, session 10,
# whole build ms at 10k / 100k / 1M / 5.8M triangles: sc 0.327 / 0.532 / 2.139 / 10.35, atom 0.304 / 0.495 /
# 2.018 / 9.90 (the climb kernel 1.24 -> 1.16 ms at 1M): atom is the default.
_FENCE = os.environ.get("LUXWARP_BVH_FENCE", "atom")
_FENCE_CODE = {"sc": ("__threadfence();", "__threadfence();"),
               "acqrel": ('asm volatile("fence.acq_rel.gpu;" ::: "memory");',) * 2,
               "atom": ("", "")}[_FENCE]  # fmt: skip
_EXCH_CODE = (
    'int old; asm volatile("atom.acq_rel.gpu.exch.b32 %0, [%1], %2;" : "=r"(old) : "l"(a.data + i), "r"(v) : "memory"); return old;'
    if _FENCE == "atom" else "return atomicExch(a.data + i, v);")


# The block-local climb (default; LUXWARP_BVH_LOCAL=0 turns it off): an LBVH node whose
# whole range lies within the leaves of one thread block is climbed by two threads of that block, so they
# publish their lists and meet in shared memory, with block-scope fences: no round trip to L2, no GPU-scope
# acquire (which empties the SM's L1). node_in_block tells from the keys alone, the same for both children,
# which nodes those are (97% of them for 200k random Morton keys and 256-thread blocks). One thread per leaf
# only (block b holds leaves b * B .. b * B + B - 1). Shared per block: B exchange words, then B published
# counts (int4), then 2B list entries (float4): 52 B bytes. On the CPU the "shared" operations go to the
# global arrays (threads run one after the other); the climb counts merges that node_in_block let span more
# than their block (counters[3]) and the primitives under the roots it wrote (counters[4], n unless two
# siblings missed each other); bvh_tree.resolve_depth raises if either is off. H100, session 13 (build-only
# medians, 10k / 100k / 1M / 5.8M triangles, against the global climb in the same sweep): 1.01 / 0.97 / 0.97 /
# 0.96 alone, 1.09 / 0.975 / 0.95 / 0.93 with unused records left unwritten (ZERO_UNUSED; 10k is host-bound).
LOCAL_ON = os.environ.get("LUXWARP_BVH_LOCAL", "1") != "0"
if LOCAL_ON and (BUILD_BLOCK % 32 != 0 or not 32 <= BUILD_BLOCK <= 512):
    # int4 alignment in shared memory, 48 KB of static shared memory, 128 registers x threads per SM
    raise ValueError(f"LUXWARP_BVH_BLOCK={BUILD_BLOCK}: the block-local climb needs a multiple of 32 up to 512")
_SMEM = f"""
#define LW_B {BUILD_BLOCK}
#define LW_PUB (4 * LW_B)
#define LW_LIST (20 * LW_B)
"""


@wp.func_native(_SMEM + """
#if defined(__CUDA_ARCH__)
__shared__ __align__(16) char lw_block_smem[52 * LW_B];
((int*)lw_block_smem)[threadIdx.x] = 0;
__syncthreads();
return (wp::uint64)(lw_block_smem);
#else
return 0;
#endif
""")
def block_smem_zeroed() -> wp.uint64:
    """The block's shared scratch (a generic address), its exchange words zeroed: every thread of the block
    must call it once, first (a barrier; the launch covers whole blocks)."""
    ...


@wp.func_native(_SMEM + """
#if defined(__CUDA_ARCH__)
if (local) {
    float4* s = (float4*)(smem + LW_LIST) + 2 * (pos - base);
    s[0] = make_float4(e0.c[0], e0.c[1], e0.c[2], e0.c[3]);
    s[1] = make_float4(e1.c[0], e1.c[1], e1.c[2], e1.c[3]);
    return;
}
#endif
a.data[2 * pos] = e0;
a.data[2 * pos + 1] = e1;
""")
def list_store(local: int, smem: wp.uint64, a: wp.array(dtype=wp.vec4), base: int, pos: int, e0: wp.vec4,
               e1: wp.vec4):  # fmt: skip
    """List entry pos (two vec4) to the block's shared list (local) or to a."""
    ...


@wp.func_native(_SMEM + """
#if defined(__CUDA_ARCH__)
if (local) {
    ((int4*)(smem + LW_PUB))[pos - base] = make_int4(v.c[0], v.c[1], v.c[2], v.c[3]);
    return;
}
#endif
a.data[pos] = v;
""")
def pub_store(local: int, smem: wp.uint64, a: wp.array(dtype=wp.vec4i), base: int, pos: int, v: wp.vec4i):
    """A range's published count and free ids to the block's shared copy (local) or to a."""
    ...


@wp.func_native(_SMEM + """
#if defined(__CUDA_ARCH__)
if (local) {
    int4 v = ((const int4*)(smem + LW_PUB))[pos - base];
    return wp::vec4i(v.x, v.y, v.z, v.w);
}
int4 v = __ldcg((const int4*)(a.data) + pos);
return wp::vec4i(v.x, v.y, v.z, v.w);
#else
return a.data[pos];
#endif
""")
def pub_load(local: int, smem: wp.uint64, a: wp.array(dtype=wp.vec4i), base: int, pos: int) -> wp.vec4i:
    """What pub_store wrote at pos (global: from L2, one 16-byte load; a must start 16-byte aligned)."""
    ...


@wp.func_native(_SMEM + """
#if defined(__CUDA_ARCH__)
if (local) {
    float4 v = ((const float4*)(smem + LW_LIST))[k - 2 * base];
    return wp::vec4(v.x, v.y, v.z, v.w);
}
float4 v = __ldcg((const float4*)(a.data) + k);
return wp::vec4(v.x, v.y, v.z, v.w);
#else
return a.data[k];
#endif
""")
def list_load(local: int, smem: wp.uint64, a: wp.array(dtype=wp.vec4), base: int, k: int) -> wp.vec4:
    """Half k of what list_store wrote (entry k // 2)."""
    ...


@wp.func_native(_SMEM + f"""
#if defined(__CUDA_ARCH__)
if (local) {{
    __threadfence_block();
    return atomicExch((int*)smem + (i - base), v);
}}
{_FENCE_CODE[0]}
{_EXCH_CODE}
#else
int old = a.data[i]; a.data[i] = v; return old;
#endif
""")
def publish_exchange(local: int, smem: wp.uint64, a: wp.array(dtype=wp.int32), base: int, i: int, v: int) -> int:
    """Release this thread's published list, then atomically exchange a[i] with v: in the block's shared
    memory with a block-scope fence (local), else in a with LUXWARP_BVH_FENCE's (the CPU runs a launch's
    threads one after the other)."""
    ...


@wp.func_native(f"""
#if defined(__CUDA_ARCH__)
if (local) {{
    __threadfence_block();
}} else {{
    {_FENCE_CODE[1]}
}}
#endif
""")
def acquire_fence(local: int):
    """The acquire after an exchange that found the sibling done (block scope for a local one)."""
    ...


@wp.func
def hb_below(y: wp.uint64, x: wp.uint64) -> int:
    """1 if the highest set bit of y lies below that of x (y = 0 and x != 0 counts)."""
    return wp.where(y < x and y < (x ^ y), 1, 0)


@wp.func
def node_in_block(keys: wp.array(dtype=wp.uint64), n: int, p: int, base: int, end: int) -> int:
    """1 if LBVH node p (split p, between slots p and p + 1) has its whole range within slots base .. end - 1.
    Its range ends at the nearest split on each side above it, and above p there is a split in slots a .. b
    (splits a .. b - 1) iff keys[a] ^ keys[b] has a higher top bit than keys[p] ^ keys[p + 1] (its top bit
    is the highest of the splits between; two splits of one top bit have a higher one between them, so
    this is split_before's order). Among equal keys (xor 0 both) it says 0: the global climb, always right."""
    if p < base or p > end - 2:
        return 0
    dp = keys[p] ^ keys[p + 1]
    if base > 0:
        if hb_below(dp, keys[base - 1] ^ keys[p]) == 0:
            return 0
    if end < n:
        if hb_below(dp, keys[p + 1] ^ keys[end]) == 0:
            return 0
    return 1


# Record ids come from the climb itself, not from a counter: a range [lo, hi] of the LBVH owns the ids lo ..
# hi - 1 (its splits), and of those, the ones its merges have not used ("free": one fewer than its clusters)
# are published with its list. At a level the pool is both children's free ids and the level's own split,
# k - 1 ids for k clusters, one for each merge down to one: no atomic on a single address that half a
# million merges per million triangles contend for, and one dependent round trip a level less. Ids above a
# mesh's root (the splits between meshes) stay unused (UNUSED_RECORD). LUXWARP_BVH_IDS=counter: ids from
# one atomic counter (the earlier scheme, for comparisons).
ID_POOL = wp.constant(0 if os.environ.get("LUXWARP_BVH_IDS", "pool") == "counter" else 1)
UNUSED_RECORD = wp.constant(1 << 30)  # node_info[t][2] of an id no merge takes (no record)


@wp.func_native("""
#if defined(__CUDA_ARCH__)
return atomicAdd(a.data + i, v);
#else
int old = a.data[i]; a.data[i] += v; return old;
#endif
""")
def take_ids(a: wp.array(dtype=wp.int32), i: int, v: int) -> int:
    """a[i] += v, returning the old value (the first of this thread's v new ids; LUXWARP_BVH_IDS=counter)."""
    ...


# clusters a range keeps at most (merging starts above), and keeps after a merge event below a mesh root;
# LUXWARP_BVH_KEEP="max,min" for experiments. H100, session 6, the register climb (build kernel ms at 10k /
# 1M triangles, SAH): 4,2 0.132 / 2.54, 3.87 / 4.44; 3,2 0.090 / 1.63, 3.88 / 4.45; 3,1 0.090 / 1.57 but
# SAH 8.2 / 9.7. Session 5's one-thread-per-merge kernel: 8,4 2.9 / 70 ms, 4,2 1.7 / 18 ms (whole build;
# max 4 since the id pool, whose free ids travel in a vec4i with the list count). Session 10: 2,2 gives the
# same trees to within 0.2% SAH (benchmark mesh 3.880 / 4.186 / 4.456 at 10k / 100k / 1M against 3.876 /
# 4.182 / 4.453; six real-scene PLY meshes -0.2 .. +0.15%), a 4-entry buffer (6 pairs a merge, not 15) that
# fits the 128-register cap without spills on sm_90 (126 registers; 3,2 spills 216 B), and CPU builds of
# 0.68x (1M) / 0.86x (100k) the time of 3,2; not yet timed on a GPU.
_KEEP = [int(v) for v in os.environ.get("LUXWARP_BVH_KEEP", "2,2").split(",")]
if not 1 <= _KEEP[1] <= _KEEP[0] <= 4:  # a published list's free ids (one fewer than its clusters) fit a vec4i
    raise ValueError(f"LUXWARP_BVH_KEEP={_KEEP}: need 1 <= min <= max <= 4")
MAX_KEEP = wp.constant(_KEEP[0])
MIN_KEEP = wp.constant(_KEEP[1])
LIST = 2 * _KEEP[0]  # the merge buffer holds both children's lists
vec_li = wp.types.vector(length=LIST, dtype=wp.int32)
vec_lf = wp.types.vector(length=LIST, dtype=float)
vec_leaf = wp.types.vector(length=16, dtype=wp.int32)

# A cluster's "meta" word: 16 * (inner levels of its subtree) + (its primitives if it is one leaf: a
# primitive or a collapsed node, else 0). Leaves have meta < LEAF_META = 16 (hence the shifts by 4).
LEAF_META = wp.constant(16)
LEAF_PAIRS = wp.constant(int(os.environ.get("LUXWARP_BVH_PAIRS", "1")))  # 0: no leaf-pair shortcut (experiments)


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
def leaf_goes_left(keys: wp.array(dtype=wp.uint64), n: int, j: int) -> int:
    """1 if leaf j is the left child of its LBVH parent (split j), 0 if the right one (of split j - 1)."""
    if j == 0:
        return 1
    if j == n - 1:
        return 0
    return split_before(keys, j, j - 1)


@wp.func
def leaf_size(c: int, n: int, node_info: wp.array(dtype=wp.vec4i)) -> int:
    """Slots cluster c takes as a leaf: 1 for a primitive, its count for a collapsed node, 0 for an
    inner node (which has its own record)."""
    if c < n:
        return 1
    return node_info[c - n][2]


@wp.func
def put_slot(k: int, p: int, order_out: wp.array(dtype=wp.int32), gather: int, points: wp.array(dtype=wp.vec3), indices: wp.array(dtype=wp.int32),
               seg: wp.array(dtype=wp.int32), seg_first: wp.array(dtype=wp.int32), tri_verts: wp.array(dtype=wp.vec4),
               tri_prim: wp.array(dtype=wp.int32)):
    """Slot k holds primitive p (and, with gather = 1, triangle p's data: bvh_build.gather_triangle)."""
    order_out[k] = p
    if gather == 1:
        gather_triangle(k, p, points, indices, seg, seg_first, tri_verts, tri_prim)


@wp.func
def leaf_slots(c: int, n: int, first: int, order: wp.array(dtype=wp.int32), node_info: wp.array(dtype=wp.vec4i),
               order_out: wp.array(dtype=wp.int32), gather: int, points: wp.array(dtype=wp.vec3), indices: wp.array(dtype=wp.int32),
               seg: wp.array(dtype=wp.int32), seg_first: wp.array(dtype=wp.int32), tri_verts: wp.array(dtype=wp.vec4),
               tri_prim: wp.array(dtype=wp.int32)):  # fmt: skip
    """Write the primitives of leaf cluster c (a primitive, or a collapsed subtree of <= 15) to slots
    first, first+1, ... in depth-first order."""
    if c < n:
        put_slot(first, order[c], order_out, gather, points, indices, seg, seg_first, tri_verts, tri_prim)
        return
    stack = vec_leaf()  # a collapsed subtree has at most MAX_LEAF_SIZE (15) leaves
    stack[0] = c
    top = int(1)
    k = int(0)
    while top > 0:
        top -= 1
        x = stack[top]
        if x < n:
            put_slot(first + k, order[x], order_out, gather, points, indices, seg, seg_first, tri_verts, tri_prim)
            k += 1
        else:
            info = node_info[x - n]
            stack[top] = info[1]
            stack[top + 1] = info[0]
            top += 2


@wp.func
def cluster_ref(c: int, n: int, size: int, slot: int, order: wp.array(dtype=wp.int32),
                node_info: wp.array(dtype=wp.vec4i), order_out: wp.array(dtype=wp.int32), gather: int, points: wp.array(dtype=wp.vec3), indices: wp.array(dtype=wp.int32),
               seg: wp.array(dtype=wp.int32), seg_first: wp.array(dtype=wp.int32), tri_verts: wp.array(dtype=wp.vec4),
               tri_prim: wp.array(dtype=wp.int32)) -> int:  # fmt: skip
    """The encoded reference to cluster c of leaf_size size: an inner node's record, or a leaf whose
    primitives are written to slots slot, slot + 1, ..."""
    if size == 0:
        return c - n
    leaf_slots(c, n, slot, order, node_info, order_out, gather, points, indices, seg, seg_first, tri_verts, tri_prim)
    return encode_ref(slot, size)


@wp.func
def is_record(t: int, node_info: wp.array(dtype=wp.vec4i), counters: wp.array(dtype=wp.int32)) -> int:
    """1 if record t belongs to a created node that stays inner (n - segments nodes are created; the
    nodes inside a collapsed leaf have no record of their own, nor have the ids between meshes)."""
    if ID_POOL == 0 and t >= counters[0]:
        return 0
    if node_info[t][2] > 0:  # collapsed or UNUSED_RECORD
        return 0
    return 1


@wp.func
def pick(v: Any, j: int):
    """v[j] for a runtime j, as a chain of selects over constant indices: the merge buffer stays in
    registers (a runtime index would put it in local memory, which spills to L2 on a full GPU)."""
    r = v[0]
    for q in range(1, LIST):
        r = wp.where(q == j, v[q], r)
    return r


@wp.func
def put(v: Any, j: int, x: Any):
    """v with v[j] = x for a runtime j (selects over constant indices, as pick)."""
    r = v
    for q in range(LIST):
        r[q] = wp.where(q == j, x, r[q])
    return r


@wp.func
def lowest_set(mask: int) -> int:
    """The lowest buffer slot whose bit is set in mask (0 if none), over constant indices."""
    r = int(0)
    for j in range(LIST - 1, -1, -1):
        if (mask >> j) & 1 == 1:
            r = j
    return r


# grid_stride=False: one work item per thread, so a block's threads run the body (and the block-local
# climb's barrier) exactly once, whatever block count a launch might be capped at.
@wp.kernel(grid_stride=False, **BUILD_OPTIONS)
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
    other: wp.array(dtype=wp.int32),
    clist: wp.array(dtype=wp.vec4),
    clist_n: wp.array(dtype=wp.vec4i),  # per range: its published clusters, then (ID_POOL) its free ids
    counters: wp.array(dtype=wp.int32),
    nodes: wp.array(dtype=wp.vec4),
    node_info: wp.array(dtype=wp.vec4i),
    roots_raw: wp.array(dtype=wp.int32),
    write_need: int,  # 1: also write the slots each record (and leaf root) takes, for the layout's scan
    need: wp.array(dtype=wp.int32),
    stride: int,  # threads launched: each climbs from leaves tid, tid + stride, ... (persistent threads)
    local_block: int,  # BUILD_BLOCK: the block-local climb (one thread per leaf, whole blocks launched); 0: off
):
    """The climbs from leaves tid, tid + stride, ... (one per thread when stride >= n), with the merge
    buffer in registers: every buffer index is a constant after unrolling. Slots 0 .. MAX_KEEP - 1 hold the
    left child's list, MAX_KEEP .. the right one's; a bit mask marks the live entries, so a merge writes
    slot a and clears slot b without moving entries. The thread going on reloads both lists (its own too)
    in one batch of independent loads. One loop iteration is one level: a lane whose climb stops starts
    its next leaf in the next iteration, so a warp's lanes stay busy instead of idling until its longest
    climb ends (the climb is a chain of latencies: idle lanes are lost throughput)."""
    tid = wp.tid()
    i = tid - stride  # the start block steps to the thread's first leaf
    base = int(0)  # the block's leaves base .. end - 1 (block-local climb)
    end = int(0)
    smem = wp.uint64(0)
    if local_block > 0:
        smem = block_smem_zeroed()
        base = (tid // local_block) * local_block
        end = wp.min(base + local_block, n)
    lo_i = int(0)
    hi_i = int(0)
    ids = new_list_i()
    meta = new_list_i()
    free = new_list_i()  # the level's free ids: left's at 0 .., the split at MAX_KEEP - 1, right's at MAX_KEEP ..
    fmask = int(0)
    xa = new_list_f()
    ya = new_list_f()
    za = new_list_f()
    xb = new_list_f()
    yb = new_list_f()
    zb = new_list_f()
    mask = int(0)
    k = int(0)
    root = int(0)
    start = int(1)
    while True:
        if start == 1:
            i += stride
            if i >= n:
                return
            start = 0
            lo_i = i
            hi_i = i
            p = order[i]
            lo = prim_lower[p]
            hi = prim_upper[p]
            ids[0] = i
            meta[0] = 1
            xa[0] = lo[0]
            ya[0] = lo[1]
            za[0] = lo[2]
            xb[0] = hi[0]
            yb[0] = hi[1]
            zb[0] = hi[2]
            mask = 1
            k = 1
            fmask = 0
            if LEAF_PAIRS == 1 and is_segment_range(keys, n, i, i, seg_shift) == 0:
                # a node whose children are both leaves: the left leaf's thread takes the right primitive
                # directly (no publish, fence or exchange), the right leaf's thread stops (the two are in one
                # mesh: the splits between meshes lie above those inside one)
                if leaf_goes_left(keys, n, i) == 1:
                    if leaf_goes_left(keys, n, i + 1) == 0:
                        p1 = order[i + 1]
                        lo1 = prim_lower[p1]
                        hi1 = prim_upper[p1]
                        ids[MAX_KEEP] = i + 1
                        meta[MAX_KEEP] = 1
                        xa[MAX_KEEP] = lo1[0]
                        ya[MAX_KEEP] = lo1[1]
                        za[MAX_KEEP] = lo1[2]
                        xb[MAX_KEEP] = hi1[0]
                        yb[MAX_KEEP] = hi1[1]
                        zb[MAX_KEEP] = hi1[2]
                        mask = mask | (1 << MAX_KEEP)
                        k = 2
                        hi_i = i + 1
                        free[MAX_KEEP - 1] = i  # the pair's split
                        fmask = 1 << (MAX_KEEP - 1)
                elif leaf_goes_left(keys, n, i - 1) == 1:
                    start = 1
                    continue
            root = is_segment_range(keys, n, lo_i, hi_i, seg_shift)
        target = int(k)
        if root == 1:
            target = 1
        elif k > MAX_KEEP:
            target = MIN_KEEP
        if target < k:
            x = int(0)
            if ID_POOL == 0:
                x = take_ids(counters, 0, k - target)
            while k > target:
                if ID_POOL == 1:  # the lowest free id
                    assert fmask != 0  # k clusters come with k - 1 free ids (checked in debug builds)
                    jf = lowest_set(fmask)
                    x = pick(free, jf)
                    fmask = fmask & ~(1 << jf)
                a = int(-1)  # the first live pair stands when every area is inf or NaN
                b = int(-1)
                best = float(wp.inf)
                for u in range(LIST):
                    for v in range(LIST):
                        if v > u:
                            if ((mask >> u) & (mask >> v) & 1) == 1:
                                ex = wp.max(xb[u], xb[v]) - wp.min(xa[u], xa[v])
                                ey = wp.max(yb[u], yb[v]) - wp.min(ya[u], ya[v])
                                ez = wp.max(zb[u], zb[v]) - wp.min(za[u], za[v])
                                d = ex * ey + ey * ez + ez * ex
                                if a < 0 or d < best:
                                    best = d
                                    a = u
                                    b = v
                la = wp.vec3(pick(xa, a), pick(ya, a), pick(za, a))
                ha = wp.vec3(pick(xb, a), pick(yb, a), pick(zb, a))
                lb = wp.vec3(pick(xa, b), pick(ya, b), pick(za, b))
                hb = wp.vec3(pick(xb, b), pick(yb, b), pick(zb, b))
                ma = pick(meta, a)
                mb = pick(meta, b)
                nlo = wp.min(la, lb)
                nhi = wp.max(ha, hb)
                collapse = int(0)
                c = int(0)
                if ma < LEAF_META and mb < LEAF_META:
                    c = ma + mb
                    cost_a = c_isect * float(ma) * box_area(la, ha)
                    cost_b = c_isect * float(mb) * box_area(lb, hb)
                    dec = sah_collapse(box_area(nlo, nhi), c, cost_a, cost_b, c_trav, c_isect, max_leaf)
                    collapse = int(dec[1])
                new_meta = c
                if collapse == 0:
                    c = 0
                    new_meta = LEAF_META * (1 + (wp.max(ma, mb) >> 4))
                    # the record's child boxes (bvh_common.py layout); hploc_layout adds the references
                    nodes[4 * x + 0] = wp.vec4(la[0], la[1], la[2], ha[0])
                    nodes[4 * x + 1] = wp.vec4(ha[1], ha[2], lb[0], lb[1])
                    nodes[4 * x + 2] = wp.vec4(lb[2], hb[0], hb[1], hb[2])
                sa = wp.where(ma < LEAF_META, ma, 0)
                sb = wp.where(mb < LEAF_META, mb, 0)
                node_info[x] = wp.vec4i(pick(ids, a), pick(ids, b), c, sa | (sb << 4))
                if write_need == 1:
                    need[x] = wp.where(collapse == 0, sa + sb, 0)
                ids = put(ids, a, n + x)
                meta = put(meta, a, new_meta)
                xa = put(xa, a, nlo[0])
                ya = put(ya, a, nlo[1])
                za = put(za, a, nlo[2])
                xb = put(xb, a, nhi[0])
                yb = put(yb, a, nhi[1])
                zb = put(zb, a, nhi[2])
                mask = mask & ~(1 << b)
                x += 1  # (the counter's next id)
                k -= 1
        if root == 1:
            r = lowest_set(mask)
            s = segment_of(keys, lo_i, seg_shift)
            roots_raw[s] = pick(ids, r)
            root_meta = pick(meta, r)
            if write_need == 1:
                need[n - 1 + s] = wp.where(root_meta < LEAF_META, root_meta, 0)
            wp.atomic_max(counters, 2, (root_meta >> 4) + 1)
            wp.atomic_add(counters, 4, hi_i - lo_i + 1)  # the primitives under roots: n if every climb met up
            if ID_POOL == 1 and hi_i < n - 1:  # the split above this mesh's last leaf: an id no merge takes
                node_info[hi_i] = wp.vec4i(0, 0, UNUSED_RECORD, 0)
            start = 1
            continue
        # ---- publish the live entries (compacted) and climb ----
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
        local = int(0)  # both children of parent publish and meet in the block's shared memory
        if local_block > 0:
            local = node_in_block(keys, n, parent, base, end)
        q = int(0)
        for j in range(LIST):
            if (mask >> j) & 1 == 1:
                e0 = wp.vec4(xa[j], ya[j], za[j], int_bits_as_float(ids[j]))
                e1 = wp.vec4(xb[j], yb[j], zb[j], int_bits_as_float(meta[j]))
                list_store(local, smem, clist, base, lo_i + q, e0, e1)
                q += 1
        pub = wp.vec4i(q, 0, 0, 0)
        if ID_POOL == 1:  # and the free ids (q - 1 of them), compacted
            f = int(1)
            for j in range(LIST):
                if (fmask >> j) & 1 == 1:
                    for r in range(1, 4):
                        pub[r] = wp.where(r == f, free[j], pub[r])
                    f += 1
        pub_store(local, smem, clist_n, base, lo_i, pub)
        bound = wp.where(left == 1, lo_i + 1, hi_i + 1)
        prev = publish_exchange(local, smem, other, base, parent, bound)
        if prev == 0:  # the sibling's climb is not done: it goes on from here
            start = 1
            continue
        acquire_fence(local)
        if left == 1:
            hi_i = prev - 1
        else:
            lo_i = prev - 1
        if local == 1 and (lo_i < base or hi_i >= end):
            wp.atomic_add(counters, 3, 1)  # node_in_block was wrong (resolve_depth raises; the CPU's check)
            start = 1  # (no loads outside the block's shared lists)
            continue
        # the merged range [lo_i, hi_i] splits after parent: its segment test and both lists, loaded together
        # (entries past a list's count are loaded too, within the array or block, and masked off)
        root = is_segment_range(keys, n, lo_i, hi_i, seg_shift)
        pub_left = pub_load(local, smem, clist_n, base, lo_i)
        pub_right = pub_load(local, smem, clist_n, base, parent + 1)
        m_left = pub_left[0]
        m_right = pub_right[0]
        if ID_POOL == 1:
            for j in range(MAX_KEEP - 1):
                free[j] = pub_left[1 + j]
                free[MAX_KEEP + j] = pub_right[1 + j]
            free[MAX_KEEP - 1] = parent
            fmask = ((1 << (m_left - 1)) - 1) | (1 << (MAX_KEEP - 1)) | (((1 << (m_right - 1)) - 1) << MAX_KEEP)
        limit = wp.where(local == 1, end, n)
        for side in range(2):  # unrolled, as is j: every buffer index q is a constant
            first = wp.where(side == 0, lo_i, parent + 1)
            for j in range(MAX_KEEP):
                if first + j < limit:
                    e0 = list_load(local, smem, clist, base, 2 * (first + j))
                    e1 = list_load(local, smem, clist, base, 2 * (first + j) + 1)
                    q = side * MAX_KEEP + j
                    ids[q] = float_bits_as_int(e0[3])
                    meta[q] = float_bits_as_int(e1[3])
                    xa[q] = e0[0]
                    ya[q] = e0[1]
                    za[q] = e0[2]
                    xb[q] = e1[0]
                    yb[q] = e1[1]
                    zb[q] = e1[2]
        mask = ((1 << m_left) - 1) | (((1 << m_right) - 1) << MAX_KEEP)
        k = m_left + m_right


# Records no node uses (two in three ids: collapsed merges, splits between meshes) are left as allocated:
# nothing reads them (traversal, statistics and the depth-first relabel all walk from the roots), and zeroing
# them cost 64 B of writes per id (42 MB at 1M triangles; H100, session 13: 3% of the build at 1M / 5.8M).
# LUXWARP_BVH_ZERO=1 zero-fills them (comparisons, debugging).
ZERO_UNUSED = wp.constant(1 if os.environ.get("LUXWARP_BVH_ZERO", "0") == "1" else 0)


# LUXWARP_BVH_SPLIT=1 (experiments): two layout threads per record, one per child, so that a record with two
# leaf children walks and gathers them in parallel (the per-record thread does one after the other: a chain
# of dependent loads per leaf); each writes its half of the record's references.
LAYOUT_SPLIT = os.environ.get("LUXWARP_BVH_SPLIT", "0") == "1"


@wp.func_native("""
union { int i; float f; } u;
u.i = ref;
float* f = (float*)(a.data + row);
f[c] = u.f;
f[c + 2] = 0.0f;
""")
def put_ref_half(a: wp.array(dtype=wp.vec4), row: int, c: int, ref: int):
    """Component c of a[row] to the bits of ref, component c + 2 to zero (one child's half of a record's
    reference row)."""
    ...


@wp.func
def layout_slot(t: int, size: int, use_offsets: int, offsets: wp.array(dtype=wp.int32),
                counters: wp.array(dtype=wp.int32)) -> int:  # fmt: skip
    """First slot of thread t's leaves: from the scan of the climb's need (large builds: no contended
    counter), else one atomic on the slot counter."""
    if use_offsets == 1:
        return offsets[t]
    return wp.atomic_add(counters, 1, size)


@wp.func
def layout_root(t: int, n: int, order: wp.array(dtype=wp.int32), node_info: wp.array(dtype=wp.vec4i),
                roots_raw: wp.array(dtype=wp.int32), counters: wp.array(dtype=wp.int32), use_offsets: int,
                offsets: wp.array(dtype=wp.int32), order_out: wp.array(dtype=wp.int32), roots: wp.array(dtype=wp.int32),
                gather: int, points: wp.array(dtype=wp.vec3), indices: wp.array(dtype=wp.int32),
                seg: wp.array(dtype=wp.int32), seg_first: wp.array(dtype=wp.int32), tri_verts: wp.array(dtype=wp.vec4),
                tri_prim: wp.array(dtype=wp.int32), seg_clo: wp.array(dtype=wp.vec3i), seg_chi: wp.array(dtype=wp.vec3i),
                seg_blo: wp.array(dtype=wp.vec3i), seg_bhi: wp.array(dtype=wp.vec3i)):  # fmt: skip
    """The layout's root thread t >= n - 1: the root reference of segment t - (n - 1) (and its slots, if the
    whole mesh is one leaf); and that segment's bounds emptied for the next build (bvh_tree: no init launch)."""
    empty_segment_box(t - (n - 1), seg_clo, seg_chi, seg_blo, seg_bhi)
    c = roots_raw[t - (n - 1)]
    ref = int(-1)
    if c >= 0:
        size = leaf_size(c, n, node_info)
        slot = int(0)
        if size > 0:
            slot = layout_slot(t, size, use_offsets, offsets, counters)
        ref = cluster_ref(c, n, size, slot, order, node_info, order_out, gather, points, indices, seg, seg_first,
                          tri_verts, tri_prim)
    roots[t - (n - 1)] = ref


@wp.kernel
def hploc_layout(
    n: int,
    order: wp.array(dtype=wp.int32),
    node_info: wp.array(dtype=wp.vec4i),
    roots_raw: wp.array(dtype=wp.int32),
    counters: wp.array(dtype=wp.int32),
    use_offsets: int,  # 1: slots from offsets (exclusive scan of the climb's need), 0: from counters[1]
    offsets: wp.array(dtype=wp.int32),
    nodes: wp.array(dtype=wp.vec4),  # the traversal records, 4 per inner node (child boxes from the climb)
    order_out: wp.array(dtype=wp.int32),
    roots: wp.array(dtype=wp.int32),  # per segment: encoded root reference, -1 if empty
    gather: int,  # 1: also write each slot's triangle data (bvh_build.gather_triangle) from the arrays below
    points: wp.array(dtype=wp.vec3),
    indices: wp.array(dtype=wp.int32),
    seg: wp.array(dtype=wp.int32),
    seg_first: wp.array(dtype=wp.int32),
    tri_verts: wp.array(dtype=wp.vec4),
    tri_prim: wp.array(dtype=wp.int32),
    seg_clo: wp.array(dtype=wp.vec3i),  # the segment bounds' reduction state, emptied by the root threads
    seg_chi: wp.array(dtype=wp.vec3i),
    seg_blo: wp.array(dtype=wp.vec3i),
    seg_bhi: wp.array(dtype=wp.vec3i),
):
    """Threads 0 .. n - 2: the child references of record t (inner node n + t, if created and not
    collapsed; others are zeroed) and the slots of its leaf children; threads n - 1 ..: the root of
    segment t - (n - 1)."""
    t = wp.tid()
    if t >= n - 1:
        layout_root(t, n, order, node_info, roots_raw, counters, use_offsets, offsets, order_out, roots, gather,
                    points, indices, seg, seg_first, tri_verts, tri_prim, seg_clo, seg_chi, seg_blo, seg_bhi)  # fmt: skip
        return
    if is_record(t, node_info, counters) == 0:
        if ZERO_UNUSED == 1:
            for r in range(4):
                nodes[4 * t + r] = wp.vec4(0.0)
        return
    info = node_info[t]
    s0 = info[3] & 15
    s1 = info[3] >> 4
    slot = int(0)
    if s0 + s1 > 0:
        slot = layout_slot(t, s0 + s1, use_offsets, offsets, counters)
    e0 = cluster_ref(info[0], n, s0, slot, order, node_info, order_out, gather, points, indices, seg, seg_first,
                     tri_verts, tri_prim)
    e1 = cluster_ref(info[1], n, s1, slot + s0, order, node_info, order_out, gather, points, indices, seg, seg_first,
                     tri_verts, tri_prim)
    nodes[4 * t + 3] = wp.vec4(int_bits_as_float(e0), int_bits_as_float(e1), 0.0, 0.0)


@wp.kernel
def hploc_layout_split(
    n: int,
    order: wp.array(dtype=wp.int32),
    node_info: wp.array(dtype=wp.vec4i),
    roots_raw: wp.array(dtype=wp.int32),
    counters: wp.array(dtype=wp.int32),
    use_offsets: int,
    offsets: wp.array(dtype=wp.int32),
    nodes: wp.array(dtype=wp.vec4),
    order_out: wp.array(dtype=wp.int32),
    roots: wp.array(dtype=wp.int32),
    gather: int,
    points: wp.array(dtype=wp.vec3),
    indices: wp.array(dtype=wp.int32),
    seg: wp.array(dtype=wp.int32),
    seg_first: wp.array(dtype=wp.int32),
    tri_verts: wp.array(dtype=wp.vec4),
    tri_prim: wp.array(dtype=wp.int32),
    seg_clo: wp.array(dtype=wp.vec3i),
    seg_chi: wp.array(dtype=wp.vec3i),
    seg_blo: wp.array(dtype=wp.vec3i),
    seg_bhi: wp.array(dtype=wp.vec3i),
):
    """hploc_layout with two threads per record (LAYOUT_SPLIT): threads 2t and 2t + 1 take record t's children
    0 and 1, then threads 2 (n - 1) .. the roots (same arguments)."""
    t = wp.tid()
    if t >= 2 * (n - 1):
        layout_root(t - (n - 1), n, order, node_info, roots_raw, counters, use_offsets, offsets, order_out, roots,
                    gather, points, indices, seg, seg_first, tri_verts, tri_prim, seg_clo, seg_chi, seg_blo,
                    seg_bhi)  # fmt: skip
        return
    c = t & 1
    t = t >> 1
    if is_record(t, node_info, counters) == 0:
        if ZERO_UNUSED == 1:
            nodes[4 * t + 2 * c] = wp.vec4(0.0)
            nodes[4 * t + 2 * c + 1] = wp.vec4(0.0)
        return
    info = node_info[t]
    s0 = info[3] & 15
    size = wp.where(c == 0, s0, info[3] >> 4)
    first = int(0)
    if size > 0:  # (from the counter each leaf's slots are consecutive; the two leaves need not be)
        first = layout_slot(t, size, use_offsets, offsets, counters)
        if use_offsets == 1 and c == 1:  # the scan gives the record's first slot: child 1's follow child 0's
            first += s0
    e = cluster_ref(info[c], n, size, first, order, node_info, order_out, gather, points, indices, seg, seg_first,
                    tri_verts, tri_prim)
    put_ref_half(nodes, 4 * t + 3, c, e)
