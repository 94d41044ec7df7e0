"""Mesh-type shapes: trianglemesh/mesh parameters (indices, quads, N, uv), Lux's
count and index errors, the N-disagrees swap, heightfield, nurbs, box/plane,
plymesh through build_shape, world-space shape area."""

import math

import numpy as np
import plyfile
import pytest

from luxwarp.geometry.meshes import TriangleMesh
from luxwarp.geometry.quadrics_host import Quadric
from luxwarp.geometry.shapes import build_shape, shape_area
from luxwarp.lxs.errors import Diagnostics, FileLoc
from luxwarp.lxs.params import Param, ParamSet
from luxwarp.scene.description import Shape

TYPES = {"P": "point", "N": "normal", "indices": "integer", "triindices": "integer", "quadindices": "integer",
         "nu": "integer", "nv": "integer", "uorder": "integer", "vorder": "integer", "nsubdivlevels": "integer",
         "nlevels": "integer", "filename": "string", "smooth": "bool", "displacementmap": "string",
         "dmsharpboundary": "bool", "dmnormalsmooth": "bool", "recenter_mesh": "bool", "p1": "point", "p2": "point"}


def make_shape(type_name, transform=None, **kw):
    ps = ParamSet()
    for line, (name, value) in enumerate(kw.items(), start=2):
        t = TYPES.get(name, "float")
        if t == "string":
            vals = [value]
        elif t == "bool":
            vals = ["true" if value else "false"]
        else:
            vals = np.asarray(value, float).ravel()
        ps.add(Param(t, name, vals, FileLoc("s.lxs", line, 3)))
    sh = Shape(kind="shape", type=type_name, params=ps, loc=FileLoc("s.lxs", 1, 1))
    if transform is not None:
        sh.world_from_object = transform
    return sh


def build(type_name, base_dir=".", **kw):
    d = Diagnostics()
    parts = build_shape(make_shape(type_name, **kw), base_dir, d)
    return parts, d


QUAD_P = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]


def test_trianglemesh_with_quads_uv_and_normals():
    parts, d = build("mesh", P=QUAD_P + [2, 0, 0], triindices=[1, 4, 2], quadindices=[0, 1, 2, 3],
                     uv=[0, 0, 1, 0, 1, 1, 0, 1, 2, 0], N=[0, 0, 1] * 5)
    assert not d.items
    (m,) = parts
    assert isinstance(m, TriangleMesh)
    assert m.indices.tolist() == [[1, 4, 2], [0, 1, 2], [0, 2, 3]]
    assert m.positions.dtype == np.float32 and m.indices.dtype == np.int32
    assert m.uvs.shape == (5, 2) and m.normals.shape == (5, 3)


@pytest.mark.parametrize("type_name", ["trianglemesh", "waldtrianglemesh", "barytrianglemesh", "loopsubdiv"])
def test_variants_accept_indices(type_name):
    parts, d = build(type_name, P=QUAD_P, indices=[0, 1, 2, 0, 2, 3])
    assert not d.errors and parts[0].triangle_count == 2
    assert parts[0].uvs is None and parts[0].normals is None  # no uv: (0.5, 0.5) downstream


def test_bad_counts_and_indices_report_the_param():
    parts, d = build("trianglemesh", P=QUAD_P, indices=[0, 1, 7])
    assert parts == [] and d.errors[0].loc.line == 3 and "vertex 7" in d.errors[0].message
    parts, d = build("trianglemesh", P=QUAD_P, indices=[0, 1])
    assert parts == [] and "multiple of 3" in d.errors[0].message
    parts, d = build("trianglemesh", indices=[0, 1, 2])
    assert parts == [] and "P" in d.errors[0].message
    # wrong N / uv counts are dropped with a warning, as LuxRender does
    parts, d = build("trianglemesh", P=QUAD_P, indices=[0, 1, 2], N=[0, 0, 1], uv=[0, 0, 1])
    assert len(parts) == 1 and parts[0].normals is None and parts[0].uvs is None
    assert len(d.warnings) == 2 and {w.loc.line for w in d.warnings} == {4, 5}


