"""Analytic scenes with exact answers, rendered through loader -> geometry ->
BVH -> shading -> path/directlighting kernels -> film (spectral: expected
values are 683 int cmf x the product spectrum). Tiny images, few samples."""

import math

import numpy as np
import pytest
from _h7_render import product_xyz, render_text

from luxwarp.data import spectra as S

E = S.rgb_to_spd((1, 1, 1), illuminant=True)  # RGB white light, Y = 1
KD = S.rgb_to_spd((0.5, 0.5, 0.5))

PLANE = """AttributeBegin
Material "matte" "color Kd" [0.5 0.5 0.5]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3]
  "point P" [-100 -100 0  100 -100 0  100 100 0  -100 100 0]
AttributeEnd
"""


def down_camera(z, fov=1.0):
    return f'LookAt 0 0 {z}  0 0 0  0 1 0\nCamera "perspective" "float fov" [{fov}]\n'


def mean_xyz(images, group="default"):
    return images[group].reshape(-1, 3).mean(axis=0)


def test_convex_object_under_uniform_infinite_light(tmp_path, device):
    """Radiance of a convex diffuser under a uniform environment = albedo x L (x gain)."""
    img, alpha, _ = render_text(down_camera(6, 12) + """SurfaceIntegrator "path"
WorldBegin
LightSource "infinite" "color L" [1 1 1] "float gain" [2]
Material "matte" "color Kd" [0.5 0.5 0.5]
Shape "sphere" "float radius" [1]
WorldEnd
""", tmp_path, device, width=8, height=8, spp=256)
    # 16k samples of a uniform-sphere light estimate (relative sd 1.3 each): ~1 % error
    np.testing.assert_allclose(mean_xyz(img), 2 * product_xyz(E, KD), rtol=0.04)
    assert alpha.min() == 1.0


def test_environment_seen_directly_and_alpha(tmp_path, device):
    img, alpha, _ = render_text(down_camera(6, 30) + """WorldBegin
LightSource "infinite" "color L" [1 1 1]
WorldEnd
""", tmp_path, device, width=4, height=4, spp=256)
    np.testing.assert_allclose(mean_xyz(img), S.spd_xyz(E), rtol=1e-2)  # Y = 1
    assert alpha.max() == 0.0


def test_plane_under_distant_light(tmp_path, device):
    theta = math.radians(60.0)
    img, _, _ = render_text(down_camera(10) + f"""WorldBegin
LightSource "distant" "point from" [{math.sin(theta)} 0 {math.cos(theta)}] "point to" [0 0 0]
  "color L" [1 1 1] "float gain" [3]
{PLANE}WorldEnd
""", tmp_path, device, width=4, height=4, spp=256)
    # L = Kd/pi * E cos(theta), E = L gain (irradiance at normal incidence)
    np.testing.assert_allclose(mean_xyz(img), product_xyz(E, KD) * 3 * math.cos(theta) / math.pi, rtol=1e-2)


def test_plane_under_point_light(tmp_path, device):
    h = 2.0
    img, _, _ = render_text(down_camera(h, 0.5) + f"""WorldBegin
LightSource "point" "point from" [0 0 {h}] "color L" [1 1 1] "float gain" [5]
{PLANE}WorldEnd
""", tmp_path, device, width=4, height=4, spp=256)
    np.testing.assert_allclose(mean_xyz(img), product_xyz(E, KD) * 5 / (h * h * math.pi), rtol=1e-2)


@pytest.mark.parametrize("angle,factor", [(10.0, 1.0), (25.0, None), (35.0, 0.0)])
def test_plane_under_spot_light(tmp_path, device, angle, factor):
    """coneangle 30, conedeltaangle 10: full inside 20 deg, ((c - c30)/(c20 - c30))^4 between."""
    h = 2.0
    if factor is None:
        c, ct, cf = (math.cos(math.radians(a)) for a in (angle, 30.0, 20.0))
        factor = ((c - ct) / (cf - ct)) ** 4
    to_x = h * math.tan(math.radians(angle))
    img, _, _ = render_text(down_camera(h, 0.05) + f"""WorldBegin
LightSource "spot" "point from" [0 0 {h}] "point to" [{to_x} 0 0] "float coneangle" [30]
  "float conedeltaangle" [10] "color L" [1 1 1]
{PLANE}WorldEnd
""", tmp_path, device, width=4, height=4, spp=256)
    expected = product_xyz(E, KD) * factor / (h * h * math.pi)
    np.testing.assert_allclose(mean_xyz(img), expected, rtol=1e-2, atol=1e-7)


