"""BVH construction: tree invariants (every primitive in exactly one leaf of its own mesh, child boxes
contain their primitives), both builders (PLOC, LBVH), SAH cost against a recorded bound, and deep or
degenerate inputs (everything at one point, huge and tiny triangles, 100k copies of one triangle): no stack
overflow, bounded depth, correct hits."""

import threading

import numpy as np
import pytest
import warp as wp

from luxwarp.accel import MeshInput, build_accel
from luxwarp.kernels import bvh_build, bvh_hploc
from luxwarp.kernels.bvh_common import STACK_SIZE
from luxwarp.kernels.bvh_intersect import intersect_closest
from luxwarp.kernels.bvh_traverse import Hit
from luxwarp.kernels.bvh_tree import build_tree, tree_stats, tree_to_numpy


def trace(accel, o, d, device):
    n = len(o)
    args = [accel.device_struct(), wp.array(o, dtype=wp.vec3, device=device), wp.array(d, dtype=wp.vec3, device=device),
            wp.zeros(n, dtype=float, device=device), wp.full(n, 1.0e30, dtype=float, device=device),
            wp.zeros(n, dtype=float, device=device)]  # fmt: skip
    out = wp.zeros(n, dtype=Hit, device=device)
    wp.launch(intersect_closest, n, inputs=args, outputs=[out], device=device)
    return out.numpy()


def boxes_tree(lo, hi, seg, n_seg, device, method):
    return build_tree(wp.array(lo, dtype=wp.vec3, device=device), wp.array(hi, dtype=wp.vec3, device=device),
                      wp.array(seg, dtype=wp.int32, device=device), n_seg, device, method=method)  # fmt: skip


def mesh_boxes(counts, seed):
    """(segment ids, lower, upper) of random boxes for meshes of the given sizes, each mesh shifted by 1."""
    rng = np.random.default_rng(seed)
    seg = np.repeat(np.arange(len(counts)), counts).astype(np.int32)
    lo = (rng.uniform(-1, 1, (len(seg), 3)) + seg[:, None]).astype(np.float32)
    return seg, lo, lo + rng.uniform(0.01, 0.2, lo.shape).astype(np.float32)


def collect_leaves(tree, root):
    """Slots reached from root, with the boxes of the leaves that hold them."""
    boxes, child, _ = tree_to_numpy(tree)
    slots, leaf_boxes, stack = [], [], [(root, None)]
    while stack:
        ref, box = stack.pop()
        if ref >= 0:
            stack += [(int(child[ref][c]), boxes[ref, c]) for c in range(2)]
        else:
            code = -ref - 1
            for s in range(code >> 4, (code >> 4) + (code & 15)):
                slots.append(s)
                leaf_boxes.append(box)
    return np.array(slots), leaf_boxes


@pytest.mark.parametrize("method", ["hploc", "ploc", "lbvh"])
def test_tree_invariants_multi_segment(device, method):
    rng = np.random.default_rng(0)
    counts = [0, 1, 57, 2, 400]  # an empty mesh, a one-triangle mesh, ...
    seg = np.repeat(np.arange(len(counts)), counts).astype(np.int32)
    c = rng.uniform(-1, 1, (len(seg), 3)) + seg[:, None] * 0.3  # overlapping meshes
    e = rng.uniform(0.001, 0.2, (len(seg), 3))
    lo, hi = (c - e).astype(np.float32), (c + e).astype(np.float32)
    tree = boxes_tree(lo, hi, seg, len(counts), device, method)
    order = tree.order.numpy()
    roots = tree.roots.numpy()
    assert roots[0] == -1
    seen = []
    for s, r in enumerate(roots):
        if counts[s] == 0:
            continue
        slots, leaf_boxes = collect_leaves(tree, int(r))
        prims = order[slots]
        assert sorted(prims.tolist()) == np.nonzero(seg == s)[0].tolist()
        for p, box in zip(prims, leaf_boxes):
            if box is not None:
                assert np.all(box[0] <= lo[p]) and np.all(box[1] >= hi[p])
        seen += prims.tolist()
    assert sorted(seen) == list(range(len(seg)))
    assert_segment_boxes(tree, lo, hi, seg, counts)


def assert_segment_boxes(tree, lo, hi, seg, counts, label=""):
    """tree.seg_lower / seg_upper: each mesh's box exactly (the reduction only compares), an empty mesh's empty."""
    seg_lo, seg_hi = tree.seg_lower.numpy(), tree.seg_upper.numpy()
    for s, count in enumerate(counts):
        if count == 0:
            assert np.all(seg_lo[s] > 1e38) and np.all(seg_hi[s] < -1e38), label
            continue
        np.testing.assert_array_equal(seg_lo[s], lo[seg == s].min(0), err_msg=label)
        np.testing.assert_array_equal(seg_hi[s], hi[seg == s].max(0), err_msg=label)


def test_segment_boxes_of_consecutive_builds(device):
    """Builds of the same mesh sizes one after another (hploc, whose layout empties the bounds' scratch for
    the next build, then lbvh and ploc, which leave it to the next build's init): each build's mesh boxes are
    its own data's, exactly, and an empty mesh's box stays empty."""
    counts = [300, 0, 41, 7]
    for k, method in enumerate(["hploc", "hploc", "lbvh", "hploc", "ploc", "hploc"]):
        seg, lo, hi = mesh_boxes(counts, 100 + k)
        lo, hi = lo * (k + 1) - 3 * k, hi * (k + 1) - 3 * k  # each build's boxes elsewhere
        tree = boxes_tree(lo, hi, seg, len(counts), device, method)
        assert_segment_boxes(tree, lo, hi, seg, counts, f"build {k} ({method})")


