"""Host API of luxwarp's own two-level BVH: build_accel(device, meshes, quadrics, instances) -> Accel.
Meshes (object-space triangles) are the bottom level, all built together on the device in one pass
(Morton sort + PLOC, kernels/bvh_tree.py); instances (static or moving) of meshes and quadrics are the top
level. Accel.device_struct() is the kernels.bvh_traverse.Accel struct that trace_closest / trace_shadow take.
"""

from dataclasses import dataclass

import numpy as np

KIND_MESH = 0
KIND_QUADRIC = 1
DEFAULT_MAX_LEAF = 8  # triangles per leaf at most
DEFAULT_C_ISECT = 0.5  # SAH cost of a triangle test relative to a node visit (leaf collapse decision)
MOTION_BOUND_SAMPLES = 33  # times at which a moving instance's box is sampled (plus a chord margin)


@dataclass
class MeshInput:
    """One bottom-level structure: positions (N,3) float32 and indices (M,3) int32, object space."""

    positions: np.ndarray
    indices: np.ndarray


@dataclass
class QuadricInput:
    """Quadric primitives: kinds (Q,) int32 (kernels/quadrics.py QUADRIC_*), params (Q,8) float32.
    bounds (Q,2,3): object-space boxes (lo, hi); world_from_object (Q,4,4): used for the automatic
    instances when build_accel gets instances=None."""

    kinds: np.ndarray
    params: np.ndarray
    bounds: np.ndarray | None = None
    world_from_object: np.ndarray | None = None


@dataclass
class InstanceInput:
    """One top-level entry. kind KIND_MESH: geom = mesh index; KIND_QUADRIC: geom = quadric index.
    world_from_instance_end set = a MotionInstance, interpolated over [time0, time1] (clamped).
    post (moving instances only): a static matrix S applied before the interpolated one, so the instance
    maps to world as Interp(start, end)(t) @ S (a shape's CTM inside a moving object; None = identity)."""

    geom: int
    world_from_instance: np.ndarray
    kind: int = KIND_MESH
    world_from_instance_end: np.ndarray | None = None
    time0: float = 0.0
    time1: float = 1.0
    post: np.ndarray | None = None


def decompose(m):
    """4x4 affine -> (translation (3,), quaternion (x,y,z,w), scale (3,)); shear and perspective dropped,
    as LuxRender 0.8's motion system. A mirror goes into the scale (negative along x)."""
    m = np.asarray(m, dtype=np.float64)
    a = m[:3, :3].copy()
    cols = [a[:, 0], a[:, 1], a[:, 2]]
    scale = np.zeros(3)
    scale[0] = max(np.linalg.norm(cols[0]), 1e-30)  # a collapsed axis stays tiny, not NaN
    c0 = cols[0] / scale[0]
    c1 = cols[1] - np.dot(c0, cols[1]) * c0
    scale[1] = max(np.linalg.norm(c1), 1e-30)
    c1 /= scale[1]
    c2 = cols[2] - np.dot(c0, cols[2]) * c0 - np.dot(c1, cols[2]) * c1
    scale[2] = max(np.linalg.norm(c2), 1e-30)
    c2 /= scale[2]
    r = np.stack([c0, c1, c2], 1)
    if np.linalg.det(r) < 0.0:
        r[:, 0] = -r[:, 0]
        scale[0] = -scale[0]
    return m[:3, 3].copy(), _matrix_to_quat(r), scale


def _matrix_to_quat(r):
    tr = np.trace(r)
    if tr > 0.0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
        q = [0.0, 0.0, 0.0, (r[k, j] - r[j, k]) / s]
        q[i] = 0.25 * s
        q[j] = (r[j, i] + r[i, j]) / s
        q[k] = (r[k, i] + r[i, k]) / s
    q = np.asarray(q)
    return q / np.linalg.norm(q)


def _quat_to_matrix(q):
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])  # fmt: skip


def _slerp(q0, q1, f):
    c = float(np.dot(q0, q1))
    if c < 0.0:
        q1, c = -q1, -c
    if c > 0.9995:
        q = (1 - f) * q0 + f * q1
    else:
        th = np.arccos(min(c, 1.0))
        q = (np.sin((1 - f) * th) * q0 + np.sin(f * th) * q1) / np.sin(th)
    return q / np.linalg.norm(q)


