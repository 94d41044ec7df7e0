"""Spectral device functions: 4 stratified wavelengths per sample (380-720 nm),
tabulated spectra (Smits 32-bin rows, 256-sample blackbody rows), device-side
Smits RGB -> spectrum, and spectrum -> XYZ with the CIE 1931 CMFs and 683 lm/W.
Tables come in as a `SpectrumTables` struct (filled by `make_spectrum_tables`).
"""

import numpy as np
import warp as wp

wp.set_module_options({"enable_backward": False})

LAMBDA_MIN = wp.constant(380.0)
LAMBDA_RANGE = wp.constant(340.0)
CMF_START = wp.constant(360.0)
CMF_LAST = wp.constant(470)
# 683 lm/W x (340 nm / 4 wavelengths): XYZ of one sample (luxrender-08-core.md 7.3)
XYZ_SCALE = wp.constant(683.0 * 85.0)
SMITS_LAST = wp.constant(31)


@wp.struct
class SpectrumTables:
    cmf: wp.array(dtype=wp.vec3)  # CIE 1931 xbar, ybar, zbar at 1 nm, 360..830 nm
    refl_basis: wp.array2d(dtype=float)  # (7, 32) W C M Y R G B, already scaled
    illum_basis: wp.array2d(dtype=float)  # (7, 32) already scaled (clamp after summing)
    spd: wp.array2d(dtype=float)  # (rows, 256) tabulated spectra over 380-720 nm
    spd_count: wp.array(dtype=int)  # samples used in each row (32 or 256)


@wp.func
def sample_wavelengths(u: float) -> wp.vec4:
    """lambda_i = 380 + 85 (i + f), f = frac(4u): stratified, one shared offset."""
    f = 4.0 * u - wp.floor(4.0 * u)
    return wp.vec4(LAMBDA_MIN + 85.0 * f, LAMBDA_MIN + 85.0 * (1.0 + f),
                   LAMBDA_MIN + 85.0 * (2.0 + f), LAMBDA_MIN + 85.0 * (3.0 + f))


@wp.struct
class SampledWavelengths:
    lam: wp.vec4  # nm
    pdf: float  # density of each wavelength: 1/340 per nm (uniform over 380-720 nm)


@wp.func
def sampled_wavelengths(u: float) -> SampledWavelengths:
    """sample_wavelengths with its pdf (the XYZ scale 340/4 = 1 / (4 pdf))."""
    sw = SampledWavelengths()
    sw.lam = sample_wavelengths(u)
    sw.pdf = 1.0 / LAMBDA_RANGE
    return sw


@wp.func
def cmf_at(tables: SpectrumTables, lam: float) -> wp.vec3:
    x = lam - CMF_START
    if x < 0.0 or x > float(CMF_LAST):
        return wp.vec3(0.0)
    i = wp.min(int(x), CMF_LAST - 1)
    t = x - float(i)
    return tables.cmf[i] * (1.0 - t) + tables.cmf[i + 1] * t


@wp.func
def spectrum_to_xyz(tables: SpectrumTables, lam: wp.vec4, value: wp.vec4) -> wp.vec3:
    """683 * 85 * sum_i cmf(lambda_i) S(lambda_i): unbiased for 683 int cmf S."""
    xyz = wp.vec3(0.0)
    for i in range(4):
        xyz += cmf_at(tables, lam[i]) * value[i]
    return xyz * XYZ_SCALE


@wp.func
def spd_sample(tables: SpectrumTables, row: int, lam: wp.vec4) -> wp.vec4:
    """Row `row` of the SPD table, linearly interpolated at 4 wavelengths."""
    n = tables.spd_count[row]
    out = wp.vec4(0.0)
    for i in range(4):
        x = (lam[i] - LAMBDA_MIN) / LAMBDA_RANGE * float(n - 1)
        if x >= 0.0 and x <= float(n - 1):
            j = wp.min(int(x), n - 2)
            t = x - float(j)
            out[i] = tables.spd[row, j] * (1.0 - t) + tables.spd[row, j + 1] * t
    return out


