"""Loop subdivision: vertex/face counts, convergence of closed meshes toward a smooth
surface, boundary rules (straight boundaries stay straight, sharp boundaries stay
fixed), uv interpolation and displacement through build_shape."""

import numpy as np
import pytest

from luxwarp.geometry.shapes import build_shape
from luxwarp.geometry.subdivision import loop_beta, loop_gamma, loop_subdivide, vertex_normals
from luxwarp.lxs.errors import Diagnostics, FileLoc
from luxwarp.lxs.params import Param, ParamSet
from luxwarp.scene.description import Shape, Texture

TETRA_P = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float)
TETRA_T = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])


def cube():
    p = np.array([[x, y, z] for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)], float)
    quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
    return p, np.array([t for q in quads for t in ([q[0], q[1], q[2]], [q[0], q[2], q[3]])])


def volume(p, t):
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    return np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0


def max_dihedral(p, t):
    """Largest angle between normals of faces sharing an edge."""
    n = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    sides = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    face = np.tile(np.arange(len(t)), 3)
    key = np.sort(sides, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    k, f = key[order], face[order]
    same = np.all(k[1:] == k[:-1], axis=1)
    cosang = np.einsum("ij,ij->i", n[f[1:][same]], n[f[:-1][same]])
    return np.degrees(np.arccos(np.clip(cosang, -1, 1))).max()


def test_counts_tetra():
    p, t, _ = loop_subdivide(TETRA_P, TETRA_T, levels=1)
    assert (len(p), len(t)) == (4 + 6, 16)
    p, t, _ = loop_subdivide(TETRA_P, TETRA_T, levels=2)
    assert (len(p), len(t)) == (34, 64)  # V' = V + E, F' = 4F


def test_first_step_weights():
    p, _, _ = loop_subdivide(TETRA_P, TETRA_T, levels=1, limit=False)
    # valence-3 vertex: (1 - 3*3/16) v + 3/16 * sum(neighbours); tetra neighbours sum to -v
    np.testing.assert_allclose(p[0], (1 - 9 / 16) * TETRA_P[0] + 3 / 16 * (-TETRA_P[0]))
    assert loop_beta(np.array([3, 6]))[1] == pytest.approx(3 / 48)
    # limit mask of a regular (valence 6) vertex: gamma = 1/(6 + 3/(8/16)) = 1/12
    assert loop_gamma(np.array([6]))[0] == pytest.approx(1 / 12)


def test_limit_push_matches_deep_subdivision():
    """LuxRender pushes the final vertices to the limit surface: one step + limit must land
    where many raw steps converge (even vertices keep their indices across levels)."""
    for p0, t0 in ((TETRA_P, TETRA_T), cube()):
        lim, _, _ = loop_subdivide(p0, t0, levels=1)
        deep, _, _ = loop_subdivide(p0, t0, levels=6, limit=False)
        n = len(lim)
        raw, _, _ = loop_subdivide(p0, t0, levels=1, limit=False)
        err_raw = np.abs(raw - deep[:n]).max()
        err_lim = np.abs(lim - deep[:n]).max()
        assert err_lim < 0.02 * err_raw and err_lim < 2e-3


def test_closed_meshes_converge_smoothly():
    for p0, t0 in ((TETRA_P, TETRA_T), cube()):
        vols, angles = [], []
        for lv in range(5):
            p, t, _ = loop_subdivide(p0, t0, levels=lv, limit=False)
            vols.append(volume(p, t))
            angles.append(max_dihedral(p, t))
        steps = np.abs(np.diff(vols))
        assert np.all(np.diff(vols) < 0)  # Loop shrinks convex shapes
        assert np.all(steps[1:] < 0.5 * steps[:-1])  # converging geometrically
        # ... toward a smooth surface: the largest crease angle keeps falling, at least by a
        # third per level from level 2 on (measured: tetra 51, 29, 15 deg; cube 48, 32, 21 deg)
        assert np.all(np.diff(angles) < 0)
        assert np.all(np.array(angles[3:]) < 0.7 * np.array(angles[2:-1]))
        # orientation preserved: outward volume stays positive
        assert vols[-1] > 0


def test_cube_limit_is_symmetric():
    p, t, _ = loop_subdivide(*cube(), levels=3)
    # octahedral symmetry of the cube survives up to the triangulation's diagonals: extents equal
    np.testing.assert_allclose(p.max(axis=0), -p.min(axis=0), atol=1e-12)
    ext = p.max(axis=0)
    assert ext.max() - ext.min() < 0.02


def grid(n=4):
    x, y = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    p = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1).astype(float)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (i * (n + 1) + j).ravel()
    t = np.concatenate([np.stack([a, a + n + 1, a + n + 2], 1), np.stack([a, a + n + 2, a + 1], 1)])
    return p, t