def test_ploc_sah_beats_lbvh_with_large_triangles(device):
    """A large ground under many small triangles: Morton order alone puts the ground deep in the tree."""
    rng = np.random.default_rng(1)
    c = rng.uniform(-1, 1, (3000, 1, 3))
    tris = np.concatenate([c + rng.normal(0, 0.02, (3000, 3, 3)), [[[-20, -20, -2], [20, -20, -2], [0, 20, -2]]]])
    lo, hi = tris.min(1).astype(np.float32), tris.max(1).astype(np.float32)
    seg = np.zeros(len(tris), np.int32)
    sah = {m: tree_stats(t, int(t.roots.numpy()[0]))["sah"] for m in ("hploc", "ploc", "lbvh")
           for t in [boxes_tree(lo, hi, seg, 1, device, m)]}  # fmt: skip
    for m in ("hploc", "ploc"):
        assert sah[m] < 0.5 * sah["lbvh"], m
        assert sah[m] < 12.0, m  # recorded: ploc 2.15, hploc 2.14 (c_trav = c_isect = 1)


def test_all_triangles_at_one_point(device):
    n = 5000
    pos = np.full((3 * n, 3), 0.25, np.float32)
    accel = build_accel(device, [MeshInput(pos, np.arange(3 * n, dtype=np.int32).reshape(-1, 3))])
    st = accel.stats()
    assert st["depth"] - 1 <= STACK_SIZE
    o = np.array([[0.25, 0.25, -1.0], [0.0, 0.0, -1.0]], np.float32)
    h = trace(accel, o, np.array([[0, 0, 1], [0.25, 0.25, 1.25]], np.float32), device)
    assert np.all(h["hit"] == 0)  # degenerate triangles are never hit
    assert accel.overflow_count() == 0


def test_copies_of_one_triangle(device):
    n = 100_000
    tri = np.array([[0, 0, 1], [1, 0, 1], [0, 1, 1]], np.float32)
    pos = np.tile(tri, (n, 1))
    accel = build_accel(device, [MeshInput(pos, np.arange(3 * n, dtype=np.int32).reshape(-1, 3))])
    assert accel.stats()["depth"] - 1 <= STACK_SIZE
    o = np.array([[0.2, 0.2, 0.0], [0.9, 0.9, 0.0]], np.float32)
    h = trace(accel, o, np.array([[0, 0, 1], [0, 0, 1]], np.float32), device)
    assert h["hit"][0] == 1 and h["t"][0] == pytest.approx(1.0) and 0 <= h["prim"][0] < n
    assert h["hit"][1] == 0
    assert accel.overflow_count() == 0


def test_huge_and_tiny_triangles(device):
    rng = np.random.default_rng(2)
    tiny = rng.uniform(-1, 1, (2000, 1, 3)) + rng.normal(0, 1e-5, (2000, 3, 3))
    huge = np.array([[[-1e5, -1e5, -3], [1e5, -1e5, -3], [0, 1e5, -3]], [[-1e5, 5, -1e5], [1e5, 5, -1e5], [0, 5, 1e5]]])
    tris = np.concatenate([tiny, huge]).astype(np.float32)
    accel = build_accel(device, [MeshInput(tris.reshape(-1, 3), np.arange(3 * len(tris), dtype=np.int32).reshape(-1, 3))])
    # rays at the tiny triangles' centroids from above, and rays that can only hit the huge ones
    cen = tris[:200].astype(np.float64).mean(1)
    o = np.concatenate([cen + [0, 0, 4], [[0, 0, 0], [0, 0, 0]]]).astype(np.float32)
    d = np.concatenate([np.tile([[0, 0, -1]], (200, 1)), [[0, 0, -1], [0, 1, 0]]]).astype(np.float32)
    h = trace(accel, o, d, device)
    assert h["hit"][-2] == 1 and h["t"][-2] == pytest.approx(3.0) and h["prim"][-2] == 2000
    assert h["hit"][-1] == 1 and h["t"][-1] == pytest.approx(5.0) and h["prim"][-1] == 2001
    # each tiny triangle is hit (by itself or by another tiny one in front of it)
    assert np.all(h["hit"][:200] == 1) and np.all(h["t"][:200] <= 4.0 + 1e-4)
    assert accel.overflow_count() == 0


@pytest.mark.parametrize("method", ["hploc", "lbvh"])
def test_boxes_of_huge_area(device, method):
    """Boxes whose pair areas overflow every finite bound (1e19 wide: area ~1e38+): every primitive still
    lands in exactly one leaf (a nearest-neighbour search seeded with 3e38 found no neighbour and merged
    garbage, writing past the slot array)."""
    lo = np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 0, 1], [0, 3, 2]], np.float32)
    hi = lo + 0.5
    hi[1] = [2e19, 2e19, 1.5]
    hi[3] = [4e19, 1.0, 3e19]
    tree = boxes_tree(lo, hi, np.zeros(len(lo), np.int32), 1, device, method)
    slots, _ = collect_leaves(tree, int(tree.roots.numpy()[0]))
    assert sorted(tree.order.numpy()[slots].tolist()) == list(range(len(lo)))


