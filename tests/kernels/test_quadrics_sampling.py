"""Quadric areas (device vs host vs summed tessellation) and area sampling:
samples lie on the clipped surface with outward normals, pdf_area = 1/area for
uniform kinds, and the sample centroid matches the surface centroid."""

import math

import numpy as np
import pytest
import warp as wp

from luxwarp.geometry.quadrics_host import (QUADRIC_HYPERBOLOID, quadric_area, quadric_from_shape, quadric_points,
                                            tessellate_quadric)
from luxwarp.lxs.errors import Diagnostics, FileLoc
from luxwarp.lxs.params import Param, ParamSet
from luxwarp.scene.description import Shape


def quadric(type_name, **kw):
    ps = ParamSet()
    for name, value in kw.items():
        kind = "point" if isinstance(value, tuple) else "float"
        ps.add(Param(kind, name, np.atleast_1d(np.asarray(value, float)), FileLoc("t")))
    q = quadric_from_shape(Shape(kind="shape", type=type_name, params=ps, loc=FileLoc("t")), Diagnostics())
    assert q is not None
    return q


CASES = [
    ("sphere", dict(radius=1.3, zmin=-0.4, zmax=1.0, phimax=300.0)),
    ("cylinder", dict(radius=0.7, zmin=-0.2, zmax=1.1, phimax=120.0)),
    ("disk", dict(height=0.3, radius=1.5, innerradius=0.4, phimax=200.0)),
    ("cone", dict(radius=1.0, height=2.0)),
    ("cone", dict(radius=0.5, radius2=1.2, height=0.8, phimax=270.0)),
    ("paraboloid", dict(radius=1.2, zmin=0.1, zmax=2.0)),
    ("hyperboloid", dict(p1=(1.0, -1.0, -1.0), p2=(0.5, 1.0, 1.5), phimax=330.0)),
    ("hyperboloid", dict()),  # default p1 (0,0,0) p2 (1,1,1): a cone through the apex
    ("lenscomponent", dict(radius=1.0, aperture=1.4)),
]
IDS = [f"{k}{i}" for i, (k, _) in enumerate(CASES)]


def tess_area_centroid(qd, nu=400, nv=400):
    pos, tri = tessellate_quadric(qd, nu, nv)
    p = pos.astype(np.float64)[tri]
    cr = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    a = 0.5 * np.linalg.norm(cr, axis=1)
    return a.sum(), (p.mean(axis=1) * a[:, None]).sum(0) / a.sum(), p, cr


def sample(device, qd, n, seed=3):
    from luxwarp.kernels import quadrics as kq

    rng = np.random.default_rng(seed)
    us = rng.random((n, 2)).astype(np.float32)
    out = [wp.zeros(n, dtype=wp.vec3, device=device) for _ in range(3)]
    area = wp.zeros(1, dtype=float, device=device)
    wp.launch(kq.sample_quadrics_batch, dim=n, device=device,
              inputs=[wp.array([qd.kind], dtype=int, device=device),
                      wp.array(qd.params[None, :], dtype=float, device=device), 0,
                      wp.array(us, dtype=wp.vec2, device=device), out[0], out[1], out[2], area])
    return [o.numpy().astype(np.float64) for o in out] + [float(area.numpy()[0])]


def numeric_normal(qd, u, v, h=1e-4):
    """normalize(dp/du x dp/dv) by central differences of the host parameterisation."""
    pu = (quadric_points(qd, u + h, v) - quadric_points(qd, u - h, v)) / (2 * h)
    pv = (quadric_points(qd, u, v + h) - quadric_points(qd, u, v - h)) / (2 * h)
    n = np.cross(pu, pv)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


@pytest.mark.parametrize("kind,p", CASES, ids=IDS)
def test_area_and_sampling(device, kind, p):
    qd = quadric(kind, **p)
    area_t, centroid_t, tp, _ = tess_area_centroid(qd)
    area_h = quadric_area(qd)
    assert area_h == pytest.approx(area_t, rel=2e-3)
    n = 20000
    pts, nrm, uvpdf, area_d = sample(device, qd, n)
    # the device integrates a hyperboloid numerically (Simpson; a two-sheet gap is a kink)
    assert area_d == pytest.approx(area_h, rel=2e-3 if qd.kind == QUADRIC_HYPERBOLOID else 2e-4)
    u, v, pdf = uvpdf.T
    if qd.kind != QUADRIC_HYPERBOLOID:
        np.testing.assert_allclose(pdf, 1.0 / area_h, rtol=1e-4)
    assert np.mean(pdf > 0) > 0.8  # a hyperboloid's two-sheet gap gives pdf 0 (discarded)
    # importance weights: E[w] = area, E[w f] = integral of f over the surface
    w = np.where(pdf > 0, 1.0 / np.maximum(pdf, 1e-30), 0.0)
    assert w.mean() == pytest.approx(area_h, rel=0.02)
    # points are on the surface, at the reported (u, v), inside the clipped range
    assert np.all((u >= -1e-6) & (u <= 1 + 1e-6))
    ok = pdf > 0
    np.testing.assert_allclose(quadric_points(qd, u[ok], v[ok]), pts[ok], atol=2e-4)
    # normals are unit, outward = dp/du x dp/dv
    np.testing.assert_allclose(np.linalg.norm(nrm, axis=1), 1.0, atol=1e-5)
    inner = ok & (v > 0.01) & (v < 0.99) & (np.abs(pts[:, :2]).sum(1) > 1e-2)
    ref = numeric_normal(qd, u[inner], v[inner])
    assert np.mean(np.sum(ref * nrm[inner], axis=1) > 0.999) > 0.995
    # first and second moments of the sample distribution match the surface's
    cen = (pts * w[:, None]).sum(0) / w.sum()
    np.testing.assert_allclose(cen, centroid_t, atol=0.03)
    tri_mid = tp.mean(axis=1)
    a = 0.5 * np.linalg.norm(np.cross(tp[:, 1] - tp[:, 0], tp[:, 2] - tp[:, 0]), axis=1)
    z2_t = (tri_mid[:, 2] ** 2 * a).sum() / a.sum()
    assert (pts[:, 2] ** 2 * w).sum() / w.sum() == pytest.approx(z2_t, abs=0.03)
    # uniform in azimuth: counts per eighth of the sweep (chi-square, 7 dof, p ~ 1e-4 cut)
    if kind != "lenscomponent":
        counts = np.histogram(u, bins=8, range=(0, 1), weights=w / w.mean())[0]
        expect = n / 8
        assert ((counts - expect) ** 2 / expect).sum() < 29.0