def interpolate_transform(start, end, f):
    """The motion-interpolated 4x4 matrix at fraction f in [0,1] (host mirror of kernels/bvh_instance.py)."""
    t0, q0, s0 = decompose(start)
    t1, q1, s1 = decompose(end)
    m = np.eye(4)
    m[:3, :3] = _quat_to_matrix(_slerp(q0, q1, f)) * ((1 - f) * s0 + f * s1)[None, :]
    m[:3, 3] = (1 - f) * t0 + f * t1
    return m


def transform_box(m, lo, hi):
    """World box of the object box [lo, hi] under the affine matrix m (centre / extent form)."""
    c = 0.5 * (lo + hi)
    e = 0.5 * (hi - lo)
    return m[:3, :3] @ c + m[:3, 3] - np.abs(m[:3, :3]) @ e, m[:3, :3] @ c + m[:3, 3] + np.abs(m[:3, :3]) @ e


def motion_box(inst, lo, hi):
    """Conservative box swept by a moving instance: boxes at sampled times, widened by the largest chord
    error of the rotation between samples."""
    lows, highs = [], []
    for f in np.linspace(0.0, 1.0, MOTION_BOUND_SAMPLES):
        m = interpolate_transform(inst.world_from_instance, inst.world_from_instance_end, f)
        a, b = transform_box(m, lo, hi)
        lows.append(a)
        highs.append(b)
    _, q0, s0 = decompose(inst.world_from_instance)
    _, q1, s1 = decompose(inst.world_from_instance_end)
    angle = 2.0 * np.arccos(min(1.0, abs(float(np.dot(q0, q1)))))
    step = angle / (MOTION_BOUND_SAMPLES - 1)
    radius = 0.5 * np.linalg.norm(hi - lo) + np.linalg.norm(0.5 * (hi + lo))
    margin = radius * max(np.abs(s0).max(), np.abs(s1).max()) * (1.0 - np.cos(0.5 * step)) * 1.01
    return np.min(lows, 0) - margin, np.max(highs, 0) + margin


def _default_quadric_bounds(kind, params):
    """Object-space box of a quadric when the caller gave none (engineer H5's geometry helper)."""
    from luxwarp.geometry.quadrics_host import quadric_bounds

    box = np.asarray(quadric_bounds(int(kind), np.asarray(params, np.float32)), dtype=np.float64)
    return box[0], box[1]


