"""Shared by the camera tests: LuxRender's LookAt as a matrix, and Camera entities
built from keyword parameters without going through the parser."""

import numpy as np

from luxwarp.lxs.errors import FileLoc
from luxwarp.lxs.params import Param, ParamSet
from luxwarp.scene.description import Camera


def look_at(eye, target, up):
    """world_from_camera of LuxRender's LookAt: columns (d x up, up', d, eye)."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    d = (target - eye) / np.linalg.norm(target - eye)
    r = np.cross(d, up)
    r /= np.linalg.norm(r)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = r, np.cross(r, d), d, eye
    return m


def camera(type_="perspective", world_from_camera=None, **params):
    ps = ParamSet()
    for name, value in params.items():
        if isinstance(value, str):
            ps.add(Param("string", name, [value], FileLoc("t")))
        elif isinstance(value, bool):
            ps.add(Param("bool", name, ["true" if value else "false"], FileLoc("t")))
        elif isinstance(value, int):
            ps.add(Param("integer", name, np.array([value], float), FileLoc("t")))
        else:
            ps.add(Param("float", name, np.atleast_1d(np.asarray(value, float)), FileLoc("t")))
    w = np.eye(4) if world_from_camera is None else world_from_camera
    return Camera("camera", type_, ps, FileLoc("t"), world_from_camera=w)
