"""Shape types (luxrender-08-scene.md §4). Fact sheet over wiki: sphere zmax +radius,
hyperboloid p2 (1,1,1) and `phimax` (wiki: `phi`), loopsubdiv = mesh with nsubdivlevels
(alias nlevels) 0, tritype auto. Array sizes (3 per triangle, 2 per uv) are checked by
the geometry code, which knows the other arrays."""

from ..registry_types import make_alias, make_type

NEW = {"lux_1x": True, "note": "a LuxRender 1.x parameter; LuxRender 0.8 ignores it"}
R = {"check": ">=0"}  # a negative radius is meaningless


def _quadric(rows):
    return rows + [("float", "phimax", 360.0)]


SUBDIV = [
    ("string", "subdivscheme", "loop", {"choices": ("loop", "microdisplacement")}),
    ("string", "displacementmap", "", {"note": "name of a float texture"}),
    ("float", "dmscale", 0.1),
    ("float", "dmoffset", 0.0),
    ("bool", "dmnormalsmooth", True),
    ("bool", "dmsharpboundary", False),
    ("bool", "dmnormalsplit", False),
]
EXTRA_1X = [("string", "name", "", NEW), ("bool", "generatetangents", False, NEW)]


def _mesh(tritype):
    return [
        ("point[]", "P", None, {"note": "required"}),
        ("integer[]", "indices", None, {"aliases": ("triindices",)}),
        ("integer[]", "quadindices", None),
        ("normal[]", "N", None),
        ("vector[]", "S", None, {"note": "tangents, ignored by LuxRender 0.8"}),
        ("float[]", "uv", None, {"aliases": ("st",)}),
        ("string", "tritype", tritype, {"choices": ("auto", "bary", "wald")}),
        ("string", "quadtype", "quadrilateral", {"choices": ("quadrilateral",)}),
        ("string", "acceltype", "auto",
         {"choices": ("auto", "bruteforce", "grid", "kdtree", "none", "qbvh")}),
        ("integer", "nsubdivlevels", 0, {"aliases": ("nlevels",), "check": ">=0"}),
    ] + SUBDIV + EXTRA_1X


_trianglemesh = make_type("shape", "trianglemesh", _mesh("auto"))
_mesh_spec = make_type("shape", "mesh", _mesh("auto"))

TYPES = [
    make_type("shape", "sphere", _quadric([
        ("float", "radius", 1.0, R),
        ("float", "zmin", None, {"note": "-radius"}),
        ("float", "zmax", None, {"note": "+radius"})]) + EXTRA_1X),
    make_type("shape", "disk", _quadric([
        ("float", "height", 0.0), ("float", "radius", 1.0, R),
        ("float", "innerradius", 0.0, R)]) + EXTRA_1X),
    make_type("shape", "cylinder", _quadric([
        ("float", "radius", 1.0, R), ("float", "zmin", -1.0), ("float", "zmax", 1.0)]) + EXTRA_1X),
    make_type("shape", "cone", _quadric([
        ("float", "radius", 1.0, R), ("float", "radius2", 0.0, R),
        ("float", "height", 1.0)]) + EXTRA_1X),
    make_type("shape", "paraboloid", _quadric([
        ("float", "radius", 1.0, R), ("float", "zmin", 0.0), ("float", "zmax", 1.0)]) + EXTRA_1X),
    make_type("shape", "hyperboloid", _quadric([
        ("point", "p1", 0.0), ("point", "p2", 1.0),
        ("float", "phi", 360.0, {"unread_by_08": True,
                                 "note": "the 0.8 documentation's name; LuxRender 0.8 reads \"phimax\""}),
    ]) + EXTRA_1X),
    make_type("shape", "torus", _quadric([
        ("float", "majorradius", 1.0, R), ("float", "minorradius", 0.25, R),
        ("float", "thetamin", 0.0), ("float", "thetamax", 360.0)]) + EXTRA_1X),
    make_type("shape", "lenscomponent", _quadric([
        ("float", "radius", 1.0, R),
        ("float", "zmin", None, {"note": "-radius"}),
        ("float", "zmax", None, {"note": "+radius"}),
        ("float", "aperture", 1.0, R)]) + EXTRA_1X),
    _trianglemesh,
    make_alias(_trianglemesh, "waldtrianglemesh"),
    make_type("shape", "barytrianglemesh", _mesh("bary")),
    _mesh_spec,
    make_alias(_mesh_spec, "loopsubdiv"),
    make_type("shape", "heightfield", [
        ("integer", "nu", None, {"note": "required", "check": ">=2"}),
        ("integer", "nv", None, {"note": "required", "check": ">=2"}),
        ("float[]", "Pz", None, {"note": "nu*nv heights, required"})] + EXTRA_1X),
    make_type("shape", "nurbs", [
        ("integer", "nu", None, {"note": "required", "check": ">=1"}),
        ("integer", "nv", None, {"note": "required", "check": ">=1"}),
        ("integer", "uorder", None, {"note": "required", "check": ">=1"}),
        ("integer", "vorder", None, {"note": "required", "check": ">=1"}),
        ("float[]", "uknots", None, {"note": "nu + uorder knots"}),
        ("float[]", "vknots", None, {"note": "nv + vorder knots"}),
        ("float", "u0", None, {"note": "uknots[uorder-1]"}),
        ("float", "v0", None, {"note": "vknots[vorder-1]"}),
        ("float", "u1", None, {"note": "uknots[nu]"}),
        ("float", "v1", None, {"note": "vknots[nv]"}),
        ("point[]", "P", None, {"note": "nu*nv control points (or Pw)"}),
        ("float[]", "Pw", None, {"note": "4*nu*nv rational control points"})] + EXTRA_1X),
    make_type("shape", "plymesh", [
        ("string", "filename", ""), ("bool", "smooth", False),
        ("integer", "nsubdivlevels", 0, {"check": ">=0"})] + SUBDIV + EXTRA_1X),
    make_type("shape", "stlmesh", [
        ("string", "filename", ""),
        ("string", "subdivscheme", "loop", {"choices": ("loop", "microdisplacement")}),
        ("integer", "nsubdivlevels", 0, {"check": ">=0"}),
        ("bool", "recenter_mesh", False)] + EXTRA_1X),
    # not LuxRender shapes: written by the yet-another-tracer and skolz-cg exporters
    make_type("shape", "plane", [("normal", "N", (0.0, 0.0, 1.0), {"aliases": ("n",)})], era="other"),
    make_type("shape", "box", [("float", "width", 1.0), ("float", "height", 1.0),
                               ("float", "depth", 1.0)], era="other"),
]
