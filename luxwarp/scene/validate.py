"""Checks that need a whole built description: mesh index ranges and counts,
referenced PLY files (missing, corrupt, truncated), referenced asset files.
(Film resolution and value counts are the registry's checks.)

In: a `SceneDescription` and the `Diagnostics`; out: errors and warnings with
the location of the offending statement or parameter, plus `triangle_count`
for `--check`'s summary (cached per PLY file, so files are read once).
"""

from __future__ import annotations

import os

import numpy as np

from .assets import resolve_asset  # noqa: F401  (re-exported: older callers import it from here)

_PLY_TRIANGLES = {}  # (realpath, mtime, size) -> triangle count


# (category, parameter) of the string parameters that name an input file
ASSET_PARAMS = {("texture", "filename"), ("light", "mapname"), ("light", "iesname"),
                ("arealight", "iesname")}


def validate_description(desc, diagnostics) -> None:
    for shape in _all_shapes(desc):
        check = _SHAPE_CHECKS.get(shape.type)
        if check is not None:
            check(shape, desc, diagnostics)
    for entity in _asset_users(desc):
        _check_assets(entity, desc.base_dir, diagnostics)


def _asset_users(desc):
    yield from desc.textures
    yield from desc.lights
    seen = set()
    for shape in desc.shapes:
        if shape.area_light is not None and id(shape.area_light.params) not in seen:
            seen.add(id(shape.area_light.params))
            yield shape.area_light


def _check_assets(entity, base_dir, diagnostics) -> None:
    for p in entity.params:
        if p.type == "string" and (entity.kind, p.name) in ASSET_PARAMS and p.values and p.values[0]:
            if resolve_asset(base_dir, p.values[0]) is None:
                diagnostics.error(p.loc, f'{entity.kind} "{entity.type}": file "{p.values[0]}" not found '
                                         f"(looked in {os.path.join(base_dir, p.values[0])})")


def _all_shapes(desc):
    yield from desc.shapes
    for obj in desc.objects.values():
        yield from obj.shapes
    yield from (p for p in desc.portals if p not in desc.shapes)


# -- meshes ---------------------------------------------------------------------------
def _check_indices(shape, param_name, group, nverts, diagnostics):
    p = shape.params.params.get(("integer", param_name))
    if p is None:
        return None
    idx = np.asarray(p.values)
    if len(idx) % group:
        diagnostics.error(p.loc, f'{shape.type}: "integer {param_name}" has {len(idx)} values, '
                                 f"not a multiple of {group}")
    if nverts is not None and len(idx):
        lo, hi = idx.min(), idx.max()
        if lo < 0 or hi >= nverts:
            bad = int(lo if lo < 0 else hi)
            diagnostics.error(p.loc, f'{shape.type}: vertex index {bad} in "{param_name}" is out of range '
                                     f"(the mesh has {nverts} vertices)")
    return len(idx) // group


def _vertex_count(shape, diagnostics):
    p = shape.params.params.get(("point", "P"))
    if p is None:
        diagnostics.error(shape.loc, f'{shape.type}: missing vertex positions "point P"')
        return None
    # wrong counts are errors (issue 2); LuxRender 0.8 logged them and dropped N / uv.
    # (A "point P" count that is no multiple of 3 is the registry's error: not repeated here.)
    nverts = len(p.values) // 3
    normals = shape.params.params.get(("normal", "N"))
    if normals is not None and len(normals.values) != 3 * nverts:
        diagnostics.error(normals.loc, f'{shape.type}: "normal N" has {len(normals.values)} numbers for '
                                       f"{nverts} vertices (expected {3 * nverts})")
    for uv_name in ("uv", "st"):
        uv = shape.params.params.get(("float", uv_name))
        if uv is not None and len(uv.values) != 2 * nverts:
            diagnostics.error(uv.loc, f'{shape.type}: "float {uv_name}" has {len(uv.values)} values for '
                                      f"{nverts} vertices (expected {2 * nverts})")
    return nverts


def _check_trianglemesh(shape, desc, diagnostics):
    nverts = _vertex_count(shape, diagnostics)
    if ("integer", "indices") not in shape.params.params and shape.type == "trianglemesh":
        diagnostics.error(shape.loc, 'trianglemesh: missing vertex indices "integer indices"')
    _check_indices(shape, "indices", 3, nverts, diagnostics)


def _check_mesh(shape, desc, diagnostics):
    nverts = _vertex_count(shape, diagnostics)
    tris = _check_indices(shape, "triindices", 3, nverts, diagnostics)
    quads = _check_indices(shape, "quadindices", 4, nverts, diagnostics)
    if tris is None and quads is None:
        diagnostics.error(shape.loc, 'mesh: needs "integer triindices" or "integer quadindices"')


def _check_loopsubdiv(shape, desc, diagnostics):
    nverts = _vertex_count(shape, diagnostics)
    _check_indices(shape, "indices", 3, nverts, diagnostics)


