"""Quadric intersection on the device against float64 analytic solutions:
hits, clipping (zmin/zmax, phimax, innerradius, aperture), rays from inside,
LuxRender's (u, v) and outward normals."""

import math

import numpy as np
import pytest
import warp as wp

from luxwarp.geometry.quadrics_host import (QUADRIC_LENSCOMPONENT, quadric_from_shape, quadric_points)
from luxwarp.lxs.errors import Diagnostics, FileLoc
from luxwarp.lxs.params import Param, ParamSet
from luxwarp.scene.description import Shape


def make_shape(type_name, **kw):
    ps = ParamSet()
    for name, value in kw.items():
        if isinstance(value, tuple):
            ps.add(Param("point", name, np.asarray(value, float), FileLoc("t")))
        else:
            ps.add(Param("float", name, np.asarray([value], float), FileLoc("t")))
    return Shape(kind="shape", type=type_name, params=ps, loc=FileLoc("t", 1, 1))


def quadric(type_name, **kw):
    d = Diagnostics()
    q = quadric_from_shape(make_shape(type_name, **kw), d)
    assert q is not None, d.items
    return q


def trace(device, qd, o, d, tmin=1e-4, tmax=1e30):
    from luxwarp.kernels import quadrics as kq

    o = np.atleast_2d(np.asarray(o, np.float32))
    d = np.atleast_2d(np.asarray(d, np.float32))
    n = len(o)
    kinds = wp.array([qd.kind], dtype=int, device=device)
    params = wp.array(qd.params[None, :], dtype=float, device=device)
    tuv = wp.zeros(n, dtype=wp.vec3, device=device)
    nrm = wp.zeros(n, dtype=wp.vec3, device=device)
    wp.launch(kq.intersect_quadrics_batch, dim=n, device=device,
              inputs=[kinds, params, wp.zeros(n, dtype=int, device=device), wp.array(o, dtype=wp.vec3, device=device),
                      wp.array(d, dtype=wp.vec3, device=device), tmin, tmax, tuv, nrm])
    return tuv.numpy().astype(np.float64), nrm.numpy().astype(np.float64)


# ---- float64 oracle written from the fact sheet's surface descriptions ------------

def oracle_inside(kind, p, pt):
    """Whether the surface point pt lies in the clipped part (fact sheet §4.1)."""
    phi = math.atan2(pt[1], pt[0]) % (2 * math.pi)
    rho = math.hypot(pt[0], pt[1])
    if kind == "lenscomponent":
        return rho <= p["aperture"] / 2
    if phi > math.radians(p.get("phimax", 360.0)) + 1e-9:
        return False
    z = pt[2]
    if kind == "sphere":
        return p.get("zmin", -p["radius"]) <= z <= p.get("zmax", p["radius"])
    if kind == "cylinder":
        return p["zmin"] <= z <= p["zmax"]
    if kind == "cone":
        return 0.0 <= z <= p["height"]
    if kind == "paraboloid":
        return p["zmin"] <= z <= p["zmax"]
    return True


def oracle_roots(kind, p, o, d):
    """All real ray parameters where the ray meets the unclipped surface, ascending."""
    ox, oy, oz = o
    dx, dy, dz = d
    if kind in ("sphere", "lenscomponent"):
        r = p["radius"]
        A, B, C = d @ d, 2 * o @ d, o @ o - r * r
    elif kind == "cylinder":
        r = p["radius"]
        A, B, C = dx * dx + dy * dy, 2 * (ox * dx + oy * dy), ox * ox + oy * oy - r * r
    elif kind == "cone":
        r, r2, h = p["radius"], p.get("radius2", 0.0), p["height"]
        ha = h if r2 == 0 else r * h / (r - r2)
        k = r / ha  # rho = r - k z   (rho^2 = (r - k z)^2)
        A = dx * dx + dy * dy - k * k * dz * dz
        B = 2 * (ox * dx + oy * dy) + 2 * k * dz * (r - k * oz)
        C = ox * ox + oy * oy - (r - k * oz) ** 2
    elif kind == "paraboloid":
        kk = p["zmax"] / p["radius"] ** 2  # z = kk rho^2
        A = kk * (dx * dx + dy * dy)
        B = kk * 2 * (ox * dx + oy * dy) - dz
        C = kk * (ox * ox + oy * oy) - oz
    if abs(A) < 1e-14:
        return [-C / B]
    disc = B * B - 4 * A * C
    if disc < 0:
        return []
    s = math.sqrt(disc)
    return sorted([(-B - s) / (2 * A), (-B + s) / (2 * A)])