def test_lbvh_depth_bound_by_construction(device):
    """Keys identical except in the last bit of a long chain: the Karras tree depth stays <= 64 + log2(n)."""
    n = 4096
    lo = np.zeros((n, 3), np.float32)
    lo[:, 0] = np.ldexp(1.0, -np.arange(n) % 60).astype(np.float32)  # exponentially clustered centroids
    tree = boxes_tree(lo, lo + 1e-3, np.zeros(n, np.int32), 1, device, "lbvh")
    assert tree_stats(tree, int(tree.roots.numpy()[0]))["depth"] <= 64 + 13


def test_triangle_bounds_kernel(device):
    """The triangle box that reduce_segment_bounds writes in its triangle mode (from_triangles = 1)."""
    pts = np.array([[0, 0, 0], [1, 2, 3], [-1, 5, 0.5]], np.float32)
    lo = wp.zeros(1, dtype=wp.vec3, device=device)
    hi = wp.zeros(1, dtype=wp.vec3, device=device)
    boxes = [wp.zeros(1, dtype=wp.vec3i, device=device) for _ in range(4)]
    wp.launch(bvh_build.init_segment_bounds, 1, inputs=boxes, device=device)
    wp.launch(bvh_build.reduce_segment_bounds, 32, inputs=[1, wp.array(pts, dtype=wp.vec3, device=device),
              wp.array([0, 1, 2], dtype=wp.int32, device=device), lo, hi, wp.zeros(1, dtype=wp.int32, device=device),
              1, *boxes], device=device)  # fmt: skip
    np.testing.assert_allclose(lo.numpy()[0], [-1, 0, 0])
    np.testing.assert_allclose(hi.numpy()[0], [1, 5, 3])


def float_of_ordered(bits):
    """numpy's restatement of bvh_build.float_of_ordered: the reduction's order-preserving ints -> floats."""
    bits = np.asarray(bits, np.int32)
    return (bits ^ ((bits >> 31) & 0x7FFFFFFF)).view(np.float32)


