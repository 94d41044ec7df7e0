"""SceneShading: the per-surface data integrators need after a hit (filled by
luxwarp.render.shading.build_shading). In: H3's Hit (inst, geom, prim, u, v,
kind) and the ray; out (`surface_at`): world point, geometric and shading
normals, uv, material and area-light indices of the surface that was hit.
"""

import warp as wp

from .quadrics import quadric_normal

wp.set_module_options({"enable_backward": False})


@wp.struct
class SceneShading:
    # meshes (BLASes), as in luxwarp.render.compile.GeometryTables.meshes
    mesh_tri_start: wp.array(dtype=int)  # first triangle of each BLAS mesh in `tris`
    tris: wp.array(dtype=wp.vec3i)  # vertex indices (global, into positions)
    positions: wp.array(dtype=wp.vec3)  # BLAS space (world for the world mesh)
    normals: wp.array(dtype=wp.vec3)  # shading normals, zero = none
    uvs: wp.array(dtype=wp.vec2)
    tri_shape: wp.array(dtype=int)  # shape record of each triangle
    # instances
    inst_blas: wp.array(dtype=int)
    inst_nmat: wp.array(dtype=wp.mat33)  # normal matrix instance -> world (inverse transpose)
    inst_material: wp.array(dtype=int)  # ObjectInstance material override, -1 = none
    # quadrics (world shapes)
    q_kind: wp.array(dtype=int)
    q_params: wp.array2d(dtype=float)
    q_object_from_world: wp.array(dtype=wp.mat44)
    q_world_from_object: wp.array(dtype=wp.mat44)
    q_nmat: wp.array(dtype=wp.mat33)  # (world_from_object)^-T
    q_shape: wp.array(dtype=int)
    # shape records
    shape_material: wp.array(dtype=int)
    shape_light: wp.array(dtype=int)  # area light index, -1 = not an emitter
    shape_flip: wp.array(dtype=float)  # -1: normal flipped (ReverseOrientation rules)
    has_null: int  # 1 if any material passes shadow rays through


@wp.struct
class SurfacePoint:
    p: wp.vec3
    ng: wp.vec3  # geometric normal, oriented (emitting side = front)
    ns: wp.vec3  # shading normal, on ng's side
    uv: wp.vec2
    material: int
    light: int


@wp.func
def triangle_surface(sc: SceneShading, inst: int, geom_tri: int, b1: float, b2: float,
                     m: wp.mat33) -> SurfacePoint:
    """m: the instance's normal matrix (inverse transpose) at the ray's time."""
    sp = SurfacePoint()
    t = sc.tris[geom_tri]
    p0 = sc.positions[t[0]]
    n_obj = wp.cross(sc.positions[t[1]] - p0, sc.positions[t[2]] - p0)
    b0 = 1.0 - b1 - b2
    ns = sc.normals[t[0]] * b0 + sc.normals[t[1]] * b1 + sc.normals[t[2]] * b2
    if wp.length_sq(ns) > 1.0e-20:
        # 0.8: the geometric front follows N when all three vertex normals disagree
        if (wp.dot(sc.normals[t[0]], n_obj) < 0.0 and wp.dot(sc.normals[t[1]], n_obj) < 0.0
                and wp.dot(sc.normals[t[2]], n_obj) < 0.0):
            n_obj = -n_obj
    else:
        ns = n_obj
    shape = sc.tri_shape[geom_tri]
    flip = sc.shape_flip[shape]
    sp.ng = wp.normalize(m * n_obj) * flip
    sp.ns = wp.normalize(m * ns)
    if wp.dot(sp.ns, sp.ng) < 0.0:
        sp.ns = -sp.ns
    sp.uv = sc.uvs[t[0]] * b0 + sc.uvs[t[1]] * b1 + sc.uvs[t[2]] * b2
    sp.material = sc.shape_material[shape]
    if sc.inst_material[inst] >= 0:
        sp.material = sc.inst_material[inst]
    sp.light = sc.shape_light[shape]
    return sp


@wp.func
def normal_matrix(m: wp.mat44) -> wp.mat33:
    """Object-to-world normal matrix of the affine m: the inverse transpose of its linear part."""
    m3 = wp.mat33(m[0, 0], m[0, 1], m[0, 2], m[1, 0], m[1, 1], m[1, 2], m[2, 0], m[2, 1], m[2, 2])
    return wp.transpose(wp.inverse(m3))


@wp.func
def quadric_surface(sc: SceneShading, q: int, p: wp.vec3, u: float, v: float, from_world: wp.mat44,
                    nmat: wp.mat33) -> SurfacePoint:
    """from_world / nmat: the quadric's world-to-object matrix and normal matrix (sc.q_object_from_world[q]
    and sc.q_nmat[q] for a static quadric; a MotionInstance's at the ray's time for a moving one)."""
    n_obj = quadric_normal(sc.q_kind[q], sc.q_params, q, wp.transform_point(from_world, p))
    shape = sc.q_shape[q]
    sp = SurfacePoint()
    sp.ng = wp.normalize(nmat * n_obj) * sc.shape_flip[shape]
    sp.ns = sp.ng
    sp.uv = wp.vec2(u, v)
    sp.material = sc.shape_material[shape]
    sp.light = sc.shape_light[shape]
    return sp


@wp.func
def surface_at(sc: SceneShading, inst: int, geom: int, prim: int, kind: int, u: float, v: float,
               p: wp.vec3, nmat: wp.mat33) -> SurfacePoint:
    """The surface a Hit describes; p = o + t d (world); nmat = the instance's normal
    matrix at the ray time (sc.inst_nmat[inst] for static instances)."""
    sp = SurfacePoint()
    if kind == 0:
        # Hit.geom = BLAS mesh, Hit.prim = triangle within it
        sp = triangle_surface(sc, inst, sc.mesh_tri_start[geom] + prim, u, v, nmat)
    else:
        # Hit.geom = index into geometry.quadrics
        sp = quadric_surface(sc, geom, p, u, v, sc.q_object_from_world[geom], sc.q_nmat[geom])
    sp.p = p
    return sp