def oracle_hit(kind, p, o, d, tmin=1e-4):
    roots = [t for t in oracle_roots(kind, p, o, d) if t > tmin]
    if kind == "cone":  # the mirrored nappe above the apex is not part of the cone
        roots = [t for t in roots if (o + t * d)[2] <= p["height"] + 1e-12]
    if kind == "lenscomponent":
        roots = roots[:1]
    for t in roots:
        if oracle_inside(kind, p, o + t * d):
            return t
    return None


CASES = [
    ("sphere", dict(radius=1.5)),
    ("sphere", dict(radius=1.0, zmin=-0.3, zmax=0.6, phimax=250.0)),
    ("cylinder", dict(radius=0.8, zmin=-0.5, zmax=1.2, phimax=300.0)),
    ("cone", dict(radius=1.0, height=1.5, phimax=270.0)),
    ("cone", dict(radius=1.2, radius2=0.4, height=1.0)),
    ("paraboloid", dict(radius=1.0, zmin=0.2, zmax=1.5, phimax=200.0)),
    ("lenscomponent", dict(radius=1.0, aperture=1.2)),
]


@pytest.mark.parametrize("kind,p", CASES, ids=[f"{k}{i}" for i, (k, _) in enumerate(CASES)])
def test_random_rays_match_oracle(device, kind, p):
    rng = np.random.default_rng(7)
    n = 1500
    o = rng.uniform(-3, 3, (n, 3))
    o[: n // 4] *= 0.15  # a quarter start inside / near the axis
    target = rng.uniform(-1, 1, (n, 3)) * [1, 1, 1.2] + [0, 0, 0.4]
    d = target - o
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o, d = o.astype(np.float32).astype(float), d.astype(np.float32).astype(float)
    qd = quadric(kind, **p)
    tuv, nrm = trace(device, qd, o, d)
    hits = 0
    mismatches = 0
    for i in range(n):
        want = oracle_hit(kind, p, o[i], d[i])
        got = tuv[i, 0] if tuv[i, 0] >= 0 else None
        if want is None and got is None:
            continue
        if (want is None) != (got is None) or abs(want - got) > 2e-4 * max(1.0, want):
            mismatches += 1  # grazing rays and hits within float32 of a clip edge may differ
            continue
        hits += 1
        pt = o[i] + got * d[i]
        # LuxRender's (u, v) maps back to the hit point through the parameterisation
        back = quadric_points(qd, tuv[i, 1], tuv[i, 2])
        np.testing.assert_allclose(back, pt, atol=2e-3)
        assert 0.0 <= tuv[i, 1] <= 1.0 + 1e-5
    assert hits > n // 10
    assert mismatches <= n // 200, mismatches


def test_sphere_known_hits_and_uv(device):
    qd = quadric("sphere", radius=2.0)
    o = [[0, 0, -5], [0, 0, 0], [0, 0, 5], [5, 0, 0.0]]
    d = [[0, 0, 1], [0, 0, 1], [0, 0, -1], [-1, 0, 0]]
    tuv, nrm = trace(device, qd, o, d)
    np.testing.assert_allclose(tuv[:, 0], [3, 2, 3, 3], rtol=1e-6)
    np.testing.assert_allclose(tuv[0, 2], 0.0, atol=1e-3)  # bottom: v = 0
    np.testing.assert_allclose(tuv[1, 2], 1.0, atol=1e-3)  # top: v = 1
    np.testing.assert_allclose(tuv[3, 1:], [0.0, 0.5], atol=1e-5)  # phi = 0, equator
    np.testing.assert_allclose(nrm, [[0, 0, -1], [0, 0, 1], [0, 0, 1], [1, 0, 0]], atol=1e-5)


def test_sphere_clipping_both_roots(device):
    # zmax cut opens the top: a ray from above passes the hole and hits the inside of the bottom
    qd = quadric("sphere", radius=1.0, zmax=0.5)
    tuv, nrm = trace(device, qd, [[0, 0, 5]], [[0, 0, -1]])
    np.testing.assert_allclose(tuv[0, 0], 6.0, rtol=1e-6)
    np.testing.assert_allclose(nrm[0], [0, 0, -1], atol=1e-6)  # outward, although hit from inside
    # phimax 180: the y < 0 half is gone; a ray along +y from y=-5 hits the far (y>0) side
    qd = quadric("sphere", radius=1.0, phimax=180.0)
    tuv, _ = trace(device, qd, [[0.1, -5, 0]], [[0, 1, 0]])
    np.testing.assert_allclose(tuv[0, 0], 5 + math.sqrt(1 - 0.01), rtol=1e-5)
    np.testing.assert_allclose(tuv[0, 1], math.atan2(math.sqrt(0.99), 0.1) / math.pi, atol=1e-4)


def test_far_ray_precision(device):
    qd = quadric("sphere", radius=1.0)
    tuv, _ = trace(device, qd, [[0.3, 0.2, -1e4]], [[0, 0, 1]])
    want = 1e4 - math.sqrt(1 - 0.13)
    assert abs(tuv[0, 0] - want) < 2e-3  # float32 spacing at 1e4 is ~1e-3


def test_disk(device):
    qd = quadric("disk", height=0.5, radius=2.0, innerradius=0.5, phimax=270.0)
    o = [[1.0, 0.0, 3.0], [0.2, 0.0, 3.0], [1.0, -0.01, 3.0], [-0.01, -1.0, -3.0], [3.0, 0.0, 3.0], [1.0, 0, 0.0]]
    d = [[0, 0, -1]] * 3 + [[0, 0, 1], [0, 0, -1], [1, 0, 0]]
    tuv, nrm = trace(device, qd, o, d)
    np.testing.assert_allclose(tuv[0], [2.5, 0.0, 1 - (1.0 - 0.5) / 1.5], atol=1e-5)
    assert tuv[1, 0] < 0  # inside innerradius
    assert tuv[2, 0] < 0  # phi just below 360 > 270
    u_want = (math.atan2(-1.0, -0.01) + 2 * math.pi) / math.radians(270.0)
    np.testing.assert_allclose(tuv[3, :2], [3.5, u_want], atol=1e-5)  # just inside phi = 270 deg, from below
    assert tuv[4, 0] < 0 and tuv[5, 0] < 0  # beyond the rim; parallel to the plane
    np.testing.assert_allclose(nrm[0], [0, 0, 1])


def test_cylinder_from_inside_and_axis_rays(device):
    qd = quadric("cylinder", radius=1.0, zmin=-1.0, zmax=1.0)
    tuv, nrm = trace(device, qd, [[0, 0, 0], [0.5, 0, -5], [0, 0, 0]], [[1, 0, 0], [0, 0, 1], [0, 0.8, 0.6]])
    np.testing.assert_allclose(tuv[0, 0], 1.0, rtol=1e-6)
    np.testing.assert_allclose(nrm[0], [1, 0, 0], atol=1e-6)
    assert tuv[1, 0] < 0  # along the axis: never meets the side
    np.testing.assert_allclose(tuv[2, 0], 1.25, rtol=1e-5)
    np.testing.assert_allclose(tuv[2, 2], (0.75 + 1) / 2, atol=1e-5)
    # the same ray steeper leaves through the open top (z = 1.33 at the wall)
    tuv, _ = trace(device, qd, [[0, 0, 0]], [[0, 0.6, 0.8]])
    assert tuv[0, 0] < 0


def test_hyperboloid_surface_and_normal(device):
    qd = quadric("hyperboloid", p1=(1.0, -1.0, -1.0), p2=(1.0, 1.0, 1.0))
    # waist at z = 0 with radius 1: this line sweeps x^2+y^2 = 1 + z^2
    np.testing.assert_allclose(qd.params[:2], [1.0, 1.0], atol=1e-6)
    tuv, nrm = trace(device, qd, [[5, 0, 0.5], [0, 0, 0]], [[-1, 0, 0], [0, 1, 0]])
    np.testing.assert_allclose(tuv[0, 0], 5 - math.sqrt(1.25), rtol=1e-5)
    np.testing.assert_allclose(tuv[0, 2], 0.75, atol=1e-5)  # v = (z - p1.z)/(p2.z - p1.z)
    # LuxRender measures phi from the segment point at that height, (1, 0.5, 0.5): the hit at
    # azimuth 0 lies atan2(0.5, 1) short of a full turn
    np.testing.assert_allclose(tuv[0, 1], 1 - math.atan2(0.5, 1.0) / (2 * math.pi), atol=1e-5)
    g = np.array([math.sqrt(1.25), 0, -0.5])
    np.testing.assert_allclose(nrm[0], g / np.linalg.norm(g), atol=1e-5)
    np.testing.assert_allclose(tuv[1, 0], 1.0, rtol=1e-5)
    # p2 below p1: dp/du x dp/dv turns inward
    qd2 = quadric("hyperboloid", p1=(1.0, 1.0, 1.0), p2=(1.0, -1.0, -1.0))
    _, nrm2 = trace(device, qd2, [[5, 0, 0.5]], [[-1, 0, 0]])
    np.testing.assert_allclose(nrm2[0], -nrm[0], atol=1e-5)


def test_lenscomponent_nearest_root_only(device):
    qd = quadric("lenscomponent", radius=1.0, aperture=1.0)
    assert qd.kind == QUADRIC_LENSCOMPONENT
    # near root at rho = 0.9 > aperture/2: LuxRender reports a miss without trying the far root
    tuv, _ = trace(device, qd, [[0.9, 0, -5], [0.2, 0, -5]], [[0, 0, 1], [0, 0, 1]])
    assert tuv[0, 0] < 0
    np.testing.assert_allclose(tuv[1, 0], 5 - math.sqrt(0.96), rtol=1e-6)


def test_hyperboloid_partial_sweep_follows_the_segment(device):
    # a 90 degree sweep starting at the segment: radial rays toward azimuths 0.02 and 0.23
    # turns past the segment hit at u = 0.08 and 0.92; toward half a turn past, the near
    # side is clipped away and the ray goes on to the far side, which is in the sweep
    qd = quadric("hyperboloid", p1=(1.0, -1.0, -1.0), p2=(1.0, 1.0, 1.0), phimax=90.0)
    z = 0.5
    ref = math.atan2(z, 1.0)  # azimuth of the segment point (1, z, z)
    rho = math.sqrt(1 + z * z)
    got = []
    for turn in (0.02, 0.23, 0.5):
        az = ref + turn * 2 * math.pi
        target = np.array([rho * math.cos(az), rho * math.sin(az), z])
        o = target * [3.0, 3.0, 1.0]
        t, _ = trace(device, qd, [o], [(target - o) / np.linalg.norm(target - o)])
        got.append(t[0])
    np.testing.assert_allclose([g[0] for g in got], [2 * rho, 2 * rho, 4 * rho], rtol=1e-5)
    np.testing.assert_allclose([g[1] for g in got], [0.08, 0.92, 0.0], atol=1e-4)


def test_hyperboloid_p2_at_z0_swaps_like_luxrender():
    qd = quadric("hyperboloid", p1=(1.0, 0.0, 1.0), p2=(1.0, 1.0, 0.0))
    np.testing.assert_allclose(qd.params[2:4], [0.0, 1.0])  # z1, z2 after the swap: v runs upward


def test_degenerate_shapes_are_errors():
    d = Diagnostics()
    assert quadric_from_shape(make_shape("disk", radius=1.0, innerradius=2.0), d) is None
    assert quadric_from_shape(make_shape("sphere", radius=-1.0), d) is None
    assert quadric_from_shape(make_shape("hyperboloid", p1=(1.0, 0, 1), p2=(0.0, 1, 1)), d) is None
    assert len(d.errors) == 3 and all(e.loc.line == 1 for e in d.errors)


def test_nearly_axial_ray_in_a_long_cylinder(device):
    # |d_xy| = 1e-4: the wall is met at t = r / 1e-4, which a long cylinder still contains
    qd = quadric("cylinder", radius=1.0, zmin=-1.0, zmax=2.0e4)
    d = np.array([1e-4, 0.0, 1.0])
    d /= np.linalg.norm(d)
    tuv, nrm = trace(device, qd, [[0, 0, 0]], [d])
    assert tuv[0, 0] == pytest.approx(1.0 / d[0], rel=1e-4)
    np.testing.assert_allclose(nrm[0], [1, 0, 0], atol=1e-5)


@pytest.mark.parametrize("kind,p", CASES[:4], ids=[f"{k}{i}" for i, (k, _) in enumerate(CASES[:4])])
def test_unnormalised_directions(device, kind, p):
    # instance transforms hand over object-space rays whose d is not unit length: t scales by 1/|d|
    rng = np.random.default_rng(11)
    o = rng.uniform(-3, 3, (200, 3))
    d = rng.uniform(-0.5, 0.5, (200, 3)) - o
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    qd = quadric(kind, **p)
    t1, _ = trace(device, qd, o, d)
    t2, _ = trace(device, qd, o, d * 3.7, tmin=1e-4 / 3.7)
    hit = t1[:, 0] >= 0
    assert hit.sum() > 20
    assert np.array_equal(hit, t2[:, 0] >= 0)
    np.testing.assert_allclose(t2[hit, 0] * 3.7, t1[hit, 0], rtol=1e-5)
    np.testing.assert_allclose(t2[hit, 1:], t1[hit, 1:], atol=1e-5)