def test_full_sphere_area_and_lux_clipped_area():
    assert quadric_area(quadric("sphere", radius=2.0)) == pytest.approx(16 * math.pi)
    # LuxRender's clipped area: phimax * r * (zmax - zmin)
    assert quadric_area(quadric("sphere", radius=2.0, zmin=0.0, phimax=90.0)) == pytest.approx(math.pi / 2 * 2 * 2)
    assert quadric_area(quadric("disk", radius=1.0)) == pytest.approx(math.pi)
    assert quadric_area(quadric("cone", radius=1.0, height=1.0)) == pytest.approx(math.pi * math.sqrt(2))


@pytest.mark.parametrize("kind,p", CASES, ids=IDS)
def test_bounds_contain_surface_tightly(kind, p):
    from luxwarp.geometry.shapes import pack_quadrics, quadric_bounds

    qd = quadric(kind, **p)
    pos, _ = tessellate_quadric(qd, 64, 64)
    lo, hi = quadric_bounds(qd.kind, qd.params)  # the (kind, params) form the BVH uses
    assert np.all(pos >= lo - 1e-5) and np.all(pos <= hi + 1e-5)
    # tight in z (exact range) and within the radius box
    assert pos[:, 2].min() == pytest.approx(lo[2], abs=1e-5) and pos[:, 2].max() == pytest.approx(hi[2], abs=1e-5)
    kinds, params = pack_quadrics([qd, qd])
    assert kinds.tolist() == [qd.kind] * 2 and params.shape == (2, 8) and params.dtype == np.float32


def test_module_compiles_for_cuda(tmp_path):
    """CI has no GPU: compile the quadric kernels to PTX for sm_90 ahead of time, so a
    CUDA-only code-generation error cannot hide behind the cpu runs."""
    if not hasattr(wp, "compile_aot_module"):
        pytest.skip("this Warp has no ahead-of-time compilation")
    from luxwarp.kernels import quadrics as kq

    try:
        out = wp.compile_aot_module(kq, arch=90, module_dir=str(tmp_path), use_ptx=True)
    except RuntimeError as e:
        if "NVRTC" in str(e) or "nvrtc" in str(e):
            pytest.skip(f"no NVRTC here: {e}")
        raise
    ptx = [p for p in out if str(p).endswith(".ptx")]
    assert ptx and "intersect_quadrics_batch" in ptx[0].read_text()


@pytest.mark.parametrize("kind,p", CASES, ids=IDS)
def test_partials_match_the_parameterisation(device, kind, p):
    from luxwarp.kernels import quadrics as kq

    qd = quadric(kind, **p)
    rng = np.random.default_rng(2)
    u = rng.uniform(0.05, 0.95, 64)
    v = rng.uniform(0.1, 0.9, 64) * (qd.params[2] / qd.params[1] if kind == "cone" else 1.0)
    pts = quadric_points(qd, u, v)
    h = 1e-5
    num_u = (quadric_points(qd, u + h, v) - quadric_points(qd, u - h, v)) / (2 * h)
    num_v = (quadric_points(qd, u, v + h) - quadric_points(qd, u, v - h)) / (2 * h)
    if kind == "disk":
        num_u *= qd.params[3] / (2 * math.pi)  # LuxRender's extra phimax/2pi on the disk
    out = [wp.zeros(64, dtype=wp.vec3, device=device) for _ in range(2)]
    wp.launch(kq.quadric_partials_batch, dim=64, device=device,
              inputs=[wp.array([qd.kind], dtype=int, device=device),
                      wp.array(qd.params[None, :], dtype=float, device=device), 0,
                      wp.array(pts.astype(np.float32), dtype=wp.vec3, device=device), out[0], out[1]])
    dpdu, dpdv = (o.numpy().astype(float) for o in out)
    ok = np.linalg.norm(pts[:, :2], axis=1) > 0.05  # away from the axis (paraboloid/cone apex)
    np.testing.assert_allclose(dpdu[ok], num_u[ok], rtol=2e-3, atol=2e-3)
    np.testing.assert_allclose(dpdv[ok], num_v[ok], rtol=2e-3, atol=2e-3)
