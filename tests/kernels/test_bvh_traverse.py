"""luxwarp's BVH traversal against brute force (float64 Moller-Trumbore over all triangles) and against
wp.mesh_query_ray on random rays: hit distance, primitive, barycentrics; shadow rays against closest hits;
the same answers on cpu and cuda."""

import numpy as np
import pytest
import warp as wp

from luxwarp.accel import MeshInput, build_accel
from luxwarp.kernels.bvh_intersect import intersect_closest, intersect_shadow
from luxwarp.kernels.bvh_traverse import Hit

wp.set_module_options({"enable_backward": False})


@wp.kernel
def query_wp_mesh(mesh: wp.uint64, o: wp.array(dtype=wp.vec3), d: wp.array(dtype=wp.vec3), t: wp.array(dtype=float),
                  face: wp.array(dtype=wp.int32)):  # fmt: skip
    i = wp.tid()
    q = wp.mesh_query_ray(mesh, o[i], d[i], 1.0e30)
    t[i] = wp.where(q.result, q.t, -1.0)
    face[i] = wp.where(q.result, q.face, -1)


def trace(accel, o, d, device, tmax=1.0e30, time=0.0, shadow=False):
    n = len(o)
    args = [accel.device_struct(), wp.array(o, dtype=wp.vec3, device=device), wp.array(d, dtype=wp.vec3, device=device),
            wp.zeros(n, dtype=float, device=device), wp.array(np.broadcast_to(np.float32(tmax), (n,)).copy(), dtype=float, device=device),
            wp.full(n, time, dtype=float, device=device)]  # fmt: skip
    out = wp.zeros(n, dtype=wp.int32 if shadow else Hit, device=device)
    wp.launch(intersect_shadow if shadow else intersect_closest, n, inputs=args, outputs=[out], device=device)
    return out.numpy()


def brute_force(tris, o, d):
    """(t, prim, u, v) of the closest hit per ray (t = -1 on a miss), float64."""
    v0, e1, e2 = tris[:, 0], tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
    o, d = o[:, None, :].astype(np.float64), d[:, None, :].astype(np.float64)
    p = np.cross(d, e2)
    det = np.einsum("rtk,tk->rt", p, e1)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        s = o - v0
        u = np.einsum("rtk,rtk->rt", s, p) * inv
        q = np.cross(s, e1)
        v = np.einsum("rtk,rtk->rt", d, q) * inv
        t = np.einsum("tk,rtk->rt", e2, q) * inv
    ok = (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0) & np.isfinite(t)
    t = np.where(ok, t, np.inf)
    k = np.argmin(t, axis=1)
    r = np.arange(len(o))
    hit = np.isfinite(t[r, k])
    return np.where(hit, t[r, k], -1.0), np.where(hit, k, -1), u[r, k], v[r, k]


def random_soup(n, seed):
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-1.0, 1.0, (n, 1, 3))
    sizes = np.exp(rng.uniform(np.log(0.01), np.log(0.3), (n, 1, 1)))
    return (centres + sizes * rng.normal(size=(n, 3, 3))).astype(np.float32)


def random_rays(n, seed, spread=2.0):
    rng = np.random.default_rng(seed)
    o = rng.uniform(-spread, spread, (n, 3)).astype(np.float32)
    towards = rng.uniform(-0.8, 0.8, (n, 3)) - o
    return o, (towards / np.linalg.norm(towards, axis=1, keepdims=True)).astype(np.float32)


def soup_accel(tris, device):
    return build_accel(device, [MeshInput(tris.reshape(-1, 3), np.arange(3 * len(tris), dtype=np.int32).reshape(-1, 3))])


def test_closest_matches_brute_force(device):
    tris = random_soup(600, 1)
    o, d = random_rays(700, 2)
    h = trace(soup_accel(tris, device), o, d, device)
    t_ref, k_ref, u_ref, v_ref = brute_force(tris.astype(np.float64), o, d)
    hit = k_ref >= 0
    assert hit.sum() > 200  # the test sees many hits and many misses
    # rays grazing an edge may legitimately differ; allow a handful
    agree = (h["hit"] == hit) & (~hit | (np.abs(h["t"] - t_ref) <= 1e-4 * np.maximum(1.0, t_ref)))
    assert agree.mean() > 0.995
    both = hit & (h["hit"] == 1)
    same_prim = h["prim"][both] == k_ref[both]
    assert same_prim.mean() > 0.99
    sel = both.nonzero()[0][same_prim]
    np.testing.assert_allclose(h["u"][sel], u_ref[sel], atol=1e-3)
    np.testing.assert_allclose(h["v"][sel], v_ref[sel], atol=1e-3)
    assert np.all(h["geom"][h["hit"] == 1] == 0) and np.all(h["inst"][h["hit"] == 1] == 0)


