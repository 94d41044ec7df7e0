"""SceneDescription -> DeviceScene: shapes grouped into BLASes (GeometryTables),
H3's acceleration structure, H7's shading tables and integrator, H6's camera and
sampler, H4's film; plus the launch/merge hooks the pass loop (driver.py) calls
and the output/FLM-resume hooks.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


# --------------------------------------------------------------------------------------------
# geometry: Shapes -> BLASes (host side, numpy)
# --------------------------------------------------------------------------------------------

@dataclass
class MeshBlas:
    """One bottom-level mesh: triangles of one or more shapes in one space."""

    positions: np.ndarray  # (N,3) float32
    indices: np.ndarray  # (M,3) int32
    normals: np.ndarray | None  # (N,3) float32 shading normals (None: geometric)
    uvs: np.ndarray | None  # (N,2) float32
    tri_shape: np.ndarray  # (M,) int32: index into GeometryTables.shapes


@dataclass
class QuadricPart:
    kind: int
    params: np.ndarray  # float32[8]
    world_from_object: np.ndarray  # 4x4 float64 (world for world shapes, object space in a BLAS)
    shape: int  # index into GeometryTables.shapes
    # a quadric of a MotionInstance: (instance start, instance end, the shape's CTM S, time0, time1);
    # world_from_object(t) = Interp(start, end)(t) @ S, world_from_object above is its start (start @ S)
    motion: tuple | None = None


@dataclass
class InstanceRef:
    blas: int  # index into GeometryTables.meshes
    world_from_instance: np.ndarray
    motion_end: np.ndarray | None = None
    time_start: float = 0.0
    time_end: float = 1.0
    source: object = None  # the description.Instance (material / media overrides); None for world


@dataclass
class GeometryTables:
    meshes: list = field(default_factory=list)  # list[MeshBlas]; meshes[0] = world triangles
    # list[QuadricPart] in world space: world shapes, then one copy per instance of an object's quadric
    quadrics: list = field(default_factory=list)
    instances: list = field(default_factory=list)  # list[InstanceRef]; instances[0] = identity world
    shapes: list = field(default_factory=list)  # list[description.Shape], ids used above


def _transform_mesh(mesh, matrix):
    """Object-space TriangleMesh arrays -> the space `matrix` maps into."""
    p = np.asarray(mesh.positions, np.float64)
    pw = p @ matrix[:3, :3].T + matrix[:3, 3]
    normals = None
    if getattr(mesh, "normals", None) is not None:
        nmat = np.linalg.inv(matrix[:3, :3]).T  # normals transform by the inverse transpose
        n = np.asarray(mesh.normals, np.float64) @ nmat.T
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)
        normals = n.astype(np.float32)
    uvs = None if getattr(mesh, "uvs", None) is None else np.asarray(mesh.uvs, np.float32)
    return pw.astype(np.float32), np.asarray(mesh.indices, np.int32).reshape(-1, 3), normals, uvs


def _concat(parts):
    """[(positions, indices, normals, uvs, shape_id)] -> one MeshBlas (None when empty)."""
    if not parts:
        return None
    n_verts = [len(p[0]) for p in parts]
    offsets = np.cumsum([0] + n_verts[:-1])
    pos = np.concatenate([p[0] for p in parts])
    idx = np.concatenate([p[1] + o for p, o in zip(parts, offsets)]).astype(np.int32)
    tri_shape = np.concatenate([np.full(len(p[1]), p[4], np.int32) for p in parts])
    normals = uvs = None
    if any(p[2] is not None for p in parts):  # missing normals -> zeros = "use geometric"
        normals = np.concatenate([p[2] if p[2] is not None else np.zeros((len(p[0]), 3), np.float32)
                                  for p in parts])
    if any(p[3] is not None for p in parts):
        uvs = np.concatenate([p[3] if p[3] is not None else np.zeros((len(p[0]), 2), np.float32)
                              for p in parts])
    return MeshBlas(pos, idx, normals, uvs, tri_shape)


def build_geometry(description, diagnostics, build_shape=None) -> GeometryTables:
    """Call H5's build_shape for every shape (each ObjectDefinition once) and group the parts.

    Every non-instanced world triangle goes into ONE BLAS (meshes[0], in world space,
    with an identity instance). Per-shape BLASes would overlap in world space (a
    Cornell box's walls, an exporter's one-shape-per-material meshes): a ray would
    enter several BLASes and pay an instance transform for each, while one SAH/LBVH
    build over all world triangles separates them. ObjectDefinitions become one BLAS
    each, referenced by their instances; quadrics stay analytic (one TLAS entry each).
    A quadric inside an ObjectDefinition is built once and flattened into one world
    quadric per instance (_instance_quadrics): it is tiny, and analytic in any space; under a
    MotionInstance it keeps its motion (a moving quadric instance, see build_scene_accel).
    """
    if build_shape is None:
        from luxwarp.geometry.shapes import build_shape
    tables = GeometryTables()
    base_dir = description.base_dir
    world_parts = []
    for shape in description.shapes:
        sid = len(tables.shapes)
        tables.shapes.append(shape)
        for part in build_shape(shape, base_dir, diagnostics) or []:
            if hasattr(part, "indices"):
                world_parts.append((*_transform_mesh(part, shape.world_from_object), sid))
            else:
                tables.quadrics.append(QuadricPart(int(part.kind), np.asarray(part.params, np.float32),
                                                   np.asarray(shape.world_from_object), sid))
    world = _concat(world_parts)
    if world is not None:
        tables.meshes.append(world)
        tables.instances.append(InstanceRef(0, np.eye(4)))
    objects = {}  # name -> (BLAS index or None, [(shape, quadric part)])
    for inst in description.instances:
        name = inst.object.name
        if name not in objects:
            objects[name] = _build_object(inst.object, tables, base_dir, diagnostics, build_shape)
        blas, quadrics = objects[name]
        if quadrics:
            _instance_quadrics(inst, quadrics, tables, diagnostics)
        if blas is not None:
            tables.instances.append(InstanceRef(blas, np.asarray(inst.world_from_instance),
                                                inst.motion_end, inst.time_start, inst.time_end, inst))
    return tables


def _build_object(obj, tables, base_dir, diagnostics, build_shape):
    """-> (index of the object's mesh BLAS or None, [(shape, quadric part)] in object space)."""
    parts, quadrics = [], []
    for shape in obj.shapes:
        sid = len(tables.shapes)
        tables.shapes.append(shape)
        for part in build_shape(shape, base_dir, diagnostics) or []:
            if hasattr(part, "indices"):
                parts.append((*_transform_mesh(part, shape.world_from_object), sid))
            else:
                quadrics.append((shape, part))
    blas = _concat(parts)
    if blas is None:
        return None, quadrics
    tables.meshes.append(blas)
    return len(tables.meshes) - 1, quadrics


def _instance_quadrics(inst, quadrics, tables, diagnostics):
    """One world QuadricPart per quadric of the instanced object, each with its own shape
    record: the shape as if written in the world with the composed transform
    (instance-to-world . object shape's CTM), the ObjectInstance's material / media
    overriding the shape's when set (as inst_material does for the object's triangles).

    Orientation: Shape.reverse_orientation is ReverseOrientation XOR (the shape's CTM swaps
    handedness); the world equivalent's CTM swaps iff the shape's XOR the instance's does,
    so a mirroring instance toggles it (shading's _flip_signs then re-applies the composed
    transform's handedness to the outward quadric normal: the net sign is ReverseOrientation's
    alone, as 0.8 gives both for the world shape and for the instanced one)."""
    import dataclasses

    m_inst = np.asarray(inst.world_from_instance, np.float64)
    inst_swaps = bool(np.linalg.det(m_inst[:3, :3]) < 0.0)
    for shape, part in quadrics:
        world = m_inst @ np.asarray(shape.world_from_object, np.float64)
        copy = dataclasses.replace(
            shape, world_from_object=world,
            reverse_orientation=bool(shape.reverse_orientation) != inst_swaps,
            swaps_handedness=bool(np.linalg.det(world[:3, :3]) < 0.0),
            material=inst.material if inst.material is not None else shape.material,
            interior=inst.interior if inst.interior is not None else shape.interior,
            exterior=inst.exterior if inst.exterior is not None else shape.exterior)
        sid = len(tables.shapes)
        tables.shapes.append(copy)
        motion = None
        if inst.motion_end is not None:  # moves with the ray time: a moving quadric instance (build_scene_accel)
            motion = (m_inst, np.asarray(inst.motion_end, np.float64), np.asarray(shape.world_from_object, np.float64),
                      float(inst.time_start), float(inst.time_end))  # fmt: skip
        tables.quadrics.append(QuadricPart(int(part.kind), np.asarray(part.params, np.float32), world, sid, motion))


# --------------------------------------------------------------------------------------------
# the DeviceScene the driver runs
# --------------------------------------------------------------------------------------------

@dataclass
class DeviceScene:
    """Everything one render needs on one device, with the driver's hooks.

    launch(dev_film, sample_start, nspp) renders samples sample_start ..
    sample_start + nspp - 1 of every pixel of the sample extent into dev_film;
    merge(dev_film) adds a worker's sums into the host film and clears them.
    """

    device: str
    film: object
    samples_per_pass: int  # pixels in the film's sample extent (haltspp counts these)
    seed: int = 0
    renderer: object = None  # the integrator side (real or stand-in)
    geometry: GeometryTables | None = None
    accel: object = None  # luxwarp.accel.Accel
    integrator_settings: object = None
    pixelsamples: int = 1  # the sampler's samples per pixel visit (chunks are multiples)
    flm_path: str | None = None
    last_result: dict | None = None

    def prepare(self):
        """Compile/load the kernels before the clock starts (rates exclude compile time)."""
        prepare = getattr(self.renderer, "prepare", None)
        if prepare is not None:
            prepare()
            return
        import warp as wp

        wp.load_module(self.renderer.kernel().module, device=self.device)

    def worker_scope(self):
        """Entered by each worker thread: makes this scene's device (CUDA context) current."""
        import warp as wp

        return wp.ScopedDevice(self.device)

    def new_worker_film(self, n_workers: int = 1):
        """A device film for one worker. Each gets its OWN max-Y warm-up state watching
        1/n_workers of the warm-up: one shared counter, atomically bumped by every sample
        of every cpu thread, serialised the threads (2 threads ran no faster than 1) and
        made the warm-up set depend on thread timing (a fixed seed must fix the image).
        The warm-up is counted here on the host, in whole samples (a sample's light-group
        contributions stay together): launch() runs the worker's first warm-up samples
        with the film's reject_warmup_done = 0, the rest with 1."""
        import math

        import warp as wp

        df = self.film.device_film(self.device)
        if n_workers > 1 and df.reject_warmup > 0:
            df.reject_max_y = wp.zeros(1, dtype=wp.float32, device=self.device)
            df.reject_warmup = int(math.ceil(df.reject_warmup / n_workers))
        warmup = 0
        if df.reject_warmup > 0 and df.reject_mode == 1:  # kernels.film.REJECT_WARMUP_MAX_Y
            per_sample = getattr(self.renderer, "contributions_per_sample", lambda: 1)()
            warmup = -(-int(df.reject_warmup) // max(1, int(per_sample)))
        df.reject_warmup_done = 0 if warmup > 0 else 1
        return WorkerFilm(df, warmup_left=warmup)

    def launch(self, worker_film, sample_start: int, nspp: int):
        if worker_film.warmup_left > 0:
            per_spp = self.renderer.samples_per_launch_pass()
            w = min(worker_film.warmup_left, per_spp * int(nspp))
            self.renderer.launch(worker_film.device, int(sample_start), int(nspp), warmup_samples=w)
            worker_film.warmup_left -= w
        else:
            self.renderer.launch(worker_film.device, int(sample_start), int(nspp))
        worker_film.pending += int(nspp) * self.samples_per_pass
        if not self.device.startswith("cpu"):
            _throttle(worker_film, self.device)

    def merge(self, worker_film):
        """Add ONE worker's sums and sample count into the host film, then zero them
        (Film.accumulate_from_device would read every worker's film, mid-launch ones too)."""
        from luxwarp.film.device import clear_device_film, read_device_film

        self.film.add_raw(*read_device_film(worker_film.device, self.film.use_zbuf))
        clear_device_film(worker_film.device)
        self.film.add_samples(worker_film.pending)  # the kernels do not count samples
        worker_film.pending = 0


@dataclass
class WorkerFilm:
    device: object  # kernels.film.FilmDevice of one worker thread
    pending: int = 0  # samples rendered since the last merge
    warmup_left: int = 0  # samples of this worker's max-Y warm-up not launched yet
    inflight: object = None  # GPU: event recorded after the previous launch


def _throttle(worker_film, device):
    """GPU launches are asynchronous: keep at most two in flight, so progress, halttime
    and Ctrl-C see (nearly) finished work and the launch queue cannot grow without bound."""
    import warp as wp

    event = wp.get_stream(device).record_event()
    if worker_film.inflight is not None:
        wp.synchronize_event(worker_film.inflight)
    worker_film.inflight = event


def _extent_pixels(film) -> int:
    x0, x1, y0, y1 = film.sample_extent
    return int((x1 - x0) * (y1 - y0))


def make_film(description, resolution, output, diagnostics):
    from luxwarp.film import Film

    return Film.from_description(description, resolution_override=resolution, output_base=output,
                                 diagnostics=diagnostics)


def compile_scene(description, *, device="cpu", seed=0, resolution=None, output=None,
                  diagnostics=None, verbose=False) -> DeviceScene:
    """Build the DeviceScene for `device` (a resolved warp device name)."""
    from luxwarp.lxs.errors import Diagnostics
    from luxwarp.render.camera import apply_autofocus, make_camera
    from luxwarp.render.integrators import IntegratorRenderer, integrator_settings
    from luxwarp.render.samplers import make_sampler
    from luxwarp.render.shading import build_shading

    diagnostics = diagnostics if diagnostics is not None else Diagnostics()
    film = make_film(description, resolution, output, diagnostics)
    scene = DeviceScene(device=device, film=film, samples_per_pass=_extent_pixels(film), seed=int(seed))
    scene.geometry = build_geometry(description, diagnostics)
    if not scene.geometry.meshes and not scene.geometry.quadrics:
        diagnostics.warning(None, "the scene has no geometry; the image will show lights only")
    scene.accel = build_scene_accel(scene.geometry, device)
    settings = integrator_settings(description, diagnostics)
    groups = [g["name"] for g in film.groups]
    shading = build_shading(description, scene.geometry, scene.accel, device, diagnostics, groups=groups,
                            strategy=settings.lightstrategy, shadow_rays=settings.shadowraycount)
    camera = make_camera(description.camera, film, diagnostics)
    apply_autofocus(camera, description.camera, film.sample_extent,
                    lambda o, d, tmin, tmax: trace_one(scene.accel, device, o, d, tmin, tmax), diagnostics)
    sampler = make_sampler(description.sampler, diagnostics, seed=seed)
    scene.renderer = IntegratorRenderer(settings, shading, scene.accel.device_struct(), camera,
                                        sampler.device_params(), film.sample_extent, device,
                                        order=_pixel_order(sampler, film, device),
                                        trace_mode=scene.accel.trace_mode, film_outliers=film.outlier_k() > 0)
    scene.integrator_settings = settings
    scene.pixelsamples = int(sampler.pixelsamples)
    return scene


def build_scene_accel(geometry: GeometryTables, device):
    """H3's two-level BVH over the grouping: mesh instances first (in geometry.instances
    order, so Hit.inst indexes it), then one instance per world quadric (Hit.prim = its
    index in geometry.quadrics)."""
    from luxwarp.accel import KIND_MESH, KIND_QUADRIC, InstanceInput, MeshInput, QuadricInput, build_accel

    meshes = [MeshInput(m.positions, m.indices) for m in geometry.meshes]
    instances = [InstanceInput(r.blas, np.asarray(r.world_from_instance), KIND_MESH, r.motion_end,
                               float(r.time_start), float(r.time_end)) for r in geometry.instances]
    quadrics = None
    if geometry.quadrics:
        w2o = np.stack([np.asarray(q.world_from_object, np.float64) for q in geometry.quadrics])
        quadrics = QuadricInput(np.array([q.kind for q in geometry.quadrics], np.int32),
                                np.stack([np.asarray(q.params, np.float32) for q in geometry.quadrics]),
                                world_from_object=w2o)
        for q, part in enumerate(geometry.quadrics):
            if part.motion is None:
                instances.append(InstanceInput(q, w2o[q], KIND_QUADRIC))
            else:  # MotionInstance: Interp(start, end)(t) @ the shape's CTM
                start, end, post, t0, t1 = part.motion
                instances.append(InstanceInput(q, start, KIND_QUADRIC, end, t0, t1, post=post))
    return build_accel(device, meshes, quadrics, instances)


def trace_one(accel, device, o, d, tmin, tmax):
    """Closest-hit distance of one world ray (autofocus), None on a miss."""
    import warp as wp

    from luxwarp.kernels.bvh_intersect import intersect_closest
    from luxwarp.kernels.bvh_traverse import Hit

    arr = lambda v, t: wp.array([v], dtype=t, device=device)  # noqa: E731
    hits = wp.empty(1, dtype=Hit, device=device)
    wp.launch(intersect_closest, dim=1, device=device,
              inputs=[accel.device_struct(), arr(wp.vec3(*o), wp.vec3), arr(wp.vec3(*d), wp.vec3),
                      arr(float(tmin), float), arr(float(tmax), float), arr(0.0, float)],
              outputs=[hits])
    hit = hits.numpy()[0]
    return float(hit["t"]) if int(hit["hit"]) else None


def _pixel_order(sampler, film, device):
    """The pixel sampler's visit order of one pass, as a device array.

    Samples are a pure function of (pixel, sample index, seed), so an order that
    visits every pixel once (vegas, linear, tile, hilbert) gives the same image in
    any order: use row-major, which keeps neighbouring GPU threads on neighbouring
    pixels (a shuffled order makes every warp's camera rays incoherent). Orders that
    repeat or miss pixels (the lowdiscrepancy pixel sampler) are kept as they are."""
    import warp as wp

    order = np.asarray(sampler.pixel_order(film.sample_extent), np.int32)
    if len(order) == film.samples_per_pass and np.array_equal(np.sort(order), np.arange(len(order))):
        order = np.arange(len(order), dtype=np.int32)
    return wp.array(order, dtype=int, device=device)


# --------------------------------------------------------------------------------------------
# outputs and FLM resume (fact sheet 4.11, 4.13)
# --------------------------------------------------------------------------------------------

def flm_interval(scene):
    """flmwriteinterval when the film keeps a resume FLM, else None (no periodic FLM)."""
    film = scene.film
    return film.flm_write_interval if film.settings.write_resume_flm else None


def resume_from_flm(scene, diagnostics) -> int:
    """write_resume_flm: load and add an existing <filename>.flm -> spp already in it
    (restart_resume_flm moves it to .flm1 instead, as 0.8; Film.prepare_resume).

    The returned spp is also where the sample indices continue, so resumed
    samples are new samples, not repeats of the loaded ones.
    """
    film = scene.film
    if not film.prepare_resume():
        return 0
    return int(round(float(film.counts.max()) / max(1, scene.samples_per_pass)))


def write_images(scene, final=True) -> list[str]:
    """The film's enabled images (PNG/TGA/EXR named from `filename`)."""
    return [str(p) for p in scene.film.write_outputs(final=final, images=True, flm=False) or []]


def write_flm(scene, always=False) -> list[str]:
    """<filename>.flm when write_resume_flm is set, or `always` (a render stopped with
    Ctrl-C keeps its samples resumable); the film writes .temp, then renames."""
    film = scene.film
    if not (always or film.settings.write_resume_flm):
        return []
    return [str(film.save_flm())]