def test_boundary_rules():
    p0, t0 = grid()
    p, t, uv = loop_subdivide(p0, t0, uvs=p0[:, :2] / 4, levels=2)
    assert np.allclose(p[:, 2], 0)  # planar stays planar
    # straight boundary edges stay on their line; boundary vertices move only along it
    p1, _, _ = loop_subdivide(p0, t0, levels=1, limit=False)
    # side x = 0 after one step: 3 non-corner vertices stay (3/4 v + 1/8 + 1/8 along the side),
    # 4 boundary edge midpoints are added, the 2 corners are pulled inward
    assert np.isclose(p1[:, 0], 0).sum() == 7
    assert p[:, 0].min() >= -1e-12 and p[:, 0].max() <= 4 + 1e-12
    # the corner is pulled in (3/4 v + 1/8 neighbours) unless the boundary is sharp
    assert not np.any(np.all(np.isclose(p, [0, 0, 0]), axis=1))
    ps, _, _ = loop_subdivide(p0, t0, levels=2, sharp_boundary=True)
    assert np.any(np.all(np.isclose(ps, [0, 0, 0]), axis=1))
    assert np.isclose(ps[:, 0], 0).sum() == 17  # the whole side stays put, refined twice
    # uv follows the same rule as the (here affine) positions
    np.testing.assert_allclose(uv, p[:, :2] / 4, atol=1e-12)


def test_single_triangle_sharp_keeps_corners():
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    p, _, _ = loop_subdivide(tri, [[0, 1, 2]], levels=1, sharp_boundary=True, limit=False)
    np.testing.assert_allclose(p[:3], tri)
    np.testing.assert_allclose(sorted(map(tuple, p[3:])), sorted([(0.5, 0, 0), (0.5, 0.5, 0), (0, 0.5, 0)]))


def shape_with(type_name, params, textures=None):
    ps = ParamSet()
    for (t, name), vals in params.items():
        ps.add(Param(t, name, vals, FileLoc("s.lxs", 2, 1)))
    sh = Shape(kind="shape", type=type_name, params=ps, loc=FileLoc("s.lxs", 1, 1))
    sh.textures = textures or {}
    return sh


def test_mesh_subdivision_and_displacement():
    p, t = cube()
    base = {("point", "P"): p.ravel(), ("integer", "indices"): t.ravel().astype(float),
            ("integer", "nsubdivlevels"): np.array([2.0])}
    d = Diagnostics()
    (m,) = build_shape(shape_with("mesh", base), ".", d)
    assert m.triangle_count == 12 * 16 and m.normals is not None  # dmnormalsmooth default true
    tex = Texture(kind="texture", type="constant", params=ParamSet(), loc=FileLoc("s.lxs", 1, 1), name="d",
                  tex_class="float")
    tex.params.add(Param("float", "value", np.array([1.0]), FileLoc("s.lxs", 1, 1)))
    disp = dict(base)
    disp[("string", "displacementmap")] = ["d"]
    disp[("float", "dmscale")] = np.array([0.2])
    (md,) = build_shape(shape_with("mesh", disp, {"displacementmap": tex}), ".", d)
    # P <- P - (dmscale * D + dmoffset) n: every vertex moves 0.2 against its normal (inward)
    shift = np.linalg.norm(m.positions - md.positions, axis=1)
    np.testing.assert_allclose(shift, 0.2, atol=1e-5)
    assert volume(md.positions.astype(float), md.indices) < volume(m.positions.astype(float), m.indices)
    assert not d.items
    # a texture we cannot evaluate on the host: warning, no displacement
    img = Texture(kind="texture", type="imagemap", params=ParamSet(), loc=FileLoc("s.lxs", 1, 1), name="d")
    d2 = Diagnostics()
    (mi,) = build_shape(shape_with("mesh", disp, {"displacementmap": img}), ".", d2)
    np.testing.assert_allclose(mi.positions, m.positions)
    assert d2.warnings and "imagemap" in d2.warnings[0].message


def test_vertex_normals_of_cube_point_outward():
    p, t = cube()
    n = vertex_normals(p, t)
    assert np.all(np.einsum("ij,ij->i", n, p) > 0)


def test_runaway_levels_are_capped(monkeypatch):
    import luxwarp.geometry.meshes as meshes

    monkeypatch.setattr(meshes, "MAX_SUBDIV_TRIANGLES", 12 * 16)
    p, t = cube()
    d = Diagnostics()
    (m,) = build_shape(shape_with("mesh", {("point", "P"): p.ravel(), ("integer", "indices"): t.ravel() * 1.0,
                                           ("integer", "nsubdivlevels"): np.array([9.0])}), ".", d)
    assert m.triangle_count == 12 * 16 and "using 2" in d.warnings[0].message


def test_inconsistent_winding_is_not_subdivided():
    p, t = cube()
    t = t.copy()
    t[0] = t[0][[0, 2, 1]]  # one face flipped: its edges run the same way as a neighbour's
    d = Diagnostics()
    (m,) = build_shape(shape_with("mesh", {("point", "P"): p.ravel(), ("integer", "indices"): t.ravel() * 1.0,
                                           ("integer", "nsubdivlevels"): np.array([2.0])}), ".", d)
    assert m.triangle_count == 12 and "winding" in d.warnings[0].message


def test_displacement_needs_a_subdivision_level():
    p, t = cube()
    tex = Texture(kind="texture", type="constant", params=ParamSet(), loc=FileLoc("s.lxs", 1, 1), name="d")
    d = Diagnostics()
    (m,) = build_shape(shape_with("mesh", {("point", "P"): p.ravel(), ("integer", "indices"): t.ravel() * 1.0,
                                           ("string", "displacementmap"): ["d"]}, {"displacementmap": tex}), ".", d)
    np.testing.assert_allclose(m.positions, p)  # LuxRender applies nothing below one level
    assert "nsubdivlevels" in d.warnings[0].message
