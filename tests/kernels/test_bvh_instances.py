"""Two-level traversal: instances of one mesh against the same geometry flattened into one mesh, motion
instances at several times against the analytically interpolated transform, quadric instances, and
instance ids / empty meshes."""

import numpy as np
import pytest
import warp as wp

from luxwarp.accel import KIND_QUADRIC, InstanceInput, MeshInput, QuadricInput, build_accel, decompose
from luxwarp.kernels.bvh_intersect import intersect_closest, intersect_closest_static
from luxwarp.kernels.bvh_traverse import MODE_GENERAL, MODE_STATIC, Hit


def trace(accel, o, d, device, time=0.0, kernel=intersect_closest):
    n = len(o)
    args = [accel.device_struct(), wp.array(o, dtype=wp.vec3, device=device), wp.array(d, dtype=wp.vec3, device=device),
            wp.zeros(n, dtype=float, device=device), wp.full(n, 1.0e30, dtype=float, device=device),
            wp.full(n, time, dtype=float, device=device)]  # fmt: skip
    out = wp.zeros(n, dtype=Hit, device=device)
    wp.launch(kernel, n, inputs=args, outputs=[out], device=device)
    return out.numpy()


def blob(n=300, seed=0):
    rng = np.random.default_rng(seed)
    tris = (rng.uniform(-1, 1, (n, 1, 3)) + rng.normal(0, 0.15, (n, 3, 3))).astype(np.float32)
    return tris.reshape(-1, 3), np.arange(3 * n, dtype=np.int32).reshape(-1, 3)


def rays(n, seed, spread=6.0):
    rng = np.random.default_rng(seed)
    o = rng.uniform(-spread, spread, (n, 3)).astype(np.float32)
    d = rng.uniform(-2, 2, (n, 3)) - o
    return o, (d / np.linalg.norm(d, axis=1, keepdims=True)).astype(np.float32)


def rotation_z(angle):
    c, s = np.cos(angle), np.sin(angle)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    return m


def translation(v):
    m = np.eye(4)
    m[:3, 3] = v
    return m


def transformed(pos, m):
    return (pos.astype(np.float64) @ m[:3, :3].T + m[:3, 3]).astype(np.float32)