def test_degenerate_triangles_dropped_and_normal_swap():
    parts, _ = build("trianglemesh", P=QUAD_P, indices=[0, 1, 2, 0, 0, 1, 0, 2, 3])
    assert parts[0].indices.tolist() == [[0, 1, 2], [0, 2, 3]]
    # N pointing -z on all corners: LuxRender swaps vertices 1 and 2 so the front follows N
    parts, _ = build("trianglemesh", P=QUAD_P, indices=[0, 1, 2], N=[0, 0, -1] * 4)
    assert parts[0].indices.tolist() == [[0, 2, 1]]
    # mixed signs: no swap
    parts, _ = build("trianglemesh", P=QUAD_P, indices=[0, 1, 2], N=[0, 0, -1, 0, 0, 1, 0, 0, -1, 0, 0, 1])
    assert parts[0].indices.tolist() == [[0, 1, 2]]


def test_heightfield_layout_and_front():
    pz = [0, 1, 2, 3, 4, 5]  # nu = 3, nv = 2
    parts, d = build("heightfield", nu=3, nv=2, Pz=pz)
    (m,) = parts
    np.testing.assert_allclose(m.positions[4], [0.5, 1.0, 4.0])  # i = 1, j = 1: Pz[1 + 1*3]
    np.testing.assert_allclose(m.uvs, m.positions[:, :2])
    assert m.triangle_count == 4
    flat = build("heightfield", nu=3, nv=3, Pz=[0] * 9)[0][0]
    p = flat.positions[flat.indices].astype(float)
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    assert np.all(n[:, 2] > 0)  # fronts face +z
    parts, d = build("heightfield", nu=3, nv=3, Pz=[0] * 8)
    assert parts == [] and d.errors[0].loc.line == 4


def test_nurbs_bilinear_patch_exact():
    corners = np.array([[0, 0, 0], [2, 0, 1], [0, 3, 0.5], [2, 3, -1]], float)  # index u + v*nu
    parts, d = build("nurbs", nu=2, uorder=2, uknots=[0, 0, 1, 1], nv=2, vorder=2, vknots=[0, 0, 1, 1],
                     P=corners)
    assert not d.errors
    (m,) = parts
    u, v = m.uvs[:, 0].astype(float), m.uvs[:, 1].astype(float)
    expect = ((1 - u) * (1 - v))[:, None] * corners[0] + (u * (1 - v))[:, None] * corners[1] \
        + ((1 - u) * v)[:, None] * corners[2] + (u * v)[:, None] * corners[3]
    np.testing.assert_allclose(m.positions, expect, atol=1e-6)
    assert len(m.positions) == 900
    # normals = dP/du x dP/dv, and the triangles wind the same way
    pu = (1 - v)[:, None] * (corners[1] - corners[0]) + v[:, None] * (corners[3] - corners[2])
    pv = (1 - u)[:, None] * (corners[2] - corners[0]) + u[:, None] * (corners[3] - corners[1])
    n = np.cross(pu, pv)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    np.testing.assert_allclose(m.normals, n, atol=1e-5)
    p = m.positions[m.indices].astype(float)
    fn = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    assert np.all(np.einsum("ij,ij->i", fn, m.normals[m.indices[:, 0]]) > 0)


def test_nurbs_rational_quarter_circle():
    # a degree-2 rational arc (weights 1, 1/sqrt2, 1) swept linearly in v: exact quarter cylinder
    w = 1 / math.sqrt(2)
    arc = [(1, 0, 1), (1, 1, w), (0, 1, 1)]
    pw = [c for z in (0.0, 1.0) for (x, y, wt) in arc for c in (x * wt, y * wt, z * wt, wt)]
    parts, d = build("nurbs", nu=3, uorder=3, uknots=[0, 0, 0, 1, 1, 1], nv=2, vorder=2, vknots=[0, 0, 1, 1],
                     Pw=pw)
    assert not d.errors
    r = np.linalg.norm(parts[0].positions[:, :2], axis=1)
    np.testing.assert_allclose(r, 1.0, atol=1e-6)
    parts, d = build("nurbs", nu=3, uorder=3, uknots=[0, 0, 1, 1], nv=2, vorder=2, vknots=[0, 0, 1, 1], Pw=pw)
    assert parts == [] and "uknots" in d.errors[0].message


def test_box_and_plane():
    (box,), _ = build("box", width=2.0, height=4.0, depth=6.0)
    assert box.triangle_count == 12
    assert shape_area([box]) == pytest.approx(2 * (8 + 12 + 24))
    p = box.positions[box.indices].astype(float)
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    assert np.all(np.einsum("ij,ij->i", n, p.mean(axis=1)) > 0)  # outward
    (plane,), d = build("plane", N=[0, 1, 0])
    p = plane.positions[plane.indices].astype(float)
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    assert np.all(n[:, 1] > 0) and np.allclose(p[..., 1], 0)
    assert d.warnings


