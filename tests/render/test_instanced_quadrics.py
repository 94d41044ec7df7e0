"""Quadrics inside ObjectBegin ... ObjectEnd, instanced (luxwarp.render.compile
_instance_quadrics): each instance gets its own world quadric (instance-to-world .
the shape's CTM) with its own shape record (material override, orientation), hit
where the analytic shape lies, rendering like the same shapes written in the world.
Under a MotionInstance the copy moves with the ray time as 0.8's: Interp(start, end)(t) @ the
shape's CTM (a moving quadric instance with a post transform).
"""

import numpy as np
import pytest
from _h7_render import build_shape_fn, render_text

from luxwarp.lxs.errors import Diagnostics
from luxwarp.render.compile import build_geometry, build_scene_accel, trace_one
from luxwarp.scene.loader import load_string

CAMERA = 'LookAt 0 -7 2.5  0 0 0.8  0 0 1\nCamera "perspective" "float fov" [55]\n'
FLOOR = """AttributeBegin
Material "matte" "color Kd" [0.7 0.7 0.7]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-6 -6 0 6 -6 0 6 6 0 -6 6 0]
AttributeEnd
"""
LIGHT = 'LightSource "point" "point from" [1 -3 4] "color L" [1 0.9 0.8] "float gain" [40]\n'


def _load(text, diag=None):
    diag = Diagnostics() if diag is None else diag
    return load_string(CAMERA + text, path="scene.lxs", diagnostics=diag), diag


def _geometry(text, device):
    desc, diag = _load(text)
    geometry = build_geometry(desc, diag, build_shape_fn())
    return geometry, build_scene_accel(geometry, device), diag


def _sphere_t(o, d, centre, radius):
    """Nearest positive root of |o + t d - c| = r (d unit)."""
    oc = np.asarray(o, float) - centre
    b = float(np.dot(oc, d))
    disc = b * b - (float(np.dot(oc, oc)) - radius * radius)
    if disc < 0.0:
        return None
    for t in (-b - np.sqrt(disc), -b + np.sqrt(disc)):
        if t > 0.0:
            return t
    return None


def _messages(diag):
    return [d.message for d in diag.warnings]


BALLS_OBJECT = """ObjectBegin "ball"
Translate 0 0 0.5
Shape "sphere" "float radius" [0.5]
ObjectEnd
"""
# two translated copies and one scaled (x1.5) copy of the object's sphere
BALLS_INSTANCES = """AttributeBegin
Translate -2 0 0
ObjectInstance "ball"
AttributeEnd
AttributeBegin
Translate 0.5 1 0
ObjectInstance "ball"
AttributeEnd
AttributeBegin
Translate 2.5 0.5 0
Scale 1.5 1.5 1.5
ObjectInstance "ball"
AttributeEnd
"""
# world centres and radii of those copies
BALLS = [((-2.0, 0.0, 0.5), 0.5), ((0.5, 1.0, 0.5), 0.5), ((2.5, 0.5, 0.75), 0.75)]


def test_instanced_sphere_hit_at_the_analytic_copies(device):
    geometry, accel, diag = _geometry("WorldBegin\n" + BALLS_OBJECT + BALLS_INSTANCES + "WorldEnd\n", device)
    assert len(geometry.quadrics) == 3
    assert not any("not instanced" in m for m in _messages(diag))
    rng = np.random.default_rng(3)
    n_hits = 0
    for centre, radius in BALLS:
        c = np.array(centre)
        for _ in range(12):
            # rays from around the scene towards points near the copy (some miss it)
            o = c + rng.normal(size=3) * 0.2 + np.array([0.0, -6.0, 1.0])
            target = c + rng.uniform(-1.2, 1.2, size=3) * radius
            d = (target - o) / np.linalg.norm(target - o)
            t = trace_one(accel, device, o, d, 0.0, 1e30)
            expect = [_sphere_t(o, d, np.array(cc), r) for cc, r in BALLS]
            expect = min((e for e in expect if e is not None), default=None)
            if expect is None:
                assert t is None
            else:
                assert t == pytest.approx(expect, rel=1e-5, abs=1e-5)
                n_hits += 1
    assert n_hits > 12
    # nothing is left at the object's own (un-instanced) place
    assert trace_one(accel, device, (0.0, 0.0, 5.0), (0.0, 0.0, -1.0), 0.0, 1e30) is None


