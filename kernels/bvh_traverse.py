"""Two-level BVH traversal: trace_closest / trace_shadow over instances (top level) of triangle meshes and
quadrics (bottom level). In: an Accel struct (luxwarp.accel.build_accel(...).device_struct()) and a ray
(o, d, tmin, tmax, time); out: a Hit record (closest) or 0/1 (shadow). Ordered (near-first) traversal of BVH2
nodes with both child boxes in the parent; one stack for both levels.
"""

import warp as wp

from luxwarp.kernels.bvh_common import (FLT_BIG, STACK_SIZE, float_bits_as_int, load_vec4, new_stack, safe_inverse,
                                        slab_entry)  # fmt: skip
from luxwarp.kernels.bvh_instance import motion_instance_from_world, motion_world_from_instance
from luxwarp.kernels.bvh_triangle import intersect_triangle, make_ray_shear

from luxwarp.kernels.quadrics import intersect_quadric

wp.set_module_options({"enable_backward": False})

KIND_TRIANGLE = wp.constant(0)
KIND_QUADRIC = wp.constant(1)

# traversal modes (the `general` argument of traverse; a constant at every call site)
MODE_TRIANGLES = wp.constant(0)  # static mesh instances only: quadrics skipped, motion ignored
MODE_GENERAL = wp.constant(1)  # everything: quadric instances, MotionInstance
MODE_FLAT = wp.constant(2)  # one static identity mesh instance (Accel.flat): its triangle tree alone
MODE_STATIC = wp.constant(3)  # static instances, quadrics too: MotionInstance ignored


@wp.struct
class Accel:
    blas_nodes: wp.array(dtype=wp.vec4)  # triangle trees of all meshes, 4 vec4 per node (bvh_common.py)
    blas_root: wp.array(dtype=wp.int32)  # per mesh: encoded root reference (-1 = empty mesh)
    tri_verts: wp.array(dtype=wp.vec4)  # 3 vertices (xyz, 0) per triangle slot (object space, sorted order)
    tri_prim: wp.array(dtype=wp.int32)  # per slot: triangle index within its mesh
    tlas_nodes: wp.array(dtype=wp.vec4)  # instance tree, same layout
    tlas_order: wp.array(dtype=wp.int32)  # per instance slot: instance index
    tlas_root: int  # encoded root of the instance tree
    inst_kind: wp.array(dtype=wp.int32)  # KIND_TRIANGLE (geom = mesh id) or KIND_QUADRIC (geom = quadric id)
    inst_geom: wp.array(dtype=wp.int32)
    inst_from_world: wp.array(dtype=wp.mat44)  # static instances (identity placeholder for motion ones)
    world_from_inst: wp.array(dtype=wp.mat44)
    inst_motion: wp.array(dtype=wp.int32)  # -1 static, else index into the motion arrays
    motion_time: wp.array(dtype=wp.vec2)  # (t0, t1)
    motion_translate: wp.array(dtype=wp.vec3)  # 2 per motion record: start, end
    motion_rotate: wp.array(dtype=wp.quat)
    motion_scale: wp.array(dtype=wp.vec3)
    motion_post: wp.array(dtype=wp.mat44)  # 2 per motion record: static post transform S, its inverse
    quad_kind: wp.array(dtype=wp.int32)  # per quadric: QUADRIC_* kind of kernels/quadrics.py
    quad_params: wp.array2d(dtype=float)  # per quadric: 8 parameters (object space)
    overflow: wp.array(dtype=wp.int32)  # [0] counts traversals that would have overflowed (never by design; per device)


@wp.struct
class Hit:
    t: float  # ray parameter of the hit; -1 on a miss
    hit: int  # 1 hit, 0 miss
    inst: int  # instance index
    geom: int  # mesh id (kind 0) or quadric id (kind 1)
    prim: int  # triangle index within the mesh, or the quadric id
    u: float  # triangle: weight of vertex 1; quadric: its (u, v)
    v: float  # triangle: weight of vertex 2
    kind: int  # KIND_TRIANGLE or KIND_QUADRIC


@wp.func
def instance_from_world(accel: Accel, inst: int, time: float) -> wp.mat44:
    m = accel.inst_motion[inst]
    if m < 0:
        return accel.inst_from_world[inst]
    return accel.motion_post[2 * m + 1] * motion_instance_from_world(
        accel.motion_time[m], accel.motion_translate[2 * m], accel.motion_translate[2 * m + 1],
        accel.motion_rotate[2 * m], accel.motion_rotate[2 * m + 1], accel.motion_scale[2 * m],
        accel.motion_scale[2 * m + 1], time,
    )  # fmt: skip


@wp.func
def world_from_instance(accel: Accel, inst: int, time: float) -> wp.mat44:
    """The instance's object-to-world matrix at the given time (for normals and shading frames)."""
    m = accel.inst_motion[inst]
    if m < 0:
        return accel.world_from_inst[inst]
    return motion_world_from_instance(
        accel.motion_time[m], accel.motion_translate[2 * m], accel.motion_translate[2 * m + 1],
        accel.motion_rotate[2 * m], accel.motion_rotate[2 * m + 1], accel.motion_scale[2 * m],
        accel.motion_scale[2 * m + 1], time,
    ) * accel.motion_post[2 * m]  # fmt: skip


