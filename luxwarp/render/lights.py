"""LightSource / AreaLightSource entities -> the device LightTable (kernels/lights.py).

point, spot, distant, infinite (constant colour) and area lights on every world
shape (triangles and quadrics), with 0.8's power/efficacy normalisation (on by
default: gain x power*efficacy/(pi A Y(L)), A = the shape's world area), `gain`
and the light strategies (auto -> all for <= 5 lights, else one). Lights of
later issues become their nearest supported light, one warning per type.
Colours: RGB -> illuminant Smits basis; a blackbody texture -> Planck spectrum.
"""

from __future__ import annotations

import math

import numpy as np

from .materials import param, registry_warned, texture_constant

POINT, SPOT, DISTANT, AREA, INFINITE = range(5)
STRATEGY_ALL, STRATEGY_ONE = 0, 1
AUTO_ALL_MAX_LIGHTS = 5
# stand-in magnitudes for sun / sky until their issue: ~1e5 lux of sun, ~1e4 lux of sky
SUN_ILLUMINANCE = 1.0e5
SKY_LUMINANCE = 3.0e3
SKY_RGB = (0.6, 0.75, 1.0)


def light_spd_row(entity, spd_table, diagnostics, name="L"):
    """SPD row for a light colour: RGB (illuminant basis), blackbody texture, or a
    constant texture; other textures -> white with one warning per type. "I" (a
    pbrt-style intensity name some exporters write) stands in for a missing "L"."""
    if name == "L" and "L" not in entity.params and "I" in entity.params:
        name = "I"
    tex = getattr(entity, "textures", {}).get(name)
    if tex is not None and hasattr(tex, "tex_class"):
        if tex.type == "blackbody":
            return spd_table.add_blackbody(float(param(tex, "temperature", 6500.0)))
        value = texture_constant(tex, diagnostics)
        if value is None:
            _warn(diagnostics, tex, ("light-texture", tex.type),
                  f'texture type "{tex.type}" as a light colour is not supported yet; using white')
            value = np.ones(3)
        return spd_table.add_rgb(value, illuminant=True)
    rgb = param(entity, name, None)
    if rgb is None or isinstance(rgb, str):
        rgb = np.ones(3)
    return spd_table.add_rgb(np.broadcast_to(np.asarray(rgb, np.float64), (3,)), illuminant=True)


def _warn(diagnostics, entity, key, message, param_level=False):
    """One warning per key, unless the registry already reported it at load time
    (a substituted type, or any parameter of a registered type)."""
    if registry_warned(entity) or (param_level and getattr(entity, "spec", None) is not None):
        return
    diagnostics.warn_once(key, entity.loc, message)


def _point(m, p):
    return (m @ np.append(np.asarray(p, np.float64), 1.0))[:3]


def _vector(m, v):
    return m[:3, :3] @ np.asarray(v, np.float64)


def _unit(v):
    n = np.linalg.norm(v)
    return v / n if n > 0 else np.array([0.0, 0.0, 1.0])


