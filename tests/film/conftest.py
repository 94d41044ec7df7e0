"""Film test helpers: build a Film from plain Python parameters (typed as .lxs
would type them) without parsing a scene, and deposit samples on a device."""

import os

import numpy as np
import pytest

from luxwarp.lxs.errors import Diagnostics, FileLoc
from luxwarp.lxs.params import Param, ParamSet
from luxwarp.scene.description import Entity, SceneDescription


def paramset(values: dict) -> ParamSet:
    ps = ParamSet()
    loc = FileLoc("test.lxs", 1, 1)
    for name, v in values.items():
        if isinstance(v, bool):
            ps.add(Param("bool", name, ["true" if v else "false"], loc))
        elif isinstance(v, int):
            ps.add(Param("integer", name, np.array([v], float), loc))
        elif isinstance(v, float):
            ps.add(Param("float", name, np.array([v], float), loc))
        elif isinstance(v, str):
            ps.add(Param("string", name, [v], loc))
        else:
            ps.add(Param("float", name, np.array(v, float), loc))
    return ps


def _entity(kind, type_name, values):
    from luxwarp.scene import registry

    return Entity(kind, type_name, paramset(values), FileLoc("test.lxs", 1, 1),
                  registry.lookup(kind, type_name))


@pytest.fixture
def make_film(tmp_path):
    """make_film(film params, filter="mitchell", filter params, light_groups, integrator)."""

    def make(film=None, filter_type="mitchell", filter_params=None, light_groups=None,
             integrator=None, output_base=None, diagnostics=None, resolution=None):
        desc = SceneDescription(path=os.path.join(str(tmp_path), "scene.lxs"))
        desc.film = _entity("film", "fleximage", dict(film or {}))
        desc.pixel_filter = _entity("filter", filter_type, dict(filter_params or {}))
        if integrator:
            desc.surface_integrator = _entity("surfaceintegrator", integrator, {})
        desc.light_groups = list(light_groups or [])
        from luxwarp.film import Film

        return Film.from_description(desc, resolution_override=resolution, output_base=output_base,
                                     diagnostics=diagnostics if diagnostics is not None else Diagnostics())

    return make


def deposit(df, device, xs, ys, xyz, alpha=None, z=None, weight=None, group=0, mode=0):
    """Launch kernels/film.add_samples_at (mode 0 add_sample, 1 splat_filtered, 2 splat)."""
    import warp as wp

    from luxwarp.kernels.film import add_samples_at

    n = len(xs)

    def arr(a, dtype=wp.float32):
        return wp.array(np.ascontiguousarray(a, dtype=np.float32), dtype=dtype, device=device)

    alpha = np.ones(n) if alpha is None else alpha
    z = np.zeros(n) if z is None else z
    weight = np.ones(n) if weight is None else weight
    wp.launch(add_samples_at, dim=n, device=device,
              inputs=[df, group, arr(xs), arr(ys), arr(np.broadcast_to(xyz, (n, 3)), wp.vec3),
                      arr(alpha), arr(z), arr(weight), mode])
