"""STAND-IN (H8, temporary): a minimal RGB path tracer so the driver, CLI,
tests and benchmark can run before the real film / camera / integrator land.

Triangle meshes only (wp.Mesh), matte Kd + area-light L (RGB, no power
normalisation), pinhole camera; deposits into H4's FilmDevice. compile.py uses
it only while H7's integrator is absent; delete this file once it is in.
"""

from __future__ import annotations

import math

import numpy as np
import warp as wp

from luxwarp.kernels.film import FilmDevice, film_add_sample

wp.set_module_options({"enable_backward": False})


@wp.func
def standin_mix(h: wp.uint32) -> wp.uint32:
    h = h ^ (h >> wp.uint32(16))
    h = h * wp.uint32(0x7FEB352D)
    h = h ^ (h >> wp.uint32(15))
    h = h * wp.uint32(0x6CA68B)
    return h ^ (h >> wp.uint32(16))


@wp.func
def standin_rand(pixel: int, sample: int, dim: int, seed: int) -> float:
    # a pure function of (pixel, sample, dim, seed): nested integer hashes
    h = standin_mix(wp.uint32(pixel) + standin_mix(wp.uint32(seed)))
    h = standin_mix(h ^ wp.uint32(sample))
    h = standin_mix(h + wp.uint32(dim) * wp.uint32(0x9E3779B))
    return float(h >> wp.uint32(8)) / 16777216.0


@wp.kernel
def trace_standin(mesh: wp.uint64, kd: wp.array(dtype=wp.vec3), le: wp.array(dtype=wp.vec3),
                  world_from_camera: wp.mat44, tan_half: wp.vec2, xres: int, yres: int,
                  x0: int, y0: int, ext_w: int, ext_h: int,
                  sample_start: int, seed: int, max_depth: int, film: FilmDevice):
    tid = wp.tid()
    npix = ext_w * ext_h
    pixel = tid % npix
    s = sample_start + tid / npix
    px = float(x0 + pixel % ext_w) + standin_rand(pixel, s, 0, seed)
    py = float(y0 + pixel / ext_w) + standin_rand(pixel, s, 1, seed)
    dc = wp.vec3((2.0 * px / float(xres) - 1.0) * tan_half[0],
                 (1.0 - 2.0 * py / float(yres)) * tan_half[1], 1.0)
    o = wp.transform_point(world_from_camera, wp.vec3(0.0))
    d = wp.normalize(wp.transform_vector(world_from_camera, dc))
    beta = wp.vec3(1.0)
    L = wp.vec3(0.0)
    for depth in range(max_depth):
        q = wp.mesh_query_ray(mesh, o, d, 1.0e30)
        if not q.result:
            break
        f = q.face
        hit = o + d * q.t
        n = wp.normalize(q.normal)
        if wp.dot(n, d) < 0.0:
            L = L + wp.cw_mul(beta, le[f])  # front-side emission only
        else:
            n = -n
        beta = wp.cw_mul(beta, kd[f])
        # cosine-weighted bounce
        u1 = standin_rand(pixel, s, 2 + 2 * depth, seed)
        u2 = standin_rand(pixel, s, 3 + 2 * depth, seed)
        r = wp.sqrt(u1)
        phi = 2.0 * wp.pi * u2
        a = wp.vec3(1.0, 0.0, 0.0)
        if wp.abs(n[0]) > 0.9:
            a = wp.vec3(0.0, 1.0, 0.0)
        t = wp.normalize(wp.cross(a, n))
        b = wp.cross(n, t)
        d = wp.normalize(t * (r * wp.cos(phi)) + b * (r * wp.sin(phi)) + n * wp.sqrt(1.0 - u1))
        o = hit + n * 1.0e-4
    # linear sRGB -> XYZ (stand-in; the real integrator is spectral)
    xyz = wp.vec3(0.4124 * L[0] + 0.3576 * L[1] + 0.1805 * L[2],
                  0.2126 * L[0] + 0.7152 * L[1] + 0.0722 * L[2],
                  0.0193 * L[0] + 0.1192 * L[1] + 0.9505 * L[2])
    film_add_sample(film, 0, px, py, xyz, 1.0, 0.0)