class LightBuilder:
    def __init__(self, spd_table, group_names, diagnostics):
        self.spd = spd_table
        self.groups = list(group_names) or ["default"]
        self.diagnostics = diagnostics
        self.rows = []  # dicts, one per light
        self.eprims = []  # dicts, one per emitter primitive

    def group_index(self, name) -> int:
        return self.groups.index(name) if name in self.groups else 0

    def _add(self, kind, entity, spd, scale, group, **kw):
        row = dict(kind=kind, spd=spd, scale=float(scale), group=self.group_index(group),
                   pos=np.zeros(3), axis=np.array([0.0, 0.0, 1.0]), cone=(1.0, 1.0),
                   prim_start=0, prim_count=0, area=0.0)
        row.update(kw)
        self.rows.append(row)
        return len(self.rows) - 1

    # -- LightSource ---------------------------------------------------------------------
    def add_light(self, light):
        d, m, t = self.diagnostics, np.asarray(light.world_from_light, np.float64), light.type
        gain = float(param(light, "gain", 1.0))
        if t in ("sky", "sun", "sunsky"):
            return self._add_sun_sky(light, m, gain)
        if t == "goniometric" or (t == "point" and (param(light, "mapname", "") or param(light, "iesname", ""))):
            _warn(d, light, ("light-standin", t + "-map"),
                  f'light "{t}" with a map/IES profile is rendered as an isotropic point light',
                  param_level=(t == "point"))
            t = "point"
        if t == "projection":
            _warn(d, light, ("light-standin", t), 'light "projection" is not supported yet; rendered as a spot light')
            half = 0.5 * float(param(light, "fov", 45.0))
            pos = _point(m, (0, 0, 0))
            return self._add(SPOT, light, light_spd_row(light, self.spd, d), gain, light.light_group,
                             pos=pos, axis=_unit(_vector(m, (0, 0, 1))),
                             cone=(math.cos(math.radians(half)), math.cos(math.radians(half))))
        spd = light_spd_row(light, self.spd, d)
        if t == "point":
            pos = _point(m, (0, 0, 0)) + np.asarray(param(light, "from", np.zeros(3)), np.float64)
            return self._add(POINT, light, spd, gain, light.light_group, pos=pos)
        if t == "spot":
            p0 = np.asarray(param(light, "from", np.zeros(3)), np.float64)
            p1 = np.asarray(param(light, "to", np.array([0.0, 0.0, 1.0])), np.float64)
            cone = float(param(light, "coneangle", 30.0))
            delta = float(param(light, "conedeltaangle", 5.0))
            return self._add(SPOT, light, spd, gain, light.light_group, pos=_point(m, p0),
                             axis=_unit(_vector(m, p1 - p0)),
                             cone=(math.cos(math.radians(cone)), math.cos(math.radians(cone - delta))))
        if t == "distant":
            p0 = np.asarray(param(light, "from", np.zeros(3)), np.float64)
            p1 = np.asarray(param(light, "to", np.array([0.0, 0.0, 1.0])), np.float64)
            theta = math.radians(float(param(light, "theta", 0.0)))
            cos_max = math.cos(theta) if theta > 0.0 else 1.0  # 0: a direction (tiny cone in 0.8)
            return self._add(DISTANT, light, spd, gain, light.light_group,
                             axis=_unit(_vector(m, p0 - p1)), cone=(cos_max, 0.0))
        if t in ("infinite", "infinitesample"):
            if param(light, "mapname", ""):
                _warn(d, light, ("light-standin", "infinite-map"),
                      f'light "{t}" with "mapname" is not supported yet; using its constant colour L only',
                      param_level=True)
            return self._add(INFINITE, light, spd, gain, light.light_group)
        _warn(d, light, ("light-skip", t), f'light type "{t}" is not supported; skipped')
        return None

    def _add_sun_sky(self, light, m, gain):
        d, t = self.diagnostics, light.type
        _warn(d, light, ("light-standin", t), f'light "{t}" is not supported yet; rendered as '
              + {"sun": "a distant light", "sky": "a constant infinite light",
                       "sunsky": "a distant light plus a constant infinite light"}[t])
        if t in ("sun", "sunsky"):
            sundir = np.asarray(param(light, "sundir", np.array([0.0, 0.0, -1.0 if t == "sun" else 1.0])))
            spd = self.spd.add_blackbody(5778.0)
            scale = gain * SUN_ILLUMINANCE / self.spd.luminance(spd)
            self._add(DISTANT, light, spd, scale, light.light_group, axis=_unit(_vector(m, sundir)),
                      cone=(1.0, 0.0))
        if t in ("sky", "sunsky"):
            self._add(INFINITE, light, self.spd.add_rgb(SKY_RGB, illuminant=True),
                      gain * SKY_LUMINANCE, light.light_group)

    # -- AreaLightSource on a shape -------------------------------------------------------
    def add_area(self, shape, shape_id, triangles, quadrics, quadric_areas, spheres=None, tri_flips=None):
        """triangles: (k, 3, 3) world vertices of the shape; quadrics: global quadric
        indices; quadric_areas: their world areas; spheres: per quadric (centre, radius)
        of a full sphere under a similarity transform, else None (cone sampling);
        tri_flips: per triangle -1 where the vertex normals turn its front around.
        Returns the light index or None."""
        al = shape.area_light
        flip = -1.0 if shape.reverse_orientation else 1.0
        start = len(self.eprims)
        areas = []
        tri_flips = np.ones(len(triangles)) if tri_flips is None else tri_flips
        for tri, tf in zip(triangles, tri_flips):
            areas.append(0.5 * float(np.linalg.norm(np.cross(tri[1] - tri[0], tri[2] - tri[0]))))
            self.eprims.append(dict(kind=0, p=tri, flip=flip * float(tf), q=0))
        for q, a, sph in zip(quadrics, quadric_areas, spheres or [None] * len(quadrics)):
            areas.append(float(a))
            self.eprims.append(dict(kind=1, p=np.zeros((3, 3)), flip=None, q=int(q), sphere=sph))
        area = float(sum(areas))
        if not areas or area <= 0.0:
            del self.eprims[start:]
            return None
        cdf = np.cumsum(areas) / area
        cdf[-1] = 1.0
        for e, c in zip(self.eprims[start:], cdf):
            e["cdf"] = float(c)
        spd = light_spd_row(al, self.spd, self.diagnostics)
        gain = float(param(al, "gain", 1.0))
        power, efficacy = float(param(al, "power", 100.0)), float(param(al, "efficacy", 17.0))
        y = self.spd.luminance(spd)
        k = power * efficacy / (area * math.pi * y) if y > 0 else 0.0
        if k > 0.0 and math.isfinite(k):
            gain *= k
        for mapped in ("mapname", "iesname"):
            if param(al, mapped, ""):
                _warn(self.diagnostics, al, ("area-map", mapped),
                      f'area light "{mapped}" is not supported yet; ignored', param_level=True)
        return self._add(AREA, al, spd, gain, al.light_group, prim_start=start,
                         prim_count=len(areas), area=area)

    def strategy(self, name: str):
        if name == "one":
            return STRATEGY_ONE
        if name == "all":
            return STRATEGY_ALL
        return STRATEGY_ALL if len(self.rows) <= AUTO_ALL_MAX_LIGHTS else STRATEGY_ONE

    def device_table(self, device, strategy_name, shadow_rays, quadric_flip):
        """LightTable; quadric_flip[q] = the sign SceneShading applies to quadric q's normal."""
        import warp as wp

        from luxwarp.kernels.lights import LightTable

        rows, ep = self.rows, self.eprims
        t = LightTable()
        t.count = len(rows)
        t.strategy = self.strategy(strategy_name)
        t.shadow_rays = max(1, int(shadow_rays))

        def arr(values, dtype, np_dtype, empty):
            data = np.array(values if len(values) else [empty], dtype=np_dtype)
            return wp.array(data, dtype=dtype, device=device)

        t.kind = arr([r["kind"] for r in rows], int, np.int32, 0)
        t.group = arr([r["group"] for r in rows], int, np.int32, 0)
        t.spd = arr([r["spd"] for r in rows], int, np.int32, 0)
        t.scale = arr([r["scale"] for r in rows], float, np.float32, 0.0)
        t.pos = arr([r["pos"] for r in rows], wp.vec3, np.float32, np.zeros(3))
        t.axis = arr([r["axis"] for r in rows], wp.vec3, np.float32, np.zeros(3))
        t.cone = arr([r["cone"] for r in rows], wp.vec2, np.float32, np.zeros(2))
        t.prim_start = arr([r["prim_start"] for r in rows], int, np.int32, 0)
        t.prim_count = arr([r["prim_count"] for r in rows], int, np.int32, 0)
        t.area = arr([r["area"] for r in rows], float, np.float32, 0.0)
        t.eprim_cdf = arr([e["cdf"] for e in ep], float, np.float32, 1.0)
        t.eprim_kind = arr([e["kind"] for e in ep], int, np.int32, 0)
        for i, name in enumerate(("eprim_p0", "eprim_p1", "eprim_p2")):
            setattr(t, name, arr([e["p"][i] for e in ep], wp.vec3, np.float32, np.zeros(3)))
        t.eprim_flip = arr([e["flip"] if e["kind"] == 0 else quadric_flip[e["q"]] for e in ep],
                           float, np.float32, 1.0)
        t.eprim_q = arr([e["q"] for e in ep], int, np.int32, 0)
        t.eprim_sphere = arr([np.append(e["sphere"][0], e["sphere"][1]) if e.get("sphere") is not None
                              else np.zeros(4) for e in ep], wp.vec4, np.float32, np.zeros(4))
        env = [i for i, r in enumerate(rows) if r["kind"] == INFINITE
               or (r["kind"] == DISTANT and r["cone"][0] < 1.0)]
        t.env = arr(env, int, np.int32, 0)
        t.env_count = len(env)
        return t
