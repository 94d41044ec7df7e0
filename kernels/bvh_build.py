"""LBVH construction, first half: primitive boxes -> per-segment bounds -> 64-bit Morton keys ->
radix sort -> Karras (2012) binary radix tree emitted in parallel (one thread per inner node).

A "segment" is one bottom-level structure (one mesh); segments are built together in one tree by putting
the segment id in the key's top bits, so each segment becomes its own subtree whose root is found here.
Raw references in this stage: r >= 0 is inner node r, r < 0 is the single-primitive leaf at slot -r-1.
"""

import warp as wp

from luxwarp.kernels.bvh_common import clz64, float_bits_as_int, int_bits_as_float

wp.set_module_options({"enable_backward": False})

REDUCE_CHUNK = 256  # primitives per warp in the segment-bounds reduction (few atomics)
REDUCE_PER_LANE = wp.constant(REDUCE_CHUNK // 32)
chunk_tris = wp.types.matrix(shape=(REDUCE_CHUNK // 32, 3), dtype=wp.int32)  # a lane's triangles' vertex indices
chunk_boxes = wp.types.matrix(shape=(REDUCE_CHUNK // 32, 3), dtype=float)  # a lane's box corners, one per row


# The segment bounds are reduced as order-preserving integers (flip_negative): an integer atomic min / max is
# one L2 operation, where a float one is a compare-and-swap loop that the warps of a small build, all flushing
# to the same twelve words, take turns at (H100, session 13: the reduction took 15-17 us at 10k triangles, 37
# warps; 8.7 us with the integer atomics, session 14, ncu). compute_morton_codes turns the box bounds back
# into floats for the tree.
@wp.func
def flip_negative(b: int) -> int:
    """Float bits -> an int of the same signed order (negative floats' magnitude bits flipped), and back."""
    return b ^ ((b >> 31) & 0x7FFFFFFF)


@wp.func
def ordered_vec(v: wp.vec3) -> wp.vec3i:
    return wp.vec3i(flip_negative(float_bits_as_int(v[0])), flip_negative(float_bits_as_int(v[1])),
                    flip_negative(float_bits_as_int(v[2])))  # fmt: skip


@wp.func
def float_of_ordered(v: wp.vec3i) -> wp.vec3:
    return wp.vec3(int_bits_as_float(flip_negative(v[0])), int_bits_as_float(flip_negative(v[1])),
                   int_bits_as_float(flip_negative(v[2])))  # fmt: skip


@wp.func
def empty_segment_box(s: int, seg_clo: wp.array(dtype=wp.vec3i), seg_chi: wp.array(dtype=wp.vec3i),
                      seg_blo: wp.array(dtype=wp.vec3i), seg_bhi: wp.array(dtype=wp.vec3i)):
    """Segment s's centroid and box bounds, empty (also done by hploc's layout for the next build)."""
    seg_clo[s] = ordered_vec(wp.vec3(3.0e38))
    seg_chi[s] = ordered_vec(wp.vec3(-3.0e38))
    seg_blo[s] = ordered_vec(wp.vec3(3.0e38))
    seg_bhi[s] = ordered_vec(wp.vec3(-3.0e38))


@wp.kernel
def init_segment_bounds(seg_clo: wp.array(dtype=wp.vec3i), seg_chi: wp.array(dtype=wp.vec3i),
                        seg_blo: wp.array(dtype=wp.vec3i), seg_bhi: wp.array(dtype=wp.vec3i)):
    """Empty boxes, the start of reduce_segment_bounds' atomics (one launch for the four arrays)."""
    empty_segment_box(wp.tid(), seg_clo, seg_chi, seg_blo, seg_bhi)


# The reduction's warp-wide steps: a CUDA warp combines its lanes' partial bounds with shuffles and lane 0
# flushes them (one set of atomics per 256 primitives); on the CPU each thread is its own "warp".
@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
for (int o = 16; o > 0; o >>= 1) {
    for (int k = 0; k < 3; ++k) {
        float y = __shfl_xor_sync(0xffffffffu, x.c[k], o);
        x.c[k] = take_max ? fmaxf(x.c[k], y) : fminf(x.c[k], y);
    }
}
#endif
return x;
"""
)
def warp_extreme3(x: wp.vec3, take_max: int) -> wp.vec3: ...  # per component: min (take_max 0) or max over the warp


@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
return (threadIdx.x & 31) == 0 ? 1 : 0;
#else
return 1;
#endif
"""
)
def warp_leader() -> int: ...


@wp.kernel
def reduce_segment_bounds(
    from_triangles: int,  # 1: the boxes are computed here from points / indices and written to lower / upper
    points: wp.array(dtype=wp.vec3),
    indices: wp.array(dtype=wp.int32),
    lower: wp.array(dtype=wp.vec3),
    upper: wp.array(dtype=wp.vec3),
    seg: wp.array(dtype=wp.int32),
    n: int,
    seg_clo: wp.array(dtype=wp.vec3i),  # ordered_vec (init_segment_bounds' empty boxes to start from)
    seg_chi: wp.array(dtype=wp.vec3i),
    seg_blo: wp.array(dtype=wp.vec3i),
    seg_bhi: wp.array(dtype=wp.vec3i),
):
    """Per segment: centroid bounds (for the Morton grid) and box bounds. 32 threads (a CUDA warp) per
    chunk of REDUCE_CHUNK primitives, each thread every 32nd of them (coalesced, independent loads). A
    chunk inside one segment (the common case: primitives are grouped by segment) is combined across the
    warp and flushed once; a chunk that straddles segments flushes per primitive. Launch 32 threads per
    chunk (whole warps: no thread may leave before the shuffles)."""
    t = wp.tid()
    lane = t % 32
    first = (t / 32) * (32 * REDUCE_PER_LANE)
    last = wp.min(first + REDUCE_CHUNK, n) - 1
    if first <= last:  # the same for the whole warp
        uniform = int(seg[first] == seg[last])
        clo = wp.vec3(3.0e38)
        chi = wp.vec3(-3.0e38)
        blo = wp.vec3(3.0e38)
        bhi = wp.vec3(-3.0e38)
        # three unrolled passes, so that every load of the lane's primitives is issued before its first store
        # to lower / upper: the arrays may alias, so a store keeps the next primitive's loads behind it (one
        # memory round trip per primitive instead of two per lane)
        tri = chunk_tris()
        box_lo = chunk_boxes()
        box_hi = chunk_boxes()
        if from_triangles == 1:
            for j in range(REDUCE_PER_LANE):
                i = wp.min(first + 32 * j + lane, last)  # (past the end: the last primitive again, not stored)
                tri[j] = wp.vec3i(indices[3 * i + 0], indices[3 * i + 1], indices[3 * i + 2])
        for j in range(REDUCE_PER_LANE):
            i = wp.min(first + 32 * j + lane, last)
            if from_triangles == 1:
                a = points[tri[j, 0]]
                b = points[tri[j, 1]]
                c = points[tri[j, 2]]
                box_lo[j] = wp.min(wp.min(a, b), c)
                box_hi[j] = wp.max(wp.max(a, b), c)
            else:
                box_lo[j] = lower[i]
                box_hi[j] = upper[i]
        for j in range(REDUCE_PER_LANE):
            i = first + 32 * j + lane
            if i <= last:
                lo = box_lo[j]
                hi = box_hi[j]
                if from_triangles == 1:
                    lower[i] = lo
                    upper[i] = hi
                cen = 0.5 * (lo + hi)
                if uniform == 1:
                    clo = wp.min(clo, cen)
                    chi = wp.max(chi, cen)
                    blo = wp.min(blo, lo)
                    bhi = wp.max(bhi, hi)
                else:
                    s = seg[i]
                    wp.atomic_min(seg_clo, s, ordered_vec(cen))
                    wp.atomic_max(seg_chi, s, ordered_vec(cen))
                    wp.atomic_min(seg_blo, s, ordered_vec(lo))
                    wp.atomic_max(seg_bhi, s, ordered_vec(hi))
        if uniform == 1:
            clo = warp_extreme3(clo, 0)
            chi = warp_extreme3(chi, 1)
            blo = warp_extreme3(blo, 0)
            bhi = warp_extreme3(bhi, 1)
            if warp_leader() == 1:
                s = seg[first]
                wp.atomic_min(seg_clo, s, ordered_vec(clo))
                wp.atomic_max(seg_chi, s, ordered_vec(chi))
                wp.atomic_min(seg_blo, s, ordered_vec(blo))
                wp.atomic_max(seg_bhi, s, ordered_vec(bhi))


@wp.func
def expand_bits21(v: wp.uint64) -> wp.uint64:
    """Spread the low 21 bits of v so that there are two zero bits between consecutive bits."""
    x = v & wp.uint64(0x1FFFFF)
    x = (x | (x << wp.uint64(32))) & wp.uint64(0x1F00000000FFFF)
    x = (x | (x << wp.uint64(16))) & wp.uint64(0x1F0000FF0000FF)
    x = (x | (x << wp.uint64(8))) & wp.uint64(0x100F00F00F00F00F)
    x = (x | (x << wp.uint64(4))) & wp.uint64(0x10C30C30C30C30C3)
    x = (x | (x << wp.uint64(2))) & wp.uint64(0x1249249249249249)
    return x


@wp.func
def quantize(x: float, lo: float, hi: float, scale: float) -> wp.uint64:
    ext = hi - lo
    f = wp.where(ext > 0.0, (x - lo) / ext, 0.5)
    return wp.uint64(wp.clamp(f * scale, 0.0, scale))


@wp.kernel
def compute_morton_codes(
    lower: wp.array(dtype=wp.vec3),
    upper: wp.array(dtype=wp.vec3),
    seg: wp.array(dtype=wp.int32),
    seg_clo: wp.array(dtype=wp.vec3i),  # reduce_segment_bounds' results (ordered_vec)
    seg_chi: wp.array(dtype=wp.vec3i),
    seg_blo: wp.array(dtype=wp.vec3i),
    seg_bhi: wp.array(dtype=wp.vec3i),
    box_lo: wp.array(dtype=wp.vec3),  # out: the segments' boxes as floats (launch max(n, n_seg) threads)
    box_hi: wp.array(dtype=wp.vec3),
    n: int,
    n_seg: int,
    bits: int,
    keys: wp.array(dtype=wp.uint64),
    values: wp.array(dtype=wp.int32),
    hploc_m: int,  # > 0: also the hploc climb's state for m = n - 1 records, zeroed (no launch of its own)
    other: wp.array(dtype=wp.int32),
    counters: wp.array(dtype=wp.int32),
    roots_raw: wp.array(dtype=wp.int32),
    write_need: int,
    need: wp.array(dtype=wp.int32),
):
    """key = segment << 3*bits | interleave(quantized centroid, bits per axis). Launch max(n, n_seg) threads,
    with hploc_m > 0 max(n, hploc_m + n_seg, counters' length)."""
    i = wp.tid()
    if hploc_m > 0:
        if i < hploc_m:
            other[i] = 0
        if write_need == 1 and i < hploc_m + n_seg:
            need[i] = 0  # records never created (several meshes) and empty meshes take no slots
        if i < n_seg:
            roots_raw[i] = -1
        if i < counters.shape[0]:
            counters[i] = 0
    if i < n_seg:
        box_lo[i] = float_of_ordered(seg_blo[i])
        box_hi[i] = float_of_ordered(seg_bhi[i])
    if i >= n:
        return
    s = seg[i]
    cen = 0.5 * (lower[i] + upper[i])
    lo = float_of_ordered(seg_clo[s])
    hi = float_of_ordered(seg_chi[s])
    scale = float((1 << bits) - 1)
    qx = quantize(cen[0], lo[0], hi[0], scale)
    qy = quantize(cen[1], lo[1], hi[1], scale)
    qz = quantize(cen[2], lo[2], hi[2], scale)
    code = (expand_bits21(qx) << wp.uint64(2)) | (expand_bits21(qy) << wp.uint64(1)) | expand_bits21(qz)
    key = (wp.uint64(s) << wp.uint64(3 * bits)) | code
    keys[i] = key
    values[i] = i


@wp.func
def common_prefix(keys: wp.array(dtype=wp.uint64), n: int, i: int, j: int) -> int:
    """Karras' delta: length of the common key prefix, extended by the slot index for equal keys."""
    if j < 0 or j >= n:
        return -1
    ki = keys[i]
    kj = keys[j]
    if ki == kj:
        return 64 + clz64(wp.uint64(i ^ j))
    return clz64(ki ^ kj)


@wp.func
def segment_of(keys: wp.array(dtype=wp.uint64), i: int, seg_shift: int) -> int:
    return int(keys[i] >> wp.uint64(seg_shift))


@wp.func
def is_segment_range(keys: wp.array(dtype=wp.uint64), n: int, lo: int, hi: int, seg_shift: int) -> int:
    """1 if slots [lo, hi] are exactly one whole segment. No branch between the four loads: hploc's climb
    issues them as one batch, not a chain."""
    s = segment_of(keys, lo, seg_shift)
    before = segment_of(keys, wp.max(lo - 1, 0), seg_shift)
    after = segment_of(keys, wp.min(hi + 1, n - 1), seg_shift)
    inside = segment_of(keys, hi, seg_shift) == s
    starts = lo == 0 or before != s
    ends = hi == n - 1 or after != s
    return wp.where(inside and starts and ends, 1, 0)


@wp.kernel
def emit_hierarchy(
    keys: wp.array(dtype=wp.uint64),
    n: int,
    seg_shift: int,
    node_child: wp.array(dtype=wp.vec2i),
    node_range: wp.array(dtype=wp.vec2i),
    node_parent: wp.array(dtype=wp.int32),
    leaf_parent: wp.array(dtype=wp.int32),
    seg_root: wp.array(dtype=wp.int32),
):
    """One thread per inner node i in [0, n-2] (Karras 2012, Algorithm 1)."""
    i = wp.tid()
    d = wp.where(common_prefix(keys, n, i, i + 1) - common_prefix(keys, n, i, i - 1) >= 0, 1, -1)
    dmin = common_prefix(keys, n, i, i - d)
    lmax = int(2)
    while common_prefix(keys, n, i, i + lmax * d) > dmin:
        lmax *= 2
    l = int(0)
    t = lmax // 2
    while t >= 1:
        if common_prefix(keys, n, i, i + (l + t) * d) > dmin:
            l += t
        t = t // 2
    j = i + l * d
    dnode = common_prefix(keys, n, i, j)
    s = int(0)
    div = int(2)
    t = (l + div - 1) // div
    while t >= 1:
        if common_prefix(keys, n, i, i + (s + t) * d) > dnode:
            s += t
        if t == 1:
            t = 0
        else:
            div *= 2
            t = (l + div - 1) // div
    split = i + s * d + wp.min(d, 0)
    lo = wp.min(i, j)
    hi = wp.max(i, j)
    left = wp.where(lo == split, -(split + 1), split)
    right = wp.where(hi == split + 1, -(split + 2), split + 1)
    node_child[i] = wp.vec2i(left, right)
    node_range[i] = wp.vec2i(lo, hi)
    if left < 0:
        leaf_parent[split] = i
    else:
        node_parent[split] = i
    if right < 0:
        leaf_parent[split + 1] = i
    else:
        node_parent[split + 1] = i
    if i == 0:
        node_parent[0] = -1
    if is_segment_range(keys, n, lo, hi, seg_shift) == 1:
        seg_root[segment_of(keys, lo, seg_shift)] = i


@wp.kernel
def find_single_leaf_roots(keys: wp.array(dtype=wp.uint64), n: int, seg_shift: int, seg_root: wp.array(dtype=wp.int32)):
    """Segments of one primitive have a leaf as root (no inner node covers exactly them)."""
    k = wp.tid()
    if is_segment_range(keys, n, k, k, seg_shift) == 1:
        seg_root[segment_of(keys, k, seg_shift)] = -(k + 1)


@wp.func
def gather_triangle(k: int, t: int, points: wp.array(dtype=wp.vec3), indices: wp.array(dtype=wp.int32),
                    seg: wp.array(dtype=wp.int32), seg_first: wp.array(dtype=wp.int32),
                    tri_verts: wp.array(dtype=wp.vec4), tri_prim: wp.array(dtype=wp.int32)):  # fmt: skip
    """Slot k holds triangle t: its vertices as 3 vec4 (16-byte loads, no indirection in traversal) and
    tri_prim = the triangle's index within its own mesh."""
    tri_prim[k] = t - seg_first[seg[t]]
    a = points[indices[3 * t + 0]]
    b = points[indices[3 * t + 1]]
    c = points[indices[3 * t + 2]]
    tri_verts[3 * k + 0] = wp.vec4(a[0], a[1], a[2], 0.0)
    tri_verts[3 * k + 1] = wp.vec4(b[0], b[1], b[2], 0.0)
    tri_verts[3 * k + 2] = wp.vec4(c[0], c[1], c[2], 0.0)


@wp.kernel
def gather_triangles(
    order: wp.array(dtype=wp.int32),
    points: wp.array(dtype=wp.vec3),
    indices: wp.array(dtype=wp.int32),
    seg: wp.array(dtype=wp.int32),
    seg_first: wp.array(dtype=wp.int32),
    tri_verts: wp.array(dtype=wp.vec4),
    tri_prim: wp.array(dtype=wp.int32),
):
    """Triangle data in slot (leaf) order, for the builders whose layout does not write it."""
    k = wp.tid()
    gather_triangle(k, order[k], points, indices, seg, seg_first, tri_verts, tri_prim)


@wp.kernel
def index_keys(order: wp.array(dtype=wp.int32), seg: wp.array(dtype=wp.int32), seg_shift: int,
               keys: wp.array(dtype=wp.uint64)):
    """Keys for the balanced fallback: segment << seg_shift | sorted position. Karras over distinct
    consecutive keys splits every range at its middle power of two: depth <= log2(n) + 1."""
    i = wp.tid()
    keys[i] = (wp.uint64(seg[order[i]]) << wp.uint64(seg_shift)) | wp.uint64(i)


@wp.kernel
def lbvh_depth(keys: wp.array(dtype=wp.uint64), n: int, seg_shift: int, leaf_parent: wp.array(dtype=wp.int32),
               node_parent: wp.array(dtype=wp.int32), node_range: wp.array(dtype=wp.vec2i),
               depth: wp.array(dtype=wp.int32)):
    """depth[0] = max over leaves of (inner nodes above it up to its segment's root + 1): an upper bound
    of the emitted tree's depth per segment (a collapsed subtree only makes it shallower). The climb
    stops at the segment root: the levels above only split segments apart, and traversal starts below."""
    i = wp.tid()
    d = int(1)
    p = leaf_parent[i]
    if is_segment_range(keys, n, i, i, seg_shift) == 1:
        p = -1  # a one-primitive segment: the leaf is its root
    while p >= 0:
        d += 1
        r = node_range[p]
        if is_segment_range(keys, n, r[0], r[1], seg_shift) == 1:
            break
        p = node_parent[p]
    wp.atomic_max(depth, 0, d)
