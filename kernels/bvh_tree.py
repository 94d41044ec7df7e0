"""Host driver of the LBVH build (Warp launches only, no host round trip): primitive boxes (+ segment id
per primitive, grouped by segment) -> Tree (traversal layout of bvh_common.py, slot order, one root per
segment, per-segment box). Used for both levels: triangles of all meshes, and instances.
"""

from dataclasses import dataclass

import os
import threading
import time

import numpy as np
import warp as wp

from luxwarp.kernels import bvh_build, bvh_hploc, bvh_ploc, bvh_ploc_tail, bvh_refit, bvh_reorder
from luxwarp.kernels.bvh_common import MAX_LEAF_SIZE, MAX_SLOTS, STACK_SIZE

PROFILE = os.environ.get("LUXWARP_BVH_PROFILE", "") == "1"  # print synchronised phase times (slows the build)
EMPTY_RAW = 2**31 - 1  # raw segment root before emission: segment has no primitive
MAX_PLOC_ROUNDS = 512  # a safety net only: PLOC needs about 70 rounds for a million triangles
SYNC_EVERY = 4  # PLOC rounds between host read-backs of the cluster count (rounds in between run blind)
# above this many primitives hploc's layout takes each record's first slot from a scan of the slots the
# records need (written by the climb), not from one atomic counter (contended: on an H100 the layout pass
# took 0.32 / 1.9 / 6.7 ms at 1M / 5.8M / 20M triangles with the counter, session 6; 0.04 at 100k, where
# the scan's launches and allocations cost more host time than the counter costs)
SCAN_LAYOUT_ABOVE = 262144
# hploc builds up to this many primitives gather the triangles in the layout pass (a thread per record writes
# its leaves' triangles: one launch less, scattered stores); larger ones in a pass of their own, a thread per
# slot (coalesced stores). H100, session 13, 128-thread climb blocks, two sweeps: 1M / 5.8M triangles built
# in 0.99 / 0.975 and 1.01 / 0.97 of the fused build's time (below the limit the build is host bound and
# fused). LUXWARP_BVH_FUSE_MAX=N for experiments.
FUSE_GATHER_MAX = int(os.environ.get("LUXWARP_BVH_FUSE_MAX", str(SCAN_LAYOUT_ABOVE)))
# CUDA builds sort their keys by replaying a CUDA graph of Warp's radix sort: one graph launch instead of the
# sort's host work (~40 us on an H100 host, session 13: small builds are host bound), from the second build
# whose key and order scratch arrays (by address) and key bits are the same; the first of them sorts directly
# (a one-off build records nothing), the second records. H100 / H200 hosts, session 14, 9.4k / 14.6k triangles:
# 0.88-0.94 / 0.90-0.94 of the direct sort's build time (H100), 0.77 (H200, 9.4k). At most SORT_GRAPHS graphs
# per thread are kept. LUXWARP_BVH_SORT_GRAPH=0 sorts directly always (comparisons).
SORT_GRAPH = os.environ.get("LUXWARP_BVH_SORT_GRAPH", "1") != "0"
SORT_GRAPHS = 8
TAIL_CLUSTERS = 256  # from this many clusters on, the rounds run inside one block (bvh_ploc_tail.py)
# CPU traversal speed follows memory order: CPU trees are relabelled depth-first (bvh_reorder.py);
# LUXWARP_BVH_DFS=1 relabels CUDA trees too (one thread walks the tree: for trace comparisons only), =0 none
CPU_DEPTH_FIRST = True


# scratch arrays of up to this many elements stay allocated for the next build of the same size (~125 B per
# primitive; keys and order hold 2 per primitive). Above 2^18 a million-triangle CUDA build allocated ten arrays
# before its climb could start, host time the GPU waited for (H100, session 13: the build's kernels took 1.12 ms
# back to back, one build alone 1.40). Up to 2^22 at most ~250 MB stay held per device and thread.
# LUXWARP_BVH_SCRATCH_MAX=N for experiments.
SCRATCH_LIMIT = int(os.environ.get("LUXWARP_BVH_SCRATCH_MAX", str(1 << 22)))
# launches whose changed arrays are bigger than this are not recorded (a record keeps its last arguments alive).
# In bytes, not elements: the limit was SCRATCH_LIMIT elements, which sent three launches of the 100k-triangle
# CUDA build (reduce_segment_bounds, the climb and the layout: nodes has 4 vec4 per record, 400k elements but
# 6.4 MB) through unrecorded launches; on an H100 host those took 50 / 65 / 64 us against 12 / 22 / 33 us at 10k
# (session 10 timeline; builds this small are host bound). Now the first unrecorded sizes are around 1M.
RECORD_LIMIT_BYTES = 64 << 20