def test_later_build_of_same_size_leaves_earlier_tree_intact(device):
    """Small builds reuse their scratch arrays (bvh_tree.scratch): a second build of the same size, on
    other triangles, must not change the first accel's answers."""
    tris_a, tris_b = random_soup(600, 1), random_soup(600, 7)
    o, d = random_rays(700, 2)
    accel_a = soup_accel(tris_a, device)
    before = trace(accel_a, o, d, device)
    accel_b = soup_accel(tris_b, device)
    after = trace(accel_a, o, d, device)
    np.testing.assert_array_equal(before, after)
    t_ref, k_ref, _, _ = brute_force(tris_b.astype(np.float64), o, d)
    h = trace(accel_b, o, d, device)
    assert ((h["hit"] == (k_ref >= 0)) & ((k_ref < 0) | (h["prim"] == k_ref))).mean() > 0.99


def test_matches_wp_mesh_query_ray(device):
    tris = random_soup(2000, 3)
    o, d = random_rays(3000, 4)
    h = trace(soup_accel(tris, device), o, d, device)
    mesh = wp.Mesh(wp.array(tris.reshape(-1, 3), dtype=wp.vec3, device=device),
                   wp.array(np.arange(3 * len(tris), dtype=np.int32), dtype=wp.int32, device=device))  # fmt: skip
    t = wp.zeros(len(o), dtype=float, device=device)
    face = wp.zeros(len(o), dtype=wp.int32, device=device)
    wp.launch(query_wp_mesh, len(o), inputs=[mesh.id, wp.array(o, dtype=wp.vec3, device=device),
                                             wp.array(d, dtype=wp.vec3, device=device)], outputs=[t, face], device=device)  # fmt: skip
    t, face = t.numpy(), face.numpy()
    assert (face >= 0).sum() > 500
    same = (h["hit"] == (face >= 0)) & ((face < 0) | (np.abs(h["t"] - t) <= 1e-4 * np.maximum(1.0, t)))
    assert same.mean() > 0.995
    both = (face >= 0) & (h["hit"] == 1)
    assert (h["prim"][both] == face[both]).mean() > 0.99


def test_shadow_agrees_with_closest(device):
    tris = random_soup(800, 5)
    o, d = random_rays(2000, 6)
    accel = soup_accel(tris, device)
    closest = trace(accel, o, d, device)
    rng = np.random.default_rng(7)
    tmax = rng.uniform(0.1, 4.0, len(o)).astype(np.float32)
    occluded = trace(accel, o, d, device, tmax=tmax, shadow=True)
    expect = (closest["hit"] == 1) & (closest["t"] < tmax)
    near = np.abs(closest["t"] - tmax) < 1e-5  # hit exactly at the segment end: either answer is fine
    assert np.all((occluded == expect) | near)
    assert 100 < expect.sum() < len(o) - 100
    assert accel.overflow_count() == 0


def test_tmin_excludes_near_hits(device):
    tris = np.array([[[-1, -1, 1], [1, -1, 1], [0, 1, 1]], [[-1, -1, 2], [1, -1, 2], [0, 1, 2]]], np.float32)
    accel = soup_accel(tris, device)
    o = np.zeros((1, 3), np.float32)
    d = np.array([[0, 0, 1]], np.float32)
    args = [accel.device_struct(), wp.array(o, dtype=wp.vec3, device=device), wp.array(d, dtype=wp.vec3, device=device),
            wp.full(1, 1.5, dtype=float, device=device), wp.full(1, 10.0, dtype=float, device=device),
            wp.zeros(1, dtype=float, device=device)]  # fmt: skip
    out = wp.zeros(1, dtype=Hit, device=device)
    wp.launch(intersect_closest, 1, inputs=args, outputs=[out], device=device)
    h = out.numpy()[0]
    assert h["hit"] == 1 and h["prim"] == 1 and h["t"] == pytest.approx(2.0)


def test_watertight_shared_edges(device):
    """Rays aimed exactly at the shared edges and vertices of a fan never slip through."""
    k = 16
    ang = np.linspace(0.0, 2 * np.pi, k, endpoint=False)
    rim = np.stack([np.cos(ang), np.sin(ang), np.zeros(k)], 1)
    tris = np.stack([np.zeros((k, 3)), rim, np.roll(rim, -1, 0)], 1).astype(np.float32)
    accel = soup_accel(tris, device)
    f = np.linspace(0.0, 0.999, 40)
    targets = (f[:, None, None] * rim[None]).reshape(-1, 3)  # points on the spokes (shared edges)
    o = np.tile(np.array([[0.013, -0.021, 3.0]], np.float32), (len(targets), 1))
    d = (targets - o).astype(np.float32)
    h = trace(accel, o, d, device)
    assert np.all(h["hit"] == 1)
    np.testing.assert_allclose(h["t"], 1.0, atol=1e-5)


