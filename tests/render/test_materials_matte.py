"""matte (Lambert / Oren-Nayar, luxrender-08-scene.md 1.2), null, and the
stand-in rules for other material and texture types."""

import math

import numpy as np
import pytest

from luxwarp.data.spectra import SpdTable
from luxwarp.lxs.errors import Diagnostics
from luxwarp.render.materials import MaterialBuilder, oren_nayar_ab
from luxwarp.scene.loader import load_string


def _materials(text):
    diag = Diagnostics()
    desc = load_string("WorldBegin\n" + text + "\nWorldEnd\n", diagnostics=diag)
    spd = SpdTable()
    mb = MaterialBuilder(spd, diag)
    rows = [mb.row(s.material) for s in desc.shapes]
    return mb, spd, rows, diag


def test_default_material_is_matte_kd_09():
    mb, spd, rows, _ = _materials('Shape "sphere"')
    assert rows == [0] and mb.kind[0] == MaterialBuilder.MATTE
    np.testing.assert_allclose(spd.rows[mb.kd[0]], spd.rows[spd.add_rgb((0.9, 0.9, 0.9))])


def test_other_materials_render_as_matte_once_warned():
    mb, spd, rows, diag = _materials("""
Material "glossy" "color Kd" [0.2 0.4 0.6]
Shape "sphere"
Shape "sphere"
Material "metal"
Shape "sphere"
Material "null"
Shape "sphere"
Texture "c" "color" "constant" "color value" [0.1 0.2 0.3]
Texture "chk" "color" "uv"
Material "matte" "texture Kd" "c"
Shape "sphere"
Material "matte" "texture Kd" "chk" "float sigma" [20]
Shape "sphere"
""")
    msgs = [d.message for d in diag.warnings]
    assert sum("glossy" in m for m in msgs) == 1 and sum("metal" in m for m in msgs) == 1
    assert sum('"uv"' in m for m in msgs) == 1  # one warning per type, not per use
    assert rows[0] == rows[0] and mb.kind[rows[0]] == MaterialBuilder.MATTE
    np.testing.assert_allclose(spd.rows[mb.kd[rows[0]]], spd.rows[spd.add_rgb((0.2, 0.4, 0.6))])
    assert mb.kind[rows[3]] == MaterialBuilder.NULL and mb.has_null
    np.testing.assert_allclose(spd.rows[mb.kd[rows[4]]], spd.rows[spd.add_rgb((0.1, 0.2, 0.3))])
    np.testing.assert_allclose(spd.rows[mb.kd[rows[5]]], spd.rows[spd.add_rgb((0.5, 0.5, 0.5))])
    assert mb.ab[rows[5]] == pytest.approx(oren_nayar_ab(20.0))


def test_oren_nayar_coefficients():
    assert oren_nayar_ab(0.0) == (1.0, 0.0)
    s = math.radians(30.0) ** 2
    assert oren_nayar_ab(30.0) == pytest.approx((1 - s / (2 * (s + 0.33)), 0.45 * s / (s + 0.09)))
    assert oren_nayar_ab(120.0) == pytest.approx(oren_nayar_ab(90.0))  # clamped to 90 degrees


def _oren_nayar_reference(ab, wo, wi):
    """f * pi / Kd from angles (independent of the kernel's vector form)."""
    to, ti = math.acos(wo[2]), math.acos(wi[2])
    po, pi_ = math.atan2(wo[1], wo[0]), math.atan2(wi[1], wi[0])
    a, b = ab
    if math.sin(ti) < 1e-4 or math.sin(to) < 1e-4:
        return a
    alpha, beta = max(ti, to), min(ti, to)
    return a + b * max(0.0, math.cos(pi_ - po)) * math.sin(alpha) * math.tan(beta)