def scratch(name, n, dtype, device, zero=False):
    """A work array of n elements that the next build of the same size (same device and thread) reuses:
    never part of a result, so a later build may overwrite it (launches are stream-ordered). Small builds
    are dominated by host overhead, where each new array costs about as much as a launch."""
    if n > SCRATCH_LIMIT:
        return (wp.zeros if zero else wp.empty)(n, dtype=dtype, device=device)
    key = (name, str(device), threading.get_ident())
    a = _SCRATCH.get(key)
    if a is None or a.shape[0] != n or a.dtype != dtype:
        a = _SCRATCH[key] = wp.empty(n, dtype=dtype, device=device)
    if zero:
        a.zero_()
    return a


def constant_zeros(n, device):
    """n int32 zeros, shared by builds that only read them (the one-mesh segment ids): a view of one array
    per device, the largest asked for so far, and the same view object for the same n (a build asks for
    two sizes: a new view each time cost a view's host time per build)."""
    if n > SCRATCH_LIMIT:
        return wp.zeros(n, dtype=wp.int32, device=device)
    key = ("zeros", str(device))
    base, views = _SCRATCH.get(key, (None, None))
    if base is None or base.shape[0] < n:
        base, views = wp.zeros(n, dtype=wp.int32, device=device), {}
        _SCRATCH[key] = (base, views)
    view = views.get(n)
    if view is None:
        if len(views) >= 8:
            views.clear()
        view = views[n] = base if base.shape[0] == n else base[:n]
    return view


_SCRATCH = {}


def launch(kernel, dim, args, device, block_dim=256):
    """wp.launch(kernel, dim, inputs=args) through a recorded launch kept per kernel, device and thread:
    a replay repacks only the arguments that changed (arrays by identity, scalars by value), which costs a
    fraction of a fresh launch's argument packing (small builds are launch-overhead bound). The record keeps
    its last arguments alive, so launches with a changed array over RECORD_LIMIT_BYTES are not recorded."""
    key = (kernel, str(device), threading.get_ident())
    rec = _LAUNCHES.get(key)
    # the module was reloaded (new options, cache cleared): record again. The loaded executable is looked up
    # first (Module.load hashes the module on every call: a few us a launch, and small builds are host bound)
    if rec is not None and kernel.module.execs.get((rec[0].device.context, rec[0].block_dim)) is not rec[0].module_exec:
        if kernel.module.load(rec[0].device, rec[0].block_dim) is not rec[0].module_exec:
            rec = None
    if rec is None:
        changed = list(enumerate(args))
    else:  # (an unchanged argument was checked when it was recorded)
        changed = [(i, a) for i, (a, b) in enumerate(zip(args, rec[1]))
                   if a is not b and (isinstance(a, wp.array) or isinstance(b, wp.array) or a != b)]
    if any(isinstance(a, wp.array) and a.capacity > RECORD_LIMIT_BYTES for _, a in changed):
        wp.launch(kernel, dim, inputs=args, device=device, block_dim=block_dim)  # a record would keep big arrays alive
        return
    if rec is None:
        cmd = wp.launch(kernel, dim, inputs=args, device=device, record_cmd=True, block_dim=block_dim)
        _LAUNCHES[key] = rec = [cmd, list(args), dim]
    else:
        cmd, old, old_dim = rec
        for i, a in changed:
            b = old[i]
            if type(a) is wp.array and type(b) is wp.array and a.dtype is b.dtype and a.ndim == b.ndim:
                # an array like the one recorded (whose type the record checked): its descriptor as is
                # (set_param_at_index packs it through Warp's argument checks: ~3 us more per array)
                cmd.set_param_at_index_from_ctype(i, a.__ctype__())
            else:
                cmd.set_param_at_index(i, a)
            old[i] = a
        if dim != old_dim:
            cmd.set_dim(dim)
            rec[2] = dim
    rec[0].launch()


_LAUNCHES = {}


@dataclass
class Tree:
    nodes: wp.array  # vec4, 4 per node: the two child boxes and encoded child references (bvh_common.py)
    order: wp.array  # int32 per slot: primitive index
    roots: wp.array  # int32 per segment: encoded root reference (-1 = empty)
    seg_lower: wp.array | None  # vec3 per segment: box of its primitives
    seg_upper: wp.array | None
    n_prims: int
    n_nodes: int  # records allocated (hploc: n - 1, of which the collapsed and never created ones are zero)
    depth: int = 1  # levels of inner nodes + 1 (an upper bound); the traversal stack needs depth - 1
    gathered: bool = False  # the layout wrote the triangle data build_tree's gather asked for
    tri_verts: wp.array | None = None  # with gather: vec4, 3 per slot (bvh_build.gather_triangle)
    tri_prim: wp.array | None = None  # with gather: int32 per slot, the triangle's index within its mesh
    pending: wp.array | None = None  # hploc's counters while depth is not read back yet (resolve_depth)


