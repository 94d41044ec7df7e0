"""LuxRender 0.8's imaging pipeline on numpy arrays: composed film XYZ (H, W, 3)
in, linear/tone-mapped RGB and LDR [0, 1] RGB out (fact sheet §4.6-4.8, §7.6).

Colour-space matrices come from colour-science (normalised primary matrix from
the colorspace_* chromaticities, no chromatic adaptation), cached per (primaries,
white, colour-science version) in the user's cache dir as the CIE table is
(importing colour costs ~1.3 s); tone mappers use 0.8's formulas, with
maxDisplayY = 100 where it appears.
"""

from __future__ import annotations

import warnings

import numpy as np


def colour_module():
    """colour-science, imported quietly (it warns about the absent SciPy)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import colour
    return colour


def normalised_primary_matrix(primaries, white) -> np.ndarray:
    """colour-science's normalised primary matrix (XYZ from linear RGB), read from the
    user's cache when colour-science already computed it for these chromaticities."""
    import hashlib

    from luxwarp.data.colour_cache import cached_table

    key = np.concatenate([np.asarray(primaries, np.float64).ravel(), np.asarray(white, np.float64).ravel()])
    name = "npm_" + hashlib.sha1(key.tobytes()).hexdigest()[:16]
    return cached_table(name, (3, 3), lambda: colour_module().normalised_primary_matrix(primaries, white))


BRADFORD = np.array([[0.8951, 0.2664, -0.1614], [-0.7502, 1.7135, 0.0367], [0.0389, -0.0685, 1.0296]])
# 0.8 uses this tabulated inverse, not the exact one (fact sheet §7.6)
BRADFORD_INV = np.array([[0.9869929, -0.1470543, 0.1599627], [0.4323053, 0.5183603, 0.0492912],
                         [-0.0085287, 0.0400428, 0.9684867]])
MAX_DISPLAY_Y = 100.0
GREY_LDR = np.array([0.212671, 0.715160, 0.072169])  # PNG/TGA grey channels
GREY_EXR = np.array([0.3, 0.59, 0.11])  # EXR "Y" channel


class ColourSpace:
    """Output colour space from xy chromaticities of the primaries and the white."""

    def __init__(self, red, green, blue, white):
        self.primaries = np.array([red, green, blue], dtype=np.float64)
        self.white = np.array(white, dtype=np.float64)
        self.xyz_from_rgb = normalised_primary_matrix(self.primaries, self.white)
        self.rgb_from_xyz = np.linalg.inv(self.xyz_from_rgb)

    @classmethod
    def from_settings(cls, s):
        return cls(s.colorspace_red, s.colorspace_green, s.colorspace_blue, s.colorspace_white)

    def white_xyz(self) -> np.ndarray:
        x, y = self.white
        return np.array([x / y, 1.0, (1.0 - x - y) / y])

    def to_rgb(self, xyz):
        return np.asarray(xyz, dtype=np.float64) @ self.rgb_from_xyz.T

    def to_rgb_constrained(self, xyz):
        return constrain(np.asarray(xyz, dtype=np.float64)[..., 1], self.to_rgb(xyz))

    def luminance(self, rgb):
        return np.asarray(rgb) @ self.xyz_from_rgb[1]


def constrain(lum, rgb):
    """0.8's gamut constraint: desaturate toward grey of equal Y until no channel is < 0."""
    rgb = np.array(rgb, dtype=np.float64, copy=True)
    lum = np.broadcast_to(np.asarray(lum, dtype=np.float64), rgb.shape[:-1])
    m = rgb.min(axis=-1)
    bad = m < 0.0
    black = bad & (lum < 0.0)
    fix = bad & ~black
    if fix.any():
        l, mm = lum[fix][:, None], m[fix][:, None]
        t = l / (l - mm)
        rgb[fix] = np.maximum(0.0, (1.0 - t) * l + t * rgb[fix])
    rgb[black] = 0.0
    return rgb


def limit(rgb, method: str, colour_space: ColourSpace):
    """0.8's LDR clamp (ldr_clamp_method lum / hue / cut) for pixels with a channel > 1."""
    rgb = np.array(rgb, dtype=np.float64, copy=True)
    over = rgb.max(axis=-1) > 1.0
    if not over.any():
        return rgb
    if method == "cut":
        rgb[over] = np.clip(rgb[over], 0.0, 1.0)
        return rgb
    c = rgb[over]
    if method == "hue":
        l = np.full(len(c), 1.0 / 3.0)
    else:
        l = colour_space.luminance(c)
    white = l > 1.0
    mx = c.max(axis=-1)
    t = ((1.0 - l) / np.where(mx - l == 0, 1.0, mx - l))[:, None]
    out = (1.0 - t) * l[:, None] + t * c
    out[white] = 1.0
    rgb[over] = out
    return rgb


def apply_gamma(rgb, gamma: float):
    """Pure power law c^(1/gamma) (no sRGB curve)."""
    g = float(gamma)
    rgb = np.maximum(np.asarray(rgb, dtype=np.float64), 0.0)
    return rgb if g == 0.0 else rgb ** (1.0 / g)