class Accel:
    """Built acceleration structure: device arrays (kept alive here), the device struct and statistics."""

    def __init__(self, device, struct, blas_tree, tlas_tree, n_meshes, n_instances, n_quadric_instances=0,
                 n_motion_instances=0, flat=False):  # fmt: skip
        self.device = device
        self._struct = struct
        self.blas_tree = blas_tree
        self.tlas_tree = tlas_tree
        self.n_meshes = n_meshes
        self.n_instances = n_instances
        self.n_quadric_instances = n_quadric_instances
        self.n_motion_instances = n_motion_instances
        self._flat = bool(flat)
        self._stats = None

    def device_struct(self):
        return self._struct

    @property
    def has_quadrics(self):
        """True if any instance is a quadric."""
        return bool(self.n_quadric_instances)

    @property
    def triangles_only(self):
        """True if every instance is a static mesh: then traversal mode MODE_TRIANGLES (kernels/bvh_traverse.py)
        gives the same answers as MODE_GENERAL with fewer registers."""
        return not self.n_quadric_instances and not self.n_motion_instances

    @property
    def flat(self):
        """True if the only instance is a static identity mesh instance (every world triangle in one tree):
        then traversal mode MODE_FLAT gives the same answers with the fewest registers."""
        return self._flat

    @property
    def trace_mode(self):
        """The traversal mode (kernels/bvh_traverse.py MODE_*) kernels should compile in for this Accel."""
        from luxwarp.kernels.bvh_traverse import MODE_FLAT, MODE_GENERAL, MODE_STATIC, MODE_TRIANGLES

        if self.flat:
            return int(MODE_FLAT)
        if self.triangles_only:
            return int(MODE_TRIANGLES)
        return int(MODE_STATIC if not self.n_motion_instances else MODE_GENERAL)

    def stats(self):
        """dict: depth (instance tree + deepest mesh tree), blas/tlas depth, nodes, leaves, triangles."""
        if self._stats is None:
            from luxwarp.kernels.bvh_tree import tree_stats

            roots = self.blas_tree.roots.numpy() if self.n_meshes else np.zeros(0, np.int32)
            blas = [tree_stats(self.blas_tree, int(r)) for r in roots]
            tlas = tree_stats(self.tlas_tree, int(self._struct.tlas_root))
            depth_b = max([s["depth"] for s in blas], default=0)
            self._stats = {
                "depth": tlas["depth"] + depth_b,
                "blas_depth": depth_b,
                "tlas_depth": tlas["depth"],
                "nodes": sum(s["nodes"] for s in blas) + tlas["nodes"],
                "leaves": sum(s["leaves"] for s in blas) + tlas["leaves"],
                "triangles": self.blas_tree.n_prims,
                "instances": self.n_instances,
                "blas_sah": [s["sah"] for s in blas],
                "tlas_sah": tlas["sah"],
            }
        return self._stats

    def sah_cost(self, mesh=0):
        """SAH cost (traversal 1, intersection 1) of one mesh's tree."""
        return self.stats()["blas_sah"][mesh]

    def rebuild(self, meshes, quadrics=None, instances=None, **options):
        """A new Accel for changed geometry or transforms on the same device (full build; no refit)."""
        return build_accel(self.device, meshes, quadrics, instances, **options)

    def overflow_count(self):
        """Traversals stopped by a full stack on this Accel's device, by any Accel there (0 by construction;
        nonzero would be a bug). One counter per device: a counter per Accel cost a small build an allocation
        and a fill (20 us of host time on an H100 host, 7% of a 10k-triangle build)."""
        return int(self._struct.overflow.numpy()[0])


def build_accel(device, meshes, quadrics=None, instances=None, max_leaf=None, c_isect=None):
    """Build the two-level BVH on `device` ("cpu" / "cuda:0"). instances=None: one identity instance per
    mesh plus one per quadric (with its world_from_object). Rebuild = call again (no refit)."""
    import warp as wp

    meshes = list(meshes or [])
    pts, idx, seg, seg_first = _concatenate(meshes)
    with wp.ScopedDevice(device):
        points = wp.array(pts, dtype=wp.vec3)
        indices = wp.array(idx, dtype=wp.int32)
        seg_d = wp.array(seg, dtype=wp.int32) if len(meshes) > 1 else None
        seg_first_d = wp.array(seg_first, dtype=wp.int32)
        return build_accel_from_device(device, points, indices, seg_d, seg_first_d, len(meshes), quadrics,
                                       instances, max_leaf, meshes, c_isect)  # fmt: skip


def build_accel_from_device(device, points, indices, seg=None, seg_first=None, n_meshes=1, quadrics=None,
                            instances=None, max_leaf=None, meshes=None, c_isect=None):  # fmt: skip
    """build_accel from arrays already on the device: points (vec3), indices (int32, 3 per triangle, into
    the concatenated points), seg (mesh id per triangle, nondecreasing; None = all mesh 0), seg_first (first
    triangle of each mesh). This is what benchmarks/bvh.py times."""
    import warp as wp

    from luxwarp.kernels.bvh_tree import constant_zeros, resolve_depth

    with wp.ScopedDevice(device):
        n = indices.shape[0] // 3
        if seg is None:
            seg = constant_zeros(max(n, 1), points.device)
        if seg_first is None:
            seg_first = constant_zeros(1, points.device)
        n_inst = len(instances) if instances is not None else n_meshes + (0 if quadrics is None else len(quadrics.kinds))
        meshes = meshes if meshes is not None else [None] * n_meshes
        limit = blas_depth_limit(n_inst)
        # the common scene (one mesh, nothing else) reads the tree depth back last, after the struct is set up
        defer = instances is None and quadrics is None and n_meshes == 1
        blas = build_blas_device(points, indices, seg, seg_first, n_meshes, max_leaf, c_isect, limit, defer, defer)
        accel = _finish(device, blas, meshes, quadrics, instances)
        if defer and resolve_depth(blas[0]) > limit:  # too deep for the stack: the builder's fallbacks
            blas = build_blas_device(points, indices, seg, seg_first, n_meshes, max_leaf, c_isect, limit, False, True,
                                     method="lbvh")  # (hploc would make the same tree again)
            accel = _finish(device, blas, meshes, quadrics, instances)
        return accel