def _read_back(a):
    """A small device array's values on the host: through a pinned buffer kept per device and size (one
    asynchronous copy and a wait for the stream, instead of a new host array and a staged copy)."""
    if a.device.is_cpu:
        return a.numpy()
    key = ("pinned", str(a.device), a.shape[0], a.dtype)
    host = _SCRATCH.get(key)
    if host is None:
        host = _SCRATCH[key] = wp.empty(a.shape[0], dtype=a.dtype, device="cpu", pinned=True)
    wp.copy(host, a)
    wp.synchronize_stream(wp.get_stream(a.device))
    return host.numpy().copy()


def resolve_depth(tree) -> int:
    """The tree's depth, read back now if build_tree deferred it (one synchronisation)."""
    if tree.pending is not None:
        counters = _read_back(tree.pending)
        tree.pending = None
        if counters[3] != 0 or counters[4] != tree.n_prims:  # (bvh_hploc.COUNTERS: the climb's own checks)
            raise RuntimeError(f"hploc build failed: {counters[3]} block-local merges spanned more than their block, "
                               f"{counters[4]} of {tree.n_prims} primitives reached a mesh root")
        tree.depth = int(counters[2])
    return tree.depth


class _Phases:
    """Phase timer for LUXWARP_BVH_PROFILE=1 (synchronises the device at every mark)."""

    def __init__(self, device, label):
        self.device, self.label, self.marks = device, label, []
        self.t = self._now()

    def _now(self):
        wp.synchronize_device(self.device)
        return time.perf_counter()

    def mark(self, name):
        if PROFILE:
            t = self._now()
            self.marks.append(f"{name} {1e3 * (t - self.t):.2f}")
            self.t = t

    def report(self, extra=""):
        if PROFILE:
            print(f"[bvh {self.label}] " + ", ".join(self.marks) + " ms " + extra, flush=True)


