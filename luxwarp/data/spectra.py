"""Host-side spectral curves (NumPy): Smits RGB -> spectrum, CIE 1931 CMFs,
blackbody, luminance, and `SpdTable`, the list of tabulated spectra the kernels
interpolate (one row per colour, 32 Smits bins or 256 blackbody samples over
380-720 nm). Behaviour per luxrender-08-core.md section 7.
"""

from __future__ import annotations

import functools

import numpy as np

from . import smits_tables as st

LAMBDA_MIN = 380.0
LAMBDA_MAX = 720.0
SPD_MAX_SAMPLES = 256  # widest row (blackbody); Smits rows use the first 32 entries
BLACKBODY_SAMPLES = 256
C2 = 1.4388e-2  # second radiation constant, m K (as 0.8's blackbody SPD)
K_M = 683.0  # lm/W, in XYZ and in Y() of SPDs


def _basis(table) -> np.ndarray:
    return np.array([table[k] for k in st.BASIS_ORDER], dtype=np.float64)  # (7, 32)


REFLECTANCE_BASIS = _basis(st.REFLECTANCE_BASIS)
ILLUMINANT_BASIS = _basis(st.ILLUMINANT_BASIS)
SMITS_GRID = LAMBDA_MIN + np.arange(st.SMITS_BINS) * (LAMBDA_MAX - LAMBDA_MIN) / (st.SMITS_BINS - 1)
W, C, M, Y, R, G, B = range(7)


def smits_weights(rgb) -> np.ndarray:
    """The 7 basis weights (W, C, M, Y, R, G, B) of Smits' rule for one RGB triple."""
    r, g, b = (float(x) for x in rgb)
    w = np.zeros(7)
    if r <= g and r <= b:
        w[W] = r
        if g <= b:
            w[C], w[B] = g - r, b - g
        else:
            w[C], w[G] = b - r, g - b
    elif g <= r and g <= b:
        w[W] = g
        if r <= b:
            w[M], w[B] = r - g, b - r
        else:
            w[M], w[R] = b - g, r - b
    else:
        w[W] = b
        if r <= g:
            w[Y], w[G] = r - b, g - r
        else:
            w[Y], w[R] = g - b, r - g
    return w


def rgb_to_spd(rgb, illuminant: bool = False) -> np.ndarray:
    """32 samples on SMITS_GRID: reflectance basis x 0.94112876 (no clamp), or
    illuminant basis / 77722.484375 with negatives clamped to 0."""
    w = smits_weights(rgb)
    if illuminant:
        return np.maximum(w @ ILLUMINANT_BASIS * st.ILLUMINANT_SCALE, 0.0)
    return w @ REFLECTANCE_BASIS * st.REFLECTANCE_SCALE


def spd_grid(n: int) -> np.ndarray:
    return np.linspace(LAMBDA_MIN, LAMBDA_MAX, n)


def spd_eval(values, lam) -> np.ndarray:
    """Linear interpolation of samples spread evenly over 380-720 nm; 0 outside."""
    values = np.asarray(values, dtype=np.float64)
    lam = np.asarray(lam, dtype=np.float64)
    out = np.interp(lam, spd_grid(len(values)), values)
    return np.where((lam < LAMBDA_MIN) | (lam > LAMBDA_MAX), 0.0, out)


@functools.lru_cache(maxsize=1)
def cie_cmf_1nm() -> np.ndarray:
    """CIE 1931 2-degree CMFs at 1 nm from 360 to 830 nm, (471, 3), from colour-science
    (computed once, then read from the user's cache: see luxwarp.data.colour_cache)."""
    from .colour_cache import cached_table

    return cached_table(CMF_CACHE_NAME, (CMF_COUNT, 3), _cmf_from_colour)


def _cmf_from_colour() -> np.ndarray:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import colour

        cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
        cmfs = cmfs.copy().align(colour.SpectralShape(360, 830, 1))
    return np.asarray(cmfs.values, dtype=np.float64)


CMF_CACHE_NAME = "cie1931_2deg_1nm_360_830"
CMF_START_NM = 360.0
CMF_COUNT = 471


def spd_luminance(values) -> float:
    """Y() of a tabulated SPD as 0.8's light normalisation: 683 * sum over
    360..830 nm (1 nm) of ybar(l) * S(l)."""
    lam = np.arange(CMF_COUNT) + CMF_START_NM
    return float(K_M * np.sum(cie_cmf_1nm()[:, 1] * spd_eval(values, lam)))


def spd_xyz(values) -> np.ndarray:
    """683 * integral over 380-720 nm of cmf * S (fine trapezoid); what the film
    receives on average from a sample carrying S."""
    lam = np.linspace(LAMBDA_MIN, LAMBDA_MAX, 34001)
    cmf = np.stack([np.interp(lam, np.arange(CMF_COUNT) + CMF_START_NM, cie_cmf_1nm()[:, i])
                    for i in range(3)], axis=1)
    s = spd_eval(values, lam)
    return K_M * np.trapezoid(cmf * s[:, None], lam, axis=0)


def planck(lam_nm, temperature: float) -> np.ndarray:
    """Planck's law shape lambda^-5 / (exp(c2/(lambda T)) - 1) (lambda in m), unnormalised."""
    lam = np.asarray(lam_nm, dtype=np.float64) * 1e-9
    return lam ** -5.0 / np.expm1(C2 / (lam * temperature))


def blackbody_spd(temperature: float) -> np.ndarray:
    """256 samples over 380-720 nm, normalised to peak 1 in that range (0.8's blackbody texture)."""
    values = np.maximum(planck(spd_grid(BLACKBODY_SAMPLES), max(float(temperature), 1.0)), 0.0)
    peak = values.max()
    return values / peak if peak > 0 else values


class SpdTable:
    """Rows of tabulated spectra for the device (`kernels/spectrum.py` SpdTable)."""

    def __init__(self):
        self.rows: list[np.ndarray] = []
        self._index: dict = {}

    def add(self, values, key=None) -> int:
        values = np.asarray(values, dtype=np.float64)
        key = key if key is not None else ("raw", values.tobytes())
        if key not in self._index:
            self._index[key] = len(self.rows)
            self.rows.append(values)
        return self._index[key]

    def add_rgb(self, rgb, illuminant: bool = False) -> int:
        rgb = tuple(float(x) for x in np.broadcast_to(np.asarray(rgb, dtype=np.float64), (3,)))
        return self.add(rgb_to_spd(rgb, illuminant), key=("rgb", rgb, illuminant))

    def add_blackbody(self, temperature: float) -> int:
        return self.add(blackbody_spd(temperature), key=("bb", float(temperature)))

    def luminance(self, row: int) -> float:
        return spd_luminance(self.rows[row])

    def arrays(self):
        """(values (n, 256) float32, counts (n,) int32); at least one (black) row."""
        rows = self.rows or [np.zeros(st.SMITS_BINS)]
        values = np.zeros((len(rows), SPD_MAX_SAMPLES), dtype=np.float32)
        counts = np.zeros(len(rows), dtype=np.int32)
        for i, r in enumerate(rows):
            values[i, : len(r)] = r
            counts[i] = len(r)
        return values, counts