@wp.func
def child_refs(b3: wp.vec4) -> wp.vec2i:
    return wp.vec2i(float_bits_as_int(b3[0]), float_bits_as_int(b3[1]))


@wp.func
def xyz(v: wp.vec4) -> wp.vec3:
    return wp.vec3(v[0], v[1], v[2])


@wp.func
def child_entries(b0: wp.vec4, b1: wp.vec4, b2: wp.vec4, o: wp.vec3, inv_d: wp.vec3, tmin: float, tmax: float) -> wp.vec2:
    """Entry distances into the two child boxes of a node (FLT_BIG = missed)."""
    t0 = slab_entry(wp.vec3(b0[0], b0[1], b0[2]), wp.vec3(b0[3], b1[0], b1[1]), o, inv_d, tmin, tmax)
    t1 = slab_entry(wp.vec3(b1[2], b1[3], b2[0]), wp.vec3(b2[1], b2[2], b2[3]), o, inv_d, tmin, tmax)
    return wp.vec2(t0, t1)


@wp.func
def make_hit(accel: Accel, t: float, slot: int, inst: int, u: float, v: float) -> Hit:
    """Hit record from the traversal's lean state (slot >= 0: triangle slot; slot < 0: quadric -slot-1)."""
    hit = Hit()
    hit.t = -1.0
    hit.inst = -1
    hit.geom = -1
    hit.prim = -1
    if inst >= 0:
        hit.t = t
        hit.hit = 1
        hit.inst = inst
        hit.geom = accel.inst_geom[inst]
        hit.u = u
        hit.v = v
        if slot >= 0:
            hit.prim = accel.tri_prim[slot]
            hit.kind = KIND_TRIANGLE
        else:
            hit.prim = -slot - 1
            hit.kind = KIND_QUADRIC
    return hit


@wp.func
def traverse_flat(accel: Accel, o: wp.vec3, d: wp.vec3, tmin: float, tmax: float, any_hit: int) -> Hit:
    """traverse for an Accel.flat scene: instance 0 is a static identity mesh instance and the only one,
    so its triangle tree is walked in world space. The same loop as traverse's inner one (a shared
    @wp.func would pass the stack by value)."""
    best_t = tmax
    best_slot = int(0)
    best_inst = int(-1)
    best_u = float(0.0)
    best_v = float(0.0)
    stack = new_stack()
    sp = int(0)
    inv_d = safe_inverse(d)
    shear = make_ray_shear(o, d)
    nodes = accel.blas_nodes
    tri_verts = accel.tri_verts
    cur = accel.blas_root[accel.inst_geom[0]]
    while True:
        if cur >= 0:
            te = child_entries(load_vec4(nodes, 4 * cur), load_vec4(nodes, 4 * cur + 1),
                               load_vec4(nodes, 4 * cur + 2), o, inv_d, tmin, best_t)  # fmt: skip
            ch = child_refs(load_vec4(nodes, 4 * cur + 3))
            if te[0] < FLT_BIG and te[1] < FLT_BIG:
                if sp >= STACK_SIZE:
                    wp.atomic_add(accel.overflow, 0, 1)
                    break
                near = wp.where(te[1] < te[0], ch[1], ch[0])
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
                r = intersect_triangle(shear, xyz(load_vec4(tri_verts, 3 * j)), xyz(load_vec4(tri_verts, 3 * j + 1)),
                                       xyz(load_vec4(tri_verts, 3 * j + 2)), tmin, best_t)  # fmt: skip
                if r[0] >= 0.0:
                    best_t = r[0]
                    best_slot = j
                    best_inst = 0
                    best_u = r[1]
                    best_v = r[2]
                    if any_hit == 1:
                        return make_hit(accel, best_t, best_slot, best_inst, best_u, best_v)
        if sp == 0:
            break
        sp -= 1
        cur = stack[sp]
    return make_hit(accel, best_t, best_slot, best_inst, best_u, best_v)