def _morton_bits(n_seg, n):
    """Bits per axis: a grid about 16 cells finer per axis than n primitives spread evenly would need
    (8 to 21; fewer sorted bits = fewer radix passes), within the 63 bits the segment id leaves."""
    seg_bits = max(0, (n_seg - 1).bit_length())
    want = max(8, min(21, -(-max(int(n), 1).bit_length() // 3) + 4))
    # the radix sort takes 8 bits a pass: up to 2 bits per axis less where that saves a pass (H100, session
    # 7: 1M / 5.8M keys of 33 / 36 bits sort in 0.177 / 0.634 ms, of 30 bits in 0.134 / 0.473; SAH of the
    # benchmark mesh unchanged: 4.454 / 4.653 with 11 / 12 bits, 4.453 / 4.656 with 10). Session 13: 8 bits
    # instead of 10 at least (10k and 100k triangles sort 24 bits in 3 passes, not 30 in 4; H100 ncu: a pass of
    # 10k keys takes 12.5 us): SAH of the benchmark mesh 3.8788 / 4.1870 against 3.8795 / 4.1859 at 10k / 100k,
    # summed over the meshes of five real scenes (22k-134k triangles, 1-20 meshes) within -0.1 .. +0.2%.
    fewer = (8 * ((3 * want + seg_bits - 1) // 8) - seg_bits) // 3
    if fewer >= max(8, want - 2):
        want = fewer
    bits = min(want, (63 - seg_bits) // 3)
    if bits < 4:
        raise ValueError(f"build_tree: too many segments ({n_seg}) for the Morton key")
    return bits, seg_bits


# above this many primitives CUDA builds with PLOC, below with hploc (its climb's cost grows a little faster
# than PLOC's rounds). H100, session 6, whole build ms hploc (keep 3,2, 128 registers) / ploc: 100k 0.65 / 4.3,
# 5.8M 11.0 / 11.3 (session 5), 20M 36.4 / 29.1, same SAH (4.79 / 4.74 at 20M). The CPU always uses hploc.
CUDA_PLOC_ABOVE = 8_000_000


def default_method(n, device) -> str:
    return "ploc" if n > CUDA_PLOC_ABOVE and wp.get_device(device).is_cuda else "hploc"


def build_tree(lower, upper, seg, n_seg, device, max_leaf=8, c_trav=1.0, c_isect=1.0, method=None, radius=4,
               max_depth=STACK_SIZE + 1, triangles=None, gather=None, defer_depth=False,
               segment_boxes=True):  # fmt: skip
    """lower/upper: wp.array(vec3) primitive boxes (written here first if triangles = (points, indices) is
    given: one box per triangle); seg: wp.array(int32) nondecreasing segment ids. gather = (seg_first,
    one_mesh) with triangles: also write each slot's triangle to tree.tri_verts and tree.tri_prim
    (bvh_build.gather_triangle; allocated after the climb is queued, so small builds queue it sooner); with
    one_mesh, tree.tri_prim is tree.order (a slot's triangle index is its primitive).
    defer_depth: an hploc tree may come back unchecked, its depth on the device (Tree.pending): the caller
    queues more work, then checks resolve_depth(tree) <= max_depth itself (and builds again without
    defer_depth if not) before the next build on this thread (the counters are scratch).
    segment_boxes=False: the tree comes without seg_lower / seg_upper (None; one allocation less each).
    method "hploc" (bvh_hploc.py: a climb and a layout launch), "ploc" (rounds of launches) or "lbvh" (None: the
    LUXWARP_BVH_METHOD environment variable, else default_method); a tree deeper than max_depth (the traversal stack holds depth - 1
    entries) is rebuilt as LBVH, and if that is still too deep, balanced over the Morton order (depth
    <= log2(largest segment) + 2: any max_depth >= 29 is always met)."""
    n = lower.shape[0]
    method = method or os.environ.get("LUXWARP_BVH_METHOD") or default_method(n, device)  # env: comparisons
    dfs = os.environ.get("LUXWARP_BVH_DFS")  # "1" / "0": relabel on every device / on none (comparisons)
    depth_first = dfs == "1" or (dfs != "0" and CPU_DEPTH_FIRST and wp.get_device(device).is_cpu)
    if n >= MAX_SLOTS:
        raise ValueError(f"build_tree: {n} primitives exceed the limit of {MAX_SLOTS - 1}")
    max_leaf = max(1, min(int(max_leaf), MAX_LEAF_SIZE))
    # the reduction's centroid and box bounds (bvh_build.ordered_vec), then the boxes as floats
    seg_box = [scratch(name, n_seg, wp.vec3i, device) for name in ("seg_clo", "seg_chi", "seg_blo", "seg_bhi")]
    if segment_boxes:
        seg_box += [wp.empty(n_seg, dtype=wp.vec3, device=device), wp.empty(n_seg, dtype=wp.vec3, device=device)]
    else:
        seg_box += [scratch("seg_lo", n_seg, wp.vec3, device), scratch("seg_hi", n_seg, wp.vec3, device)]
    boxes = (seg_box[4], seg_box[5]) if segment_boxes else (None, None)  # the tree's seg_lower, seg_upper
    # the reduction starts from empty bounds: an hploc build's layout empties them for the next build
    clean_key = (str(device), threading.get_ident())
    if _CLEAN_BOUNDS.pop(clean_key, None) is not seg_box[0]:
        launch(bvh_build.init_segment_bounds, n_seg, seg_box[:4], device)
    hploc_state = _hploc_state(n, n_seg, device) if method == "hploc" and n > 1 else None
    if n == 0:
        if segment_boxes:  # (compute_morton_codes writes them otherwise)
            boxes[0].fill_(wp.vec3(3.0e38))
            boxes[1].fill_(wp.vec3(-3.0e38))
        empty = wp.full(n_seg, -1, dtype=wp.int32, device=device)
        tree = Tree(wp.zeros(4, dtype=wp.vec4, device=device), wp.zeros(1, dtype=wp.int32, device=device), empty,
                    *boxes, 0, 0)
        if gather is not None:
            tree.tri_verts, tree.tri_prim = _gather_outputs(0, gather[1], None, device)
        return tree
    phases = _Phases(device, f"{method} n={n}") if PROFILE else None
    keys, order, seg_shift = _sorted_primitives(lower, upper, seg, n_seg, seg_box, device, triangles, hploc_state)
    if phases:
        phases.mark("morton+sort")
    costs = (float(c_trav), float(c_isect), max_leaf)
    tree = None
    if method in ("hploc", "ploc") and n > 1:
        if method == "hploc":
            # (the relabel moves the slots: gathered after it)
            fuse = gather is not None and not depth_first and n <= FUSE_GATHER_MAX
            tri_gather = (triangles[0], triangles[1], seg, *gather) if fuse else None  # (.., seg_first, one_mesh)
            tree = _emit_hploc(lower, upper, keys, order, n, n_seg, seg_shift, costs, device, hploc_state, seg_box,
                               phases, tri_gather, defer_depth)  # fmt: skip
            _CLEAN_BOUNDS[clean_key] = seg_box[0]  # (the layout is queued)
        else:  # None: PLOC stalled (MAX_PLOC_ROUNDS)
            tree = _emit_ploc(lower, upper, seg, order, n, n_seg, costs, radius, device, phases)
        if tree is not None and tree.pending is None and tree.depth > max_depth:
            tree = None
    if tree is None:
        tree = _emit_lbvh(lower, upper, keys, order, n, n_seg, seg_shift, costs, device)
        if tree.depth > max_depth:  # adversarial input (e.g. long runs of equal Morton codes)
            wp.launch(bvh_build.index_keys, n, inputs=[order, seg, seg_shift], outputs=[keys], device=device)
            tree = _emit_lbvh(lower, upper, keys, order, n, n_seg, seg_shift, costs, device)
        if phases:
            phases.mark("lbvh")
            phases.report()
    tree.seg_lower, tree.seg_upper = boxes
    if depth_first:
        _relabel_depth_first(tree, n_seg, device)
    if gather is not None and not tree.gathered:
        tree.tri_verts, tree.tri_prim = _gather_outputs(n, gather[1], tree.order, device)  # (order: in place)
        launch(bvh_build.gather_triangles, n, [tree.order, triangles[0], triangles[1], seg, gather[0],
                                               tree.tri_verts, tree.tri_prim], device)  # fmt: skip
        tree.gathered = True
    return tree


def _gather_outputs(n, one_mesh, order, device):
    """The gathered triangle arrays of n slots: (tri_verts, tri_prim); one mesh's tri_prim is order."""
    tri_verts = wp.empty(max(3 * n, 3), dtype=wp.vec4, device=device)
    if one_mesh and order is not None:
        return tri_verts, order
    return tri_verts, wp.empty(max(n, 1), dtype=wp.int32, device=device)


def _relabel_depth_first(tree, n_seg, device):
    """Records in depth-first pre-order and slots in the order the walk reaches them (bvh_reorder.py)."""
    m = tree.nodes.shape[0] // 4
    new_index = wp.full(m, -1, dtype=wp.int32, device=device)
    leaf_first = wp.empty(m, dtype=wp.vec2i, device=device)
    slot_map = wp.empty(tree.n_prims, dtype=wp.int32, device=device)
    roots = wp.empty(n_seg, dtype=wp.int32, device=device)
    stack = wp.empty(m + 1, dtype=wp.int32, device=device)
    wp.launch(bvh_reorder.dfs_relabel, 1, inputs=[tree.nodes, tree.roots, n_seg, stack],
              outputs=[new_index, leaf_first, slot_map, roots], device=device)  # fmt: skip
    nodes = wp.zeros(4 * m, dtype=wp.vec4, device=device)
    wp.launch(bvh_reorder.apply_relabel, m, inputs=[tree.nodes, new_index, leaf_first], outputs=[nodes], device=device)
    order = wp.empty(tree.n_prims, dtype=wp.int32, device=device)
    wp.launch(bvh_reorder.permute_slots, tree.n_prims, inputs=[tree.order, slot_map], outputs=[order], device=device)
    tree.nodes, tree.order, tree.roots = nodes, order, roots


def _sorted_primitives(lower, upper, seg, n_seg, seg_box, device, triangles=None, hploc_state=None):
    """Segment bounds (and first the primitive boxes, from triangles = (points, indices) if given), 64-bit
    Morton keys (their kernel also zeroes hploc_state, _hploc_state's arrays), radix sort: (keys, order) of
    length 2n (sort scratch), seg shift."""
    n = lower.shape[0]
    chunks = (n + bvh_build.REDUCE_CHUNK - 1) // bvh_build.REDUCE_CHUNK
    points, indices = triangles if triangles is not None else (lower, constant_zeros(1, device))  # (unread)
    launch(bvh_build.reduce_segment_bounds, 32 * chunks,
           [int(triangles is not None), points, indices, lower, upper, seg, n, *seg_box[:4]], device)  # fmt: skip
    bits, seg_bits = _morton_bits(n_seg, n)
    keys = scratch("keys", 2 * n, wp.uint64, device)
    order = scratch("order", 2 * n, wp.int32, device)
    if hploc_state is None:
        zeros = constant_zeros(1, device)  # (unread)
        hploc_zero, dim = [0, zeros, zeros, zeros, 0, zeros], max(n, n_seg)
    else:
        other, counters, roots_raw, use_offsets, need = hploc_state[:5]
        hploc_zero = [n - 1, other, counters, roots_raw, use_offsets, need]
        dim = max(n, n - 1 + n_seg, counters.shape[0])
    launch(bvh_build.compute_morton_codes, dim,
           [lower, upper, seg, *seg_box, n, n_seg, bits, keys, order, *hploc_zero], device)  # fmt: skip
    if SORT_GRAPH and wp.get_device(device).is_cuda:  # (the CPU's radix sort is one native call)
        _graph_sort(keys, order, n, 3 * bits + seg_bits, device)
    else:
        wp.utils.radix_sort_pairs(keys, order, n, 0, 3 * bits + seg_bits)
    return keys, order, 3 * bits


def _graph_sort(keys, order, n, end_bit, device):
    """wp.utils.radix_sort_pairs(keys, order, n, 0, end_bit) on the device's current stream, through a
    recorded graph when the same sort (same arrays, by address) ran before on this thread (SORT_GRAPH). A graph
    refers to the arrays by address: whichever array is at that address now is the one sorted."""
    stream = wp.get_stream(device)
    if stream.is_capturing or wp.config.verify_cuda:  # (the caller's own capture; or no capture allowed)
        wp.utils.radix_sort_pairs(keys, order, n, 0, end_bit)
        return
    key = (keys.ptr, order.ptr, n, end_bit, stream.cuda_stream)
    graphs = _SORT_GRAPHS.setdefault(threading.get_ident(), {})
    graph = graphs.pop(key, None)
    if graph is None:  # the first such sort: direct (a one-off build pays no capture)
        wp.utils.radix_sort_pairs(keys, order, n, 0, end_bit)
        graph = True
    else:
        if graph is True:  # the second: record it (capture only records: the launch below runs it)
            wp.capture_begin(stream=stream, force_module_load=False)
            try:
                wp.utils.radix_sort_pairs(keys, order, n, 0, end_bit)
            finally:
                graph = wp.capture_end(stream=stream)
        wp.capture_launch(graph, stream=stream)
    graphs[key] = graph  # (most recent last)
    while len(graphs) > SORT_GRAPHS:
        graphs.pop(next(iter(graphs)))


_SORT_GRAPHS = {}


def _emit_lbvh(lower, upper, keys, order, n, n_seg, seg_shift, costs, device):
    """Karras hierarchy + atomic bottom-up bounds: depth <= 64 + log2(n) by construction."""
    m = max(n - 1, 1)
    seg_raw = wp.full(n_seg, EMPTY_RAW, dtype=wp.int32, device=device)
    node_child = wp.empty(m, dtype=wp.vec2i, device=device)
    node_range = wp.zeros(m, dtype=wp.vec2i, device=device)
    node_parent = wp.empty(m, dtype=wp.int32, device=device)
    leaf_parent = wp.full(n, -1, dtype=wp.int32, device=device)
    nodes = wp.zeros(4 * m, dtype=wp.vec4, device=device)
    roots = wp.empty(n_seg, dtype=wp.int32, device=device)
    node_collapse = wp.zeros(m, dtype=wp.int32, device=device)
    if n > 1:
        wp.launch(bvh_build.emit_hierarchy, n - 1, inputs=[keys, n, seg_shift],
                  outputs=[node_child, node_range, node_parent, leaf_parent, seg_raw], device=device)  # fmt: skip
        counters = wp.zeros(m, dtype=wp.int32, device=device)
        node_lo = wp.empty(m, dtype=wp.vec3, device=device)
        node_hi = wp.empty(m, dtype=wp.vec3, device=device)
        node_cost = wp.empty(m, dtype=float, device=device)
        wp.launch(bvh_refit.propagate_bounds, n,
                  inputs=[order, lower, upper, leaf_parent, node_parent, node_child, node_range, *costs],
                  outputs=[counters, node_lo, node_hi, node_cost, node_collapse], device=device)  # fmt: skip
        wp.launch(bvh_refit.write_nodes, n - 1,
                  inputs=[order, lower, upper, node_child, node_range, node_lo, node_hi, node_collapse],
                  outputs=[nodes], device=device)  # fmt: skip
    wp.launch(bvh_build.find_single_leaf_roots, n, inputs=[keys, n, seg_shift], outputs=[seg_raw], device=device)
    wp.launch(bvh_refit.finalize_roots, n_seg, inputs=[seg_raw, node_range, node_collapse, EMPTY_RAW],
              outputs=[roots], device=device)  # fmt: skip
    depth = 1
    if n > 1:
        depth_d = wp.zeros(1, dtype=wp.int32, device=device)
        wp.launch(bvh_build.lbvh_depth, n, inputs=[keys, n, seg_shift, leaf_parent, node_parent, node_range],
                  outputs=[depth_d], device=device)  # fmt: skip
        depth = int(depth_d.numpy()[0])
    slot_order = wp.empty(n, dtype=wp.int32, device=device)  # order is sort scratch (reused by later builds)
    wp.copy(slot_order, order, count=n)
    return Tree(nodes, slot_order, roots, None, None, n, n - 1, depth)


def _hploc_state(n, n_seg, device):
    """hploc's climb state (zeroed by compute_morton_codes): (other, counters, roots_raw, use_offsets, need,
    offsets)."""
    m = n - 1
    counters = scratch("hploc_counters", bvh_hploc.COUNTERS, wp.int32, device)
    other = scratch("hploc_other", m, wp.int32, device)
    roots_raw = scratch("hploc_roots", n_seg, wp.int32, device)
    use_offsets = int(n > SCAN_LAYOUT_ABOVE)
    need = offsets = counters  # (unread)
    if use_offsets:
        need = scratch("hploc_need", m + n_seg, wp.int32, device)
        offsets = scratch("hploc_offsets", m + n_seg, wp.int32, device)
    return other, counters, roots_raw, use_offsets, need, offsets


_CLEAN_BOUNDS = {}  # (device, thread): the segment-bounds scratch array the last hploc layout emptied


def _emit_hploc(lower, upper, keys, order, n, n_seg, seg_shift, costs, device, state, seg_box, phases=None,
                tri_gather=None, defer_depth=False):  # fmt: skip
    """Two launches (bvh_hploc.py): the clustering climb, then records and leaf slots (and the triangle data
    if tri_gather = (points, indices, seg, seg_first, one_mesh); the segment bounds seg_box[:4] emptied for
    the next build); one read-back."""
    m = n - 1
    other, counters, roots_raw, use_offsets, need, offsets = state
    node_info = scratch("hploc_info", m, wp.vec4i, device)
    nodes = wp.empty(4 * m, dtype=wp.vec4, device=device)  # boxes from the climb, the rest from the layout
    clist_n = scratch("hploc_clist_n", n, wp.vec4i, device)
    assert clist_n.ptr % 16 == 0  # the climb loads its entries 16 bytes at a time
    work = [other, scratch("hploc_clist", 2 * n, wp.vec4, device), clist_n,
            counters, nodes, node_info, roots_raw, use_offsets, need]
    threads = bvh_hploc.climb_threads(n, device)
    block = bvh_hploc.BUILD_BLOCK
    local_block = block if bvh_hploc.LOCAL_ON and threads >= n else 0
    if local_block:  # whole blocks: each thread of a block takes part in its shared memory's zeroing barrier
        threads = -(-n // block) * block
    launch(bvh_hploc.hploc_build, threads,
           [keys, order, lower, upper, n, seg_shift, *costs, *work, threads, local_block], device, block)
    order_out = wp.empty(n, dtype=wp.int32, device=device)
    roots = wp.empty(n_seg, dtype=wp.int32, device=device)
    if use_offsets:
        wp.utils.array_scan(need, offsets, inclusive=False)
    do_gather = int(tri_gather is not None)
    tri_out = (None, None)
    if tri_gather is None:  # unread stand-ins of the right types
        zeros = constant_zeros(1, device)
        tri_gather = (lower, zeros, zeros, zeros, nodes, zeros)
    else:  # (one mesh: each slot's triangle index is its primitive, order_out, written twice)
        tri_out = _gather_outputs(n, tri_gather[4], order_out, device)
        tri_gather = (*tri_gather[:4], *tri_out)
    split = bvh_hploc.LAYOUT_SPLIT
    launch(bvh_hploc.hploc_layout_split if split else bvh_hploc.hploc_layout, (1 + split) * m + n_seg,
           [n, order, node_info, roots_raw, counters, use_offsets, offsets, nodes, order_out, roots, do_gather,
            *tri_gather, *seg_box[:4]], device)  # fmt: skip
    tree = Tree(nodes, order_out, roots, None, None, n, m, gathered=bool(do_gather), pending=counters,
                tri_verts=tri_out[0], tri_prim=tri_out[1])
    if not defer_depth or phases:
        resolve_depth(tree)
    if phases:
        phases.mark("hploc")
        phases.report(f"depth {tree.depth}")
    return tree


def _record_rounds(clusters, states, nn, merge_flag, keep_flag, keep_scan, round_info, node_arrays, radius, n,
                   costs, bound, device):  # fmt: skip
    """The three kernels of a PLOC round, recorded once per buffer parity and replayed (cheap launches)."""
    node_lo, node_hi, node_cost, node_count, node_seg = node_arrays[:5]
    out = []
    for p in range(2):
        cur, nxt, st, st_next = clusters[p], clusters[1 - p], states[p], states[1 - p]
        find = wp.launch(bvh_ploc.find_nearest, bound, inputs=[cur, st, radius, node_lo, node_hi, node_seg],
                         outputs=[nn], device=device, record_cmd=True)  # fmt: skip
        mark = wp.launch(bvh_ploc.mark_merges, bound, inputs=[nn, st], outputs=[merge_flag, keep_flag], device=device,
                         record_cmd=True)  # fmt: skip
        merge = wp.launch(bvh_ploc.merge_and_compact, bound,
                          inputs=[cur, nn, merge_flag, keep_flag, keep_scan, st, 0, n, *costs],
                          outputs=[*node_arrays, nxt, st_next, round_info], device=device, record_cmd=True)  # fmt: skip
        out.append((find, mark, merge))
    return out


def _emit_ploc(lower, upper, seg, order, n, n_seg, costs, radius, device, phases=None):
    """PLOC rounds (a host read-back every few rounds only), then top-down slot offsets and the layout."""
    total = 2 * n - 1
    node_lo = wp.empty(total, dtype=wp.vec3, device=device)
    node_hi = wp.empty(total, dtype=wp.vec3, device=device)
    node_cost = wp.empty(total, dtype=float, device=device)
    node_count = wp.empty(total, dtype=wp.int32, device=device)
    node_seg = wp.empty(total, dtype=wp.int32, device=device)
    node_child = wp.empty(n - 1, dtype=wp.vec2i, device=device)
    node_collapse = wp.empty(n - 1, dtype=wp.int32, device=device)
    clusters = [wp.empty(n, dtype=wp.int32, device=device) for _ in range(2)]
    nn, merge_flag, keep_flag, keep_scan = (wp.empty(n, dtype=wp.int32, device=device) for _ in range(4))
    states = [wp.array([n, 0, 1, 0, 0], dtype=wp.int32, device=device), wp.zeros(5, dtype=wp.int32, device=device)]
    round_info = wp.zeros(MAX_PLOC_ROUNDS + TAIL_CLUSTERS + SYNC_EVERY, dtype=wp.vec2i, device=device)
    wp.launch(bvh_ploc.init_leaves, n, inputs=[order, lower, upper, seg, costs[1]],
              outputs=[node_lo, node_hi, node_cost, node_count, node_seg, clusters[0]], device=device)  # fmt: skip
    node_arrays = [node_lo, node_hi, node_cost, node_count, node_seg, node_child, node_collapse]
    bound, n_rounds, done = n, 0, False  # bound: host-side upper bound of the live clusters (launch size)
    launches = _record_rounds(clusters, states, nn, merge_flag, keep_flag, keep_scan, round_info, node_arrays,
                              radius, n, costs, bound, device)  # fmt: skip
    scan_in, scan_out = keep_flag[:bound], keep_scan[:bound]
    while bound > TAIL_CLUSTERS and not done:
        find, mark, merge = launches[n_rounds % 2]
        find.launch()
        mark.launch()
        wp.utils.array_scan(scan_in, scan_out, inclusive=False)
        merge.set_param_at_index(6, n_rounds)
        merge.launch()
        n_rounds += 1
        if n_rounds % SYNC_EVERY == 0:
            n_cur, _, merges, _, _ = (int(v) for v in states[n_rounds % 2].numpy())
            if n_cur != bound:
                bound = max(n_cur, 1)
                for rec in launches:
                    for launch in rec:
                        launch.set_dim(bound)
                scan_in, scan_out = keep_flag[:bound], keep_scan[:bound]
            done = merges == 0  # only whole segments are left (more segments than TAIL_CLUSTERS)
            if n_rounds >= MAX_PLOC_ROUNDS:  # stalled (pathological input): the caller uses LBVH
                return None
    cur = clusters[n_rounds % 2]
    state = states[n_rounds % 2]
    node_offset = wp.empty(total, dtype=wp.int32, device=device)
    node_depth = wp.empty(total, dtype=wp.int32, device=device)
    max_depth = wp.ones(1, dtype=wp.int32, device=device)
    if not done:  # the last rounds, and the placement of their nodes, in one block
        threads = TAIL_CLUSTERS if wp.get_device(device).is_cuda else 1
        wp.launch(bvh_ploc_tail.ploc_tail, threads,
                  inputs=[cur, clusters[(n_rounds + 1) % 2], nn, n_rounds, n, threads, *costs],
                  outputs=[state, node_lo, node_hi, node_cost, node_count, node_seg, node_child, node_collapse,
                           round_info, node_offset, node_depth, max_depth], device=device, block_dim=threads)  # fmt: skip
    else:
        wp.launch(bvh_ploc.place_roots, 1, inputs=[cur, bound, node_count], outputs=[node_offset, node_depth],
                  device=device)  # fmt: skip
    n_cur, created = (int(v) for v in state.numpy()[:2])
    rounds = [(int(f), int(c)) for f, c in round_info.numpy()[:n_rounds] if c > 0]  # the rounds before the tail
    if phases:
        phases.mark(f"ploc {n_rounds} rounds + tail")
    roots_list = cur
    place = wp.launch(bvh_ploc.assign_offsets, 1, inputs=[0, n, node_child, node_count],
                      outputs=[node_offset, node_depth, max_depth], device=device, record_cmd=True)  # fmt: skip
    for first, count in reversed(rounds):
        place.set_param_at_index(0, first)
        place.set_dim(count)
        place.launch()
    m = max(created, 1)
    nodes = wp.zeros(4 * m, dtype=wp.vec4, device=device)
    if created:
        wp.launch(bvh_ploc.write_layout, created,
                  inputs=[n, node_child, node_lo, node_hi, node_count, node_offset, node_collapse],
                  outputs=[nodes], device=device)  # fmt: skip
    final_order = wp.empty(n, dtype=wp.int32, device=device)
    roots = wp.full(n_seg, -1, dtype=wp.int32, device=device)
    wp.launch(bvh_ploc.write_roots_and_order, n,
              inputs=[roots_list, n_cur, n, order, node_count, node_offset, node_collapse, node_seg],
              outputs=[final_order, roots], device=device)  # fmt: skip
    depth = int(max_depth.numpy()[0])
    if phases:
        phases.mark("offsets+layout")
        phases.report(f"depth {depth}")
    return Tree(nodes, final_order, roots, None, None, n, created, depth)


def tree_to_numpy(tree):
    """(bounds (m,2,2,3): child, lo/hi, xyz; child refs (m,2); roots) on the host, for statistics and tests."""
    b = tree.nodes.numpy().reshape(-1, 16)
    lo0, hi0 = b[:, 0:3], b[:, 3:6]
    lo1, hi1 = b[:, 6:9], b[:, 9:12]
    boxes = np.stack([np.stack([lo0, hi0], 1), np.stack([lo1, hi1], 1)], 1)
    return boxes, np.ascontiguousarray(b[:, 12:14]).view(np.int32), tree.roots.numpy()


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