def _concatenate(meshes):
    counts = [len(np.asarray(m.indices).reshape(-1, 3)) for m in meshes]
    offsets = np.cumsum([0] + [len(np.asarray(m.positions).reshape(-1, 3)) for m in meshes])
    pts = np.concatenate([np.asarray(m.positions, np.float32).reshape(-1, 3) for m in meshes] or [np.zeros((0, 3))])
    idx = [np.asarray(m.indices, np.int64).reshape(-1, 3) + offsets[i] for i, m in enumerate(meshes)]
    idx = np.concatenate(idx or [np.zeros((0, 3), np.int64)]).astype(np.int32).reshape(-1)
    seg = np.repeat(np.arange(len(meshes), dtype=np.int32), counts)
    seg_first = np.cumsum([0] + counts)[:-1].astype(np.int32) if meshes else np.zeros(1, np.int32)
    return pts.astype(np.float32), idx, seg, seg_first


def _balanced_depth(n):
    """Depth of build_tree's balanced fallback over n primitives (an upper bound)."""
    return max(0, int(n) - 1).bit_length() + 1


def blas_depth_limit(n_instances):
    """Deepest triangle tree that leaves the instance tree of n_instances room on the traversal stack
    ((tlas_depth - 1) + (blas_depth - 1) <= STACK_SIZE), even as a balanced tree."""
    from luxwarp.kernels.bvh_common import STACK_SIZE

    if n_instances <= 1:
        return int(STACK_SIZE) + 1
    return int(STACK_SIZE) + 2 - _balanced_depth(n_instances)


def build_blas_device(points, indices, seg, seg_first, n_meshes, max_leaf=None, c_isect=None, max_depth=None,
                      defer_depth=False, one_instance=False, method=None):  # fmt: skip
    """Device part of the triangle level (timed by benchmarks/bvh.py): boxes, tree, vertex gather.
    defer_depth: see bvh_tree.build_tree (the caller checks the depth); one_instance: the scene is this
    one mesh, whose box (tree.seg_lower / seg_upper) nothing reads."""
    import warp as wp

    from luxwarp.kernels.bvh_tree import build_tree, scratch

    n = indices.shape[0] // 3
    device = points.device
    lower = scratch("tri_lo", n, wp.vec3, device)
    upper = scratch("tri_hi", n, wp.vec3, device)
    one = n_meshes <= 1 and n > 0  # one mesh: a slot's triangle index is its primitive, tree.order
    tree = build_tree(lower, upper, seg, max(n_meshes, 1), device, max_leaf=max_leaf or DEFAULT_MAX_LEAF,
                      c_isect=DEFAULT_C_ISECT if c_isect is None else c_isect,
                      max_depth=blas_depth_limit(1) if max_depth is None else max_depth,
                      triangles=(points, indices), gather=(seg_first, one),
                      defer_depth=defer_depth, segment_boxes=not one_instance, method=method)  # fmt: skip
    return tree, tree.tri_verts, tree.tri_prim


def _default_instances(meshes, quadrics):
    insts = [InstanceInput(i, np.eye(4)) for i in range(len(meshes))]
    if quadrics is not None:
        w = quadrics.world_from_object
        for q in range(len(quadrics.kinds)):
            insts.append(InstanceInput(q, np.eye(4) if w is None else np.asarray(w[q]), KIND_QUADRIC))
    return insts


def _start_matrix(inst):
    """world_from_instance, with a static instance's post transform folded in (a moving one keeps it apart)."""
    m = np.asarray(inst.world_from_instance, np.float64)
    if inst.post is None or inst.world_from_instance_end is not None:
        return m
    return m @ np.asarray(inst.post, np.float64)