@wp.func
def basis_at(basis: wp.array2d(dtype=float), k: int, lam: float) -> float:
    x = (lam - LAMBDA_MIN) / LAMBDA_RANGE * float(SMITS_LAST)
    if x < 0.0 or x > float(SMITS_LAST):
        return 0.0
    j = wp.min(int(x), SMITS_LAST - 1)
    t = x - float(j)
    return basis[k, j] * (1.0 - t) + basis[k, j + 1] * t


@wp.func
def smits_weights(c: wp.vec3) -> wp.vec4:
    """(white weight, first basis weight, second basis weight, case 0..5)."""
    r = c[0]
    g = c[1]
    b = c[2]
    if r <= g and r <= b:
        if g <= b:
            return wp.vec4(r, g - r, b - g, 0.0)  # cyan, blue
        return wp.vec4(r, b - r, g - b, 1.0)  # cyan, green
    if g <= r and g <= b:
        if r <= b:
            return wp.vec4(g, r - g, b - r, 2.0)  # magenta, blue
        return wp.vec4(g, b - g, r - b, 3.0)  # magenta, red
    if r <= g:
        return wp.vec4(b, r - b, g - r, 4.0)  # yellow, green
    return wp.vec4(b, g - b, r - g, 5.0)  # yellow, red


@wp.func
def smits_eval(basis: wp.array2d(dtype=float), c: wp.vec3, lam: wp.vec4) -> wp.vec4:
    w = smits_weights(c)
    case = int(w[3])
    k1 = 1 + case / 2  # C=1 (cases 0,1), M=2 (2,3), Y=3 (4,5)
    k2 = 6  # blue
    if case == 1 or case == 4:
        k2 = 5  # green
    if case == 3 or case == 5:
        k2 = 4  # red
    out = wp.vec4(0.0)
    for i in range(4):
        out[i] = (w[0] * basis_at(basis, 0, lam[i]) + w[1] * basis_at(basis, k1, lam[i])
                  + w[2] * basis_at(basis, k2, lam[i]))
    return out


@wp.func
def rgb_to_spectrum_reflectance(tables: SpectrumTables, c: wp.vec3, lam: wp.vec4) -> wp.vec4:
    return smits_eval(tables.refl_basis, c, lam)


@wp.func
def rgb_to_spectrum_illuminant(tables: SpectrumTables, c: wp.vec3, lam: wp.vec4) -> wp.vec4:
    s = smits_eval(tables.illum_basis, c, lam)
    return wp.vec4(wp.max(s[0], 0.0), wp.max(s[1], 0.0), wp.max(s[2], 0.0), wp.max(s[3], 0.0))


@wp.func
def spectrum_mean(s: wp.vec4) -> float:
    return 0.25 * (s[0] + s[1] + s[2] + s[3])


def make_spectrum_tables(spd_table, device) -> SpectrumTables:
    """SpectrumTables on `device` from a luxwarp.data.spectra.SpdTable."""
    from luxwarp.data import smits_tables, spectra

    t = SpectrumTables()
    t.cmf = wp.array(spectra.cie_cmf_1nm().astype(np.float32), dtype=wp.vec3, device=device)
    t.refl_basis = wp.array((spectra.REFLECTANCE_BASIS * smits_tables.REFLECTANCE_SCALE)
                            .astype(np.float32), dtype=float, device=device)
    t.illum_basis = wp.array((spectra.ILLUMINANT_BASIS * smits_tables.ILLUMINANT_SCALE)
                             .astype(np.float32), dtype=float, device=device)
    values, counts = spd_table.arrays()
    t.spd = wp.array(values, dtype=float, device=device)
    t.spd_count = wp.array(counts, dtype=int, device=device)
    return t
