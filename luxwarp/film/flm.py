"""LuxRender's FLM film file (resume / network film), fact sheet §4.13: gzip
(level 4), little-endian; header, typed parameters, then per light group a
float64 sample count and, per buffer, rows top first of 5 float32 raw sums
(X, Y, Z, alpha, weight). FlmData in, bytes out, and back.
"""

from __future__ import annotations

import gzip
import io
import os
import struct
from dataclasses import dataclass, field

import numpy as np

MAGIC = 0xCEBCD816
VERSION = 0
BUFFER_PER_PIXEL, BUFFER_PER_SCREEN, BUFFER_RAW = 0, 1, 2
PARAM_FLOAT, PARAM_STRING, PARAM_DOUBLE = 0, 1, 2

# Film parameters written in a resume file, in 0.8's order (Appendix B ids)
FILM_PARAM_IDS = list(range(0, 9)) + [64] + list(range(9, 18)) + [62, 63] + list(range(18, 31)) + [61] \
    + list(range(32, 50))
GROUP_PARAM_IDS = [53, 51, 54, 56, 55, 57, 52]
STRING_IDS = frozenset({52, 63})
TONEMAPPER_CODES = ("reinhard", "linear", "contrast", "maxwhite", "autolinear")
CLAMP_CODES = ("lum", "hue", "cut")
# GUI-only imaging controls (bloom, vignetting, aberration, glare, noise reduction): luxwarp
# does not apply them; written with 0.8's defaults where the fact sheet gives them (§4.9),
# else off / neutral, and kept as read when a file is loaded.
GUI_DEFAULTS = {18: 0.0, 19: 0.0, 20: 0.07, 21: 0.25, 22: 0.0, 23: 0.4, 24: 0.0, 25: 0.005,
                26: 0.0, 27: 0.0, 28: 0.03, 29: 0.03, 30: 3.0, 61: 0.5}


class FlmError(ValueError):
    pass


@dataclass
class FlmParam:
    type: int
    id: int
    index: int
    value: object  # float or str


@dataclass
class FlmData:
    xres: int
    yres: int
    buffer_types: list
    counts: np.ndarray  # (groups,) float64
    buffers: np.ndarray  # (groups, buffers, yres, xres, 5) float32 raw sums
    params: list = field(default_factory=list)  # list[FlmParam]

    @property
    def groups(self) -> int:
        return len(self.counts)

    def param(self, pid: int, index: int = 0, default=None):
        for p in self.params:
            if p.id == pid and p.index == index:
                return p.value
        return default


def encode(data: FlmData) -> bytes:
    out = io.BytesIO()
    g, nb = data.groups, len(data.buffer_types)
    out.write(struct.pack("<iiIIII", _signed(MAGIC), VERSION, data.xres, data.yres, g, nb))
    out.write(struct.pack(f"<{nb}i", *data.buffer_types))
    out.write(struct.pack("<I", len(data.params)))
    for p in data.params:
        if p.type == PARAM_STRING:
            raw = str(p.value).encode("utf-8")
            out.write(struct.pack("<iIiI", p.type, len(raw), p.id, p.index) + raw)
        elif p.type == PARAM_DOUBLE:
            out.write(struct.pack("<iIiId", p.type, 8, p.id, p.index, float(p.value)))
        else:
            out.write(struct.pack("<iIiIf", PARAM_FLOAT, 4, p.id, p.index, float(p.value)))
    bufs = np.asarray(data.buffers, dtype="<f4")
    for k in range(g):
        out.write(struct.pack("<d", float(data.counts[k])))
        out.write(np.ascontiguousarray(bufs[k]).tobytes())
    return gzip.compress(out.getvalue(), compresslevel=4)


def decode(blob: bytes) -> FlmData:
    try:
        raw = gzip.decompress(blob)
    except (OSError, EOFError) as exc:
        raise FlmError(f"not a gzip FLM stream: {exc}") from exc
    r = _Reader(raw)
    magic, version = r.unpack("<ii")
    if magic != _signed(MAGIC):
        raise FlmError(f"bad FLM magic number 0x{magic & 0xFFFFFFFF:08X}")
    if version != VERSION:
        raise FlmError(f"unsupported FLM version {version}")
    xres, yres, g, nb = r.unpack("<IIII")
    types = list(r.unpack(f"<{nb}i"))
    (nparams,) = r.unpack("<I")
    params = []
    for _ in range(nparams):
        ptype, size, pid, index = r.unpack("<iIiI")
        if ptype == PARAM_FLOAT:
            (value,) = r.unpack("<f")
        elif ptype == PARAM_DOUBLE:
            (value,) = r.unpack("<d")
        elif ptype == PARAM_STRING:
            value = r.take(size).decode("utf-8", "replace")
        else:
            raise FlmError(f"bad FLM parameter type {ptype}")
        params.append(FlmParam(ptype, pid, index, value))
    counts = np.zeros(g, np.float64)
    buffers = np.zeros((g, nb, yres, xres, 5), np.float32)
    per_group = nb * yres * xres * 5 * 4
    for k in range(g):
        (counts[k],) = r.unpack("<d")
        buffers[k] = np.frombuffer(r.take(per_group), "<f4").reshape(nb, yres, xres, 5)
    return FlmData(xres, yres, types, counts, buffers, params)


def write_flm(path: str, data: FlmData) -> None:
    """Write to `<path>.temp`, then rename (as 0.8 does)."""
    tmp = path + ".temp"
    with open(tmp, "wb") as fh:
        fh.write(encode(data))
    os.replace(tmp, path)


def read_flm(path: str) -> FlmData:
    with open(path, "rb") as fh:
        return decode(fh.read())


def check_compatible(data: FlmData, xres, yres, groups, buffer_types) -> str | None:
    """None if `data` can be added to a film of this shape, else why not."""
    if (data.xres, data.yres) != (xres, yres):
        return f"FLM is {data.xres}x{data.yres}, the film's crop is {xres}x{yres}"
    if data.groups != groups:
        return f"FLM has {data.groups} light groups, the film {groups}"
    if list(data.buffer_types) != list(buffer_types):
        return f"FLM buffer types {data.buffer_types} differ from the film's {list(buffer_types)}"
    return None


def _signed(v: int) -> int:
    return v - (1 << 32) if v >= 1 << 31 else v


class _Reader:
    def __init__(self, raw: bytes):
        self.raw, self.pos = raw, 0

    def take(self, n: int) -> bytes:
        if self.pos + n > len(self.raw):
            raise FlmError("truncated FLM file")
        chunk = self.raw[self.pos:self.pos + n]
        self.pos += n
        return chunk

    def unpack(self, fmt: str):
        return struct.unpack(fmt, self.take(struct.calcsize(fmt)))
