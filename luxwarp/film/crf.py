"""Camera response functions (`cameraresponse`): a DoRF-style text file in, a
per-channel irradiance -> brightness mapping applied to tone-mapped RGB out
(fact sheet §4.10). The 50 built-in 0.8 preset tables are not available to
luxwarp; their names give a clear message and no response is applied.
"""

from __future__ import annotations

import os
import re

import numpy as np

# Appendix C of the fact sheet: the names LuxRender 0.8 has built in (tables absent).
PRESETS = frozenset("""
Advantix_100CD Advantix_200CD Advantix_400CD Agfachrome_ctpecisa_200CD Agfachrome_ctprecisa_100CD
Agfachrome_rsx2_050CD Agfachrome_rsx2_100CD Agfachrome_rsx2_200CD Agfacolor_futura_100CD
Agfacolor_futura_200CD Agfacolor_futura_400CD Agfacolor_futuraII_100CD Agfacolor_futuraII_200CD
Agfacolor_futuraII_400CD Agfacolor_hdc_100_plusCD Agfacolor_hdc_200_plusCD Agfacolor_hdc_400_plusCD
Agfacolor_optimaII_100CD Agfacolor_optimaII_200CD Agfacolor_ultra_050_CD Agfacolor_vista_100CD
Agfacolor_vista_200CD Agfacolor_vista_400CD Agfacolor_vista_800CD Agfapan_apx_025CD Agfapan_apx_100CD
Agfapan_apx_400CD Ektachrome_100_plusCD Ektachrome_100CD Ektachrome_320TCD Ektachrome_400XCD
Ektachrome_64CD Ektachrome_64TCD Ektachrome_E100SCD F125CD F250CD F400CD FCICD Gold_100CD Gold_200CD
Kodachrome_200CD Kodachrome_25CD Kodachrome_64CD Max_Zoom_800CD Portra_100TCD Portra_160NCCD
Portra_160VCCD Portra_400NCCD Portra_400VCCD Portra_800CD
""".split())

_CHANNELS = ("Red", "Green", "Blue")
REC709_Y = np.array([0.212671, 0.715160, 0.072169])  # 0.8's RGBColor::Y weights (core/color.h)
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_NUMERIC_LINE = re.compile(r"^[-+0-9.eE,;\s]+$")


class CRFError(ValueError):
    pass


class CameraResponse:
    """Curves (I, B) per channel; monochrome when only Red (or no suffix) is given."""

    def __init__(self, curves: dict, name: str = "", remove_gamma: bool = True):
        if "Red" not in curves:
            raise CRFError("camera response file has no Red (or unsuffixed) curve")
        self.name = name
        self.colour = all(c in curves for c in _CHANNELS)
        self.curves = {c: (np.asarray(i, float), np.asarray(b, float)) for c, (i, b) in curves.items()}
        self.gamma = 1.0
        if remove_gamma:
            self._remove_gamma()

    # -- reading ------------------------------------------------------------------
    @classmethod
    def from_file(cls, path: str, remove_gamma: bool = True) -> "CameraResponse":
        with open(path, encoding="latin-1") as fh:
            return cls(parse_dorf(fh.read()), os.path.basename(path), remove_gamma)

    def _eval(self, channel, x):
        i, b = self.curves[channel if channel in self.curves else "Red"]
        return np.interp(x, i, b)  # piecewise linear, clamped to the end values

    def _remove_gamma(self):
        """Fit B ~ I^g to the mapped grey, then B <- B^(1/g), as 0.8's EstimateGamma: grey =
        Rec.709 Y of the mapped (I, I, I) at every distinct I (RGBColor::Y, whatever the
        film's colour space), Gauss-Newton from g = 1, points with I < 1e-12 left out,
        stopping when the squared residual sum changes by < 1e-6 or the step is < 1e-9
        (at most 100 steps), the result rounded to float32."""
        xs = np.unique(np.concatenate([i for i, _ in self.curves.values()]))
        if self.colour:
            y = np.stack([self._eval(c, xs) for c in _CHANNELS], axis=-1) @ REC709_Y
        else:
            y = self._eval("Red", xs)
        keep = xs >= 1e-12
        x, y = xs[keep], y[keep]
        lx = np.log(x)
        g, last_ssr = 1.0, 1e30
        for _ in range(100):
            xg = np.exp(g * lx)
            r = y - xg
            ssr = float((r * r).sum())
            if abs(ssr - last_ssr) < 1e-6:
                break
            j = lx * xg
            jtj = float((j * j).sum())
            if jtj == 0.0:
                break
            delta = float((j * r).sum()) / jtj
            if abs(delta) < 1e-9:
                break
            g += delta
            last_ssr = ssr
        g = float(np.float32(g))
        if np.isfinite(g) and g > 0:
            self.gamma = g
            self.curves = {c: (i, np.maximum(b, 0.0) ** (1.0 / g)) for c, (i, b) in self.curves.items()}

    # -- applying -----------------------------------------------------------------
    def apply(self, rgb, colour_space=None):
        """Per channel I -> B; monochrome: every channel = f(Rec.709 Y(rgb)) (0.8's
        RGBColor::Y; `colour_space` is accepted for the callers but, as in 0.8, not used)."""
        rgb = np.asarray(rgb, dtype=np.float64)
        if self.colour:
            return np.stack([self._eval(c, rgb[..., k]) for k, c in enumerate(_CHANNELS)], axis=-1)
        v = self._eval("Red", rgb @ REC709_Y)
        return np.repeat(v[..., None], 3, axis=-1)