def _check_plymesh(shape, desc, diagnostics):
    p = shape.params.params.get(("string", "filename"))
    if p is None:
        diagnostics.error(shape.loc, 'plymesh: missing "string filename"')
        return
    name = p.values[0]
    path = resolve_asset(desc.base_dir, name)
    if path is None:
        diagnostics.error(p.loc, f'plymesh: PLY file "{name}" not found '
                                 f"(looked in {os.path.join(desc.base_dir, name)})")
        return
    try:
        ply_triangles(path)
    except ImportError:  # the PLY reader is not installed yet: existence is all we can check
        return
    except Exception as exc:  # PlyError (a bad file), or anything plyfile raises on garbage
        message = str(exc) or type(exc).__name__
        diagnostics.error(p.loc, f'plymesh: cannot use "{name}": {message}')


def _check_by_geometry(shape, desc, diagnostics):
    """nurbs: its rules live in luxwarp.geometry (a small, fixed-size tessellation), so run
    the builder into a scratch collector and keep the errors (its warnings come again when
    the shape is built for rendering)."""
    import warnings

    from ..geometry.shapes import build_shape
    from ..lxs.errors import Diagnostics

    scratch = Diagnostics()
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")  # NumPy noise from degenerate input is no diagnostic
            build_shape(shape, desc.base_dir, scratch)
    except ImportError:  # geometry not installed: nothing more to check here
        return
    except Exception as exc:  # noqa: BLE001 - a geometry bug must not become a traceback here
        diagnostics.error(shape.loc, f'Shape "{shape.type}" cannot be built: {type(exc).__name__}: {exc}')
        return
    for d in scratch.errors:
        diagnostics.add(d)


def _check_heightfield(shape, desc, diagnostics):
    """luxwarp.geometry.heightfield's rules (same messages), without tessellating: a field of
    millions of heights would cost GBs here and is built once, for rendering."""
    params = shape.params.params
    nu, nv, pz = params.get(("integer", "nu")), params.get(("integer", "nv")), params.get(("float", "Pz"))
    if nu is None or nv is None or pz is None or len(nu.values) != 1 or len(nv.values) != 1:
        diagnostics.error(shape.loc, 'Shape "heightfield" needs "integer nu", "integer nv" and "float Pz"; '
                                     "shape ignored")
        return
    n_u, n_v = int(nu.values[0]), int(nv.values[0])
    if n_u < 2 or n_v < 2:
        return  # the registry's error ("integer nu" ... must be >= 2)
    if len(pz.values) != n_u * n_v:
        diagnostics.error(pz.loc, f'"float Pz" has {len(pz.values)} values, nu*nv = {n_u * n_v}; shape ignored')


def _check_stlmesh(shape, desc, diagnostics):
    """The STL file is read (not welded or subdivided) as luxwarp.geometry will read it."""
    p = shape.params.params.get(("string", "filename"))
    if p is None or not p.values[0]:
        diagnostics.error(shape.loc, 'Shape "stlmesh" needs "string filename"; shape ignored')
        return
    try:
        from ..geometry.stl import StlError, read_stl
    except ImportError:
        return
    name = p.values[0]
    try:
        read_stl(name if os.path.isabs(name) else os.path.join(desc.base_dir, name))
    except StlError as exc:
        diagnostics.error(p.loc, f"{exc}; shape ignored")


_SHAPE_CHECKS = {"trianglemesh": _check_trianglemesh, "mesh": _check_mesh,
                 "loopsubdiv": _check_loopsubdiv, "plymesh": _check_plymesh,
                 "heightfield": _check_heightfield, "nurbs": _check_by_geometry,
                 "stlmesh": _check_stlmesh}


def ply_triangles(path: str) -> int:
    """Triangles of a PLY file (after quad splitting); reads it once per version."""
    from ..geometry.ply import read_ply

    st = os.stat(path)
    key = (os.path.realpath(path), st.st_mtime_ns, st.st_size)
    if key not in _PLY_TRIANGLES:
        _PLY_TRIANGLES[key] = int(len(read_ply(path).faces))
    return _PLY_TRIANGLES[key]


def triangle_count(shape, base_dir: str) -> int:
    """Triangles a shape contributes, from its parameters (PLY: its faces); 0 for quadrics and
    for shapes tessellated when rendered (heightfield, nurbs, torus, stlmesh)."""
    params = shape.params.params
    if shape.type in ("trianglemesh", "loopsubdiv"):
        p = params.get(("integer", "indices"))
        return len(p.values) // 3 if p is not None else 0
    if shape.type == "mesh":
        tri, quad = params.get(("integer", "triindices")), params.get(("integer", "quadindices"))
        return (len(tri.values) // 3 if tri else 0) + 2 * (len(quad.values) // 4 if quad else 0)
    if shape.type == "box":
        return 12
    if shape.type == "plane":
        return 2
    if shape.type == "plymesh":
        p = params.get(("string", "filename"))
        path = resolve_asset(base_dir, p.values[0]) if p is not None else None
        try:
            return ply_triangles(path) if path else 0
        except Exception:  # noqa: BLE001 - already reported by validate_description
            return 0
    return 0
