"""Image files: float arrays in, PNG (8/16 bit, written here with zlib so the
16-bit and cHRM cases need no extra dependency), TGA (uncompressed) and OpenEXR
(through the OpenEXR package) out, plus small PNG/TGA readers for round trips.

Quantisation is 0.8's (fact sheet §4.6 step 12): PNG floor(255c) or floor(65535c),
TGA floor(256c) clamped to 255. Channel names are LuxRender's: Y, YA, RGB, RGBA.
"""

from __future__ import annotations

import os
import struct
import zlib

import numpy as np

CHANNELS = ("Y", "YA", "RGB", "RGBA")
EXR_COMPRESSION = {"PIZ (lossless)": "PIZ_COMPRESSION", "RLE (lossless)": "RLE_COMPRESSION",
                   "ZIP (lossless)": "ZIP_COMPRESSION", "Pxr24 (lossy)": "PXR24_COMPRESSION",
                   "None": "NO_COMPRESSION"}
ZBUF_NORMALISATIONS = ("None", "Min/Max", "Camera Start/End clip")
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_PNG_COLOUR_TYPE = {"Y": 0, "YA": 4, "RGB": 2, "RGBA": 6}


def quantise_png(c, bits16: bool):
    top = 65535.0 if bits16 else 255.0
    return np.floor(np.clip(np.asarray(c, np.float64) * top, 0.0, top)).astype(np.uint16 if bits16 else np.uint8)


def quantise_tga(c):
    return np.floor(np.clip(np.asarray(c, np.float64) * 256.0, 0.0, 255.0)).astype(np.uint8)


def assemble(rgb, alpha, channels: str, grey_weights):
    """(H, W, n) float planes in channel order: Y from `grey_weights`, alpha appended."""
    rgb = np.asarray(rgb, np.float64)
    planes = [rgb @ np.asarray(grey_weights)] if channels.startswith("Y") else [rgb[..., k] for k in range(3)]
    if channels.endswith("A"):
        planes.append(np.asarray(alpha, np.float64))
    return np.stack(planes, axis=-1)


def _chunk(tag: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)


def write_png(path, planes, bits16=False, chromaticities=None):
    """planes: (H, W, n) floats in [0, 1], n = 1..4 (Y, YA, RGB, RGBA).
    chromaticities: (white, red, green, blue) xy pairs for a cHRM chunk (no gAMA)."""
    planes = np.asarray(planes)
    h, w, n = planes.shape
    colour_type = {1: 0, 2: 4, 3: 2, 4: 6}[n]
    data = quantise_png(planes, bits16)
    if bits16:
        data = data.astype(">u2")
    raw = np.concatenate([np.zeros((h, 1), np.uint8), data.reshape(h, -1).view(np.uint8)], axis=1)
    out = [_PNG_SIGNATURE, _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16 if bits16 else 8,
                                                      colour_type, 0, 0, 0))]
    if chromaticities is not None:
        vals = [int(round(v * 100000)) for xy in chromaticities for v in xy]
        out.append(_chunk(b"cHRM", struct.pack(">8I", *vals)))
    out.append(_chunk(b"IDAT", zlib.compress(raw.tobytes(), 6)))
    out.append(_chunk(b"IEND", b""))
    _write_bytes(path, b"".join(out))


def read_png(path):
    """Minimal reader for non-interlaced 8/16-bit grey/grey-alpha/RGB/RGBA PNGs:
    returns (integer array (H, W, n), chunks dict of raw chunk payloads)."""
    with open(path, "rb") as fh:
        blob = fh.read()
    if blob[:8] != _PNG_SIGNATURE:
        raise ValueError(f"{path}: not a PNG file")
    pos, chunks, idat = 8, {}, []
    while pos < len(blob):
        (length,) = struct.unpack(">I", blob[pos:pos + 4])
        tag = blob[pos + 4:pos + 8]
        payload = blob[pos + 8:pos + 8 + length]
        pos += 12 + length
        if tag == b"IDAT":
            idat.append(payload)
        else:
            chunks[tag.decode()] = payload
    w, h, depth, colour_type, _, _, interlace = struct.unpack(">IIBBBBB", chunks["IHDR"])
    n = {0: 1, 4: 2, 2: 3, 6: 4}[colour_type]
    bpp = n * depth // 8
    raw = np.frombuffer(zlib.decompress(b"".join(idat)), np.uint8).reshape(h, 1 + w * bpp)
    rows = _unfilter(raw, bpp)
    dtype = ">u2" if depth == 16 else np.uint8
    img = rows.view(dtype).reshape(h, w, n).astype(np.uint16 if depth == 16 else np.uint8)
    return img, chunks