def parse_dorf(text: str) -> dict:
    """Blocks `NAME[Red|Green|Blue]`, a `graph...` line, `I = v, ...`, `B = v, ...`."""
    curves, base, current, key, values = {}, None, None, None, {}
    lines = text.splitlines()

    def finish():
        if current is None:
            return
        i, b = values.get("I", []), values.get("B", [])
        if len(i) != len(b) or not i:
            raise CRFError(f"curve {current!r}: I has {len(i)} values and B {len(b)}")
        curves[channel_of(current)] = (i, b)

    def channel_of(name):
        for c in _CHANNELS:
            if name.endswith(c):
                return c
        return "Red"  # no suffix: monochrome

    for raw in lines:
        line = raw.strip()
        if not line:
            continue
        m = re.match(r"^([IB])\s*=(.*)$", line)
        if m and current is not None:
            key = m.group(1)
            values[key] = [float(v) for v in _NUMBER.findall(m.group(2))]
        elif line.lower().startswith("graph"):
            key = None
        elif key is not None and _NUMERIC_LINE.match(line):
            values[key].extend(float(v) for v in _NUMBER.findall(line))
        else:
            finish()
            current, key, values = line, None, {}
            stem = line
            for c in _CHANNELS:
                if stem.endswith(c):
                    stem = stem[: -len(c)]
            if base is None:
                base = stem
            elif stem != base:
                raise CRFError(f"camera response blocks differ in name: {base!r} and {stem!r}")
    finish()
    return curves


def load_camera_response(name: str, base_dir: str, diagnostics=None, loc=None):
    """The film's `cameraresponse` value -> CameraResponse or None (with a message)."""
    if not name:
        return None
    path = name if os.path.isabs(name) else os.path.join(base_dir, name)
    if os.path.isfile(path):
        try:
            return CameraResponse.from_file(path)
        except (CRFError, OSError, ValueError) as exc:
            if diagnostics is not None:
                diagnostics.warning(loc, f'cameraresponse "{name}": {exc}; no camera response applied')
            return None
    if diagnostics is not None:
        if name in PRESETS:
            diagnostics.warning(loc, f'cameraresponse "{name}" is a LuxRender 0.8 built-in preset whose '
                                "table luxwarp does not have; give a DoRF-format curve file instead. "
                                "No camera response applied")
        else:
            diagnostics.warning(loc, f'cameraresponse file "{name}" not found (looked for {path}); '
                                "no camera response applied")
    return None