@pytest.mark.skipif(len(__import__("tests.conftest", fromlist=["DEVICES"]).DEVICES) < 2, reason="needs cuda")
def test_cpu_and_cuda_agree():
    tris = random_soup(3000, 8)
    o, d = random_rays(4000, 9)
    a = trace(soup_accel(tris, "cpu"), o, d, "cpu")
    b = trace(soup_accel(tris, "cuda:0"), o, d, "cuda:0")
    assert np.array_equal(a["hit"], b["hit"]) and np.array_equal(a["prim"], b["prim"])
    # CUDA contracts the shear's multiply-adds into FMAs (the CPU build does not), so t may
    # differ in the last bits: ~1e-6 relative on an H100, and for hits a few 1e-3 from the
    # origin ~3e-8 absolute (float32 rounding at the scene's unit scale, not at t's)
    np.testing.assert_allclose(a["t"], b["t"], rtol=1e-5, atol=1e-7)


@pytest.mark.parametrize("variant", ["triangles", "flat"])
def test_triangle_only_variants_agree(device, variant):
    from luxwarp.kernels import bvh_intersect

    intersect_closest_triangles = getattr(bvh_intersect, f"intersect_closest_{variant}")
    intersect_shadow_triangles = getattr(bvh_intersect, f"intersect_shadow_{variant}")
    tris = random_soup(500, 10)
    o, d = random_rays(800, 11)
    accel = soup_accel(tris, device)
    assert accel.triangles_only and not accel.has_quadrics and accel.flat and accel.trace_mode == 2
    n = len(o)
    args = [accel.device_struct(), wp.array(o, dtype=wp.vec3, device=device), wp.array(d, dtype=wp.vec3, device=device),
            wp.zeros(n, dtype=float, device=device), wp.full(n, 2.0, dtype=float, device=device),
            wp.zeros(n, dtype=float, device=device)]  # fmt: skip
    hits = wp.zeros(n, dtype=Hit, device=device)
    occ = wp.zeros(n, dtype=wp.int32, device=device)
    wp.launch(intersect_closest_triangles, n, inputs=args, outputs=[hits], device=device)
    wp.launch(intersect_shadow_triangles, n, inputs=args, outputs=[occ], device=device)
    ref = trace(accel, o, d, device, tmax=2.0)
    h = hits.numpy()
    assert np.array_equal(h["hit"], ref["hit"]) and np.array_equal(h["prim"], ref["prim"])
    assert np.array_equal(h["t"], ref["t"])
    assert np.array_equal(occ.numpy(), ref["hit"])


def test_watertight_jittered_grid(device):
    """A closed-looking sheet of jittered triangles: rays aimed at its vertices and edge midpoints from
    random directions all hit (no ray slips between two triangles)."""
    rng = np.random.default_rng(12)
    k = 24
    gx, gy = np.meshgrid(np.linspace(-1, 1, k), np.linspace(-1, 1, k), indexing="ij")
    pts = np.stack([gx, gy, 0.05 * rng.normal(size=gx.shape)], -1).reshape(-1, 3)
    pts[:, :2] += rng.uniform(-0.02, 0.02, (len(pts), 2))
    i, j = np.meshgrid(np.arange(k - 1), np.arange(k - 1), indexing="ij")
    a, b, c, d = i * k + j, (i + 1) * k + j, (i + 1) * k + j + 1, i * k + j + 1
    idx = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    accel = build_accel(device, [MeshInput(pts.astype(np.float32), idx.astype(np.int32))])
    inner = (i.reshape(-1) > 0) & (j.reshape(-1) > 0)
    verts = pts[a.reshape(-1)[inner]]
    mids = 0.5 * (pts[a.reshape(-1)] + pts[c.reshape(-1)])[inner]  # on the diagonals
    targets = np.concatenate([verts, mids])
    o = (targets + rng.normal(size=targets.shape) * [0.5, 0.5, 0.0] + [0.0, 0.0, 2.0]).astype(np.float32)
    h = trace(accel, o, (targets - o).astype(np.float32), device)
    assert np.all(h["hit"] == 1)


def test_flat_only_for_one_identity_instance(device):
    from luxwarp.accel import InstanceInput

    tris = random_soup(50, 12)
    mesh = MeshInput(tris.reshape(-1, 3), np.arange(3 * len(tris), dtype=np.int32).reshape(-1, 3))
    moved = np.eye(4)
    moved[0, 3] = 1.0
    assert not build_accel(device, [mesh], instances=[InstanceInput(0, moved)]).flat
    two = build_accel(device, [mesh, mesh])
    assert not two.flat and two.triangles_only and two.trace_mode == 0