def _instance_tables(instances, blas_lo, blas_hi, quad_lo, quad_hi):
    """Per instance: matrices, motion records and world boxes (numpy; static instances vectorised)."""
    n = len(instances)
    inv = np.tile(np.eye(4), (max(n, 1), 1, 1))
    fwd = inv.copy()
    motion = np.full(max(n, 1), -1, np.int32)
    m_time, m_tr, m_rot, m_sc, m_post = [], [], [], [], []
    kinds = np.array([i.kind for i in instances] or [KIND_MESH])
    geoms = np.array([i.geom for i in instances] or [0])
    lo = np.where((kinds == KIND_MESH)[:, None], blas_lo[np.minimum(geoms, len(blas_lo) - 1)],
                  quad_lo[np.minimum(geoms, len(quad_lo) - 1)])  # fmt: skip
    hi = np.where((kinds == KIND_MESH)[:, None], blas_hi[np.minimum(geoms, len(blas_hi) - 1)],
                  quad_hi[np.minimum(geoms, len(quad_hi) - 1)])  # fmt: skip
    empty = ~np.all(lo <= hi, axis=1)  # empty mesh: a point box, never entered (its root is empty)
    lo[empty] = hi[empty] = 0.0
    static = np.array([i.world_from_instance_end is None for i in instances] or [True])
    if n:
        fwd[:n] = np.stack([_start_matrix(i) for i in instances])
        inv[:n][static[:n]] = np.linalg.inv(fwd[:n][static[:n]])
    c, e = 0.5 * (lo + hi), 0.5 * (hi - lo)
    wc = np.einsum("nij,nj->ni", fwd[:, :3, :3], c) + fwd[:, :3, 3]
    we = np.einsum("nij,nj->ni", np.abs(fwd[:, :3, :3]), e)
    lows, highs = wc - we, wc + we
    for i, inst in enumerate(instances):
        if static[i]:
            continue
        inv[i] = np.eye(4)  # placeholder: moving instances are interpolated on the device
        motion[i] = len(m_time)
        m_time.append((inst.time0, inst.time1))
        for m in (inst.world_from_instance, inst.world_from_instance_end):
            t, q, s = decompose(m)
            m_tr.append(t)
            m_rot.append(q)
            m_sc.append(s)
        post = np.eye(4) if inst.post is None else np.asarray(inst.post, np.float64)
        m_post += [post, np.linalg.inv(post)]
        plo, phi = (lo[i], hi[i]) if inst.post is None else transform_box(post, lo[i], hi[i])
        lows[i], highs[i] = motion_box(inst, plo, phi)
    motion_arrays = (np.asarray(m_time or [(0, 1)], np.float32), np.asarray(m_tr or [(0, 0, 0)] * 2, np.float32),
                     np.asarray(m_rot or [(0, 0, 0, 1)] * 2, np.float32), np.asarray(m_sc or [(1, 1, 1)] * 2, np.float32),
                     np.asarray(m_post or [np.eye(4)] * 2, np.float32))  # fmt: skip
    return fwd, inv, motion, motion_arrays, lows[:n], highs[:n]


_FLAT_TABLES = {}
_FLAT_INSTANCES = [InstanceInput(0, np.eye(4))]  # the one-mesh scene's instance (read only)
_SINGLE_LEAF = {}


def _single_leaf_tree(device):
    """The instance tree of one instance: one leaf holding slot 0 (shared, read-only)."""
    import warp as wp

    from luxwarp.kernels.bvh_tree import Tree

    key = str(wp.get_device(device))
    if key not in _SINGLE_LEAF:
        _SINGLE_LEAF[key] = Tree(wp.zeros(4, dtype=wp.vec4, device=device), wp.zeros(1, dtype=wp.int32, device=device),
                                 wp.full(1, -(0 * 16 + 1) - 1, dtype=wp.int32, device=device), None, None, 1, 0)  # fmt: skip
    return _SINGLE_LEAF[key]


def _flat_tables(device):
    """The instance tables of a one-mesh, identity-instance scene are the same for every such Accel:
    made and uploaded once per device (read-only on the device), which spares a build a dozen small copies."""
    import warp as wp

    key = str(wp.get_device(device))
    if key not in _FLAT_TABLES:
        insts = [InstanceInput(0, np.eye(4))]
        box = np.zeros((1, 3))
        fwd, inv, motion, motion_arrays, _, _ = _instance_tables(insts, box, box, box, box)
        _FLAT_TABLES[key] = _table_arrays(device, insts, fwd, inv, motion, motion_arrays, np.zeros(1, np.int32),
                                          np.zeros((1, 8), np.float32))  # fmt: skip
    return _FLAT_TABLES[key]