def test_two_instances_match_flattened_geometry(device):
    pos, idx = blob()
    a = translation([2.5, 0, 0]) @ np.diag([1.0, 2.0, 1.0, 1.0])
    b = translation([-2.0, 1.0, 0.5]) @ rotation_z(0.7) @ np.diag([0.5, 0.5, 0.5, 1.0])
    inst = build_accel(device, [MeshInput(pos, idx)], instances=[InstanceInput(0, a), InstanceInput(0, b)])
    flat_pos = np.concatenate([transformed(pos, a), transformed(pos, b)])
    flat = build_accel(device, [MeshInput(flat_pos, np.concatenate([idx, idx + len(pos)]))])
    o, d = rays(3000, 1)
    h1, h2 = trace(inst, o, d, device), trace(flat, o, d, device)
    assert h2["hit"].sum() > 300
    assert np.mean(h1["hit"] == h2["hit"]) > 0.998
    m = (h1["hit"] == 1) & (h2["hit"] == 1)
    np.testing.assert_allclose(h1["t"][m], h2["t"][m], rtol=1e-4, atol=1e-5)
    n_tri = len(idx)
    assert np.mean(h1["prim"][m] == h2["prim"][m] % n_tri) > 0.995
    assert np.mean(h1["inst"][m] == h2["prim"][m] // n_tri) > 0.995
    np.testing.assert_allclose(h1["u"][m], h2["u"][m], atol=2e-3)


def expected_motion_matrix(f):
    """The test's motion: scale 1 -> 2 (uniform), rotation about z 0 -> 1.2 rad, translation (1,0,0) -> (0,3,1)."""
    s = 1.0 + f
    return translation((1 - f) * np.array([1.0, 0, 0]) + f * np.array([0.0, 3, 1])) @ rotation_z(1.2 * f) @ np.diag([s, s, s, 1])


def test_decompose_roundtrip():
    m = translation([1, 2, 3]) @ rotation_z(2.5) @ np.diag([2.0, 0.5, 3.0, 1.0])
    t, q, s = decompose(m)
    np.testing.assert_allclose(t, [1, 2, 3], atol=1e-12)
    np.testing.assert_allclose(s, [2.0, 0.5, 3.0], atol=1e-12)
    np.testing.assert_allclose(np.abs(q), [0, 0, np.sin(1.25), np.cos(1.25)], atol=1e-12)


@pytest.mark.parametrize("time, fraction", [(0.0, 0.0), (0.25, 0.0), (0.4, 0.25), (0.6, 0.75), (0.7, 1.0), (2.0, 1.0)])
def test_motion_instance_at_time(device, time, fraction):
    pos, idx = blob(200, 3)
    start, end = expected_motion_matrix(0.0), expected_motion_matrix(1.0)
    moving = build_accel(device, [MeshInput(pos, idx)],
                         instances=[InstanceInput(0, start, world_from_instance_end=end, time0=0.3, time1=0.7)])  # fmt: skip
    still = build_accel(device, [MeshInput(transformed(pos, expected_motion_matrix(fraction)), idx)])
    assert moving.trace_mode == int(MODE_GENERAL)  # motion needs the general variant
    o, d = rays(2500, 4)
    h1, h2 = trace(moving, o, d, device, time=time), trace(still, o, d, device)
    assert h2["hit"].sum() > 200
    assert np.mean(h1["hit"] == h2["hit"]) > 0.995
    m = (h1["hit"] == 1) & (h2["hit"] == 1)
    np.testing.assert_allclose(h1["t"][m], h2["t"][m], rtol=1e-3, atol=1e-4)
    assert np.mean(h1["prim"][m] == h2["prim"][m]) > 0.99


def test_quadric_instances_and_ids(device):
    sphere = np.array([1.0, -1.0, 1.0, 2 * np.pi, 0.0, np.pi, 0.0, 0.0], np.float32)
    pos, idx = blob(50, 5)
    quadrics = QuadricInput(np.array([0], np.int32), sphere[None])
    insts = [InstanceInput(0, translation([0, 0, 5]), KIND_QUADRIC), InstanceInput(1, translation([0, 0, -5])),
             InstanceInput(0, translation([3, 0, 0]) @ np.diag([2.0, 2.0, 2.0, 1.0]), KIND_QUADRIC)]  # fmt: skip
    accel = build_accel(device, [MeshInput(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.int32)), MeshInput(pos, idx)],
                        quadrics, insts)  # fmt: skip
    o = np.array([[0, 0, 0], [0, 0, 0], [3, 0, -10], [0, 10, 0]], np.float32)
    d = np.array([[0, 0, 1], [0, 0, -1], [0, 0, 1], [0, 1, 0]], np.float32)
    h = trace(accel, o, d, device)
    assert h["hit"][0] == 1 and h["kind"][0] == 1 and h["inst"][0] == 0 and h["t"][0] == pytest.approx(4.0, abs=1e-5)
    assert h["hit"][1] == 1 and h["kind"][1] == 0 and h["inst"][1] == 1 and h["geom"][1] == 1
    assert h["hit"][2] == 1 and h["inst"][2] == 2 and h["t"][2] == pytest.approx(8.0, abs=1e-4)
    assert h["hit"][3] == 0 and h["t"][3] < 0
    # no MotionInstance: the static traversal variant (the renderer's pick) answers the same
    assert accel.trace_mode == int(MODE_STATIC)
    hs = trace(accel, o, d, device, kernel=intersect_closest_static)
    for k in ("hit", "kind", "inst", "geom", "prim", "t"):
        assert np.array_equal(hs[k], h[k])


def test_empty_scene_misses(device):
    accel = build_accel(device, [])
    h = trace(accel, np.zeros((4, 3), np.float32), np.tile(np.array([[0, 0, 1]], np.float32), (4, 1)), device)
    assert np.all(h["hit"] == 0)


def test_instance_of_missing_geometry_is_an_error():
    pos, idx = blob(5, 6)
    with pytest.raises(ValueError, match="mesh 3"):
        build_accel("cpu", [MeshInput(pos, idx)], instances=[InstanceInput(3, np.eye(4))])
    with pytest.raises(ValueError, match="quadric 0"):
        build_accel("cpu", [MeshInput(pos, idx)], instances=[InstanceInput(0, np.eye(4), KIND_QUADRIC)])


def test_triangles_only_flag():
    pos, idx = blob(5, 7)
    static = build_accel("cpu", [MeshInput(pos, idx)], instances=[InstanceInput(0, np.eye(4)), InstanceInput(0, translation([3, 0, 0]))])
    moving = build_accel("cpu", [MeshInput(pos, idx)], instances=[InstanceInput(0, np.eye(4), world_from_instance_end=translation([1, 0, 0]))])
    assert static.triangles_only and not moving.triangles_only and not moving.has_quadrics


def test_rebuild_moves_geometry(device):
    pos, idx = blob(40, 8)
    a = build_accel(device, [MeshInput(pos, idx)])
    b = a.rebuild([MeshInput(transformed(pos, translation([0, 0, 10])), idx)])
    c = pos[idx[0]].astype(np.float64).mean(0)
    o, d = np.array([c + [0, 0, 30]], np.float32), np.array([[0, 0, -1]], np.float32)
    ha, hb = trace(a, o, d, device), trace(b, o, d, device)
    assert ha["hit"][0] == 1 and hb["hit"][0] == 1 and hb["t"][0] == pytest.approx(ha["t"][0] - 10.0, abs=1e-4)