def test_object_shapes_built_once_quadrics_copied_per_instance():
    build = build_shape_fn()
    calls = []

    def counting(shape, base_dir, diagnostics):
        calls.append(shape.type)
        return build(shape, base_dir, diagnostics)

    text = """WorldBegin
ObjectBegin "thing"
Shape "sphere" "float radius" [0.3]
Shape "trianglemesh" "integer indices" [0 1 2] "point P" [0 0 0 1 0 0 0 1 0]
ObjectEnd
""" + "".join(f"AttributeBegin\nTranslate {x} 0 0\nObjectInstance \"thing\"\nAttributeEnd\n"
              for x in (-1, 0, 1)) + "WorldEnd\n"
    desc, diag = _load(text)
    geometry = build_geometry(desc, diag, counting)
    assert sorted(calls) == ["sphere", "trianglemesh"]  # once per shape, not per instance
    assert len(geometry.meshes) == 1 and len(geometry.instances) == 3  # one shared BLAS
    assert len({r.blas for r in geometry.instances}) == 1
    assert len(geometry.quadrics) == 3
    np.testing.assert_allclose([q.world_from_object[0, 3] for q in geometry.quadrics], [-1, 0, 1])
    assert len({q.shape for q in geometry.quadrics}) == 3  # one shape record per copy


def _scene(body):
    return 'SurfaceIntegrator "path" "integer maxdepth" [3]\nWorldBegin\n' + LIGHT + FLOOR + body + "WorldEnd\n"


# the instanced scene: object shapes with their own materials, one instance with a material
# override and one mirroring instance; WORLD_EQUIVALENT writes the same spheres in the world
INSTANCED = _scene("""ObjectBegin "pair"
AttributeBegin
Material "matte" "color Kd" [0.8 0.2 0.1]
Translate 0 0 0.5
Shape "sphere" "float radius" [0.5]
AttributeEnd
AttributeBegin
Material "matte" "color Kd" [0.1 0.3 0.9] "float sigma" [20]
Translate 0.9 0 0.3
Shape "sphere" "float radius" [0.3] "float zmin" [-0.1]
AttributeEnd
ObjectEnd
AttributeBegin
Translate -2.2 0 0
ObjectInstance "pair"
AttributeEnd
AttributeBegin
Translate 0 1 0
Rotate 30 0 0 1
Material "matte" "color Kd" [0.2 0.8 0.3]
ObjectInstance "pair"
AttributeEnd
AttributeBegin
Translate 2.2 0 0
Scale -1 1 1.2
ObjectInstance "pair"
AttributeEnd
""")
WORLD_EQUIVALENT = _scene("""AttributeBegin
Translate -2.2 0 0
AttributeBegin
Material "matte" "color Kd" [0.8 0.2 0.1]
Translate 0 0 0.5
Shape "sphere" "float radius" [0.5]
AttributeEnd
AttributeBegin
Material "matte" "color Kd" [0.1 0.3 0.9] "float sigma" [20]
Translate 0.9 0 0.3
Shape "sphere" "float radius" [0.3] "float zmin" [-0.1]
AttributeEnd
AttributeEnd
AttributeBegin
Translate 0 1 0
Rotate 30 0 0 1
Material "matte" "color Kd" [0.2 0.8 0.3]
AttributeBegin
Translate 0 0 0.5
Shape "sphere" "float radius" [0.5]
AttributeEnd
AttributeBegin
Translate 0.9 0 0.3
Shape "sphere" "float radius" [0.3] "float zmin" [-0.1]
AttributeEnd
AttributeEnd
AttributeBegin
Translate 2.2 0 0
Scale -1 1 1.2
AttributeBegin
Material "matte" "color Kd" [0.8 0.2 0.1]
Translate 0 0 0.5
Shape "sphere" "float radius" [0.5]
AttributeEnd
AttributeBegin
Material "matte" "color Kd" [0.1 0.3 0.9] "float sigma" [20]
Translate 0.9 0 0.3
Shape "sphere" "float radius" [0.3] "float zmin" [-0.1]
AttributeEnd
AttributeEnd
""")