# -- tone mappers: XYZ (H, W, 3) -> scaled XYZ ------------------------------------
def reinhard(xyz, prescale=1.0, postscale=1.0, burn=6.0):
    y = xyz[..., 1]
    n = y.size
    ywa = y[y > 0].sum() / n if n else 0.0
    if ywa == 0.0:
        ywa = 1.0
    yw = prescale * 0.1 * burn
    inv_y2 = 1.0 / (yw * yw) if yw != 0 else 0.0
    s = postscale * prescale * 0.1 / ywa * (1.0 + y * inv_y2) / (1.0 + y)
    return xyz * s[..., None]


def linear_scale(sensitivity=50.0, exposure=1.0, fstop=2.8, gamma=1.0):
    return exposure / (fstop * fstop) * sensitivity / 10.0 * (118.0 / 255.0) ** gamma


def linear(xyz, sensitivity=50.0, exposure=1.0, fstop=2.8, gamma=1.0):
    return xyz * linear_scale(sensitivity, exposure, fstop, gamma)


def contrast(xyz, ywa=1.0):
    y = xyz[..., 1]
    n = y.size
    pos = y[y > 0]
    lbar = np.exp(np.log(pos).sum() / n) if n else 1.0
    s = ((1.219 + ywa**0.4) / (1.219 + lbar**0.4)) ** 2.5 / MAX_DISPLAY_Y
    return xyz * s


def maxwhite(xyz):
    m = xyz[..., 1].max() if xyz.size else 0.0
    return xyz / m if m > 0 else xyz


def autolinear(xyz, gamma=2.2, average_y=None):
    if average_y is None:
        average_y = xyz[..., 1].mean() if xyz.size else 0.0
    if average_y <= 0:
        return xyz
    return xyz * (1.25 / average_y * (118.0 / 255.0) ** gamma)


def tone_map(xyz, s, average_y=None):
    """The film's tonemapkernel with its parameters (s: FilmSettings-like)."""
    kernel = s.tonemapkernel
    if kernel == "linear":
        return linear(xyz, s.linear_sensitivity, s.linear_exposure, s.linear_fstop, s.linear_gamma)
    if kernel == "contrast":
        return contrast(xyz, s.contrast_ywa)
    if kernel == "maxwhite":
        return maxwhite(xyz)
    if kernel == "autolinear":
        return autolinear(xyz, s.gamma, average_y)
    return reinhard(xyz, s.reinhard_prescale, s.reinhard_postscale, s.reinhard_burn)


# -- light groups -------------------------------------------------------------------
def adaptation(from_xyz, to_xyz):
    """0.8's light-group conversion A(f->t) = K^-1 diag(t/f) K (XYZ ratios)."""
    f, t = np.asarray(from_xyz, float), np.asarray(to_xyz, float)
    return BRADFORD_INV @ np.diag(t / f) @ BRADFORD


def blackbody_xyz(temperature: float) -> np.ndarray:
    """XYZ (Y = 1) of a Planck spectrum over 380-720 nm, CIE 1931 2 degree."""
    cmfs = colour_module().MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
    lam = np.arange(380, 721, dtype=np.float64)
    c2 = 1.4388e-2
    lm = lam * 1e-9
    b = lm**-5 / np.expm1(c2 / (lm * temperature))
    xyz = (cmfs[lam] * b[:, None]).sum(axis=0)
    return xyz / xyz[1]


def group_matrix(cs: ColourSpace, scale=1.0, rgb_scale=(1.0, 1.0, 1.0), temperature=0.0):
    """A_g = scale * A(W -> XYZ(rgbScale)) * A(W -> XYZ(BB(T))/Y); identity by default."""
    w = cs.white_xyz()
    m = np.eye(3) * float(scale)
    rgb_scale = np.asarray(rgb_scale, float)
    if not np.allclose(rgb_scale, 1.0):
        m = m @ adaptation(w, cs.xyz_from_rgb @ rgb_scale)
    if temperature > 0:
        m = m @ adaptation(w, blackbody_xyz(temperature))
    return m


def imaging(xyz, s, cs: ColourSpace, crf=None, average_y=None):
    """Steps 3-8: clamp XYZ >= 0, tone map, XYZ -> constrained RGB, camera response.
    Returns tone-mapped linear RGB (the applyimaging EXR values, before Limit)."""
    xyz = np.maximum(np.asarray(xyz, dtype=np.float64), 0.0)
    mapped = tone_map(xyz, s, average_y)
    rgb = cs.to_rgb_constrained(mapped)
    if crf is not None:
        rgb = crf.apply(rgb, cs)
    return rgb


def to_ldr(rgb, s, cs: ColourSpace):
    """Step 11: Limit (ldr_clamp_method), then the gamma power."""
    return apply_gamma(limit(rgb, s.ldr_clamp_method, cs), s.gamma)


__all__ = ["ColourSpace", "constrain", "limit", "apply_gamma", "reinhard", "linear", "contrast",
           "maxwhite", "autolinear", "tone_map", "linear_scale", "group_matrix", "adaptation",
           "imaging", "to_ldr", "GREY_LDR", "GREY_EXR"]
