"""BVH benchmark: luxwarp's BVH against wp.Mesh ("sah", and "lbvh" on CUDA) on the same displaced-sphere
mesh (+ a large ground quad). Per builder: build time (device arrays in, synchronised, best of repeats,
compile excluded), SAH cost, and Mrays/s for primary (pinhole camera), incoherent (random directions from
surface points) and shadow rays (surface points to a point light); luxwarp's hits are checked against
wp.Mesh's while timing. "luxwarp" traces as the renderer does for this scene (one world mesh: Accel.flat, the
single-level traversal); "luxwarp/general" with quadric and motion support compiled in,
"luxwarp/triangles" with the two-level static-mesh traversal (scenes with ObjectInstances).  Usage: python benchmarks/bvh.py [--device cpu|cuda] [--triangles N ...] [--build-only] [--json]
"""

import argparse
import json
import time

import numpy as np
import warp as wp

wp.config.log_level = wp.LOG_WARNING  # keep stdout to the results (--json lines)
wp.set_module_options({"enable_backward": False})


@wp.kernel
def mesh_closest(mesh: wp.uint64, o: wp.array(dtype=wp.vec3), d: wp.array(dtype=wp.vec3), t_out: wp.array(dtype=float),
                 prim_out: wp.array(dtype=wp.int32)):  # fmt: skip
    i = wp.tid()
    q = wp.mesh_query_ray(mesh, o[i], d[i], 1.0e30)
    t_out[i] = wp.where(q.result, q.t, -1.0)
    prim_out[i] = wp.where(q.result, q.face, -1)


@wp.kernel
def mesh_shadow(mesh: wp.uint64, o: wp.array(dtype=wp.vec3), d: wp.array(dtype=wp.vec3), out: wp.array(dtype=wp.int32)):
    i = wp.tid()
    out[i] = wp.where(wp.mesh_query_ray_anyhit(mesh, o[i], d[i], 0.9999), 1, 0)


def make_mesh(n_tris, seed=0):
    """Displaced, jittered UV sphere (about n_tris - 2 triangles) plus a 2-triangle ground quad."""
    nv = max(3, int(np.sqrt(max(n_tris - 2, 8) / 4.0)))
    nu = 2 * nv
    th = np.linspace(0.0, np.pi, nv)[:, None]
    ph = np.linspace(0.0, 2.0 * np.pi, nu, endpoint=False)[None, :]
    r = 1.0 + 0.08 * np.sin(7 * th) * np.sin(5 * ph) + 0.03 * np.sin(23 * th + 3 * ph) * np.cos(17 * ph)
    p = np.stack([r * np.sin(th) * np.cos(ph), r * np.sin(th) * np.sin(ph), r * np.cos(th) * np.ones_like(ph)], -1)
    rng = np.random.default_rng(seed)
    p = (p.reshape(-1, 3) + rng.normal(0.0, 0.25 * np.pi / nv, (nv * nu, 3))).astype(np.float32)
    i, j = np.meshgrid(np.arange(nv - 1), np.arange(nu), indexing="ij")
    a, b = i * nu + j, i * nu + (j + 1) % nu
    c, d = a + nu, b + nu
    tris = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    g = np.array([[-10, -10, -1.3], [10, -10, -1.3], [10, 10, -1.3], [-10, 10, -1.3]], np.float32)
    n0 = len(p)
    tris = np.concatenate([tris, [[n0, n0 + 1, n0 + 2], [n0, n0 + 2, n0 + 3]]]).astype(np.int32)
    return np.concatenate([p, g]), tris