def test_instanced_renders_like_the_world_equivalent(tmp_path, device):
    a, alpha_a, diag = render_text(INSTANCED, tmp_path, device, width=24, height=12, spp=4, seed=5)
    b, alpha_b, _ = render_text(WORLD_EQUIVALENT, tmp_path, device, width=24, height=12, spp=4, seed=5)
    assert not any("instanced" in m for m in _messages(diag))
    np.testing.assert_allclose(a["default"], b["default"], rtol=1e-5, atol=1e-7)
    np.testing.assert_allclose(alpha_a, alpha_b, rtol=1e-6)
    # the spheres are really there: the same scene without the instances differs
    c, _, _ = render_text(_scene(""), tmp_path, device, width=24, height=12, spp=4, seed=5)
    assert np.abs(a["default"] - c["default"]).max() > 0.05 * a["default"].max()


def test_instance_material_override_applies_to_quadrics():
    """A Material current at ObjectInstance overrides the object's (core.md 2.9): the copies
    of that instance take it, the others keep their shapes' own."""
    desc, diag = _load(INSTANCED)
    geometry = build_geometry(desc, diag, build_shape_fn())
    override = desc.instances[1].material
    assert override is not None and desc.instances[0].material is None
    own = [s.material for s in desc.instances[0].object.shapes]
    mats = [geometry.shapes[q.shape].material for q in geometry.quadrics]
    assert len(mats) == 6
    assert mats[0:2] == own and mats[2:4] == [override, override] and mats[4:6] == own


def _surface_normals(text, device, origins, directions):
    """(oriented geometric normals, Hits) where the rays hit: the kernels' intersect_closest,
    then scene_data.surface_at on build_shading's tables (NaN rows for misses)."""
    import warp as wp

    from luxwarp.kernels.bvh_intersect import intersect_closest
    from luxwarp.kernels.bvh_traverse import Hit
    from luxwarp.kernels.scene_data import SceneShading, surface_at
    from luxwarp.render.shading import build_shading

    @wp.kernel
    def probe(sc: SceneShading, o: wp.array(dtype=wp.vec3), d: wp.array(dtype=wp.vec3),
              hits: wp.array(dtype=Hit), ng: wp.array(dtype=wp.vec3)):
        i = wp.tid()
        h = hits[i]
        if h.hit == 1:
            sp = surface_at(sc, h.inst, h.geom, h.prim, h.kind, h.u, h.v, o[i] + d[i] * h.t,
                            sc.inst_nmat[wp.max(h.inst, 0)])
            ng[i] = sp.ng

    desc, diag = _load(text)
    geometry = build_geometry(desc, diag, build_shape_fn())
    accel = build_scene_accel(geometry, device)
    shading = build_shading(desc, geometry, accel.device_struct(), device, diag)
    n = len(origins)
    vec = lambda a: wp.array(np.asarray(a, np.float32), dtype=wp.vec3, device=device)  # noqa: E731
    flt = lambda v: wp.array(np.full(n, v, np.float32), dtype=float, device=device)  # noqa: E731
    o, d = vec(origins), vec(directions)
    hits = wp.empty(n, dtype=Hit, device=device)
    wp.launch(intersect_closest, dim=n, device=device,
              inputs=[accel.device_struct(), o, d, flt(0.0), flt(1e30), flt(0.0)], outputs=[hits])
    ng = wp.array(np.full((n, 3), np.nan, np.float32), dtype=wp.vec3, device=device)
    wp.launch(probe, dim=n, device=device, inputs=[shading.shading, o, d, hits], outputs=[ng])
    return ng.numpy(), hits.numpy()