def test_plymesh_through_build_shape(tmp_path):
    v = np.array([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], dtype=[("x", "f4"), ("y", "f4"), ("z", "f4")])
    f = np.empty(1, dtype=[("vertex_indices", object)])
    f["vertex_indices"] = [np.array([0, 1, 2, 3], "i4")]
    plyfile.PlyData([plyfile.PlyElement.describe(v, "vertex"), plyfile.PlyElement.describe(f, "face")],
                    text=False).write(str(tmp_path / "q.ply"))
    (m,), d = build("plymesh", base_dir=str(tmp_path), filename="q.ply")
    assert m.triangle_count == 2
    np.testing.assert_allclose(m.normals, [[0, 0, 1]] * 4)  # no normals in the file: recomputed
    (m2,), _ = build("plymesh", base_dir=str(tmp_path), filename="q.ply", nsubdivlevels=1)
    assert m2.triangle_count == 8
    parts, d = build("plymesh", base_dir=str(tmp_path), filename="missing.ply")
    assert parts == [] and d.errors[0].loc.line == 2 and "missing.ply" in d.errors[0].message


def test_quadric_part_and_world_area():
    t = np.diag([2.0, 2.0, 2.0, 1.0])
    sh = make_shape("sphere", transform=t, radius=1.0)
    d = Diagnostics()
    parts = build_shape(sh, ".", d)
    assert isinstance(parts[0], Quadric)
    assert shape_area(parts, t) == pytest.approx(16 * math.pi)
    # non-uniform scale: area from a fine tessellation (ellipsoid 1,1,2: 4pi*(1 + 2*asin(e)/e ...)/2)
    t2 = np.diag([1.0, 1.0, 2.0, 1.0])
    e = math.sqrt(1 - 1 / 4)
    prolate = 2 * math.pi * (1 + 2 / e * math.asin(e))
    assert shape_area(parts, t2) == pytest.approx(prolate, rel=1e-3)


def test_unknown_shape_warns():
    parts, d = build("superquadric", radius=1.0)
    assert parts == [] and d.warnings


def test_stlmesh_binary_and_ascii(tmp_path):
    tris = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0], [0, 1, 0]]], np.float32)
    rec = np.zeros(2, dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    rec["v"] = tris
    (tmp_path / "b.stl").write_bytes(b"solid but binary".ljust(80) + np.uint32(2).tobytes() + rec.tobytes())
    text = "solid t\n" + "".join(
        "facet normal 0 0 1\nouter loop\n" + "".join(f"vertex {x} {y} {z}\n" for x, y, z in t)
        + "endloop\nendfacet\n" for t in tris) + "endsolid t\n"
    (tmp_path / "a.stl").write_text(text)
    for name in ("b.stl", "a.stl"):
        (m,), d = build("stlmesh", base_dir=str(tmp_path), filename=name)
        assert len(m.positions) == 6 and m.triangle_count == 2  # LuxRender: no welding
        p = m.positions[m.indices].astype(float)
        np.testing.assert_allclose(p, tris)
    (m,), _ = build("stlmesh", base_dir=str(tmp_path), filename="b.stl", recenter_mesh=True)
    np.testing.assert_allclose(m.positions.min(0) + m.positions.max(0), 0.0)
    (tmp_path / "bad.stl").write_bytes(b"\x00" * 90)
    parts, d = build("stlmesh", base_dir=str(tmp_path), filename="bad.stl")
    assert parts == [] and "bad.stl" in d.errors[0].message


def test_nurbs_parameter_subrange():
    corners = np.array([[0, 0, 0], [2, 0, 0], [0, 3, 0], [2, 3, 0]], float)
    (m,), d = build("nurbs", nu=2, uorder=2, uknots=[0, 0, 1, 1], nv=2, vorder=2, vknots=[0, 0, 1, 1],
                    P=corners, u0=0.25, u1=0.75, v1=0.5)
    np.testing.assert_allclose([m.uvs[:, 0].min(), m.uvs[:, 0].max(), m.uvs[:, 1].max()], [0.25, 0.75, 0.5])
    np.testing.assert_allclose(m.positions.min(0), [0.5, 0, 0], atol=1e-6)
    np.testing.assert_allclose(m.positions.max(0), [1.5, 1.5, 0], atol=1e-6)
