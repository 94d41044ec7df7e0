"""STL meshes (binary and ASCII) for the undocumented 0.8 `stlmesh` shape.

In: a path. Out: (positions (3M,3) float64, triangles (M,3) int32), three vertices
of its own per triangle as LuxRender 0.8 loads them (`shapes/stlmesh.cpp`: no
welding, so subdivision treats every facet as an open patch). Facet normals are
ignored; the winding gives the front. Raises `StlError` naming the file on damage.
"""

from __future__ import annotations

import os

import numpy as np


class StlError(Exception):
    """An STL file that cannot be used."""


def _binary_triangles(data: bytes):
    if len(data) < 84:
        return None
    n = int(np.frombuffer(data, "<u4", 1, 80)[0])
    if len(data) != 84 + 50 * n:
        return None
    rec = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    return np.frombuffer(data, rec, n, 84)["v"].astype(np.float64)


def _ascii_triangles(path, data: bytes):
    words = data.split()
    idx = [i for i, w in enumerate(words) if w == b"vertex"]
    if not idx or len(idx) % 3:
        raise StlError(f"{path}: corrupt ASCII STL ({len(idx)} vertices, not a multiple of 3)")
    try:
        v = np.array([[float(words[i + 1]), float(words[i + 2]), float(words[i + 3])] for i in idx])
    except (ValueError, IndexError):
        raise StlError(f"{path}: corrupt ASCII STL (bad vertex coordinates)") from None
    return v.reshape(-1, 3, 3)


def read_stl(path):
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise StlError(f"{path}: cannot read STL file ({e.strerror or e})") from None
    tris = _binary_triangles(data)
    if tris is None:
        if not data.lstrip().startswith(b"solid"):
            raise StlError(f"{path}: not an STL file (binary size mismatch, no 'solid' header)")
        tris = _ascii_triangles(path, data)
    if not np.all(np.isfinite(tris)):
        raise StlError(f"{path}: STL coordinates contain NaN or infinity")
    return tris.reshape(-1, 3), np.arange(3 * len(tris), dtype=np.int32).reshape(-1, 3)