# (object-side transform, ReverseOrientation in the object, instance transform)
ORIENTATION_CASES = [
    ("", False, "Scale -1 1 1"),  # mirroring instance
    ("", True, "Scale -1 1 1"),  # mirroring instance of a reversed shape
    ("Scale 1 1 -1", False, ""),  # mirror inside the object, plain instance
    ("Scale 1 1 -1", True, "Scale -1 1 1"),  # both mirror
    ("Scale 1 -1 1", False, "Scale 1 1 -1"),
]


@pytest.mark.parametrize("obj_xf,reverse,inst_xf", ORIENTATION_CASES)
def test_mirroring_instance_keeps_the_world_equivalent_orientation(device, obj_xf, reverse, inst_xf):
    """0.8: a quadric's normal is outward, flipped by ReverseOrientation only, whatever the
    transforms' handedness (luxrender-08-scene.md 4.0; an instance maps the object's normal
    as a normal); the world shape with the composed CTM gives the same."""
    ro = "ReverseOrientation\n" if reverse else ""
    sphere = 'Shape "sphere" "float radius" [0.6]\n'
    disk = 'Shape "disk" "float height" [0.2] "float radius" [0.5]\n'
    instanced = ("WorldBegin\nObjectBegin \"o\"\n" + ro + obj_xf + "\n" + sphere + "ObjectEnd\n"
                 "ObjectBegin \"d\"\n" + ro + obj_xf + "\n" + disk + "ObjectEnd\n"
                 "AttributeBegin\nTranslate -1 0 1\n" + inst_xf + "\nObjectInstance \"o\"\nAttributeEnd\n"
                 "AttributeBegin\nTranslate 1 0 1\n" + inst_xf + "\nObjectInstance \"d\"\nAttributeEnd\n"
                 "WorldEnd\n")
    world = ("WorldBegin\nAttributeBegin\nTranslate -1 0 1\n" + inst_xf + "\n" + ro + obj_xf + "\n" + sphere
             + "AttributeEnd\nAttributeBegin\nTranslate 1 0 1\n" + inst_xf + "\n" + ro + obj_xf + "\n" + disk
             + "AttributeEnd\nWorldEnd\n")
    rng = np.random.default_rng(11)
    origins, dirs = [], []
    for cx in (-1.0, 1.0):
        for _ in range(16):
            o = np.array([cx, 0.0, 1.0]) + rng.normal(size=3) * 3.0
            target = np.array([cx, 0.0, 1.0]) + rng.uniform(-0.3, 0.3, size=3)
            origins.append(o)
            dirs.append((target - o) / np.linalg.norm(target - o))
    n_inst, h_inst = _surface_normals(instanced, device, origins, dirs)
    n_world, h_world = _surface_normals(world, device, origins, dirs)
    np.testing.assert_array_equal(h_inst["hit"], h_world["hit"])
    hit = h_inst["hit"] == 1
    assert hit.sum() >= 12
    np.testing.assert_allclose(h_inst["t"][hit], h_world["t"][hit], rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(n_inst[hit], n_world[hit], atol=1e-4)
    # and that is 0.8's rule: outward (sphere: away from its centre) unless ReverseOrientation
    sign = -1.0 if reverse else 1.0
    centre = np.array([-1.0, 0.0, 1.0])
    on_sphere = 0
    for i in np.nonzero(hit)[0]:
        p = origins[i] + dirs[i] * h_inst["t"][i]
        if abs(np.linalg.norm(p - centre) - 0.6) < 1e-3:
            np.testing.assert_allclose(n_inst[i], sign * (p - centre) / 0.6, atol=1e-3)
            on_sphere += 1
    assert on_sphere >= 6


AREA_OBJECT = """ObjectBegin "lamp"
AttributeBegin
AreaLightSource "area" "color L" [1 1 1] "float power" [30]
Translate 0 0 1.5
Shape "sphere" "float radius" [0.3]
AttributeEnd
ObjectEnd
AttributeBegin
Translate -1.5 0 0
ObjectInstance "lamp"
AttributeEnd
AttributeBegin
Translate 1.5 0 0
Scale 1.5 1.5 1.5
ObjectInstance "lamp"
AttributeEnd
"""


def _lamps(emit):
    area = 'AreaLightSource "area" "color L" [1 1 1] "float power" [30]\n' if emit else ""
    return ("AttributeBegin\nTranslate -1.5 0 0\nAttributeBegin\n" + area
            + "Translate 0 0 1.5\nShape \"sphere\" \"float radius\" [0.3]\nAttributeEnd\nAttributeEnd\n"
            "AttributeBegin\nTranslate 1.5 0 0\nScale 1.5 1.5 1.5\nAttributeBegin\n" + area
            + "Translate 0 0 1.5\nShape \"sphere\" \"float radius\" [0.3]\nAttributeEnd\nAttributeEnd\n")


def test_area_light_inside_an_object_does_not_emit_as_in_08(tmp_path, device):
    """LuxRender 0.8 adds shapes inside ObjectBegin without their AreaLightSource (warning;
    luxrender-08-scene.md 0 and 3.5); the scene builder does the same for every shape, so an
    instanced emitting quadric renders as the world quadrics that do not emit (like an
    instanced mesh), while the world quadrics that do emit are brighter."""
    kw = dict(width=16, height=12, spp=8, seed=2)
    a, _, diag = render_text(_scene(AREA_OBJECT), tmp_path, device, **kw)
    assert any("AreaLightSource inside ObjectBegin" in m and "lamp" in m for m in _messages(diag))
    dark, _, _ = render_text(_scene(_lamps(False)), tmp_path, device, **kw)
    lit, _, _ = render_text(_scene(_lamps(True)), tmp_path, device, **kw)
    np.testing.assert_allclose(a["default"], dark["default"], rtol=1e-5, atol=1e-7)
    assert lit["default"][..., 1].mean() > 1.2 * dark["default"][..., 1].mean()


MOTION = """TransformBegin
Translate 0 0 2
CoordinateSystem "up"
TransformEnd
ObjectBegin "ball"
Translate 0 0 0.5
Shape "sphere" "float radius" [0.5]
Shape "trianglemesh" "integer indices" [0 1 2] "point P" [3 0 0 4 0 0 3 0 1]
ObjectEnd
AttributeBegin
Translate -1 0 0
MotionInstance "ball" 0 1 "up"
AttributeEnd
AttributeBegin
Translate 1 0 0
MotionInstance "ball" 0 1 "up"
AttributeEnd
ObjectInstance "ball"
"""


def test_motion_instance_quadric_moves_with_the_instance(device):
    """Quadrics of a MotionInstance move as its meshes do (no warning): at time 0 they are at the
    start transform, at time 1 at the end one (the "up" coordinate system, the same for both:
    the spheres meet at (0, 0, 2.5)); a plain instance stays."""
    geometry, accel, diag = _geometry("WorldBegin\n" + MOTION + "WorldEnd\n", device)
    assert not any("motion blur" in m or "not instanced" in m for m in _messages(diag))
    assert len(geometry.quadrics) == 3
    assert sum(r.motion_end is not None for r in geometry.instances) == 2
    assert sum(q.motion is not None for q in geometry.quadrics) == 2
    for time, x, z in ((0.0, -1.0, 0.5), (0.0, 1.0, 0.5), (1.0, 0.0, 2.5), (0.5, -0.5, 1.5), (0.5, 0.5, 1.5)):
        t = _trace_at(accel, device, [(x, -5.0, z)], [(0.0, 1.0, 0.0)], time)[0]["t"]
        assert t == pytest.approx(4.5, abs=1e-4)
    # at time 0 nothing is at the end position
    assert _trace_at(accel, device, [(0.0, -5.0, 2.5)], [(0.0, 1.0, 0.0)], 0.0)[0]["hit"] == 0
    # the plain ObjectInstance's sphere does not move
    assert _trace_at(accel, device, [(0.0, -5.0, 0.5)], [(0.0, 1.0, 0.0)], 1.0)[0]["t"] == pytest.approx(4.5, abs=1e-5)


def _rot(deg, axis):
    """4x4 rotation by deg degrees about axis (right-handed, as lxs Rotate)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    th = np.radians(deg)
    m = np.eye(4)
    m[:3, :3] = np.eye(3) + np.sin(th) * k + (1 - np.cos(th)) * (k @ k)
    return m


def _tr(x, y, z):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def _sc(x, y, z):
    return np.diag([x, y, z, 1.0])


# the object's sphere sits off the object origin, rotated and squashed (S = its CTM); the instance
# translates and turns 80 degrees about z between its start and end
SPIN_RADIUS = 0.5
SPIN_OBJECT = """ObjectBegin "spin"
Translate 0.9 0.2 0.4
Rotate 35 1 0 0
Scale 1 1 0.6
Shape "sphere" "float radius" [0.5]
ObjectEnd
"""
SPIN_S = _tr(0.9, 0.2, 0.4) @ _rot(35, (1, 0, 0)) @ _sc(1, 1, 0.6)
SPIN_I0 = _tr(-0.5, 0.0, 0.3)
SPIN_I1 = _tr(0.7, 0.4, 0.6) @ _rot(80, (0, 0, 1))
SPIN_SCENE = ("TransformBegin\nTranslate 0.7 0.4 0.6\nRotate 80 0 0 1\nCoordinateSystem \"spinend\"\nTransformEnd\n"
              + SPIN_OBJECT + "AttributeBegin\nTranslate -0.5 0 0.3\nMotionInstance \"spin\" 0 1 \"spinend\"\n"
              "AttributeEnd\n")


def _trace_at(accel, device, origins, directions, time, shading=None):
    """Hits of world rays at one ray time (kernels intersect_closest); with shading, also the
    integrators' hit_surface geometric normals (NaN rows for misses)."""
    import warp as wp

    from luxwarp.kernels.bvh_intersect import intersect_closest
    from luxwarp.kernels.bvh_traverse import Hit

    n = len(origins)
    vec = lambda a: wp.array(np.asarray(a, np.float32), dtype=wp.vec3, device=device)  # noqa: E731
    flt = lambda v: wp.array(np.full(n, v, np.float32), dtype=float, device=device)  # noqa: E731
    o, d = vec(origins), vec(directions)
    hits = wp.empty(n, dtype=Hit, device=device)
    wp.launch(intersect_closest, dim=n, device=device,
              inputs=[accel.device_struct(), o, d, flt(0.0), flt(1e30), flt(time)], outputs=[hits])
    if shading is None:
        return hits.numpy()
    ng = wp.array(np.full((n, 3), np.nan, np.float32), dtype=wp.vec3, device=device)
    wp.launch(_hit_normal_probe(), dim=n, device=device,
              inputs=[accel.device_struct(), shading.shading, o, d, hits, time], outputs=[ng])
    return hits.numpy(), ng.numpy()


_PROBE = []


def _hit_normal_probe():
    if not _PROBE:
        import warp as wp

        from luxwarp.kernels.bvh_traverse import MODE_GENERAL, Accel, Hit
        from luxwarp.kernels.integrators import hit_surface
        from luxwarp.kernels.scene_data import SceneShading

        @wp.kernel
        def hit_normal_probe(accel: Accel, sc: SceneShading, o: wp.array(dtype=wp.vec3), d: wp.array(dtype=wp.vec3),
                             hits: wp.array(dtype=Hit), time: float, ng: wp.array(dtype=wp.vec3)):  # fmt: skip
            i = wp.tid()
            h = hits[i]
            if h.hit == 1:
                ng[i] = hit_surface(accel, sc, h, o[i], d[i], time, MODE_GENERAL).ng

        _PROBE.append(hit_normal_probe)
    return _PROBE[0]


def _ellipsoid_hits(m, origins, directions):
    """Analytic (t, outward unit normal) of the rays against the radius-SPIN_RADIUS sphere mapped
    to world by m (NaN for misses)."""
    inv = np.linalg.inv(m)
    ts, ns = [], []
    for o, d in zip(origins, directions):
        oo = inv[:3, :3] @ o + inv[:3, 3]
        dd = inv[:3, :3] @ d
        a, b, c = dd @ dd, 2 * oo @ dd, oo @ oo - SPIN_RADIUS ** 2
        disc = b * b - 4 * a * c
        if disc < 0:
            ts.append(np.nan)
            ns.append(np.full(3, np.nan))
            continue
        t = (-b - np.sqrt(disc)) / (2 * a)
        n = inv[:3, :3].T @ (oo + t * dd)
        ts.append(t)
        ns.append(n / np.linalg.norm(n))
    return np.array(ts), np.array(ns)


def _spin_rays(m, n=24, seed=7):
    """Rays from a camera-ish cloud aimed near the shape's centre at world_from_shape m."""
    rng = np.random.default_rng(seed)
    centre = m[:3, 3]
    origins = centre + np.array([0.3, -6.0, 1.0]) + rng.uniform(-0.5, 0.5, (n, 3))
    aims = centre + rng.uniform(-0.3, 0.3, (n, 3))
    d = aims - origins
    return origins, d / np.linalg.norm(d, axis=1, keepdims=True)


@pytest.mark.parametrize("time", [0.0, 0.5, 1.0])
def test_moving_instanced_quadric_is_interp_of_the_instance_then_the_shape_ctm(device, time):
    """0.8: world_from_shape(t) = Interp(instance start, end)(t) @ S. Hit distances and the
    shading normals (hit_surface) match the analytic ellipsoid at that transform."""
    from luxwarp.accel import interpolate_transform
    from luxwarp.render.shading import build_shading

    desc, diag = _load("WorldBegin\n" + SPIN_SCENE + "WorldEnd\n")
    geometry = build_geometry(desc, diag, build_shape_fn())
    assert not any("motion blur" in m for m in _messages(diag))
    (q,) = geometry.quadrics
    start, end, post, t0, t1 = q.motion
    np.testing.assert_allclose(start, SPIN_I0, atol=1e-6)
    np.testing.assert_allclose(end, SPIN_I1, atol=1e-6)
    np.testing.assert_allclose(post, SPIN_S, atol=1e-6)
    accel = build_scene_accel(geometry, device)
    shading = build_shading(desc, geometry, accel.device_struct(), device, diag)
    m = interpolate_transform(SPIN_I0, SPIN_I1, time) @ SPIN_S
    origins, dirs = _spin_rays(m)
    t_ref, n_ref = _ellipsoid_hits(m, origins, dirs)
    assert np.isfinite(t_ref).sum() >= 12
    hits, ng = _trace_at(accel, device, origins, dirs, time, shading)
    hit = hits["hit"] == 1
    np.testing.assert_array_equal(hit, np.isfinite(t_ref))
    np.testing.assert_allclose(hits["t"][hit], t_ref[hit], rtol=1e-4, atol=1e-4)
    np.testing.assert_allclose(ng[hit], n_ref[hit], atol=2e-3)


def test_composed_decomposition_would_not_match(device):
    """The test above discriminates: interpolating decompose(I0 @ S) and decompose(I1 @ S) (no
    post transform) puts the shape elsewhere at mid-shutter."""
    from luxwarp.accel import KIND_QUADRIC, InstanceInput, QuadricInput, build_accel, interpolate_transform

    desc, diag = _load("WorldBegin\n" + SPIN_SCENE + "WorldEnd\n")
    geometry = build_geometry(desc, diag, build_shape_fn())
    (q,) = geometry.quadrics
    quadrics = QuadricInput(np.array([q.kind], np.int32), np.asarray(q.params, np.float32)[None])
    shortcut = build_accel(device, [], quadrics, [InstanceInput(0, SPIN_I0 @ SPIN_S, KIND_QUADRIC,
                                                                SPIN_I1 @ SPIN_S, 0.0, 1.0)])  # fmt: skip
    exact = build_accel(device, [], quadrics, [InstanceInput(0, SPIN_I0, KIND_QUADRIC, SPIN_I1, 0.0, 1.0,
                                                             post=SPIN_S)])  # fmt: skip
    m = interpolate_transform(SPIN_I0, SPIN_I1, 0.5) @ SPIN_S
    origins, dirs = _spin_rays(m)
    t_ref, _ = _ellipsoid_hits(m, origins, dirs)
    ok = _trace_at(exact, device, origins, dirs, 0.5)
    bad = _trace_at(shortcut, device, origins, dirs, 0.5)
    both = np.isfinite(t_ref) & (ok["hit"] == 1)
    np.testing.assert_allclose(ok["t"][both], t_ref[both], rtol=1e-4, atol=1e-4)
    t_bad = np.where(bad["hit"] == 1, bad["t"], np.inf)
    assert np.nanmax(np.abs(t_bad - t_ref)[np.isfinite(t_ref)]) > 0.05
    np.testing.assert_allclose(interpolate_transform(SPIN_I0 @ SPIN_S, SPIN_I1 @ SPIN_S, 0.0),
                               interpolate_transform(SPIN_I0, SPIN_I1, 0.0) @ SPIN_S, atol=1e-9)


BLUR_SCENE = """TransformBegin
Translate 2 0 0
Rotate 60 0 0 1
CoordinateSystem "blurend"
TransformEnd
ObjectBegin "blurball"
Material "matte" "color Kd" [0.8 0.2 0.2]
Translate 0.3 0 0.8
Rotate 20 0 1 0
Shape "sphere" "float radius" [0.6]
ObjectEnd
AttributeBegin
MotionInstance "blurball" 0 1 "blurend"
AttributeEnd
"""


def _blur_scene(instance_line):
    text = BLUR_SCENE.replace('MotionInstance "blurball" 0 1 "blurend"', instance_line)
    return ('LookAt 0 -7 2.5  0 0 0.8  0 0 1\nCamera "perspective" "float fov" [40] "float shutteropen" [0] '
            '"float shutterclose" [1]\nWorldBegin\n' + LIGHT + FLOOR + text + "WorldEnd\n")


def _red_centroid(img):
    """Image column centroid of the red sphere (X above Z: the grey floor has X ~ Z)."""
    r = np.maximum(img[..., 0] - 1.2 * img[..., 2], 0.0).sum(axis=0)
    return float((r * np.arange(len(r))).sum() / r.sum())


def test_moving_instanced_sphere_blurs_in_a_render(tmp_path, device):
    """Over the shutter the sphere sweeps to the right: the render differs from the start-only
    (ObjectInstance) one, and the sphere's centroid lies between the start-only and end-only ones."""
    kw = dict(width=32, height=16, spp=16, seed=3)
    moving, _, diag = render_text(_blur_scene('MotionInstance "blurball" 0 1 "blurend"'), tmp_path, device, **kw)
    assert not any("motion blur" in m for m in _messages(diag))
    start, _, _ = render_text(_blur_scene('ObjectInstance "blurball"'), tmp_path, device, **kw)
    end, _, _ = render_text(_blur_scene('CoordSysTransform "blurend"\nObjectInstance "blurball"'), tmp_path, device,
                            **kw)  # fmt: skip
    a, b, c = moving["default"], start["default"], end["default"]
    assert np.abs(a - b).max() > 0.05 * b.max()
    cs, cm, ce = _red_centroid(b), _red_centroid(a), _red_centroid(c)
    assert ce > cs + 3.0
    assert cs + 0.25 * (ce - cs) < cm < ce - 0.25 * (ce - cs)


def test_plain_instance_of_quadrics_gives_no_warning(device):
    _, _, diag = _geometry("WorldBegin\n" + BALLS_OBJECT + BALLS_INSTANCES + "WorldEnd\n", device)
    assert _messages(diag) == []
