"""Light factories (luxrender-08-scene.md 3): positions and frames, power /
efficacy normalisation with the shape's world area, colours, strategies and
the stand-ins for lights of later issues."""

import math

import numpy as np
import pytest
from _h7_render import build_shape_fn

from luxwarp.data import spectra as S
from luxwarp.data.spectra import SpdTable
from luxwarp.lxs.errors import Diagnostics
from luxwarp.render import lights as L
from luxwarp.render.compile import build_geometry
from luxwarp.render.shading import build_lights
from luxwarp.scene.loader import load_string


def lights_of(world):
    diag = Diagnostics()
    desc = load_string("WorldBegin\n" + world + "\nWorldEnd\n", diagnostics=diag)
    geometry = build_geometry(desc, diag, build_shape_fn())
    spd = SpdTable()
    lb, shape_light = build_lights(desc, geometry, spd, desc.light_groups, diag)
    return lb, spd, shape_light, diag


def test_point_from_is_added_in_world_space():
    lb, spd, _, _ = lights_of('Translate 1 0 0\nScale 2 2 2\nLightSource "point" "point from" [0 0 3] "float gain" [2]')
    row = lb.rows[0]
    assert row["kind"] == L.POINT and row["scale"] == 2.0
    np.testing.assert_allclose(row["pos"], [1, 0, 3])  # CTM origin + from (not CTM * from)
    np.testing.assert_allclose(spd.rows[row["spd"]], S.rgb_to_spd((1, 1, 1), True))


def test_spot_frame_and_cone():
    lb, _, _, _ = lights_of('Translate 0 0 1\nLightSource "spot" "point from" [1 0 0] "point to" [1 0 -5] '
                            '"float coneangle" [40] "float conedeltaangle" [15]')
    row = lb.rows[0]
    np.testing.assert_allclose(row["pos"], [1, 0, 1])  # from transformed by the CTM
    np.testing.assert_allclose(row["axis"], [0, 0, -1], atol=1e-12)
    assert row["cone"] == pytest.approx((math.cos(math.radians(40)), math.cos(math.radians(25))))


def test_distant_direction_points_to_the_light():
    lb, _, _, _ = lights_of('Rotate 90 0 0 1\nLightSource "distant" "point from" [1 0 0] "point to" [0 0 0] '
                            '"float theta" [2]')
    row = lb.rows[0]
    np.testing.assert_allclose(row["axis"], [0, 1, 0], atol=1e-12)
    assert row["cone"][0] == pytest.approx(math.cos(math.radians(2)))


def test_area_normalisation_uses_world_area_and_luminance():
    quad = 'Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [0 0 0 1 0 0 1 1 0 0 1 0]'
    lb, spd, shape_light, _ = lights_of(f"""AttributeBegin
Scale 3 2 1
AreaLightSource "area" "color L" [2 1 0.5] "float gain" [1.5] "float power" [50] "float efficacy" [10]
{quad}
AttributeEnd
AttributeBegin
AreaLightSource "area" "color L" [2 1 0.5] "float power" [0] "float gain" [1.5]
{quad}
AttributeEnd
Shape "sphere" """)
    assert list(shape_light) == [0, 1, -1]
    a, b = lb.rows
    assert a["area"] == pytest.approx(6.0) and a["kind"] == L.AREA and a["prim_count"] == 2
    y = S.spd_luminance(S.rgb_to_spd((2, 1, 0.5), True))
    assert a["scale"] == pytest.approx(1.5 * 50 * 10 / (math.pi * 6.0 * y))
    assert b["scale"] == 1.5  # power 0: raw L x gain


def test_quadric_area_under_scale():
    lb, _, _, _ = lights_of('AttributeBegin\nScale 2 2 2\nAreaLightSource "area"\nShape "sphere" "float radius" [1]\n'
                            'AttributeEnd\nAttributeBegin\nScale 1 1 3\nAreaLightSource "area"\n'
                            'Shape "cylinder" "float radius" [1] "float zmin" [0] "float zmax" [1]\nAttributeEnd')
    assert lb.rows[0]["area"] == pytest.approx(16.0 * math.pi, rel=1e-6)
    assert lb.rows[1]["area"] == pytest.approx(2.0 * math.pi * 3.0, rel=1e-3)  # stretched along its axis


def test_blackbody_light_colour():
    lb, spd, _, _ = lights_of('Texture "bb" "color" "blackbody" "float temperature" [3200]\n'
                              'LightSource "point" "texture L" "bb"')
    np.testing.assert_allclose(spd.rows[lb.rows[0]["spd"]], S.blackbody_spd(3200.0))


def test_strategy_auto_switches_above_five_lights():
    lb, _, _, _ = lights_of("\n".join(['LightSource "point"'] * 5))
    assert lb.strategy("auto") == L.STRATEGY_ALL and lb.strategy("one") == L.STRATEGY_ONE
    lb, _, _, _ = lights_of("\n".join(['LightSource "point"'] * 6))
    assert lb.strategy("auto") == L.STRATEGY_ONE and lb.strategy("all") == L.STRATEGY_ALL


def test_later_issue_lights_become_nearest_supported_ones():
    lb, _, _, diag = lights_of('LightSource "sky"\nLightSource "sky"\nLightSource "sun" "vector sundir" [0 0 1]\n'
                               'LightSource "sunsky"\n'
                               'LightSource "goniometric"')
    kinds = [r["kind"] for r in lb.rows]
    assert kinds == [L.INFINITE, L.INFINITE, L.DISTANT, L.DISTANT, L.INFINITE, L.POINT]
    np.testing.assert_allclose(lb.rows[2]["axis"], [0, 0, 1])
    msgs = [w.message for w in diag.warnings]
    assert sum('"sky"' in m for m in msgs) == 1  # one warning per type, not per light
    assert sum('"goniometric"' in m for m in msgs) == 1
