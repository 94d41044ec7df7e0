"""Traversal-stack experiment behind kernels/bvh_common.STACK_SIZE: single-level triangle traversal with
stacks of 32, 64 or 192 entries, holding (node, entry distance) pairs ("d", popped entries beyond the
closest hit are skipped) or nodes only ("n"), against wp.Mesh (sah) on the same rays, in one run.
On an H100 (1M triangles, Mrays/s primary / incoherent): s192d 998 / 331, s64d 1633 / 393, s32d 1869 / 411,
s64n 1888 / 467, s32n 1967 / 477, wp.Mesh sah 1632 / 278: the per-thread stack frame's size is what costs.
    python benchmarks/bvh_stack.py [TRIANGLES ...]
"""
import json
import os
import sys

import numpy as np
import warp as wp
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bvh as B
from luxwarp.kernels.bvh_common import FLT_BIG, float_bits_as_int, int_bits_as_float, load_vec4, safe_inverse
from luxwarp.kernels.bvh_triangle import intersect_triangle, make_ray_shear
from luxwarp.kernels.bvh_traverse import Accel, child_entries, child_refs, xyz
wp.set_module_options({"enable_backward": False})

def make(stack_n, dist):
    SN = wp.constant(stack_n)
    W = 2 if dist else 1
    StackT = wp.types.vector(length=stack_n * W, dtype=wp.int32)
    DIST = wp.constant(dist)
    @wp.func
    def walk(accel: Accel, o: wp.vec3, d: wp.vec3, tmax: float) -> wp.vec2:
        best_t = tmax
        best = int(-1)
        stack = StackT()  # zero-initialised here (the renderer's new_stack is not): same for every variant
        sp = int(0)
        inv_d = safe_inverse(d)
        shear = make_ray_shear(o, d)
        nodes = accel.blas_nodes
        tv = accel.tri_verts
        cur = accel.blas_root[0]
        while True:
            if cur >= 0:
                te = child_entries(load_vec4(nodes, 4 * cur), load_vec4(nodes, 4 * cur + 1),
                                   load_vec4(nodes, 4 * cur + 2), o, inv_d, 0.0, best_t)
                ch = child_refs(load_vec4(nodes, 4 * cur + 3))
                if te[0] < FLT_BIG and te[1] < FLT_BIG:
                    if sp >= SN:
                        break
                    near = wp.where(te[1] < te[0], ch[1], ch[0])
                    if DIST == 1:
                        stack[2 * sp] = wp.where(te[1] < te[0], ch[0], ch[1])
                        stack[2 * sp + 1] = float_bits_as_int(wp.max(te[0], te[1]))
                    else:
                        stack[sp] = wp.where(te[1] < te[0], ch[0], ch[1])
                    sp += 1
                    cur = near
                    continue
                if te[0] < FLT_BIG:
                    cur = ch[0]
                    continue
                if te[1] < FLT_BIG:
                    cur = ch[1]
                    continue
            else:
                leaf = -cur - 1
                for j in range(leaf >> 4, (leaf >> 4) + (leaf & 15)):
                    r = intersect_triangle(shear, xyz(load_vec4(tv, 3 * j)), xyz(load_vec4(tv, 3 * j + 1)),
                                           xyz(load_vec4(tv, 3 * j + 2)), 0.0, best_t)
                    if r[0] >= 0.0:
                        best_t = r[0]
                        best = j
            cur = int(-1)
            while sp > 0:
                sp -= 1
                if DIST == 1:
                    if int_bits_as_float(stack[2 * sp + 1]) < best_t:
                        cur = stack[2 * sp]
                        break
                else:
                    cur = stack[sp]
                    break
            if cur == -1:
                break
        return wp.vec2(wp.where(best >= 0, best_t, -1.0), float(best))

    @wp.kernel
    def k(accel: Accel, o: wp.array(dtype=wp.vec3), d: wp.array(dtype=wp.vec3), t_out: wp.array(dtype=float)):
        i = wp.tid()
        r = walk(accel, o[i], d[i], 1.0e30)
        t_out[i] = r[0]
    return k

VARIANTS = {"s192d": make(192, 1), "s64d": make(64, 1), "s32d": make(32, 1), "s64n": make(64, 0), "s32n": make(32, 0)}

def main():
    wp.init()
    dev = wp.get_device("cuda" if wp.is_cuda_available() else "cpu")
    from luxwarp.accel import build_accel_from_device
    sizes = [int(s) for s in sys.argv[1:]] or [10000, 1000000]
    for n in sizes:
        pts, tris = B.make_mesh(n)
        side = 1024 if dev.is_cuda else 64
        rays = B.make_rays(pts, tris, side, side * side)
        rays = [tuple(wp.array(a, dtype=wp.vec3, device=dev) for a in r) for r in rays]
        points = wp.array(pts, dtype=wp.vec3, device=dev)
        indices = wp.array(tris.reshape(-1), dtype=wp.int32, device=dev)
        acc = build_accel_from_device(dev, points, indices)
        s = acc.device_struct()
        mesh = wp.Mesh(points, indices, bvh_constructor="sah")
        res = {}
        for name, (o, d) in (("primary", rays[0]), ("incoherent", rays[1])):
            nr = len(o)
            t_ref = wp.empty(nr, dtype=float, device=dev); pr = wp.empty(nr, dtype=wp.int32, device=dev)
            f = lambda: wp.launch(B.mesh_closest, nr, inputs=[mesh.id, o, d], outputs=[t_ref, pr], device=dev)
            res[("wp.Mesh/sah", name)] = B.best_time(f, dev, 5)
            ref = t_ref.numpy()
            for vname, kern in VARIANTS.items():
                for bd in ([64, 128, 256] if vname == "s192d" else [256]):
                    t_out = wp.empty(nr, dtype=float, device=dev)
                    f = lambda: wp.launch(kern, nr, inputs=[s, o, d], outputs=[t_out], device=dev, block_dim=bd)
                    res[(f"{vname}/b{bd}", name)] = B.best_time(f, dev, 5)
                    t = t_out.numpy()
                    ok = float((np.abs(t - ref) <= 1e-3 * np.maximum(1, np.abs(ref))).mean())
                    res[(f"{vname}/b{bd}", name + "_agree")] = ok
        for (v, kind), val in sorted(res.items()):
            if kind.endswith("agree"):
                continue
            print(json.dumps({"n": n, "variant": v, "kind": kind, "mrays_s": round(len(rays[0][0]) / val / 1e6, 1),
                              "agree": res.get((v, kind + "_agree"))}), flush=True)

if __name__ == "__main__":
    main()
