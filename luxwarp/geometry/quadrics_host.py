"""Quadric shapes on the host: Shape parameters -> the float32[8] record that
`luxwarp.kernels.quadrics` reads (layout documented there), plus object-space
bounds, clipped surface area and a (u, v)-grid tessellation for the preview.

In: a Shape entity (sphere, disk, cylinder, cone, paraboloid, hyperboloid,
lenscomponent). Out: `Quadric(kind, params)`; parameter rules follow
LuxRender 0.8 (`shapes/*.cpp`, fact sheet §4.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

QUADRIC_SPHERE, QUADRIC_CYLINDER, QUADRIC_DISK, QUADRIC_CONE = 0, 1, 2, 3
QUADRIC_PARABOLOID, QUADRIC_HYPERBOLOID, QUADRIC_LENSCOMPONENT = 4, 5, 6
KIND_NAMES = ("sphere", "cylinder", "disk", "cone", "paraboloid", "hyperboloid", "lenscomponent")
QUADRIC_TYPES = frozenset(KIND_NAMES)


@dataclass
class Quadric:
    kind: int  # QUADRIC_*
    params: np.ndarray  # float32[8], layout in kernels/quadrics.py

    @property
    def name(self) -> str:
        return KIND_NAMES[self.kind]


def _record(*values) -> np.ndarray:
    out = np.zeros(8, np.float32)
    out[: len(values)] = values
    return out


def _phimax(ps) -> float:
    return math.radians(min(max(ps.find_float("phimax", 360.0), 0.0), 360.0))


class _Degenerate(ValueError):
    """A quadric whose parameters leave no surface."""


def _sphere_like(ps, phimax, lens):
    r = ps.find_float("radius", 1.0)
    if r <= 0.0:
        raise _Degenerate("radius must be > 0")
    z0, z1 = ps.find_float("zmin", -r), ps.find_float("zmax", r)
    zmin, zmax = min(max(min(z0, z1), -r), r), min(max(max(z0, z1), -r), r)  # clamped to the sphere
    tmin, tmax = math.acos(zmin / r), math.acos(zmax / r)
    if not lens:
        if zmax <= zmin:
            raise _Degenerate("zmin and zmax leave nothing of the sphere")
        return QUADRIC_SPHERE, (r, zmin, zmax, phimax, tmin, tmax)
    if zmax == zmin:  # only enters (u, v): keep it finite
        tmin, tmax = 0.0, math.pi
    ap = ps.find_float("aperture", 1.0) * 0.5  # `aperture` is a diameter
    return QUADRIC_LENSCOMPONENT, (r, zmin, zmax, phimax, tmin, tmax, min(ap, r))


def _cylinder(ps, phimax):
    r = ps.find_float("radius", 1.0)
    z0, z1 = ps.find_float("zmin", -1.0), ps.find_float("zmax", 1.0)
    if r <= 0.0 or z0 == z1:
        raise _Degenerate("needs radius > 0 and zmin != zmax")
    return QUADRIC_CYLINDER, (r, min(z0, z1), max(z0, z1), phimax)


def _disk(ps, phimax):
    h, r, ri = ps.find_float("height", 0.0), ps.find_float("radius", 1.0), ps.find_float("innerradius", 0.0)
    if r <= 0.0 or not (0.0 <= ri < r):
        raise _Degenerate("needs radius > innerradius >= 0")
    return QUADRIC_DISK, (h, r, ri, phimax)


def _cone(ps, phimax):
    r, r2, height = ps.find_float("radius", 1.0), ps.find_float("radius2", 0.0), ps.find_float("height", 1.0)
    if r2 > r:
        r, r2 = r2, r  # LuxRender swaps so that the radius shrinks upward
    if r <= 0.0 or height <= 0.0:
        raise _Degenerate("needs radius > 0 and height > 0")
    if r2 == r:  # a frustum of zero taper is a cylinder
        return QUADRIC_CYLINDER, (r, 0.0, height, phimax)
    h_apex = height if r2 <= 0.0 else r * height / (r - r2)
    return QUADRIC_CONE, (r, h_apex, height, phimax)


def _paraboloid(ps, phimax):
    r = ps.find_float("radius", 1.0)
    z0, z1 = ps.find_float("zmin", 0.0), ps.find_float("zmax", 1.0)
    zmin, zmax = min(z0, z1), max(z0, z1)
    if r <= 0.0 or zmax <= 0.0 or zmin < 0.0 or zmin == zmax:
        raise _Degenerate("needs radius > 0 and 0 <= zmin < zmax")
    return QUADRIC_PARABOLOID, (r, zmin, zmax, phimax)


def _hyperboloid(ps, phimax):
    p1 = np.asarray(ps.find_point("p1", np.zeros(3)), float)
    p2 = np.asarray(ps.find_point("p2", np.ones(3)), float)  # 0.8 default (1,1,1), fact sheet 8.1 #16
    if p1[2] == p2[2]:
        raise _Degenerate("p1 and p2 at the same height sweep no surface")
    if p1[0] == p1[1] == p2[0] == p2[1] == 0.0:
        raise _Degenerate("p1 and p2 both on the axis sweep no surface")
    if p2[2] == 0.0:
        p1, p2 = p2, p1  # as LuxRender: its fit divides by p2.z (this also flips v)
    return QUADRIC_HYPERBOLOID, (*hyperboloid_coeffs(p1, p2), p1[2], p2[2], phimax, *hyperboloid_reference(p1, p2))


_BUILDERS = {"sphere": lambda ps, ph: _sphere_like(ps, ph, False),
             "lenscomponent": lambda ps, ph: _sphere_like(ps, ph, True),
             "cylinder": _cylinder, "disk": _disk, "cone": _cone, "paraboloid": _paraboloid,
             "hyperboloid": _hyperboloid}


def quadric_from_shape(shape, diagnostics=None) -> Quadric | None:
    """The Quadric for a quadric-type Shape, or None (with an error) when degenerate."""
    build = _BUILDERS.get(shape.type)
    if build is None:
        return None
    try:
        phimax = _phimax(shape.params)
        if phimax <= 0.0:
            raise _Degenerate("phimax must be > 0")
        kind, values = build(shape.params, phimax)
    except _Degenerate as e:
        if diagnostics is not None:
            diagnostics.error(shape.loc, f'Shape "{shape.type}": {e}; shape ignored')
        return None
    return Quadric(kind, _record(*values))


def hyperboloid_coeffs(p1, p2):
    """(a, c) of x^2+y^2 = a z^2 + c for LuxRender's hyperboloid (p2.z != 0).

    LuxRender (as pbrt) fits ah (x^2+y^2) - ch z^2 = 1 through p2 and
    pp = p1 + 2k (p2 - p1), for the first k = 1, 2, ... that gives finite values
    (a pp on the axis gives NaN there and is skipped). When no k works (the
    segment meets the axis: LuxRender loops forever) we fit a z^2 + c through p1
    and p2 themselves, which is exact for a segment through the axis at z = 0.
    """
    r2 = p2[0] ** 2 + p2[1] ** 2
    pp = p1.astype(float).copy()
    for _ in range(16):
        pp = pp + 2.0 * (p2 - p1)
        rp = pp[0] ** 2 + pp[1] ** 2
        det = -rp * p2[2] ** 2 + r2 * pp[2] ** 2
        if rp > 0.0 and abs(det) > 1e-12 * max(rp * p2[2] ** 2, r2 * pp[2] ** 2):
            ah = (pp[2] ** 2 - p2[2] ** 2) / det
            ch = (rp - r2) / det
            if math.isfinite(ah) and math.isfinite(ch) and ah != 0.0:
                return ch / ah, 1.0 / ah
    r1 = p1[0] ** 2 + p1[1] ** 2
    if p1[2] ** 2 == p2[2] ** 2:
        raise _Degenerate("p1 and p2 admit no hyperboloid")
    a = (r2 - r1) / (p2[2] ** 2 - p1[2] ** 2)
    return a, r1 - a * p1[2] ** 2


def hyperboloid_reference(p1, p2):
    """(ref_az, kx, ky): the segment point at v has azimuth ref_az + atan2(v ky, 1 + v kx)."""
    rho1 = math.hypot(p1[0], p1[1])
    if rho1 == 0.0:  # the segment starts on the axis: its azimuth is that of p2 throughout
        return math.atan2(p2[1], p2[0]), 0.0, 0.0
    a1 = math.atan2(p1[1], p1[0])
    dx, dy = p2[0] - p1[0], p2[1] - p1[1]
    c, s = math.cos(a1), math.sin(a1)
    return a1, (c * dx + s * dy) / rho1, (-s * dx + c * dy) / rho1


# -- geometry of a record -------------------------------------------------------

def _hyper_rho2(p, z):
    return p[0] * z * z + p[1]


def _hyper_ref(p, v):
    return p[5] + np.arctan2(v * p[7], 1.0 + v * p[6])


def quadric_bounds(qd, params=None) -> np.ndarray:
    """Object-space box [[xmin, ymin, zmin], [xmax, ymax, zmax]] of a Quadric, or of
    (kind, params) given separately (`lo, hi = quadric_bounds(kind, params)`)."""
    if params is not None:
        qd = Quadric(int(qd), np.asarray(params, np.float32))
    p = qd.params.astype(np.float64)
    k = qd.kind
    if k == QUADRIC_DISK:
        return np.array([[-p[1], -p[1], p[0]], [p[1], p[1], p[0]]])
    if k == QUADRIC_CONE:
        return np.array([[-p[0], -p[0], 0.0], [p[0], p[0], p[2]]])
    if k == QUADRIC_LENSCOMPONENT:
        return np.array([[-p[6], -p[6], -p[0]], [p[6], p[6], p[0]]])
    if k == QUADRIC_HYPERBOLOID:
        zs = [p[2], p[3]] + ([0.0] if min(p[2], p[3]) < 0.0 < max(p[2], p[3]) else [])  # a < 0: waist is a max
        rmax = math.sqrt(max(max(_hyper_rho2(p, z) for z in zs), 0.0))
        return np.array([[-rmax, -rmax, min(p[2], p[3])], [rmax, rmax, max(p[2], p[3])]])
    r = p[0]
    return np.array([[-r, -r, p[1]], [r, r, p[2]]])


def quadric_area(qd, params=None) -> float:
    """Area of the clipped surface (float64; matches kernels.quadrics.quadric_area);
    takes a Quadric or (kind, params)."""
    if params is not None:
        qd = Quadric(int(qd), np.asarray(params, np.float32))
    p = qd.params.astype(np.float64)
    k = qd.kind
    phimax = p[4] if k == QUADRIC_HYPERBOLOID else p[3]
    r = p[0]
    if k in (QUADRIC_SPHERE, QUADRIC_CYLINDER):
        return phimax * r * (p[2] - p[1])
    if k == QUADRIC_DISK:
        return 0.5 * phimax * (p[1] ** 2 - p[2] ** 2)
    if k == QUADRIC_CONE:
        rc = r * (1.0 - p[2] / p[1])
        return 0.5 * phimax * (r + rc) * math.hypot(r - rc, p[2])
    if k == QUADRIC_PARABOLOID:
        kk = p[2] / r**2
        a1, a2 = 1 + 4 * kk * p[1], 1 + 4 * kk * p[2]
        return phimax / (12 * kk**2) * (a2**1.5 - a1**1.5)
    if k == QUADRIC_LENSCOMPONENT:
        zc = math.sqrt(max(r * r - p[6] ** 2, 0.0))
        return 4.0 * math.pi * r * (r - zc)
    z = np.linspace(p[2], p[3], 2001)
    rho2 = _hyper_rho2(p, z)
    g = np.where(rho2 >= 0.0, np.sqrt(np.maximum(rho2 + (p[0] * z) ** 2, 0.0)), 0.0)
    return float(phimax * abs(np.trapezoid(g, z)))


def quadric_points(qd: Quadric, u, v) -> np.ndarray:
    """Surface points at parameters (u, v) (arrays of one shape) -> (..., 3)."""
    p = qd.params.astype(np.float64)
    k = qd.kind
    u, v = np.asarray(u, float), np.asarray(v, float)
    phi = u * (p[4] if k == QUADRIC_HYPERBOLOID else p[3])
    if k in (QUADRIC_SPHERE, QUADRIC_LENSCOMPONENT):
        theta = p[4] + v * (p[5] - p[4])
        rho, z = p[0] * np.sin(theta), p[0] * np.cos(theta)
    elif k == QUADRIC_CYLINDER:
        rho, z = np.full_like(v, p[0]), p[1] + v * (p[2] - p[1])
    elif k == QUADRIC_DISK:
        rho, z = p[2] + (1.0 - v) * (p[1] - p[2]), np.full_like(v, p[0])
    elif k == QUADRIC_CONE:
        z = v * p[1]
        rho = p[0] * (1.0 - z / p[1])
    elif k == QUADRIC_PARABOLOID:
        z = p[1] + v * (p[2] - p[1])
        rho = np.sqrt(np.maximum(z * p[0] ** 2 / p[2], 0.0))
    else:
        z = p[2] + v * (p[3] - p[2])
        rho = np.sqrt(np.maximum(_hyper_rho2(p, z), 0.0))
        phi = phi + _hyper_ref(p, v)  # phi counts from the generating segment's azimuth
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1)


def pack_quadrics(quadrics):
    """(kinds (Q,) int32, params (Q, 8) float32) for the device arrays."""
    kinds = np.array([q.kind for q in quadrics], np.int32)
    params = np.stack([q.params for q in quadrics]).astype(np.float32) if quadrics else np.zeros((0, 8), np.float32)
    return kinds, params


def grid_triangles(nu: int, nv: int) -> np.ndarray:
    """Triangles of an (nu+1) x (nv+1) vertex grid (index i*(nv+1)+j), wound so that
    the normal follows dp/du x dp/dv."""
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a = (i * (nv + 1) + j).ravel()
    b, c, d = a + (nv + 1), a + (nv + 1) + 1, a + 1
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int32)


def tessellate_quadric(qd: Quadric, nu: int = 48, nv: int = 24):
    """(positions (N,3) float32, triangles (M,3) int32) in object space, outward-wound."""
    p = qd.params
    if qd.kind == QUADRIC_LENSCOMPONENT:
        # the two caps inside the aperture (what a ray can hit)
        tc = math.asin(min(p[6] / p[0], 1.0))
        parts = []
        for lo, hi in ((0.0, tc), (math.pi - tc, math.pi)):
            sub = Quadric(QUADRIC_SPHERE, _record(p[0], 0, 0, 2 * math.pi, lo, hi))
            parts.append(tessellate_quadric(sub, nu, max(nv // 2, 2)))
        pos = np.concatenate([parts[0][0], parts[1][0]])
        tri = np.concatenate([parts[0][1], parts[1][1] + len(parts[0][0])])
        return pos, tri
    vmax = p[2] / p[1] if qd.kind == QUADRIC_CONE else 1.0
    u, v = np.meshgrid(np.linspace(0, 1, nu + 1), np.linspace(0, vmax, nv + 1), indexing="ij")
    pos = quadric_points(qd, u.ravel(), v.ravel()).astype(np.float32)
    return pos, grid_triangles(nu, nv)  # wound along dp/du x dp/dv, like the device normal