def _unfilter(raw, bpp):
    h, stride = raw.shape[0], raw.shape[1] - 1
    out = np.zeros((h, stride), np.uint8)
    prev = np.zeros(stride, np.int32)
    for y in range(h):
        ftype, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        if ftype == 0:
            cur = line
        elif ftype == 2:
            cur = (line + prev) & 0xFF
        else:  # sub / average / Paeth depend on the pixel to the left: per byte
            cur = np.zeros(stride, np.int32)
            for x in range(stride):
                a = cur[x - bpp] if x >= bpp else 0
                b, c = prev[x], (prev[x - bpp] if x >= bpp else 0)
                if ftype == 1:
                    pred = a
                elif ftype == 3:
                    pred = (a + b) // 2
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[x] = (line[x] + pred) & 0xFF
        out[y] = cur
        prev = cur
    return out


def write_tga(path, planes):
    """Uncompressed TGA, top-left origin; planes (H, W, n) n = 1 (grey), 3 or 4 (BGR(A))."""
    planes = np.asarray(planes)
    h, w, n = planes.shape
    if n == 2:
        raise ValueError("TGA has no grey+alpha form")
    data = quantise_tga(planes)
    if n >= 3:
        data = data[..., [2, 1, 0] + ([3] if n == 4 else [])]
    descriptor = 0x20 | (8 if n == 4 else 0)
    header = struct.pack("<BBBHHBHHHHBB", 0, 0, 3 if n == 1 else 2, 0, 0, 0, 0, 0, w, h, 8 * n, descriptor)
    _write_bytes(path, header + np.ascontiguousarray(data).tobytes())


def read_tga(path):
    """Reader for what write_tga writes (uncompressed grey/BGR/BGRA): (H, W, n) uint8, RGB order."""
    with open(path, "rb") as fh:
        blob = fh.read()
    idlen, _, itype, _, _, _, _, _, w, h, depth, desc = struct.unpack("<BBBHHBHHHHBB", blob[:18])
    if itype not in (2, 3):
        raise ValueError(f"{path}: unsupported TGA type {itype}")
    n = depth // 8
    img = np.frombuffer(blob[18 + idlen:18 + idlen + w * h * n], np.uint8).reshape(h, w, n)
    if not desc & 0x20:
        img = img[::-1]
    if n >= 3:
        img = img[..., [2, 1, 0] + ([3] if n == 4 else [])]
    return img


def write_exr(path, planes, channels: str, half: bool, compression: str, data_window, display_size,
              zbuf=None):
    """planes (H, W, n) in channel order; data_window = (x0, y0, x1, y1) inclusive crop
    pixels; display_size = (xres, yres); zbuf (H, W) adds a float "Z" channel."""
    import OpenEXR

    names = {"Y": ["Y"], "YA": ["Y", "A"], "RGB": ["R", "G", "B"], "RGBA": ["R", "G", "B", "A"]}[channels]
    dtype = np.float16 if half else np.float32
    chans = {name: np.ascontiguousarray(planes[..., k].astype(dtype)) for k, name in enumerate(names)}
    if zbuf is not None:
        chans["Z"] = np.ascontiguousarray(np.asarray(zbuf, np.float32))
    x0, y0, x1, y1 = data_window
    header = {"compression": getattr(OpenEXR, EXR_COMPRESSION.get(compression, "PIZ_COMPRESSION")),
              "type": OpenEXR.scanlineimage,
              "dataWindow": (np.array([x0, y0], np.int32), np.array([x1, y1], np.int32)),
              "displayWindow": (np.array([0, 0], np.int32),
                                np.array([display_size[0] - 1, display_size[1] - 1], np.int32))}
    tmp = path + ".temp.exr"
    with OpenEXR.File(header, chans) as f:
        f.write(tmp)
    os.replace(tmp, path)


def read_exr(path):
    """(header dict, {channel name: array}) via the OpenEXR package."""
    import OpenEXR

    with OpenEXR.File(path, separate_channels=True) as f:
        return dict(f.header()), {k: np.array(v.pixels) for k, v in f.channels().items()}


def normalise_zbuf(z, method: str, hither=1e-3, yon=1e30):
    """Depth for output: None (raw), Min/Max over pixels with depth, Camera clip range.
    Pixels without depth stay 0."""
    z = np.asarray(z, np.float64)
    have = z > 0
    if method == "Min/Max" and have.any():
        lo, hi = z[have].min(), z[have].max()
        return np.where(have, (z - lo) / (hi - lo) if hi > lo else 0.0, 0.0)
    if method == "Camera Start/End clip":
        return np.where(have, (z - hither) / (yon - hither), 0.0)
    return z


def _write_bytes(path, data: bytes):
    tmp = path + ".temp"
    with open(tmp, "wb") as fh:
        fh.write(data)
    os.replace(tmp, path)