def test_inside_emitting_diffuse_sphere(tmp_path, device):
    """Everywhere inside a closed emitter of radiance Le and albedo a: L = Le / (1 - a)."""
    img, _, _ = render_text("""LookAt 0 0 0  0 1 0  0 0 1
Camera "perspective" "float fov" [60]
SurfaceIntegrator "path" "integer maxdepth" [24]
WorldBegin
AttributeBegin
ReverseOrientation
AreaLightSource "area" "color L" [1 1 1] "float power" [0]
Material "matte" "color Kd" [0.5 0.5 0.5]
Shape "sphere" "float radius" [1]
AttributeEnd
WorldEnd
""", tmp_path, device, width=4, height=4, spp=32)
    lam = np.linspace(380, 720, 3401)
    expected = S.spd_xyz(np.interp(S.spd_grid(3401), lam, S.spd_eval(E, lam) / (1 - S.spd_eval(KD, lam))))
    np.testing.assert_allclose(mean_xyz(img), expected, rtol=0.02)


@pytest.mark.parametrize("shape,area", [
    ('Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-1 -1 0 1 -1 0 1 1 0 -1 1 0]', 4.0),
    ('Scale 2 2 2 Shape "sphere" "float radius" [0.5]', 4.0 * math.pi),
    ('Shape "disk" "float radius" [1.5]', math.pi * 1.5 ** 2),
])
def test_area_light_power_normalisation(tmp_path, device, shape, area):
    """Default power 100 W x efficacy 17 lm/W: seen from the front, Y = P eta / (pi A)
    whatever L's magnitude and colour."""
    img, _, _ = render_text(down_camera(5, 2) + f"""WorldBegin
AttributeBegin
AreaLightSource "area" "color L" [4 2 1]
{shape}
AttributeEnd
WorldEnd
""", tmp_path, device, width=4, height=4, spp=256)
    assert mean_xyz(img)[1] == pytest.approx(1700.0 / (math.pi * area), rel=1e-2)


def test_area_light_raw_radiance(tmp_path, device):
    """power 0 switches the normalisation off: radiance = L x gain."""
    quad = 'Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-1 -1 0 1 -1 0 1 1 0 -1 1 0]'
    img, _, _ = render_text(down_camera(5, 2) + f"""WorldBegin
AttributeBegin
AreaLightSource "area" "color L" [1 1 1] "float power" [0] "float gain" [3]
{quad}
AttributeEnd
WorldEnd
""", tmp_path, device, width=4, height=4, spp=256)
    np.testing.assert_allclose(mean_xyz(img), 3 * S.spd_xyz(E), rtol=1e-2)


@pytest.mark.parametrize("reverse", [False, True])
def test_area_light_emits_from_its_front_only(tmp_path, device, reverse):
    img, _, _ = render_text(down_camera(5, 2) + f"""WorldBegin
AttributeBegin
{"ReverseOrientation" if reverse else ""}
AreaLightSource "area" "color L" [1 1 1] "float power" [0]
Shape "disk" "float radius" [1]
AttributeEnd
WorldEnd
""", tmp_path, device, width=4, height=4, spp=64)
    # the disk's normal is +z (towards the camera) unless reversed
    assert mean_xyz(img)[1] == (0.0 if reverse else pytest.approx(1.0, rel=1e-2))


@pytest.mark.parametrize("phimax", [360.0, 359.99])
def test_plane_under_sphere_light(tmp_path, device, phimax):
    """A sphere of radiance Le (radius r, centre at height D) over a point of the plane
    gives E = pi Le (r/D)^2, so the diffuse radiance is Kd Le (r/D)^2. Full spheres are
    sampled by cone, clipped ones by area: the same answer."""
    r, d = 0.5, 2.0
    img, _, _ = render_text(f"""LookAt 3 0 0.5  0 0 0  0 0 1
Camera "perspective" "float fov" [0.5]
WorldBegin
AttributeBegin
Translate 0 0 {d}
AreaLightSource "area" "color L" [1 1 1] "float power" [0]
Shape "sphere" "float radius" [{r}] "float phimax" [{phimax}]
AttributeEnd
{PLANE}WorldEnd
""", tmp_path, device, width=8, height=8, spp=256 if phimax == 360.0 else 1024)
    # ~ -0.7 % from the off-axis plane points the pixels see; area sampling: ~0.6 % noise
    np.testing.assert_allclose(mean_xyz(img), product_xyz(E, KD) * (r / d) ** 2, rtol=0.025)


@pytest.mark.parametrize("normals,lit", [("", False), ('"normal N" [0 0 -1 0 0 -1 0 0 -1 0 0 -1]', True)])
def test_emitting_side_follows_vertex_normals(tmp_path, device, normals, lit):
    """A quad wound towards +z emits upwards, unless all its vertex normals point down
    (0.8 turns the geometric front to follow N): only then is the floor below lit."""
    img, _, _ = render_text(f"""LookAt 0 0 -0.5  0 0 -1  0 1 0
Camera "perspective" "float fov" [30]
WorldBegin
AttributeBegin
AreaLightSource "area" "color L" [1 1 1] "float power" [0]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-1 -1 0 1 -1 0 1 1 0 -1 1 0] {normals}
AttributeEnd
AttributeBegin
Translate 0 0 -1
{PLANE}AttributeEnd
WorldEnd
""", tmp_path, device, width=4, height=4, spp=16)
    y = mean_xyz(img)[1]
    assert (y > 0.05) if lit else (y == 0.0)