def _table_arrays(device, instances, fwd, inv, motion, motion_arrays, kinds, params):
    """The Accel struct's instance, motion and quadric tables on the device."""
    import warp as wp

    m_time, m_tr, m_rot, m_sc, m_post = motion_arrays
    tables = {"inst_kind": (np.array([i.kind for i in instances] or [0], np.int32), wp.int32),
              "inst_geom": (np.array([i.geom for i in instances] or [0], np.int32), wp.int32),
              "inst_from_world": (inv.astype(np.float32), wp.mat44), "world_from_inst": (fwd.astype(np.float32), wp.mat44),
              "inst_motion": (motion, wp.int32), "motion_time": (m_time, wp.vec2), "motion_translate": (m_tr, wp.vec3),
              "motion_rotate": (m_rot, wp.quat), "motion_scale": (m_sc, wp.vec3), "motion_post": (m_post, wp.mat44),
              "quad_kind": (kinds, wp.int32), "quad_params": (params, float)}  # fmt: skip
    return {name: wp.array(values, dtype=dtype, device=device) for name, (values, dtype) in tables.items()}


def _finish(device, blas, meshes, quadrics, instances):
    import warp as wp

    from luxwarp.kernels.bvh_tree import build_tree, constant_zeros

    tree, tri_verts, tri_prim = blas
    if instances is None and quadrics is None and len(meshes) == 1:  # the common scene, without the checks below
        return _accel_struct(device, tree, tri_verts, tri_prim, _single_leaf_tree(device), -(0 * 16 + 1) - 1,
                             _flat_tables(device), meshes, _FLAT_INSTANCES, True)
    if instances is None:
        instances = _default_instances(meshes, quadrics)
    n_q = 0 if quadrics is None else len(quadrics.kinds)
    kinds = np.zeros(1, np.int32) if not n_q else np.asarray(quadrics.kinds, np.int32)
    params = np.zeros((1, 8), np.float32) if not n_q else np.asarray(quadrics.params, np.float32).reshape(n_q, -1)
    quad_lo, quad_hi = np.zeros((max(n_q, 1), 3)), np.zeros((max(n_q, 1), 3))
    for q in range(n_q):
        if quadrics.bounds is not None:
            quad_lo[q], quad_hi[q] = np.asarray(quadrics.bounds[q][0]), np.asarray(quadrics.bounds[q][1])
        else:
            quad_lo[q], quad_hi[q] = _default_quadric_bounds(kinds[q], params[q])
    for i, inst in enumerate(instances):
        limit = len(meshes) if inst.kind == KIND_MESH else n_q
        if inst.kind not in (KIND_MESH, KIND_QUADRIC) or not 0 <= inst.geom < limit:
            raise ValueError(f"build_accel: instance {i} refers to {'mesh' if inst.kind == KIND_MESH else 'quadric'} "
                             f"{inst.geom}, which does not exist")  # fmt: skip
    n_i = len(instances)
    single = n_i == 1 and instances[0].world_from_instance_end is None
    if single:  # one static instance: its boxes are never tested, so no read-back of the mesh boxes
        blas_lo = blas_hi = np.zeros((max(len(meshes), 1), 3))
    else:
        blas_lo = tree.seg_lower.numpy().astype(np.float64)
        blas_hi = tree.seg_upper.numpy().astype(np.float64)
    flat = single and instances[0].kind == KIND_MESH and np.array_equal(
        np.asarray(instances[0].world_from_instance, np.float64), np.eye(4))
    if flat and n_q == 0:  # the common scene: its tables are constants
        return _accel_struct(device, tree, tri_verts, tri_prim, _single_leaf_tree(device), -(0 * 16 + 1) - 1,
                             _flat_tables(device), meshes, instances, True)
    fwd, inv, motion, motion_arrays, lows, highs = _instance_tables(instances, blas_lo, blas_hi, quad_lo, quad_hi)
    if single:  # the instance tree is one leaf holding slot 0
        tlas = _single_leaf_tree(device)
        tlas_root = -(0 * 16 + 1) - 1
    else:
        from luxwarp.kernels.bvh_common import STACK_SIZE

        room = int(STACK_SIZE) + 2 - tree.depth  # the instance tree's depth the stack has room for
        if room < _balanced_depth(n_i):
            raise ValueError(f"build_accel: a triangle tree of depth {tree.depth} leaves no room on the "
                             f"traversal stack for {n_i} instances")
        tlas = build_tree(wp.array(lows.astype(np.float32), dtype=wp.vec3, device=device),
                          wp.array(highs.astype(np.float32), dtype=wp.vec3, device=device),
                          constant_zeros(max(n_i, 1), device), 1, device, max_leaf=1,
                          max_depth=room)  # fmt: skip
        tlas_root = int(tlas.roots.numpy()[0])
    arrays = _table_arrays(device, instances, fwd, inv, motion, motion_arrays, kinds, params)
    return _accel_struct(device, tree, tri_verts, tri_prim, tlas, tlas_root, arrays, meshes, instances, flat)