def make_rays(points, tris, n_primary_side, n_random, seed=1):
    """(primary, incoherent, shadow): each (origins, directions) float32 arrays."""
    w = h = n_primary_side
    eye, fov = np.array([0.0, -3.6, 0.7]), np.radians(45.0)
    fwd = -eye / np.linalg.norm(eye)
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    x, y = np.meshgrid((np.arange(w) + 0.5) / w * 2 - 1, (np.arange(h) + 0.5) / h * 2 - 1)
    s = np.tan(0.5 * fov)
    dp = fwd + s * x.reshape(-1, 1) * right + s * y.reshape(-1, 1) * up
    primary = (np.tile(eye, (w * h, 1)), dp / np.linalg.norm(dp, axis=1, keepdims=True))
    rng = np.random.default_rng(seed)
    t = rng.integers(0, len(tris), n_random)
    u, v = rng.random((2, n_random))
    flip = u + v > 1
    u, v = np.where(flip, 1 - u, u), np.where(flip, 1 - v, v)
    v0, v1, v2 = (points[tris[t, k]].astype(np.float64) for k in range(3))
    surf = v0 + u[:, None] * (v1 - v0) + v[:, None] * (v2 - v0)
    dr = rng.normal(size=(n_random, 3))
    dr /= np.linalg.norm(dr, axis=1, keepdims=True)
    incoherent = (surf + 1e-4 * dr, dr)
    to_light = np.array([2.0, -2.0, 3.0]) - surf
    shadow = (surf + 1e-4 * to_light, to_light)
    return [tuple(a.astype(np.float32) for a in r) for r in (primary, incoherent, shadow)]


def best_time(fn, device, repeats):
    best = float("inf")
    for _ in range(repeats):
        wp.synchronize_device(device)
        t0 = time.perf_counter()
        fn()
        wp.synchronize_device(device)
        best = min(best, time.perf_counter() - t0)
    return best