@pytest.mark.parametrize("from_triangles", [0, 1])
def test_segment_bounds_reduction(device, from_triangles):
    """Per-segment box and centroid bounds against numpy, with segments that fill, straddle and skip the
    reduction's chunks of 256 primitives (one of them empty), from boxes and from triangles."""
    sizes = [1, 255, 0, 257, 1000, 3, 512, 40]
    seg = np.repeat(np.arange(len(sizes), dtype=np.int32), sizes)
    n = len(seg)
    rng = np.random.default_rng(7)
    pts = (rng.normal(0, 1, (3 * n, 3)) + seg.repeat(3)[:, None]).astype(np.float32)
    idx = np.arange(3 * n, dtype=np.int32)
    tri = pts.reshape(n, 3, 3)
    lo_np, hi_np = tri.min(1), tri.max(1)
    dev = lambda a, t=wp.vec3: wp.array(a, dtype=t, device=device)  # noqa: E731
    lower = dev(lo_np if not from_triangles else np.zeros_like(lo_np))
    upper = dev(hi_np if not from_triangles else np.zeros_like(hi_np))
    boxes = [wp.zeros(len(sizes), dtype=wp.vec3i, device=device) for _ in range(4)]
    wp.launch(bvh_build.init_segment_bounds, len(sizes), inputs=boxes, device=device)
    chunks = -(-n // bvh_build.REDUCE_CHUNK)
    wp.launch(bvh_build.reduce_segment_bounds, 32 * chunks, inputs=[from_triangles, dev(pts), dev(idx, wp.int32),
              lower, upper, dev(seg, wp.int32), n, *boxes], device=device)  # fmt: skip
    np.testing.assert_array_equal(lower.numpy(), lo_np)
    np.testing.assert_array_equal(upper.numpy(), hi_np)
    clo, chi, blo, bhi = (float_of_ordered(b.numpy()) for b in boxes)
    cen = 0.5 * (lo_np + hi_np)
    for s_id, size in enumerate(sizes):
        if size == 0:
            assert clo[s_id][0] > 1e38 and bhi[s_id][0] < -1e38  # untouched: still empty
            continue
        m = seg == s_id
        np.testing.assert_array_equal(blo[s_id], lo_np[m].min(0))
        np.testing.assert_array_equal(bhi[s_id], hi_np[m].max(0))
        np.testing.assert_allclose(clo[s_id], cen[m].min(0), rtol=1e-6)
        np.testing.assert_allclose(chi[s_id], cen[m].max(0), rtol=1e-6)


def test_many_meshes_more_than_the_tail(device):
    """More meshes than PLOC's single-block tail handles: the rounds end with one cluster per mesh."""
    n_mesh, per = 300, 3
    rng = np.random.default_rng(4)
    meshes = []
    for m in range(n_mesh):
        tris = (rng.uniform(-1, 1, (per, 1, 3)) * 0.1 + [m * 0.3, 0, 0] + rng.normal(0, 0.02, (per, 3, 3))).astype(np.float32)
        meshes.append(MeshInput(tris.reshape(-1, 3), np.arange(3 * per, dtype=np.int32).reshape(-1, 3)))
    accel = build_accel(device, meshes)
    roots = accel.blas_tree.roots.numpy()
    order = accel.blas_tree.order.numpy()
    for m in (0, 17, n_mesh - 1):
        slots, _ = collect_leaves(accel.blas_tree, int(roots[m]))
        assert sorted(order[slots].tolist()) == list(range(m * per, (m + 1) * per))
    c = meshes[17].positions.astype(np.float64).reshape(-1, 3, 3).mean(1)[1]
    h = trace(accel, np.array([c + [0, 0, 5]], np.float32), np.array([[0, 0, -1]], np.float32), device)
    assert h["hit"][0] == 1 and h["geom"][0] == 17 and h["inst"][0] == 17


def test_depth_limit_falls_back_to_shallower_trees(device):
    """A tree deeper than max_depth is rebuilt (LBVH, then balanced over the Morton order): the traversal
    stack (STACK_SIZE entries, depth - 1 needed) never overflows, and hits stay exact."""
    rng = np.random.default_rng(3)
    n = 6000
    # points on a spiral of wildly varying density: deep PLOC and LBVH trees
    t = np.sort(rng.uniform(0, 1, n)) ** 6
    c = np.stack([np.cos(40 * t) * t, np.sin(40 * t) * t, t], 1)
    tris = (c[:, None, :] + rng.normal(0, 1e-4, (n, 3, 3))).astype(np.float32)
    lo, hi = tris.min(1), tris.max(1)
    seg = np.zeros(n, np.int32)
    free = build_tree(wp.array(lo, dtype=wp.vec3, device=device), wp.array(hi, dtype=wp.vec3, device=device),
                      wp.array(seg, dtype=wp.int32, device=device), 1, device)
    limit = 15  # the balanced tree over 6000 primitives has depth 14
    assert free.depth > limit
    tree = build_tree(wp.array(lo, dtype=wp.vec3, device=device), wp.array(hi, dtype=wp.vec3, device=device),
                      wp.array(seg, dtype=wp.int32, device=device), 1, device, max_depth=limit)
    st = tree_stats(tree, int(tree.roots.numpy()[0]))
    assert st["depth"] <= tree.depth <= limit
    slots, _ = collect_leaves(tree, int(tree.roots.numpy()[0]))
    assert sorted(tree.order.numpy()[slots].tolist()) == list(range(n))


def test_reported_depth_bounds_the_tree(device):
    tris = np.random.default_rng(4).uniform(-1, 1, (3000, 3, 3)).astype(np.float32)
    lo, hi = tris.min(1), tris.max(1)
    for method in ("hploc", "ploc", "lbvh"):
        tree = boxes_tree(lo, hi, np.zeros(len(lo), np.int32), 1, device, method)
        assert tree_stats(tree, int(tree.roots.numpy()[0]))["depth"] <= tree.depth <= STACK_SIZE + 1


@pytest.mark.parametrize("method", ["ploc", "hploc"])
def test_stalled_ploc_falls_back_to_lbvh(device, monkeypatch, method):
    """Tiny triangles along a diagonal at geometric spacing: PLOC stalls (MAX_PLOC_ROUNDS) and the build
    goes on as LBVH instead of failing; the one-launch build takes the same input in one pass (or its depth
    fallback). Either way the stack bound holds and hits stay exact."""
    monkeypatch.setenv("LUXWARP_BVH_METHOD", method)
    n = 4000
    c = (1.02 ** -np.arange(n))[:, None] * np.ones(3)
    tris = (c[:, None, :] + np.array([[0, 0, 0], [1e-9, 0, 0], [0, 1e-9, 0]])[None] * c[:, None, :1]).astype(np.float32)
    accel = build_accel(device, [MeshInput(tris.reshape(-1, 3), np.arange(3 * n, dtype=np.int32).reshape(-1, 3))])
    assert accel.stats()["depth"] - 1 <= STACK_SIZE
    assert accel.overflow_count() == 0


def test_lbvh_depth_is_per_mesh(device):
    """With many meshes the reported depth counts from each mesh's root, not from the levels that only
    split meshes apart (those would push good trees into the balanced fallback)."""
    rng = np.random.default_rng(5)
    n_seg, per = 1000, 8
    seg = np.repeat(np.arange(n_seg), per).astype(np.int32)
    c = rng.uniform(-1, 1, (n_seg * per, 3))
    lo, hi = (c - 0.01).astype(np.float32), (c + 0.01).astype(np.float32)
    tree = boxes_tree(lo, hi, seg, n_seg, device, "lbvh")
    real = max(tree_stats(tree, int(r))["depth"] for r in tree.roots.numpy())
    assert real <= tree.depth <= per + 1  # a mesh of 8 primitives has at most 7 inner levels


@pytest.mark.parametrize("method", ["hploc", "ploc", "lbvh"])
def test_later_build_of_same_size_leaves_earlier_tree_intact(device, method):
    """Small builds reuse their scratch arrays (bvh_tree.scratch): no builder may return one of them as
    part of its tree, or the next build of the same size would overwrite it."""
    rng = np.random.default_rng(5)
    lo = rng.uniform(-1.0, 1.0, (300, 3)).astype(np.float32)
    seg = np.zeros(300, np.int32)
    first = boxes_tree(lo, lo + 0.05, seg, 1, device, method)
    saved = [a.numpy().copy() for a in (first.nodes, first.order, first.roots)]
    lo2 = rng.uniform(-1.0, 1.0, (300, 3)).astype(np.float32)
    boxes_tree(lo2, lo2 + 0.05, seg, 1, device, method)
    for a, b in zip((first.nodes, first.order, first.roots), saved):
        np.testing.assert_array_equal(a.numpy(), b)


def test_one_mesh_accels_keep_their_own_arrays(device):
    """One-mesh scenes share a template of the Accel struct's constant fields (accel._flat_template):
    two such accels of the same size each trace their own mesh."""
    quad = lambda z: MeshInput(np.array([[-1, -1, z], [1, -1, z], [1, 1, z], [-1, 1, z]], np.float32),  # noqa: E731
                               np.array([[0, 1, 2], [0, 2, 3]], np.int32))  # fmt: skip
    near, far = build_accel(device, [quad(1.0)]), build_accel(device, [quad(3.0)])
    o, d = np.zeros((1, 3), np.float32), np.array([[0.1, 0.2, 1.0]], np.float32)
    assert near.device_struct() is not far.device_struct()
    np.testing.assert_allclose(trace(near, o, d, device)["t"], [1.0], rtol=1e-6)
    np.testing.assert_allclose(trace(far, o, d, device)["t"], [3.0], rtol=1e-6)
    np.testing.assert_allclose(trace(near, o, d, device)["t"], [1.0], rtol=1e-6)


def test_hploc_scan_layout(device, monkeypatch):
    """Large builds take hploc's leaf slots from a scan instead of an atomic counter: forced on for a
    small multi-mesh build, the tree keeps every invariant and has the same leaves and SAH."""
    from luxwarp.kernels import bvh_tree

    test_tree_invariants_multi_segment(device, "hploc")  # the atomic path, for reference
    counts = [5, 300, 0, 90]
    seg, lo, hi = mesh_boxes(counts, 3)
    stats = []
    for above in (1 << 30, 0):
        monkeypatch.setattr(bvh_tree, "SCAN_LAYOUT_ABOVE", above)
        tree = boxes_tree(lo, hi, seg, len(counts), device, "hploc")
        assert sorted(tree.order.numpy().tolist()) == list(range(len(seg)))  # every slot filled once
        stats.append([tree_stats(tree, int(r))["sah"] for r in tree.roots.numpy()])
    np.testing.assert_allclose(stats[0], stats[1], rtol=1e-6)
    monkeypatch.setattr(bvh_tree, "SCAN_LAYOUT_ABOVE", 0)
    test_tree_invariants_multi_segment(device, "hploc")


@pytest.mark.parametrize("method,scan,depth_first", [("hploc", False, False), ("hploc", True, False),
                                                     ("hploc", False, True), ("ploc", False, True),
                                                     ("lbvh", False, False)])  # fmt: skip
@pytest.mark.parametrize("n_meshes", [1, 3])
def test_slots_hold_their_triangles(device, monkeypatch, method, scan, depth_first, n_meshes):
    """Each slot's vertex data and mesh-local triangle index match the primitive the tree put there
    (hploc's layout writes them itself unless the tree is relabelled depth-first afterwards, as CPU trees
    are; the other builders gather through gather_triangles), for one mesh and for three."""
    from luxwarp.kernels import bvh_tree

    monkeypatch.setenv("LUXWARP_BVH_METHOD", method)
    monkeypatch.setattr(bvh_tree, "SCAN_LAYOUT_ABOVE", 0 if scan else 1 << 30)
    monkeypatch.setattr(bvh_tree, "CPU_DEPTH_FIRST", depth_first)
    rng = np.random.default_rng(11)
    meshes = []
    for n_tri, shift in ((40, 0.0), (1, 2.0), (300, -1.0))[3 - n_meshes:]:
        pts = (rng.uniform(-1, 1, (n_tri + 2, 3)) + shift).astype(np.float32)
        meshes.append(MeshInput(pts, rng.integers(0, n_tri + 2, (n_tri, 3)).astype(np.int32)))
    accel = build_accel(device, meshes)
    all_pts = np.concatenate([m.positions for m in meshes])
    offsets = np.cumsum([0] + [len(m.positions) for m in meshes])[:-1]
    all_idx = np.concatenate([m.indices + o for m, o in zip(meshes, offsets)])
    first = np.cumsum([0] + [len(m.indices) for m in meshes])[:-1]
    seg = np.repeat(np.arange(n_meshes), [len(m.indices) for m in meshes])
    order = accel.blas_tree.order.numpy()
    assert sorted(order.tolist()) == list(range(len(all_idx)))
    verts = accel.device_struct().tri_verts.numpy().reshape(-1, 3, 4)
    np.testing.assert_array_equal(verts[:, :, :3], all_pts[all_idx[order]])
    np.testing.assert_array_equal(accel.device_struct().tri_prim.numpy(), order - first[seg[order]])


def test_one_mesh_accel_checks_its_deferred_depth(device, monkeypatch):
    """One-mesh accels read hploc's tree depth back only after setting up the struct: a tree too deep
    for the (here lowered) limit is still replaced by a shallower one, and every ray hits as before."""
    import luxwarp.accel as accel_mod

    rng = np.random.default_rng(3)
    n = 6000  # the spiral of test_depth_limit_falls_back_to_shallower_trees
    t = np.sort(rng.uniform(0, 1, n)) ** 6
    c = np.stack([np.cos(40 * t) * t, np.sin(40 * t) * t, t], 1)
    pts = (c[:, None, :] + rng.normal(0, 1e-4, (n, 3, 3))).astype(np.float32).reshape(-1, 3)
    mesh = MeshInput(pts, np.arange(3 * n, dtype=np.int32).reshape(n, 3))
    free = build_accel(device, [mesh])
    limit = 15
    assert free.blas_tree.depth > limit
    monkeypatch.setattr(accel_mod, "blas_depth_limit", lambda n_instances: limit)
    accel = build_accel(device, [mesh])
    root = int(accel.blas_tree.roots.numpy()[0])
    assert accel.blas_tree.pending is None
    assert tree_stats(accel.blas_tree, root)["depth"] <= accel.blas_tree.depth <= limit
    o = (c + np.array([0.0, 0.0, -2.0])).astype(np.float32)  # rays up the z axis through each triangle's centre
    cen = pts.reshape(n, 3, 3).mean(1)
    d = (cen - o).astype(np.float32)
    got, want = trace(accel, o, d, device), trace(free, o, d, device)
    assert (want["hit"] == 1).mean() > 0.9
    np.testing.assert_array_equal(got["hit"], want["hit"])
    np.testing.assert_allclose(got["t"], want["t"], rtol=1e-5)  # (the spiral has near-ties between triangles)


@pytest.mark.parametrize("method", ["hploc", "ploc", "lbvh"])
def test_cpu_trees_are_depth_first(method):
    """CPU builds relabel their records in depth-first pre-order (left child first), and each record's leaf
    children take the next slots when the walk reaches it (bvh_reorder.py), over every mesh in turn."""
    rng = np.random.default_rng(8)
    counts = [200, 0, 1, 57]
    seg = np.repeat(np.arange(len(counts)), counts).astype(np.int32)
    lo = (rng.uniform(-1, 1, (len(seg), 3)) + seg[:, None]).astype(np.float32)
    tree = boxes_tree(lo, lo + 0.05, seg, len(counts), "cpu", method)
    _, child, roots = tree_to_numpy(tree)
    next_record, next_slot = 0, 0
    def take_slots(ref):
        nonlocal next_slot
        code = -ref - 1
        assert code >> 4 == next_slot
        next_slot += code & 15

    for r in roots:
        if r < -1:
            take_slots(int(r))
        stack = [int(r)] if r >= 0 else []
        while stack:
            ref = stack.pop()
            assert ref == next_record
            next_record += 1
            for c in (0, 1):
                if child[ref][c] < 0:
                    take_slots(int(child[ref][c]))
            stack += [int(c) for c in child[ref][::-1] if c >= 0]
    assert next_slot == len(seg)
    test_tree_invariants_multi_segment("cpu", method)


def test_hploc_with_fewer_climb_threads_than_leaves(device, monkeypatch):
    """Persistent climb threads (LUXWARP_BVH_PERSIST on CUDA): each takes leaf after leaf; forced to 7
    threads, the build keeps every invariant and makes a tree of the same SAH cost."""
    from luxwarp.kernels import bvh_hploc

    counts = [300, 1, 0, 77]
    seg, lo, hi = mesh_boxes(counts, 9)
    sah = []
    for threads in (None, 7):
        if threads:
            monkeypatch.setattr(bvh_hploc, "climb_threads", lambda n, dev: min(n, threads))
        tree = boxes_tree(lo, hi, seg, len(counts), device, "hploc")
        assert sorted(tree.order.numpy().tolist()) == list(range(len(seg)))
        sah.append([tree_stats(tree, int(r))["sah"] for r in tree.roots.numpy()])
    np.testing.assert_allclose(sah[0], sah[1], rtol=1e-6)
    test_tree_invariants_multi_segment(device, "hploc")


@wp.kernel
def _node_in_block_kernel(keys: wp.array(dtype=wp.uint64), n: int, block: int, out: wp.array(dtype=wp.int32)):
    p = wp.tid()
    base = (p // block) * block
    out[p] = bvh_hploc.node_in_block(keys, n, p, base, wp.min(base + block, n))


def lbvh_ranges(keys):
    """Each LBVH node's leaf range (first, last) in numpy: a split's range ends at the nearest split on each
    side that lies above it in bvh_hploc.split_before's order (differing bits, then i ^ (i + 1), then i)."""
    n = len(keys)
    rank = [(int(d), i ^ (i + 1), i) for i, d in enumerate(keys[:-1] ^ keys[1:])]
    first, last = np.zeros(n - 1, int), np.zeros(n - 1, int)
    for out, order, edge, step in ((first, range(n - 1), 0, 1), (last, range(n - 2, -1, -1), n - 1, 0)):
        stack = []
        for p in order:
            while stack and rank[stack[-1]] < rank[p]:
                stack.pop()
            out[p] = stack[-1] + step if stack else edge
            stack.append(p)
    return first, last


@pytest.mark.parametrize("block", [8, 64, 256])
@pytest.mark.parametrize("duplicates", [False, True])
def test_node_in_block_matches_the_lbvh(device, block, duplicates):
    """The block-local climb's test (bvh_hploc.node_in_block) against each node's range from the keys: exact
    for distinct keys; among equal keys it may only say 0 (the global path) where the node is local."""
    rng = np.random.default_rng(block + duplicates)
    n = 3000
    top = 2000 if duplicates else 1 << 40
    keys = np.sort(rng.choice(top, n, replace=duplicates).astype(np.uint64) << np.uint64(rng.integers(0, 20)))
    out = wp.zeros(n - 1, dtype=wp.int32, device=device)
    wp.launch(_node_in_block_kernel, n - 1, inputs=[wp.array(keys, dtype=wp.uint64, device=device), n, block, out],
              device=device)  # fmt: skip
    got = out.numpy().astype(bool)
    first, last = lbvh_ranges(keys)
    base = np.arange(n - 1) // block * block
    exact = (first >= base) & (last <= np.minimum(base + block, n) - 1)
    assert not np.any(got & ~exact)  # never local where the siblings may sit in two blocks
    p = np.arange(n - 1)
    end = np.minimum(base + block, n)
    tied = (keys[p] == keys[p + 1]) & ((base > 0) & (keys[np.maximum(base - 1, 0)] == keys[p])
                                       | (end < n) & (keys[np.minimum(end, n - 1)] == keys[p + 1]))  # fmt: skip
    np.testing.assert_array_equal(got[~tied], exact[~tied])  # exact wherever a split's order is by its bits
    assert tied.any() == duplicates and 0.05 < exact.mean() < 1.0


@pytest.mark.parametrize("local", [False, True])
def test_hploc_block_local_climb(device, monkeypatch, local):
    """The climb meets in shared memory for nodes within a thread block (bvh_hploc.LOCAL_ON): on and off, a
    multi-mesh build over several blocks keeps every invariant and the same SAH, and so does one where most
    keys are equal (every node there takes the global path)."""
    from luxwarp.kernels import bvh_tree

    counts = [700, 1, 0, 77, 2000]
    seg, lo, hi = mesh_boxes(counts, 5)
    monkeypatch.setattr(bvh_tree, "SCAN_LAYOUT_ABOVE", 1000)
    sah = []
    for on in (False, local):
        monkeypatch.setattr(bvh_hploc, "LOCAL_ON", on)
        tree = boxes_tree(lo, hi, seg, len(counts), device, "hploc")
        assert sorted(tree.order.numpy().tolist()) == list(range(len(seg)))
        sah.append([tree_stats(tree, int(r))["sah"] for r in tree.roots.numpy()])
    np.testing.assert_allclose(sah[0], sah[1], rtol=1e-6)
    test_tree_invariants_multi_segment(device, "hploc")
    test_copies_of_one_triangle(device)


@pytest.mark.parametrize("scan", [False, True])
def test_hploc_layout_split_by_child(device, monkeypatch, scan):
    """LUXWARP_BVH_SPLIT: one layout thread per child of a record instead of one per record; the slots
    from the scan or from the atomic counter (where a record's two leaves need not be adjacent), the same
    invariants, leaves, SAH and gathered triangles."""
    monkeypatch.setattr(bvh_hploc, "LAYOUT_SPLIT", True)
    test_hploc_scan_layout(device, monkeypatch)
    for n_meshes in (1, 3):
        test_slots_hold_their_triangles(device, monkeypatch, "hploc", scan, False, n_meshes)
    test_tree_invariants_in_build_order(device, monkeypatch, "hploc")


@pytest.mark.parametrize("local", [False, True])
def test_hploc_build_checks_its_climb(device, monkeypatch, local):
    """The climb counts the primitives under the roots it writes (n unless two siblings missed each other)
    and block-local merges that spanned more than their block (none): bvh_tree.resolve_depth raises if
    either is off, instead of returning a tree with a lost subtree."""
    from luxwarp.kernels import bvh_tree

    monkeypatch.setattr(bvh_hploc, "LOCAL_ON", local)
    counts = [700, 1, 0, 77, 2000]
    seg, lo, hi = mesh_boxes(counts, 6)
    args = [wp.array(a, dtype=t, device=device) for a, t in ((lo, wp.vec3), (hi, wp.vec3), (seg, wp.int32))]
    tree = build_tree(*args, len(counts), device, method="hploc", defer_depth=True)
    counters = tree.pending.numpy()
    assert counters[3] == 0 and counters[4] == len(seg)
    assert bvh_tree.resolve_depth(tree) == counters[2] > 1
    for k, value in ((4, len(seg) - 1), (3, 1)):
        bad = counters.copy()
        bad[k] = value
        tree.pending = wp.array(bad, dtype=wp.int32, device=device)
        with pytest.raises(RuntimeError, match="hploc build failed"):
            bvh_tree.resolve_depth(tree)


@pytest.mark.parametrize("method", ["hploc", "ploc", "lbvh"])
def test_tree_invariants_in_build_order(device, monkeypatch, method):
    """The trees as CUDA keeps them (no depth-first relabel): the same invariants."""
    from luxwarp.kernels import bvh_tree

    monkeypatch.setattr(bvh_tree, "CPU_DEPTH_FIRST", False)
    test_tree_invariants_multi_segment(device, method)
    test_hploc_scan_layout(device, monkeypatch)


def test_hploc_record_ids_are_the_splits(device, monkeypatch):
    """hploc's merges take their record ids from the splits of their LBVH ranges (bvh_hploc ID_POOL): over
    stale scratch, every id of a multi-mesh build is written in this build, once per merge, and exactly the
    splits between non-empty meshes are left without a record."""
    from luxwarp.kernels import bvh_hploc, bvh_tree

    if bvh_hploc.ID_POOL == 0:
        pytest.skip("LUXWARP_BVH_IDS=counter")
    monkeypatch.setattr(bvh_tree, "CPU_DEPTH_FIRST", False)  # records stay at their ids
    counts = [40, 0, 1, 300, 2, 77]
    seg, lo, hi = mesh_boxes(counts, 5)
    n = len(seg)
    bvh_tree.scratch("hploc_info", n - 1, wp.vec4i, device).fill_(wp.vec4i(-7, -7, -7, -7))
    tree = boxes_tree(lo, hi, seg, len(counts), device, "hploc")
    info = bvh_tree.scratch("hploc_info", n - 1, wp.vec4i, device).numpy()
    assert not np.any(info[:, 0] == -7)
    unused = np.nonzero(info[:, 2] == int(bvh_hploc.UNUSED_RECORD))[0]
    assert len(unused) == sum(c > 0 for c in counts) - 1
    records = tree.nodes.numpy().reshape(-1, 16)
    assert not np.any(records[unused]) or not bvh_hploc.ZERO_UNUSED  # no record there: zeroed by the layout
    used = info[:, 2] != int(bvh_hploc.UNUSED_RECORD)
    merged = np.concatenate([info[used, 0], info[used, 1]])
    assert len(np.unique(merged)) == len(merged)  # each cluster merged once


@wp.kernel
def _add_one(src: wp.array(dtype=float), n: int, dst: wp.array(dtype=float)):
    i = wp.tid()
    if i < n:
        dst[i] = src[i] + 1.0


def test_recorded_launches_replay_changed_arguments(device, monkeypatch):
    """bvh_tree.launch replays a recorded launch with only the changed arguments repacked; arrays above
    RECORD_LIMIT_BYTES go through an unrecorded launch, so that no record keeps them alive."""
    import threading
    import weakref

    from luxwarp.kernels import bvh_tree

    monkeypatch.setattr(bvh_tree, "RECORD_LIMIT_BYTES", 32)  # 4 floats are recorded, 16 are not
    small = [wp.array(np.arange(4, dtype=np.float32) * k, dtype=float, device=device) for k in (1, 2)]
    out = wp.zeros(4, dtype=float, device=device)
    for src in small + small[::-1]:
        bvh_tree.launch(_add_one, 4, [src, 4, out], device)
        np.testing.assert_array_equal(out.numpy(), src.numpy() + 1.0)
    big = wp.array(np.arange(16, dtype=np.float32), dtype=float, device=device)
    big_out = wp.zeros(16, dtype=float, device=device)
    bvh_tree.launch(_add_one, 16, [big, 16, big_out], device)  # a changed argument that is too big to keep
    np.testing.assert_array_equal(big_out.numpy(), np.arange(16) + 1.0)
    record = bvh_tree._LAUNCHES[(_add_one, str(device), threading.get_ident())][1]
    assert not any(a is big or a is big_out for a in record)
    alive = weakref.ref(big)
    del big
    assert alive() is None  # nothing kept the big array
    bvh_tree.launch(_add_one, 4, [small[0], 3, out], device)  # a changed scalar only
    np.testing.assert_array_equal(out.numpy()[:3], small[0].numpy()[:3] + 1.0)


def test_graph_sort_builds_the_direct_sort_tree(device, monkeypatch):
    """On CUDA the radix sort replayed from a recorded graph (bvh_tree.SORT_GRAPH, the default: the first
    build of a size sorts directly, the second records, the third replays) gives the tree the direct sort
    gives (the same depth, node and leaf counts and SAH cost per mesh; record ids may differ between CUDA
    builds); inside the caller's own graph capture the sort is recorded into it, directly."""
    from luxwarp.kernels import bvh_tree

    if not wp.get_device(device).is_cuda:
        pytest.skip("CPU builds sort directly (one native call)")
    seg, lo, hi = mesh_boxes([700, 5, 300], 11)
    stats = []
    for graph in (False, True, True, True):
        monkeypatch.setattr(bvh_tree, "SORT_GRAPH", graph)
        t = boxes_tree(lo, hi, seg, 3, device, "hploc")
        stats.append([tree_stats(t, int(r)) for r in t.roots.numpy()])
    assert all(s == stats[0] for s in stats[1:])
    graphs = bvh_tree._SORT_GRAPHS[threading.get_ident()]
    assert any(g is not True for g in graphs.values())  # a graph recorded and replayed
    n_graphs = len(graphs)
    k = np.random.default_rng(3).integers(0, 1000, 500).astype(np.uint64)
    keys = wp.array(np.concatenate([k, k]), dtype=wp.uint64, device=device)
    order = wp.array(np.tile(np.arange(500, dtype=np.int32), 2), dtype=wp.int32, device=device)
    with wp.ScopedCapture(device, force_module_load=False) as capture:
        bvh_tree._graph_sort(keys, order, 500, 10, device)
    wp.capture_launch(capture.graph)
    np.testing.assert_array_equal(order.numpy()[:500], np.argsort(k, kind="stable"))
    assert len(graphs) == n_graphs  # (nothing recorded inside the caller's capture)