def test_bsdf_eval_and_sample(device):
    import warp as wp

    from luxwarp.kernels.materials import MaterialTable, bsdf_eval, bsdf_sample

    @wp.kernel
    def probe(mats: MaterialTable, m: int, wo: wp.array(dtype=wp.vec3), wi: wp.array(dtype=wp.vec3),
              us: wp.array(dtype=wp.vec2), f: wp.array(dtype=wp.vec4), w: wp.array(dtype=wp.vec4),
              sdir: wp.array(dtype=wp.vec3)):
        i = wp.tid()
        n = wp.vec3(0.0, 0.0, 1.0)
        kd = wp.vec4(0.5, 0.6, 0.7, 0.8)
        f[i] = bsdf_eval(mats, m, kd, n, n, wo[i], wi[i])
        s = bsdf_sample(mats, m, kd, n, n, wo[i], us[i][0], us[i][1])
        w[i] = s.weight
        sdir[i] = s.wi

    rng = np.random.default_rng(5)

    def hemi(k):
        v = rng.normal(size=(k, 3))
        v[:, 2] = np.abs(v[:, 2]) + 0.05
        return (v / np.linalg.norm(v, axis=1, keepdims=True)).astype(np.float32)

    k = 2000
    wo, wi = hemi(k), hemi(k)
    wi[:5, 2] *= -1.0  # across the surface: no reflection
    wi[:5] /= np.linalg.norm(wi[:5], axis=1, keepdims=True)
    mb = MaterialBuilder(SpdTable(), Diagnostics())
    mb._add(MaterialBuilder.MATTE, np.ones(3), 25.0)
    mb._add(MaterialBuilder.NULL, np.ones(3), 0.0)
    mats = mb.device_table(device)
    kd = np.array([0.5, 0.6, 0.7, 0.8])
    for m, sigma in ((0, 0.0), (1, 25.0)):
        f, w, sdir = (wp.zeros(k, dtype=t, device=device) for t in (wp.vec4, wp.vec4, wp.vec3))
        wp.launch(probe, k, inputs=[mats, m, wp.array(wo, dtype=wp.vec3, device=device),
                                    wp.array(wi, dtype=wp.vec3, device=device),
                                    wp.array(rng.uniform(size=(k, 2)).astype(np.float32), dtype=wp.vec2,
                                             device=device)], outputs=[f, w, sdir], device=device)
        f, w, sdir = f.numpy(), w.numpy(), sdir.numpy()
        assert np.all(f[:5] == 0.0)
        ab = oren_nayar_ab(sigma)
        ref = np.array([_oren_nayar_reference(ab, a, b) * b[2] / math.pi for a, b in zip(wo[5:], wi[5:])])
        np.testing.assert_allclose(f[5:], ref[:, None] * kd[None, :], rtol=2e-4, atol=1e-6)
        assert np.all(sdir[:, 2] >= 0.0)
        if sigma == 0.0:  # cosine sampling of Lambert: weight = Kd exactly
            np.testing.assert_allclose(w, np.tile(kd, (k, 1)), rtol=1e-5)
        else:  # weight f |cos| / pdf = Kd x the Oren-Nayar factor; below Kd on average
            fac = np.array([_oren_nayar_reference(ab, a, b) for a, b in zip(wo, sdir)])
            np.testing.assert_allclose(w, fac[:, None] * kd[None, :], rtol=5e-4, atol=1e-5)
            assert np.all(w.mean(axis=0) < kd)
    # null: pass straight through with weight 1
    f, w, sdir = (wp.zeros(k, dtype=t, device=device) for t in (wp.vec4, wp.vec4, wp.vec3))
    wp.launch(probe, k, inputs=[mats, 2, wp.array(wo, dtype=wp.vec3, device=device),
                                wp.array(wi, dtype=wp.vec3, device=device),
                                wp.array(np.full((k, 2), 0.3, np.float32), dtype=wp.vec2, device=device)],
              outputs=[f, w, sdir], device=device)
    np.testing.assert_allclose(sdir.numpy(), -wo, atol=1e-6)
    np.testing.assert_allclose(w.numpy(), 1.0)
    assert np.all(f.numpy() == 0.0)
