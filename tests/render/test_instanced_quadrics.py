"""Quadrics inside ObjectBegin ... ObjectEnd, instanced (luxwarp.render.compile
_instance_quadrics): each instance gets its own world quadric (instance-to-world .
the shape's CTM) with its own shape record (material override, orientation), hit
where the analytic shape lies, rendering like the same shapes written in the world.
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


def test_motion_instance_quadric_warns_once_and_stays_at_the_start(device):
    geometry, accel, diag = _geometry("WorldBegin\n" + MOTION + "WorldEnd\n", device)
    motion = [m for m in _messages(diag) if "motion blur" in m]
    assert len(motion) == 1 and "'ball'" in motion[0] and "quadric" in motion[0]
    assert not any("not instanced" in m for m in _messages(diag))
    assert len(geometry.quadrics) == 3
    # the meshes still move (their instances keep the end transform); the spheres do not
    assert sum(r.motion_end is not None for r in geometry.instances) == 2
    for x in (-1.0, 1.0, 0.0):
        t = trace_one(accel, device, (x, -5.0, 0.5), (0.0, 1.0, 0.0), 0.0, 1e30)
        assert t == pytest.approx(4.5, abs=1e-5)


def test_plain_instance_of_quadrics_gives_no_warning(device):
    _, _, diag = _geometry("WorldBegin\n" + BALLS_OBJECT + BALLS_INSTANCES + "WorldEnd\n", device)
    assert _messages(diag) == []
