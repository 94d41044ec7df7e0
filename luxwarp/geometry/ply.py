"""PLY meshes (ASCII and binary, either endianness) read with `plyfile`.

In: a path. Out: `PlyData` with float64 positions, int32 triangles (quads
split (q0,q1,q2),(q0,q2,q3) as LuxRender 0.8 does; other polygons skipped),
and normals / uvs when the file has one per vertex. Every failure raises
`PlyError` with a one-line message naming the file.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np


class PlyError(Exception):
    """A PLY file that cannot be used: missing, unreadable, corrupt or truncated."""


@dataclass
class PlyData:
    positions: np.ndarray  # (N, 3) float64
    faces: np.ndarray  # (M, 3) int32 triangles
    normals: np.ndarray | None = None  # (N, 3) float64 when the file has nx ny nz
    uvs: np.ndarray | None = None  # (N, 2) float64 from s t (preferred) or u v
    skipped_faces: int = 0  # faces with fewer than 3 or more than 4 vertices
    quads: int = 0  # number of quads split into two triangles

    @property
    def triangle_count(self) -> int:
        return len(self.faces)


_UV_NAMES = (("s", "t"), ("u", "v"))  # what LuxRender 0.8's plymesh reads, s t first
_FACE_LISTS = ("vertex_indices", "vertex_index")


def _fail(path, why) -> PlyError:
    return PlyError(f"{path}: {why}")


def read_ply(path) -> PlyData:
    """Read a PLY mesh; raises PlyError (never another exception type) on bad input."""
    import plyfile

    path = os.fspath(path)
    if not os.path.isfile(path):
        raise _fail(path, "PLY file not found")
    from .ply_fast import read_fast

    fast = read_fast(path)  # NumPy for the common layouts; None -> plyfile (and its messages)
    if fast is not None:
        return _convert(path, fast)
    try:
        with open(path, "rb") as f:
            ply = plyfile.PlyData.read(f, mmap=False)  # into memory: the file closes here
    except PlyError:
        raise
    except Exception as e:  # plyfile raises several types for header/body damage
        msg = str(e).strip() or type(e).__name__
        if "early end" in msg.lower() or "unexpected end" in msg.lower() or isinstance(e, EOFError):
            msg = f"truncated PLY file ({msg})"
        raise _fail(path, f"cannot read PLY: {msg}") from None
    return _convert(path, {el.name: {p.name: el.data[p.name] for p in el.properties} for el in ply.elements})


def _columns(el, names):
    if not all(n in el for n in names):
        return None
    return np.stack([np.asarray(el[n], dtype=np.float64) for n in names], axis=1)


def _convert(path, elements) -> PlyData:
    """{element: {property: values}} -> PlyData, with LuxRender's rules."""
    vert = elements.get("vertex")
    if vert is None:
        raise _fail(path, 'PLY file has no "vertex" element')
    positions = _columns(vert, ("x", "y", "z"))
    if positions is None:
        raise _fail(path, "PLY vertex element lacks x, y, z properties")
    n = len(positions)
    if not np.all(np.isfinite(positions)):
        raise _fail(path, "PLY vertex positions contain NaN or infinity")
    normals = _columns(vert, ("nx", "ny", "nz"))
    uvs = None
    for names in _UV_NAMES:
        uvs = _columns(vert, names)
        if uvs is not None:
            break

    face = elements.get("face")
    if face is None:
        raise _fail(path, 'PLY file has no "face" element')
    list_name = next((nm for nm in _FACE_LISTS if nm in face), None)
    if list_name is None:
        raise _fail(path, 'PLY face element lacks the "vertex_indices" list property')
    tris, quads, skipped = _split_faces(face[list_name])
    if len(tris) and (tris.min() < 0 or tris.max() >= n):
        bad = int(tris.max()) if tris.max() >= n else int(tris.min())
        raise _fail(path, f"PLY face index {bad} out of range (file has {n} vertices)")
    return PlyData(positions, tris, normals, uvs, skipped_faces=skipped, quads=quads)


def _face_groups(lists):
    """Face index lists -> (lengths (M,), {3: (n3, 3), 4: (n4, 4)} int64 arrays)."""
    if isinstance(lists, tuple):  # (padded (M, kmax), lengths) from the NumPy fast path
        padded, counts = lists
        return counts, {k: padded[counts == k, :k] for k in (3, 4) if np.any(counts == k)}
    arr = np.asarray(lists)
    if arr.dtype != object and arr.ndim == 2:  # every face the same length
        return np.full(len(arr), arr.shape[1]), {arr.shape[1]: arr}
    counts = np.fromiter((len(f) for f in lists), dtype=np.int64, count=len(lists))
    groups = {}
    for k in (3, 4):
        sel = np.nonzero(counts == k)[0]
        if len(sel):
            groups[k] = np.array([np.asarray(lists[i], dtype=np.int64) for i in sel]).reshape(-1, k)
    return counts, groups


def _split_faces(lists):
    """Face index lists -> (M,3) int32 triangles, quad count, skipped count."""
    counts, groups = _face_groups(lists)
    out = []
    order = []  # keep the file's face order: triangles of face i before those of face i+1
    if 3 in groups:
        t = np.asarray(groups[3], dtype=np.int64)
        out.append(t)
        order.append(np.nonzero(counts == 3)[0] * 2)
    nquads = 0
    if 4 in groups:
        q = np.asarray(groups[4], dtype=np.int64)
        nquads = len(q)
        qi = np.nonzero(counts == 4)[0] * 2
        out.append(q[:, [0, 1, 2]])
        order.append(qi)
        out.append(q[:, [0, 2, 3]])
        order.append(qi + 1)
    skipped = int(np.count_nonzero((counts != 3) & (counts != 4)))
    if not out:
        return np.zeros((0, 3), np.int32), nquads, skipped
    tris = np.concatenate(out)
    tris = tris[np.argsort(np.concatenate(order), kind="stable")]
    return tris.astype(np.int32), nquads, skipped


def ply_face_count(path) -> int:
    """Number of faces declared in the header (reads the header only); raises PlyError."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            if f.readline().strip() != b"ply":
                raise _fail(path, "not a PLY file (missing 'ply' magic line)")
            for _ in range(10000):
                line = f.readline()
                if not line:
                    break
                words = line.split()
                if words[:1] == [b"end_header"]:
                    break
                if len(words) == 3 and words[0] == b"element" and words[1] == b"face":
                    return int(words[2])
    except OSError as e:
        raise _fail(path, f"cannot read PLY: {e.strerror or e}") from None
    except ValueError:
        raise _fail(path, "corrupt PLY header (bad face count)") from None
    raise _fail(path, 'PLY header declares no "face" element')