def wp_mesh_sah(mesh):
    """SAH cost (c_trav = c_isect = 1) of a wp.Mesh's tree, read from its native struct (layout of warp
    1.19's native/mesh.h and bvh.h: array_t is 56 bytes); None if the layout does not match."""
    raw = wp.array(ptr=mesh.id, dtype=wp.uint8, shape=(280,), device=mesh.device).numpy()
    ptrs, ints = raw.view(np.uint64), raw.view(np.int32)
    if int(ptrs[0]) != mesh.points.ptr or int(ints[196 // 4]) != mesh.indices.shape[0] // 3:
        return None
    lowers_p, uppers_p = int(ptrs[200 // 8]), int(ptrs[208 // 8])
    max_nodes, root_p = int(ints[244 // 4]), int(ptrs[256 // 8])
    lo = wp.array(ptr=lowers_p, dtype=wp.vec4ui, shape=(max_nodes,), device=mesh.device).numpy()
    hi = wp.array(ptr=uppers_p, dtype=wp.vec4ui, shape=(max_nodes,), device=mesh.device).numpy()
    root = int(wp.array(ptr=root_p, dtype=wp.int32, shape=(1,), device=mesh.device).numpy()[0])
    with np.errstate(invalid="ignore"):  # unused node slots hold garbage
        blo, bhi = lo[:, :3].view(np.float32).astype(np.float64), hi[:, :3].view(np.float32).astype(np.float64)
    e = np.maximum(bhi - blo, 0.0)
    area = 2.0 * (e[:, 0] * e[:, 1] + e[:, 1] * e[:, 2] + e[:, 2] * e[:, 0])
    leaf = (lo[:, 3] >> 31) == 1
    a_idx, b_idx = lo[:, 3] & 0x7FFFFFFF, hi[:, 3] & 0x7FFFFFFF
    frontier, cost = np.array([root]), 0.0
    while frontier.size:
        is_leaf = leaf[frontier]
        f_leaf, f_inner = frontier[is_leaf], frontier[~is_leaf]
        cost += float((area[f_leaf] * (b_idx[f_leaf].astype(np.float64) - a_idx[f_leaf])).sum())
        cost += float(area[f_inner].sum())
        frontier = np.concatenate([a_idx[f_inner], b_idx[f_inner]]).astype(np.int64)
    return cost / max(area[root], 1e-30)


def trace_wp_mesh(mesh, rays, device):
    (po, pd), (io, idr), (so, sd) = rays
    out = {}
    for name, (o, d) in (("primary", (po, pd)), ("incoherent", (io, idr))):
        n = len(o)
        t_out, prim = wp.empty(n, dtype=float, device=device), wp.empty(n, dtype=wp.int32, device=device)
        out[name] = (lambda o=o, d=d, n=n, t_out=t_out, prim=prim: wp.launch(
            mesh_closest, n, inputs=[mesh.id, o, d], outputs=[t_out, prim], device=device), t_out, n)
    n = len(so)
    occ = wp.empty(n, dtype=wp.int32, device=device)
    out["shadow"] = (lambda: wp.launch(mesh_shadow, n, inputs=[mesh.id, so, sd], outputs=[occ], device=device), occ, n)
    return out


def trace_luxwarp(accel, rays, device, variant=None):
    """variant None: the traversal the renderer picks for this Accel (Accel.trace_mode); else
    "general" (quadrics + motion compiled in), "triangles" (two-level, static meshes) or "flat"."""
    from luxwarp.kernels import bvh_intersect
    from luxwarp.kernels.bvh_traverse import Hit

    variant = variant or {0: "triangles", 1: "general", 2: "flat"}[accel.trace_mode]
    suffix = "" if variant == "general" else "_" + variant
    intersect_closest = getattr(bvh_intersect, "intersect_closest" + suffix)
    intersect_shadow = getattr(bvh_intersect, "intersect_shadow" + suffix)

    s = accel.device_struct()
    out = {}
    for name, (o, d) in zip(("primary", "incoherent", "shadow"), rays):
        n = len(o)
        zeros = wp.zeros(n, dtype=float, device=device)
        tmax = wp.full(n, 0.9999 if name == "shadow" else 1.0e30, dtype=float, device=device)
        if name == "shadow":
            res = wp.empty(n, dtype=wp.int32, device=device)
            kern = intersect_shadow
        else:
            res = wp.empty(n, dtype=Hit, device=device)
            kern = intersect_closest
        out[name] = (lambda kern=kern, o=o, d=d, n=n, zeros=zeros, tmax=tmax, res=res: wp.launch(
            kern, n, inputs=[s, o, d, zeros, tmax, zeros], outputs=[res], device=device), res, n)
    return out


# seconds of builds before timing: the first compiles, the rest bring the GPU's clocks up. 0.05 s on an H100
# (session 14) left the first builder timed at a size (always luxwarp) 1.26x / 2.6x slower at 9.4k / 14.6k
# triangles than the same build timed next
WARM_UP_S = {"cpu": 0.05, "cuda": 0.5}


def warm_up_s(device):
    return WARM_UP_S["cuda" if wp.get_device(device).is_cuda else "cpu"]


MIN_TIMED_S = 0.1  # fast builds repeat until about this long has been timed (at most MAX_BUILD_REPEATS)
MAX_BUILD_REPEATS = 30


def run_builder(name, build, sah_of, tracer, rays, device, build_repeats, warm_up=True):
    """Build (best of repeats, after warm-up builds: the first compiles) and prepare the trace launches.
    With one warm-up build the first builder timed at a size came out slower than the same build timed
    later (H100, session 10: 0.51 ms at 10k triangles, against 0.33 two rows later; most likely a GPU whose
    clocks had dropped during the mesh and ray setup). At most two builds are alive at a time, and the older
    one is dropped outside the timed part (a wp.Mesh frees its arrays when it goes)."""
    keep = []

    def timed():
        del keep[:-1]  # (before best_time's synchronise and clock start)
        return best_time(lambda: keep.append(build()), device, 1)

    if warm_up:
        spent = timed()
        while spent < warm_up_s(device):
            spent += timed()
        build_repeats = max(build_repeats, min(MAX_BUILD_REPEATS, int(MIN_TIMED_S / max(timed(), 1e-6))))
    build_s = min(timed() for _ in range(build_repeats))
    obj = keep[-1]
    traced = tracer(obj, rays, device)
    for fn, _, _ in traced.values():
        fn()  # compile / warm up
    row = {"builder": name, "device": str(device), "build_ms": build_s * 1e3, "sah_cost": sah_of(obj)}
    return row, traced, obj


def time_traces(entries, device, repeats):
    """Best-of-repeats Mrays/s, interleaving the builders so that a noisy machine treats them alike."""
    best, n_rays = {}, {}
    for _ in range(repeats):
        for name, traced in entries:
            for kind, (fn, _, n) in traced.items():
                best[(name, kind)] = min(best.get((name, kind), float("inf")), best_time(fn, device, 1))
                n_rays[(name, kind)] = n
    return {key: n_rays[key] / t / 1e6 for key, t in best.items()}


def agreement(lux, ref):
    """Fraction of rays where luxwarp and wp.Mesh agree (hit/miss and distance within 1e-3 relative)."""
    out = {}
    for kind in ("primary", "incoherent"):
        h, t_ref = lux[kind], ref[kind]
        t = np.where(h["hit"] == 1, h["t"], -1.0)
        same = ((t < 0) & (t_ref < 0)) | ((t >= 0) & (t_ref >= 0) & (np.abs(t - t_ref) <= 1e-3 * np.maximum(1, t_ref)))
        out[kind] = float(same.mean())
    out["shadow"] = float((lux["shadow"] == ref["shadow"]).mean())
    return out


def bench_builds(n_tris, device, args):
    """--build-only: luxwarp's build against wp.Mesh's (lbvh on CUDA, sah on the CPU), no rays. The builders
    alternate build by build after a warm-up (a drifting clock treats both alike); best and median of
    --build-repeats each."""
    from luxwarp.accel import build_accel_from_device

    pts, tris = make_mesh(n_tris)
    ctor = "lbvh" if wp.get_device(device).is_cuda else "sah"
    points = wp.array(pts, dtype=wp.vec3, device=device)
    indices = wp.array(tris.reshape(-1), dtype=wp.int32, device=device)
    builders = {"luxwarp": (lambda: build_accel_from_device(device, points, indices), lambda a: a.sah_cost(0)),
                f"wp.Mesh/{ctor}": (lambda: wp.Mesh(points, indices, bvh_constructor=ctor), wp_mesh_sah)}
    keep = {name: [] for name in builders}
    times = {name: [] for name in builders}

    def timed(name):
        del keep[name][:-1]  # at most two builds of a builder alive; the older dropped before the clock starts
        return best_time(lambda: keep[name].append(builders[name][0]()), device, 1)

    spent = 0.0
    while spent < warm_up_s(device) or not all(keep.values()):
        spent += sum(timed(name) for name in builders)
    for _ in range(args.build_repeats):
        for name in builders:
            times[name].append(timed(name) * 1e3)
    rows = []
    for name, (_, sah_of) in builders.items():
        t = np.array(times[name])
        rows.append({"builder": name, "device": str(device), "triangles": int(len(tris)), "build_ms": float(t.min()),
                     "build_ms_median": float(np.median(t)), "sah_cost": sah_of(keep[name][-1])})  # fmt: skip
    rows[0]["build_ratio_median"] = rows[0]["build_ms_median"] / rows[1]["build_ms_median"]
    return rows


def bench_size(n_tris, device, args):
    from luxwarp.accel import build_accel_from_device

    pts, tris = make_mesh(n_tris)
    cuda = wp.get_device(device).is_cuda
    side = args.primary_side or (1024 if cuda else 96)
    n_random = args.random_rays or (side * side)
    rays_np = make_rays(pts, tris, side, n_random)
    rays = [tuple(wp.array(a, dtype=wp.vec3, device=device) for a in r) for r in rays_np]
    points = wp.array(pts, dtype=wp.vec3, device=device)
    indices = wp.array(tris.reshape(-1), dtype=wp.int32, device=device)
    build_rep = args.repeats if len(tris) <= 2_000_000 or cuda else 1
    trace_rep = args.repeats
    lux = lambda: build_accel_from_device(device, points, indices)  # noqa: E731
    builders = [("luxwarp", lux, lambda a: a.sah_cost(0), trace_luxwarp)]
    for v in ("general", "triangles"):  # the heavier traversals (scenes with quadrics / motion / instances)
        builders.append((f"luxwarp/{v}", lux, lambda a: a.sah_cost(0),
                         lambda a, r, dev, v=v: trace_luxwarp(a, r, dev, variant=v)))  # fmt: skip
    for v in args.variants:  # extra luxwarp rows with other leaf parameters, "max_leaf:c_isect"
        ml, ci = v.split(":")
        builders.append((f"luxwarp[{v}]", lambda ml=int(ml), ci=float(ci): build_accel_from_device(
            device, points, indices, max_leaf=ml, c_isect=ci), lambda a: a.sah_cost(0), trace_luxwarp))  # fmt: skip
    for ctor in ([] if args.only_luxwarp else ["sah", "lbvh"] if cuda else ["sah"]):
        builders.append((f"wp.Mesh/{ctor}", lambda ctor=ctor: wp.Mesh(points, indices, bvh_constructor=ctor),
                         wp_mesh_sah, trace_wp_mesh))  # fmt: skip
    rows, entries, keep = [], [], []
    for name, build, sah_of, tracer in builders:
        slow = name == "wp.Mesh/sah" and len(tris) > 1_000_000  # native host build: seconds, nothing to compile
        row, traced, obj = run_builder(name, build, sah_of, tracer, rays, device, 1 if slow else build_rep,
                                       warm_up=not slow)  # fmt: skip
        rows.append(row)
        entries.append((name, traced))
        keep.append(obj)  # keep the structures alive while their launches are timed
    rates = time_traces(entries, device, trace_rep)
    if args.profile:  # one more luxwarp build with synchronised phase times (printed to stderr)
        import contextlib
        import sys

        from luxwarp.kernels import bvh_tree

        bvh_tree.PROFILE = True
        with contextlib.redirect_stdout(sys.stderr):
            build_accel_from_device(device, points, indices)
        bvh_tree.PROFILE = False
    for row in rows:
        for kind in ("primary", "incoherent", "shadow"):
            row[f"{kind}_mrays_s"] = rates[(row["builder"], kind)]
    results = {name: {k: v[1].numpy() for k, v in traced.items()} for name, traced in entries}
    if "wp.Mesh/sah" in results:
        rows[0]["agree"] = agreement(results["luxwarp"], results["wp.Mesh/sah"])
    for r in rows:
        r["triangles"] = int(len(tris))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="cuda" if wp.is_cuda_available() else "cpu")
    ap.add_argument("--triangles", type=int, nargs="+", default=None)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--primary-side", type=int, default=0, help="primary rays = side x side (default 1024 cuda, 96 cpu)")
    ap.add_argument("--random-rays", type=int, default=0, help="incoherent / shadow rays (default side^2)")
    ap.add_argument("--variants", nargs="*", default=[], help="extra luxwarp builds, each max_leaf:c_isect")
    ap.add_argument("--only-luxwarp", action="store_true", help="skip the wp.Mesh builders")
    ap.add_argument("--profile", action="store_true", help="print luxwarp's build phases (stderr)")
    ap.add_argument("--build-only", action="store_true",
                    help="builds only: luxwarp against wp.Mesh (lbvh on CUDA), best and median, no rays")
    ap.add_argument("--build-repeats", type=int, default=15, help="with --build-only: timed builds per builder")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    wp.config.quiet = True
    wp.init()
    device = wp.get_device(args.device)
    sizes = args.triangles or ([10_000, 100_000, 1_000_000, 5_800_000, 20_000_000] if device.is_cuda
                               else [10_000, 100_000, 1_000_000])  # fmt: skip
    keys = ["builder", "device", "triangles", "build_ms", "sah_cost", "primary_mrays_s", "incoherent_mrays_s", "shadow_mrays_s"]
    for n in sizes:
        if args.build_only:
            for row in bench_builds(n, device, args):
                if args.json:
                    print(json.dumps(row), flush=True)
                else:
                    tail = f"  median {row['build_ms_median']:.3f} ms" + (
                        f"  ratio {row['build_ratio_median']:.3f}" if "build_ratio_median" in row else "")
                    print(f"{row['builder']:13s} {row['device']:7s} {row['triangles']:>9d} tris  build {row['build_ms']:9.3f} ms"
                          + tail, flush=True)  # fmt: skip
            continue
        for row in bench_size(n, device, args):
            row = {k: row[k] for k in keys} | {k: v for k, v in row.items() if k not in keys}
            if args.json:
                print(json.dumps(row), flush=True)
            else:
                sah = "-" if row["sah_cost"] is None else f"{row['sah_cost']:.1f}"
                print(f"{row['builder']:13s} {row['device']:7s} {row['triangles']:>9d} tris  build {row['build_ms']:9.2f} ms  "
                      f"SAH {sah:>6s}  primary {row['primary_mrays_s']:8.2f}  incoherent {row['incoherent_mrays_s']:8.2f}  "
                      f"shadow {row['shadow_mrays_s']:8.2f} Mrays/s" + (f"  agree {row['agree']}" if "agree" in row else ""),
                      flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
