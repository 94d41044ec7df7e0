"""A Film's images, in 0.8's pipeline order (fact sheet §4.6): linear EXR
(applyimaging off), tone-mapped EXR, then the LDR PNG and TGA; each named
`<filename>.<ext>`. Depth images for PNG/TGA go to `<filename>_zbuf.<ext>`
(0.8 passes its ZBuf flags to the PNG/TGA writers without the depth data, so
this naming is luxwarp's). Returns the paths written.
"""

from __future__ import annotations

import numpy as np

from . import outputs
from .pipeline import GREY_EXR, GREY_LDR, ColourSpace, imaging, limit


def _channels(film, fmt):
    s = film.settings
    ch = getattr(s, f"write_{fmt}_channels")
    allowed = ("Y", "RGB", "RGBA") if fmt == "tga" else outputs.CHANNELS
    if ch not in allowed:
        if f"write_{fmt}_channels" not in s.reported:  # else the registry has said so
            film._warn(f'write_{fmt}_channels "{ch}" is not one of {", ".join(allowed)}: using "RGB"')
        ch = "RGB"
    return forced_alpha(fmt, ch, s.premultiplyalpha)


def forced_alpha(fmt, ch, premultiplyalpha):
    """premultiplyalpha adds an alpha channel: Y -> YA, RGB -> RGBA; a TGA "Y" stays grey
    (0.8's TGA writer has no grey + alpha form, and 0.8 forces only RGB there)."""
    if premultiplyalpha and ch in (("RGB",) if fmt == "tga" else ("Y", "RGB")):
        return {"Y": "YA", "RGB": "RGBA"}[ch]
    return ch


def _exr(film, rgb, alpha, premultiply):
    s = film.settings
    ch = _channels(film, "exr")
    if ch.endswith("A") and premultiply:
        rgb = rgb * alpha[..., None]
    planes = outputs.assemble(rgb, alpha, ch, GREY_EXR)
    z = None
    if s.write_exr_ZBuf:
        z = outputs.normalise_zbuf(film.depth(), s.write_exr_zbuf_normalizationtype, *film.camera_clip)
    if (s.write_exr_compressiontype not in outputs.EXR_COMPRESSION
            and "write_exr_compressiontype" not in s.reported):
        film._warn(f'write_exr_compressiontype "{s.write_exr_compressiontype}" unknown: using PIZ')
    x0, x1, y0, y1 = film.crop
    path = film.output_base + ".exr"
    outputs.write_exr(path, planes, ch, bool(s.write_exr_halftype), s.write_exr_compressiontype,
                      (x0, y0, x1 - 1, y1 - 1), (film.xres, film.yres), z)
    return path


def _chroma(cs):
    return (tuple(cs.white), tuple(cs.primaries[0]), tuple(cs.primaries[1]), tuple(cs.primaries[2]))


def _ldr_planes(ldr_linear, alpha, ch, gamma):
    """Channels from Limit-ed linear RGB: the gamma power first, then (Y, YA) the
    Rec.709 Y of the gamma-encoded RGB, as 0.8's PNG/TGA writers take Y() of the
    colours they are given (already Limit-ed and raised to 1/gamma)."""
    from .pipeline import apply_gamma

    return outputs.assemble(apply_gamma(ldr_linear, gamma), alpha, ch, GREY_LDR)


def _zbuf_image(film, fmt):
    s = film.settings
    method = getattr(s, f"write_{fmt}_zbuf_normalizationtype")
    z = outputs.normalise_zbuf(film.depth(), method, *film.camera_clip)
    return np.clip(z, 0.0, 1.0)[..., None]


def write_images(film) -> list:
    s = film.settings
    written = []
    xyz, alpha = film.compose()
    average_y = float(xyz[..., 1].mean()) if xyz.size else 0.0
    cs = ColourSpace.from_settings(s)
    straight_ok = not (s.premultiplyalpha or s.write_exr_straightcolors)
    if s.write_exr and not s.write_exr_applyimaging:
        written.append(_exr(film, cs.to_rgb_constrained(xyz), alpha, straight_ok))
    if not ((s.write_exr and s.write_exr_applyimaging) or s.write_png or s.write_tga):
        return written
    rgb = imaging(xyz, s, cs, film.camera_response(), average_y)
    if s.write_exr and s.write_exr_applyimaging:
        written.append(_exr(film, rgb, alpha, straight_ok))
    if not (s.write_png or s.write_tga):
        return written
    ldr = limit(rgb, s.ldr_clamp_method, cs)
    if s.write_tga:
        path = film.output_base + ".tga"
        outputs.write_tga(path, _ldr_planes(ldr, alpha, _channels(film, "tga"), s.gamma))
        written.append(path)
        if s.write_tga_ZBuf:
            outputs.write_tga(film.output_base + "_zbuf.tga", _zbuf_image(film, "tga"))
            written.append(film.output_base + "_zbuf.tga")
    if s.write_png:
        path = film.output_base + ".png"
        outputs.write_png(path, _ldr_planes(ldr, alpha, _channels(film, "png"), s.gamma),
                          bool(s.write_png_16bit), _chroma(cs))
        written.append(path)
        if s.write_png_ZBuf:
            outputs.write_png(film.output_base + "_zbuf.png", _zbuf_image(film, "png"),
                              bool(s.write_png_16bit))
            written.append(film.output_base + "_zbuf.png")
    return written


__all__ = ["write_images", "forced_alpha"]