def _rgb(entity, name, default):
    """A colour parameter of an entity as a float32 rgb (textures -> default)."""
    if entity is None:
        return np.array(default, np.float32)
    value = entity.params.find_color(name, None) if hasattr(entity.params, "find_color") else None
    if value is None:
        return np.array(default, np.float32)
    return np.asarray(value, np.float32).reshape(3)


def _ints(entity, name):
    v = entity.params.find_ints(name)
    return None if v is None else np.asarray(v, np.int64)


def _points(entity, name):
    v = entity.params.find_points(name)
    return None if v is None else np.asarray(v, np.float64).reshape(-1, 3)


def world_triangles(description, diagnostics):
    """(positions (N,3) f32 world, indices (M,3) i32, kd (M,3), le (M,3)) of every trianglemesh."""
    pos, idx, kd, le, base = [], [], [], [], 0
    for shape in description.shapes:
        P, I = _points(shape, "P"), _ints(shape, "indices")
        if P is None or I is None or shape.type not in ("trianglemesh", "mesh"):
            diagnostics.warn_once(("standin-shape", shape.type), shape.loc,
                                  f"stand-in renderer skips shape {shape.type!r}")
            continue
        M = shape.world_from_object
        Pw = (np.c_[P, np.ones(len(P))] @ M.T)[:, :3]
        tris = I.reshape(-1, 3)
        if shape.reverse_orientation:
            tris = tris[:, ::-1]
        pos.append(Pw)
        idx.append(tris + base)
        base += len(P)
        kd.append(np.tile(_rgb(shape.material, "Kd", (0.9, 0.9, 0.9)), (len(tris), 1)))
        emit = _rgb(shape.area_light, "L", (1, 1, 1)) if shape.area_light is not None else np.zeros(3)
        le.append(np.tile(np.asarray(emit, np.float32), (len(tris), 1)))
    if not pos:
        return None
    return (np.concatenate(pos).astype(np.float32), np.concatenate(idx).astype(np.int32),
            np.concatenate(kd).astype(np.float32), np.concatenate(le).astype(np.float32))


class StandinRenderer:
    """The launch side: camera from the description, wp.Mesh over the world triangles."""

    def __init__(self, description, film, device, seed, diagnostics, max_depth=None):
        tris = world_triangles(description, diagnostics)
        if tris is None:
            raise RuntimeError("stand-in renderer: the scene has no triangle meshes")
        pos, idx, kd, le = tris
        self.device, self.film, self.seed = device, film, int(seed)
        self.points = wp.array(pos, dtype=wp.vec3, device=device)
        self.indices = wp.array(idx.reshape(-1), dtype=int, device=device)
        self.mesh = wp.Mesh(points=self.points, indices=self.indices)
        self.kd = wp.array(kd, dtype=wp.vec3, device=device)
        self.le = wp.array(le, dtype=wp.vec3, device=device)
        cam = description.camera
        fov = cam.params.find_float("fov", 90.0) if cam is not None else 90.0
        t = math.tan(math.radians(fov) / 2)
        aspect = film.xres / film.yres
        self.tan_half = wp.vec2(t * aspect, t) if aspect >= 1 else wp.vec2(t, t / aspect)
        m = cam.world_from_camera if cam is not None else np.eye(4)
        self.world_from_camera = wp.mat44(*np.asarray(m, np.float32).reshape(-1))
        integ = description.surface_integrator
        depth = integ.params.find_int("maxdepth", 5) if integ is not None else 5
        self.max_depth = int(max_depth or depth)

    def prepare(self):
        wp.load_module(trace_standin.module, device=self.device)

    def launch(self, dev_film, sample_start, nspp):
        x0, x1, y0, y1 = self.film.sample_extent
        n = (x1 - x0) * (y1 - y0)
        wp.launch(trace_standin, dim=n * nspp, device=self.device,
                  inputs=[self.mesh.id, self.kd, self.le, self.world_from_camera, self.tan_half,
                          self.film.xres, self.film.yres, x0, y0, x1 - x0, y1 - y0,
                          int(sample_start), self.seed, self.max_depth, dev_film])
        wp.synchronize_device(self.device)
