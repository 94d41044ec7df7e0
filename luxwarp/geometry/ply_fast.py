"""A NumPy fast path for the usual PLY layouts (scalar vertex properties, one face
list property), which plyfile parses row by row (about 12 s per million faces).

In: a path. Out: {element name: {property: array}} with a list property as
(padded (M, kmax) array, lengths (M,)), or None whenever the file is anything else
(several list properties, wide list counts with mixed lengths, damage of any
kind): the caller then falls back to plyfile, which also words the errors.
"""

from __future__ import annotations

import numpy as np

_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
          "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
          "float": "f4", "float32": "f4", "double": "f8", "float64": "f8"}


def _header(f):
    if f.readline().strip() != b"ply":
        return None
    fmt, elements = None, []
    for _ in range(100000):
        line = f.readline()
        if not line:
            return None
        w = line.decode("ascii", "replace").split()
        if not w or w[0] in ("comment", "obj_info"):
            continue
        if w[0] == "format":
            fmt = w[1]
        elif w[0] == "element":
            elements.append((w[1], int(w[2]), []))
        elif w[0] == "property":
            if w[1] == "list":
                elements[-1][2].append((w[4], "list", _TYPES[w[2]], _TYPES[w[3]]))
            else:
                elements[-1][2].append((w[2], _TYPES[w[1]], None, None))
        elif w[0] == "end_header":
            return fmt, elements
    return None


def read_fast(path):
    try:
        with open(path, "rb") as f:
            head = _header(f)
            if head is None:
                return None
            fmt, elements = head
            body = f.read()
    except (OSError, KeyError, ValueError, IndexError):
        return None
    if fmt == "ascii":
        return _ascii(body, elements)
    if fmt in ("binary_little_endian", "binary_big_endian"):
        return _binary(body, elements, "<" if fmt == "binary_little_endian" else ">")
    return None


def _binary(body, elements, bo):
    out, offset = {}, 0
    for name, count, props in elements:
        lists = [p for p in props if p[1] == "list"]
        if not lists:
            dt = np.dtype([(p[0], bo + p[1]) for p in props])
            if offset + dt.itemsize * count > len(body):
                return None
            arr = np.frombuffer(body, dt, count, offset)
            offset += dt.itemsize * count
            out[name] = {p[0]: arr[p[0]] for p in props}
            continue
        if len(lists) != 1 or count == 0:
            return None
        got = _list_element(body, offset, count, props, bo)
        if got is None:
            return None
        out[name], offset = got
    return out


def _list_element(body, offset, count, props, bo):
    """An element with one list property, scalars only before it: ({prop: values}, end offset).

    The list comes back as (padded (M, kmax) array, lengths (M,)). Uniform lengths
    (the all-triangle file) are checked with one strided view; otherwise one Python
    pass finds each row's offset (mixed triangles and quads, as LuxBlend writes them)
    and NumPy gathers the values."""
    li = next(i for i, p in enumerate(props) if p[1] == "list")
    if li != len(props) - 1:
        return None  # scalars after the list: leave to plyfile
    ctype, itype = np.dtype(bo + props[li][2]), np.dtype(bo + props[li][3])
    pre = sum(np.dtype(p[1]).itemsize for p in props[:li])
    if offset + pre + ctype.itemsize > len(body):
        return None
    k = int(np.frombuffer(body, ctype, 1, offset + pre)[0])
    row = pre + ctype.itemsize + itype.itemsize * k
    starts = ks = None
    if k > 0 and offset + row * count <= len(body):
        ks = np.ndarray((count,), ctype, body, offset + pre, (row,))  # counts if all rows are alike
        if np.all(ks == k):  # one structured view, no copies
            dt = np.dtype([(p[0], bo + p[1]) for p in props[:li]] + [("_n", ctype), ("_v", itype, (k,))])
            arr = np.frombuffer(body, dt, count, offset)
            values = {p[0]: arr[p[0]] for p in props[:li]}
            values[props[li][0]] = (arr["_v"], np.full(count, k, np.int64))
            return values, offset + row * count
    if starts is None:
        if ctype.itemsize != 1:
            return None  # mixed lengths with wide counts: rare, leave to plyfile
        starts = np.empty(count, np.int64)
        ks = np.empty(count, np.int64)
        pos, isz, end = offset, itype.itemsize, len(body)
        for i in range(count):
            if pos + pre >= end:
                return None
            n = body[pos + pre]
            starts[i] = pos
            ks[i] = n
            pos += pre + 1 + n * isz
        if pos > end:
            return None
        end_offset = pos
    ks = np.asarray(ks, np.int64)
    raw = np.frombuffer(body, np.uint8)

    def gather(first, dt, n):  # n values of dtype dt per row, from byte offsets first (M,)
        idx = first[:, None] + np.arange(n * dt.itemsize)[None, :]
        return raw[np.minimum(idx, len(raw) - 1)].copy().view(dt).reshape(count, n)

    values, at = {}, 0
    for pname, kind, _, _ in props[:li]:
        dt = np.dtype(bo + kind)
        values[pname] = gather(starts + at, dt, 1)[:, 0]
        at += dt.itemsize
    kmax = int(ks.max()) if count else 0
    values[props[li][0]] = (gather(starts + at + ctype.itemsize, itype, kmax), ks)
    return values, end_offset


def _ascii(body, elements):
    lines = body.split(b"\n")
    out, row = {}, 0
    for name, count, props in elements:
        block = lines[row: row + count]
        if len(block) < count:
            return None
        row += count
        try:
            if not any(p[1] == "list" for p in props):
                vals = np.array(b" ".join(block).split(), dtype=np.float64).reshape(count, len(props))
                out[name] = {p[0]: vals[:, i].astype(p[1]) for i, p in enumerate(props)}  # declared type
                continue
            if len(props) != 1 or count == 0:
                return None
            ntok = np.fromiter((len(line.split()) for line in block), np.int64, count)
            if np.any(ntok < 2):
                return None
            flat = np.array(b" ".join(block).split(), dtype=np.float64)
            starts = np.concatenate([[0], np.cumsum(ntok)[:-1]])
            ks = flat[starts].astype(np.int64)
            if np.any(ks != ntok - 1) or np.any(ks <= 0):
                return None
            kmax = int(ks.max())
            idx = np.minimum(starts[:, None] + 1 + np.arange(kmax)[None, :], len(flat) - 1)
            out[name] = {props[0][0]: (flat[idx].astype(np.int64), ks)}
        except (ValueError, IndexError):
            return None
    return out