def _clone_struct(template):
    """A copy of a Warp struct instance: its ctypes value and its Python field references (arrays kept
    alive). Setting a dozen array fields anew costs about as much host time as a small build's launches."""
    out = object.__new__(type(template))
    object.__setattr__(out, "_ctype", type(template._ctype).from_buffer_copy(template._ctype))
    out.__dict__.update({k: v for k, v in template.__dict__.items() if k != "_ctype"})
    return out


def _flat_template(device, tlas, tlas_root, arrays):
    """The Accel struct with the flat scene's constant fields (instance tree and tables) set, per device;
    None if copying it does not reproduce a struct built field by field (a Warp whose struct internals
    differ: then every build sets every field)."""
    import warp as wp

    from luxwarp.kernels.bvh_traverse import Accel as AccelStruct

    key = str(wp.get_device(device))
    if key not in _FLAT_TEMPLATE:
        template = AccelStruct()
        _set_instance_fields(template, tlas, tlas_root, arrays)
        probe, direct = _clone_struct(template), AccelStruct()
        for s in (probe, direct):  # any arrays of the right types stand in for a build's
            s.blas_nodes = s.tri_verts = tlas.nodes
            s.blas_root = s.tri_prim = tlas.order
        _set_instance_fields(direct, tlas, tlas_root, arrays)
        same = bytes(probe._ctype) == bytes(direct._ctype) and probe.__dict__.keys() == direct.__dict__.keys()
        _FLAT_TEMPLATE[key] = template if same else None
    return _FLAT_TEMPLATE[key]


_FLAT_TEMPLATE = {}


def _set_instance_fields(s, tlas, tlas_root, arrays):
    """The Accel struct's instance level: its tree and the instance tables; and the device's overflow counter."""
    s.tlas_nodes, s.tlas_order = tlas.nodes, tlas.order
    s.tlas_root = tlas_root
    for name, array in arrays.items():
        setattr(s, name, array)
    s.overflow = _overflow_counter(tlas.nodes.device)


def _overflow_counter(device):
    import warp as wp

    key = str(wp.get_device(device))
    if key not in _OVERFLOW:
        _OVERFLOW[key] = wp.zeros(1, dtype=wp.int32, device=device)
    return _OVERFLOW[key]


_OVERFLOW = {}


def _accel_struct(device, tree, tri_verts, tri_prim, tlas, tlas_root, arrays, meshes, instances, flat):
    from luxwarp.kernels.bvh_traverse import Accel as AccelStruct

    template = None
    if flat and arrays is _flat_tables(device) and tlas is _single_leaf_tree(device):  # constant fields: copied
        template = _flat_template(device, tlas, tlas_root, arrays)
    if template is not None:
        s = _clone_struct(template)
    else:
        s = AccelStruct()
        _set_instance_fields(s, tlas, tlas_root, arrays)
    s.blas_nodes, s.blas_root = tree.nodes, tree.roots
    s.tri_verts, s.tri_prim = tri_verts, tri_prim
    return Accel(device, s, tree, tlas, len(meshes), len(instances), sum(i.kind == KIND_QUADRIC for i in instances),
                 sum(i.world_from_instance_end is not None for i in instances), flat)  # fmt: skip
