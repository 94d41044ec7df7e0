"""Host builder of the shading side of a device scene: SceneShading (per-mesh
normals/uvs, per-shape material, light and orientation, instance and quadric
tables), the MaterialTable, the LightTable and the SpectrumTables, from the
SceneDescription and luxwarp.render.compile.GeometryTables (the BLAS grouping
H8 hands to H3's build_accel: meshes[i] = BLAS i, Hit.prim = triangle within
it, quadric Hit.prim = index into geometry.quadrics).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from luxwarp.data.spectra import SpdTable

from .lights import LightBuilder
from .materials import MaterialBuilder


@dataclass
class ShadingScene:
    shading: object  # kernels.scene_data.SceneShading
    materials: object  # kernels.materials.MaterialTable
    lights: object  # kernels.lights.LightTable
    spectra: object  # kernels.spectrum.SpectrumTables
    n_lights: int
    shadow_rays_per_vertex: int  # shadow rays one vertex casts (for the sampler dimensions)
    groups: list  # light group names (film buffer order)


def _world_instance(geometry):
    for i, inst in enumerate(geometry.instances):
        if inst.source is None:
            return i
    return None


def _flip_signs(geometry):
    """Per shape: the sign applied to the BLAS-space normal (fact sheet 4.0).

    Triangles are already in BLAS space (the shape's transform baked in), so the
    cross product carries the handedness and only `reverse_orientation` (0.8's
    ReverseOrientation XOR swaps-handedness) flips. Quadric normals come outward
    through the inverse transpose, so the handedness sign must be re-applied."""
    flips = np.array([-1.0 if s.reverse_orientation else 1.0 for s in geometry.shapes], np.float64)
    for q in geometry.quadrics:
        det = np.linalg.det(np.asarray(q.world_from_object, np.float64)[:3, :3])
        flips[q.shape] = (-1.0 if geometry.shapes[q.shape].reverse_orientation else 1.0) * np.sign(det or 1.0)
    return flips


def _quadric_world_area(q) -> float:
    """World area of a transformed quadric: exact object area x (tessellated world /
    tessellated object area), exact for similarity transforms."""
    from luxwarp.geometry.quadrics_host import Quadric, quadric_area, tessellate_quadric

    qd = Quadric(int(q.kind), np.asarray(q.params, np.float32))
    exact = quadric_area(qd)
    m = np.asarray(q.world_from_object, np.float64)
    pos, tri = tessellate_quadric(qd, 64, 32)
    pos = np.asarray(pos, np.float64)

    def tess_area(p):
        a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
        return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()

    obj = tess_area(pos)
    world = tess_area(pos @ m[:3, :3].T)
    return float(exact * world / obj) if obj > 0 else 0.0


def _normal_flips(mesh, sel, tris):
    """Per triangle -1 where all three vertex normals oppose the winding: 0.8 then
    turns the geometric front (emitting side) to follow N (as surface_at does)."""
    if mesh.normals is None or len(sel) == 0:
        return np.ones(len(sel))
    cross = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    n = np.asarray(mesh.normals, np.float64)[mesh.indices[sel]]  # (k, 3, 3)
    against = np.all(np.einsum("kvi,ki->kv", n, cross) < 0.0, axis=1)
    return np.where(against, -1.0, 1.0)


def _full_sphere(q):
    """(world centre, world radius) of an unclipped sphere under a similarity
    transform (light sampling by cone from outside), else None."""
    from luxwarp.geometry.quadrics_host import QUADRIC_SPHERE

    p = np.asarray(q.params, np.float64)
    if int(q.kind) != int(QUADRIC_SPHERE) or p[1] > -p[0] * 0.99999 or p[2] < p[0] * 0.99999 \
            or p[3] < 2 * np.pi * 0.99999:
        return None
    m = np.asarray(q.world_from_object, np.float64)
    g = m[:3, :3].T @ m[:3, :3]
    s2 = np.trace(g) / 3.0
    if np.abs(g - s2 * np.eye(3)).max() > 1e-6 * s2:
        return None
    return m[:3, 3].copy(), float(np.sqrt(s2) * p[0])


def build_lights(description, geometry, spd, groups, diagnostics):
    lb = LightBuilder(spd, groups, diagnostics)
    for light in description.lights:
        lb.add_light(light)
    shape_light = np.full(len(geometry.shapes), -1, np.int32)
    world = _world_instance(geometry)
    mesh = geometry.meshes[geometry.instances[world].blas] if world is not None else None
    world_ids = {id(s) for s in description.shapes}
    for sid, shape in enumerate(geometry.shapes):
        if shape.area_light is None:
            continue
        if id(shape) not in world_ids:
            diagnostics.warn_once(("area-in-object",), shape.loc,
                                  "area lights inside ObjectBegin are not supported (as 0.8); ignored")
            continue
        tris, tri_flip = np.zeros((0, 3, 3)), np.zeros(0)
        if mesh is not None:
            sel = np.nonzero(mesh.tri_shape == sid)[0]
            tris = np.asarray(mesh.positions, np.float64)[mesh.indices[sel]]
            tri_flip = _normal_flips(mesh, sel, tris)
        qs = [i for i, q in enumerate(geometry.quadrics) if q.shape == sid]
        light = lb.add_area(shape, sid, tris, qs, [_quadric_world_area(geometry.quadrics[i]) for i in qs],
                            [_full_sphere(geometry.quadrics[i]) for i in qs], tri_flip)
        if light is not None:
            shape_light[sid] = light
    return lb, shape_light


def build_shading(description, geometry, accel, device, diagnostics, groups=None, strategy="auto",
                  shadow_rays=1) -> ShadingScene:
    """Fill SceneShading, MaterialTable, LightTable and SpectrumTables on `device`.

    `accel` is accepted for the interface (the indexing follows `geometry`, the
    same tables build_accel received); `groups` = film light-group names."""
    import warp as wp

    from luxwarp.kernels.scene_data import SceneShading
    from luxwarp.kernels.spectrum import make_spectrum_tables

    groups = list(groups or description.light_groups or ["default"])
    max_groups = 8  # kernels.integrators.MAX_GROUPS (a fixed-size accumulator per thread)
    if len(groups) > max_groups:
        diagnostics.warning(None, f"{len(groups)} light groups: luxwarp keeps {max_groups}; lights of "
                                  f"groups after \"{groups[max_groups - 1]}\" are added to it")
    spd = SpdTable()
    mb = MaterialBuilder(spd, diagnostics)
    shape_material = np.array([mb.row(s.material) for s in geometry.shapes] or [0], np.int32)
    lb, shape_light = build_lights(description, geometry, spd, groups, diagnostics)
    flips = _flip_signs(geometry)

    sc = SceneShading()

    def arr(data, dtype, np_dtype, empty_shape):
        data = np.asarray(data, np_dtype)
        if data.size == 0:
            data = np.zeros(empty_shape, np_dtype)
        return wp.array(data, dtype=dtype, device=device)

    meshes = geometry.meshes
    vstart = np.cumsum([0] + [len(m.positions) for m in meshes])
    tstart = np.cumsum([0] + [len(m.indices) for m in meshes])
    cat = lambda xs, shape: np.concatenate(xs) if xs else np.zeros(shape)  # noqa: E731
    sc.mesh_tri_start = arr(tstart[:-1], int, np.int32, (1,))
    sc.tris = arr(cat([np.asarray(m.indices, np.int32) + vstart[i] for i, m in enumerate(meshes)], (0, 3)),
                  wp.vec3i, np.int32, (1, 3))
    sc.positions = arr(cat([m.positions for m in meshes], (0, 3)), wp.vec3, np.float32, (1, 3))
    sc.normals = arr(cat([m.normals if m.normals is not None else np.zeros((len(m.positions), 3))
                          for m in meshes], (0, 3)), wp.vec3, np.float32, (1, 3))
    sc.uvs = arr(cat([m.uvs if m.uvs is not None else np.full((len(m.positions), 2), 0.5)
                      for m in meshes], (0, 2)), wp.vec2, np.float32, (1, 2))
    sc.tri_shape = arr(cat([m.tri_shape for m in meshes], (0,)), int, np.int32, (1,))

    inst = geometry.instances
    sc.inst_blas = arr([i.blas for i in inst], int, np.int32, (1,))
    sc.inst_nmat = arr([np.linalg.inv(np.asarray(i.world_from_instance, np.float64)[:3, :3]).T for i in inst],
                       wp.mat33, np.float32, (1, 3, 3))
    sc.inst_material = arr([mb.row(i.source.material) if i.source is not None and i.source.material is not None
                            else -1 for i in inst], int, np.int32, (1,))

    qs = geometry.quadrics
    w2o = [np.asarray(q.world_from_object, np.float64) for q in qs]
    sc.q_kind = arr([q.kind for q in qs], int, np.int32, (1,))
    sc.q_params = arr([q.params for q in qs], float, np.float32, (1, 8))
    sc.q_object_from_world = arr([np.linalg.inv(m) for m in w2o], wp.mat44, np.float32, (1, 4, 4))
    sc.q_world_from_object = arr(w2o, wp.mat44, np.float32, (1, 4, 4))
    sc.q_nmat = arr([np.linalg.inv(m[:3, :3]).T for m in w2o], wp.mat33, np.float32, (1, 3, 3))
    sc.q_shape = arr([q.shape for q in qs], int, np.int32, (1,))

    sc.shape_material = arr(shape_material, int, np.int32, (1,))
    sc.shape_light = arr(shape_light, int, np.int32, (1,))
    sc.shape_flip = arr(flips, float, np.float32, (1,))
    sc.has_null = 1 if mb.has_null else 0

    quadric_flip = [float(flips[q.shape]) for q in qs]
    lights = lb.device_table(device, strategy, shadow_rays, quadric_flip)
    per_vertex = lights.shadow_rays * (lights.count if lights.strategy == 0 else 1)
    return ShadingScene(sc, mb.device_table(device), lights, make_spectrum_tables(spd, device),
                        lights.count, per_vertex, groups)