@wp.func
def traverse(accel: Accel, o: wp.vec3, d: wp.vec3, tmin: float, tmax: float, time: float, any_hit: int,
             general: int) -> Hit:  # fmt: skip
    """Outer loop: instance tree in world space; inner loop: one instance's triangle tree in its space, on
    the same stack above the outer loop's entries (sp_base). Only (t, slot, inst, u, v) live in the loops.
    any_hit and general (a MODE_*) are constants at every call site (the compiler drops the unused code).
    MODE_TRIANGLES is for static triangle instances only: quadric instances are skipped and motion is
    ignored, which frees the registers that code needs; MODE_STATIC keeps quadrics and ignores motion;
    MODE_FLAT walks instance 0's triangle tree alone, in world space (no second copy of the ray: the
    fewest registers)."""
    if general == MODE_FLAT:
        return traverse_flat(accel, o, d, tmin, tmax, any_hit)
    best_t = tmax
    best_slot = int(0)
    best_inst = int(-1)
    best_u = float(0.0)
    best_v = float(0.0)
    stack = new_stack()
    sp = int(0)
    inv_d = safe_inverse(d)
    tlas_nodes = accel.tlas_nodes
    blas_nodes = accel.blas_nodes
    tri_verts = accel.tri_verts
    cur = accel.tlas_root
    while True:
        if cur >= 0:  # inner node of the instance tree
            te = child_entries(load_vec4(tlas_nodes, 4 * cur), load_vec4(tlas_nodes, 4 * cur + 1),
                               load_vec4(tlas_nodes, 4 * cur + 2), o, inv_d, tmin, best_t)  # fmt: skip
            ch = child_refs(load_vec4(tlas_nodes, 4 * cur + 3))
            if te[0] < FLT_BIG and te[1] < FLT_BIG:
                if sp >= STACK_SIZE:
                    wp.atomic_add(accel.overflow, 0, 1)
                    break
                near = wp.where(te[1] < te[0], ch[1], ch[0])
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
        else:  # leaf of instances
            code = -cur - 1
            for k in range(code >> 4, (code >> 4) + (code & 15)):
                inst = accel.tlas_order[k]
                xf = accel.inst_from_world[inst]
                if general == MODE_GENERAL:
                    xf = instance_from_world(accel, inst, time)
                io = wp.transform_point(xf, o)
                idir = wp.transform_vector(xf, d)
                geom = accel.inst_geom[inst]
                if accel.inst_kind[inst] == KIND_QUADRIC:
                    if general == MODE_TRIANGLES:
                        continue
                    r = intersect_quadric(accel.quad_kind[geom], accel.quad_params, geom, io, idir, tmin, best_t)
                    if r[0] >= 0.0 and r[0] < best_t:
                        best_t = r[0]
                        best_slot = -geom - 1
                        best_inst = inst
                        best_u = r[1]
                        best_v = r[2]
                        if any_hit == 1:
                            return make_hit(accel, best_t, best_slot, best_inst, best_u, best_v)
                    continue
                # triangle tree of this instance
                i_inv = safe_inverse(idir)
                shear = make_ray_shear(io, idir)
                sp_base = sp
                bcur = accel.blas_root[geom]
                while True:
                    if bcur >= 0:
                        te = child_entries(load_vec4(blas_nodes, 4 * bcur), load_vec4(blas_nodes, 4 * bcur + 1),
                                           load_vec4(blas_nodes, 4 * bcur + 2), io, i_inv, tmin, best_t)  # fmt: skip
                        ch = child_refs(load_vec4(blas_nodes, 4 * bcur + 3))
                        if te[0] < FLT_BIG and te[1] < FLT_BIG:
                            if sp >= STACK_SIZE:
                                wp.atomic_add(accel.overflow, 0, 1)
                                return make_hit(accel, best_t, best_slot, best_inst, best_u, best_v)
                            near = wp.where(te[1] < te[0], ch[1], ch[0])
                            stack[sp] = wp.where(te[1] < te[0], ch[0], ch[1])
                            sp += 1
                            bcur = near
                            continue
                        if te[0] < FLT_BIG:
                            bcur = ch[0]
                            continue
                        if te[1] < FLT_BIG:
                            bcur = ch[1]
                            continue
                    else:
                        leaf = -bcur - 1
                        for j in range(leaf >> 4, (leaf >> 4) + (leaf & 15)):
                            r = intersect_triangle(shear, xyz(load_vec4(tri_verts, 3 * j)), xyz(load_vec4(tri_verts, 3 * j + 1)),
                                                   xyz(load_vec4(tri_verts, 3 * j + 2)), tmin, best_t)  # fmt: skip
                            if r[0] >= 0.0:
                                best_t = r[0]
                                best_slot = j
                                best_inst = inst
                                best_u = r[1]
                                best_v = r[2]
                                if any_hit == 1:
                                    return make_hit(accel, best_t, best_slot, best_inst, best_u, best_v)
                    if sp == sp_base:  # this instance's entries are done
                        break
                    sp -= 1
                    bcur = stack[sp]
        if sp == 0:
            break
        sp -= 1
        cur = stack[sp]
    return make_hit(accel, best_t, best_slot, best_inst, best_u, best_v)


@wp.func
def trace_closest(accel: Accel, o: wp.vec3, d: wp.vec3, tmin: float, tmax: float, time: float) -> Hit:
    """Closest hit with t in (tmin, tmax); Hit.hit == 0 (t = -1) on a miss."""
    return traverse(accel, o, d, tmin, tmax, time, 0, MODE_GENERAL)


@wp.func
def trace_shadow(accel: Accel, o: wp.vec3, d: wp.vec3, tmin: float, tmax: float, time: float) -> int:
    """1 if anything is hit with t in (tmin, tmax) (any hit, early exit), else 0."""
    return traverse(accel, o, d, tmin, tmax, time, 1, MODE_GENERAL).hit
