"""Camera factory: the scene's `Camera` entity + full film resolution -> the device
`CameraParams` struct of `luxwarp.kernels.camera` (LuxRender 0.8 semantics, fact sheet §3),
plus the host side of `autofocus` (one centre ray, traced by a caller-supplied function).
Warnings go to a `Diagnostics`; nothing is printed. Warp is imported inside the functions.

Parameters read (Lux type, 0.8 default):
  all:          hither float 1e-3 (>= 1e-4), yon float 1e30, shutteropen float 0, shutterclose float 1,
                shutterdistribution string "uniform"|"gaussian", frameaspectratio float xres/yres,
                screenwindow float[4] (see `default_screen_window`)
  perspective:  fov float 90 (across the shorter side), lensradius float 0, focaldistance float 1e30,
                autofocus bool false, blades integer 0, distribution string "uniform", power integer 3
  orthographic: lensradius/focaldistance/autofocus parsed, no depth of field (as 0.8)
  environment:  lat-long over the whole raster with 0.8's x sign (mirrored; `environment_1x` flips it)
  realistic:    renders black, as 0.8 does (a warning says so)
"""

from __future__ import annotations

import math

import numpy as np

from ..lxs.errors import Diagnostics

CAMERA_TYPES = {"perspective": 0, "orthographic": 1, "environment": 2, "realistic": 3}
LENS_DISTRIBUTIONS = {"uniform": 0, "exponential": 1, "inverse exponential": 2, "gaussian": 3,
                      "inverse gaussian": 4}
SHUTTER_DISTRIBUTIONS = {"uniform": 0, "gaussian": 1}
MAX_YON = 1e30
MIN_HITHER = 1e-4


def default_screen_window(frame_aspect: float) -> tuple:
    """(x0, x1, y0, y1): the shorter side spans [-1, 1] (so fov is across it)."""
    f = float(frame_aspect)
    if f > 1.0:
        return (-f, f, -1.0, 1.0)
    return (-1.0, 1.0, -1.0 / f, 1.0 / f)


def _value(entity, name: str, type_word: str, default):
    """A one-element parameter as 0.8 looks it up (name and type; arrays of != 1 element
    are ignored), else the registry's 0.8 default, else `default`."""
    if entity is None:
        return default
    p = entity.params.get(name, type_word)
    if p is not None and p.count == 1:
        v = p.values[0]
        if type_word == "float":
            return float(v)
        if type_word == "integer":
            return int(float(v))
        if type_word == "bool":
            return v == "true"
        return v
    spec = entity.spec.params.get(name) if getattr(entity, "spec", None) is not None else None
    if spec is not None and spec.default is not None and not isinstance(spec.default, (list, tuple)):
        return spec.default
    return default


def _mat44(m):
    import warp as wp

    return wp.mat44(*[float(x) for x in np.asarray(m, dtype=np.float64).ravel()])


def _mat33(m):
    import warp as wp

    return wp.mat33(*[float(x) for x in np.asarray(m, dtype=np.float64).ravel()])


def decompose(m: np.ndarray):
    """4x4 affine -> (translation, rotation quaternion (x, y, z, w), 3x3 scale/stretch S)
    with m[:3,:3] = R(q) @ S (polar decomposition; a mirror stays inside S so R is proper)."""
    m = np.asarray(m, dtype=np.float64)
    a = m[:3, :3]
    sign = -1.0 if np.linalg.det(a) < 0 else 1.0
    r = sign * a
    for _ in range(100):
        r_next = 0.5 * (r + np.linalg.inv(r).T)
        if np.max(np.abs(r_next - r)) < 1e-12:
            r = r_next
            break
        r = r_next
    s = r.T @ a
    return m[:3, 3].copy(), _quat_from_matrix(r), s


def _quat_from_matrix(r: np.ndarray) -> np.ndarray:
    tr = np.trace(r)
    if tr > 0:
        k = math.sqrt(tr + 1.0) * 2.0
        q = [(r[2, 1] - r[1, 2]) / k, (r[0, 2] - r[2, 0]) / k, (r[1, 0] - r[0, 1]) / k, 0.25 * k]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k_ = (i + 1) % 3, (i + 2) % 3
        k = math.sqrt(1.0 + r[i, i] - r[j, j] - r[k_, k_]) * 2.0
        q = [0.0, 0.0, 0.0, (r[k_, j] - r[j, k_]) / k]
        q[i] = 0.25 * k
        q[j] = (r[j, i] + r[i, j]) / k
        q[k_] = (r[k_, i] + r[i, k_]) / k
    q = np.asarray(q)
    return q / np.linalg.norm(q)


def make_camera(camera, xresolution, yresolution=None, diagnostics: Diagnostics | None = None, *,
                focal_distance: float | None = None, environment_1x: bool = False):
    """CameraParams for `camera` (a `luxwarp.scene.description.Camera`, or None for 0.8's
    default perspective camera at the origin) on a film of the FULL resolution given
    (not the crop): two numbers, or a film object with `.xres`/`.yres` in place of
    `xresolution` (luxwarp.film.Film). `focal_distance` overrides the file's (e.g. the
    autofocus result). Camera motion uses `camera.world_from_camera_end` when present."""
    from luxwarp.kernels import camera as kc

    if yresolution is None or not isinstance(yresolution, (int, float, np.integer, np.floating)):
        if diagnostics is None and isinstance(yresolution, Diagnostics):
            diagnostics = yresolution  # make_camera(camera, film, diagnostics)
        xresolution, yresolution = xresolution.xres, xresolution.yres

    diag = diagnostics if diagnostics is not None else Diagnostics()
    loc = getattr(camera, "loc", None)
    # a camera from the loader was validated: the registry (and the scene builder, for
    # endtransform) already warned about its bad choices and the realistic type
    validated = getattr(camera, "spec", None) is not None
    type_name = camera.type if camera is not None else "perspective"
    if type_name not in CAMERA_TYPES:
        diag.warning(loc, f'unknown camera type "{type_name}"; using "perspective"')
        type_name = "perspective"
    cam = kc.CameraParams()
    cam.type = CAMERA_TYPES[type_name]
    cam.xres, cam.yres = float(xresolution), float(yresolution)

    # -- screen window (perspective, orthographic) --------------------------------------------
    f = _value(camera, "frameaspectratio", "float", None)
    if f is None or f <= 0:
        f = float(xresolution) / float(yresolution)
    window = default_screen_window(f)
    p = camera.params.get("screenwindow", "float") if camera is not None else None
    if p is not None:
        if len(p.values) == 4:
            window = tuple(float(v) for v in p.values)
        else:
            diag.warning(p.loc, f'"screenwindow" needs exactly 4 values, got {len(p.values)}; ignored (as 0.8)')
    cam.screen = _vec4(window)
    # fov outside (0, 180) is the registry's warning; the same tan() as 0.8 then flips/zooms
    fov = _value(camera, "fov", "float", 90.0) if type_name == "perspective" else 90.0
    cam.tan_half_fov = math.tan(math.radians(fov) / 2.0)

    # -- clipping ----------------------------------------------------------------------------
    hither = _value(camera, "hither", "float", 1e-3)
    yon = _value(camera, "yon", "float", MAX_YON)
    if type_name != "realistic":
        hither = max(hither, MIN_HITHER)
    yon = min(yon, MAX_YON)
    if type_name == "perspective":
        yon = max(yon, hither)
    cam.hither, cam.yon = hither, yon

    _set_lens(cam, camera, type_name, diag, focal_distance, validated)
    _set_shutter_and_motion(cam, camera, diag, validated)
    cam.env_x_sign = -1.0 if environment_1x else 1.0
    if type_name == "realistic" and not validated:
        diag.warning(loc, 'the "realistic" camera is not functional in LuxRender 0.8 (every camera ray is '
                          'rejected); luxwarp renders it black as 0.8 does. Use "perspective" instead.')
    return cam


def _vec4(v):
    import warp as wp

    return wp.vec4(*[float(x) for x in v])


def _set_lens(cam, camera, type_name, diag, focal_distance, validated=False):
    loc = getattr(camera, "loc", None)
    radius = _value(camera, "lensradius", "float", 0.0)
    fd = _value(camera, "focaldistance", "float", 1e30)
    if focal_distance is not None:
        fd = float(focal_distance)
    blades = _value(camera, "blades", "integer", 0)
    power = _value(camera, "power", "integer", 3)
    dist_name = _value(camera, "distribution", "string", "uniform")
    if dist_name not in LENS_DISTRIBUTIONS:
        if not validated:
            diag.warning(loc, f'unknown lens distribution "{dist_name}"; using "uniform"')
        dist_name = "uniform"
    if type_name != "perspective":
        if radius > 0.0 and type_name in ("orthographic", "environment"):
            diag.warning(loc, f"{type_name} camera: lensradius is ignored (LuxRender 0.8 has no depth "
                              "of field for it)")
        radius = 0.0
    if radius > 0.0 and fd <= 0.0:
        diag.warning(loc, f"focaldistance {fd:g} <= 0 with a lens: using pinhole rays")
        radius = 0.0
    cam.lens_radius = max(radius, 0.0)
    cam.focal_distance = fd if fd > 0.0 else 1e30
    cam.blades = int(blades)
    cam.distribution = LENS_DISTRIBUTIONS[dist_name]
    cam.power = float(power)  # 0 is kept: the exponential radii then clamp to 1 (or 0) as in 0.8
    cam.cos_half_blade = math.cos(math.pi / blades) if blades >= 3 else 1.0


def _set_shutter_and_motion(cam, camera, diag, validated=False):
    loc = getattr(camera, "loc", None)
    cam.shutter_open = _value(camera, "shutteropen", "float", 0.0)
    cam.shutter_close = _value(camera, "shutterclose", "float", 1.0)
    name = _value(camera, "shutterdistribution", "string", "uniform")
    if name not in SHUTTER_DISTRIBUTIONS:
        if not validated:
            diag.warning(loc, f'unknown shutterdistribution "{name}"; using "uniform" (as 0.8)')
        name = "uniform"
    cam.shutter_distribution = SHUTTER_DISTRIBUTIONS[name]

    world_from_camera = camera.world_from_camera if camera is not None else np.eye(4)
    cam.world_from_camera = _mat44(world_from_camera)
    end = getattr(camera, "world_from_camera_end", None)
    end_name = _value(camera, "endtransform", "string", "")
    if end is None and end_name and not hasattr(camera, "world_from_camera_end"):
        diag.warning(loc, f'camera "endtransform" "{end_name}": the end transform is not available; '
                          "the camera does not move")
    t0, q0, s0 = decompose(np.linalg.inv(world_from_camera))
    t1, q1, s1 = (t0, q0, s0) if end is None else decompose(np.linalg.inv(end))
    if np.dot(q0, q1) < 0:
        q1 = -q1  # slerp the short way
    # 0.8: motion is off when both ends decompose to the same values
    same = np.allclose(t0, t1) and np.allclose(q0, q1) and np.allclose(s0, s1)
    cam.motion = 0 if same else 1
    import warp as wp

    cam.translate0, cam.translate1 = wp.vec3(*t0), wp.vec3(*t1)
    cam.rotate0, cam.rotate1 = wp.quat(*q0), wp.quat(*q1)
    cam.scale0, cam.scale1 = _mat33(s0), _mat33(s1)


# -- autofocus -------------------------------------------------------------------------------

def wants_autofocus(camera) -> bool:
    """True for a perspective camera with `autofocus` on and a lens (without one the focal
    distance changes nothing, so the driver may skip the ray)."""
    if camera is None or camera.type != "perspective" or not _value(camera, "autofocus", "bool", False):
        return False
    return _value(camera, "lensradius", "float", 0.0) > 0.0


def autofocus_raster(sample_extent) -> tuple:
    """0.8's autofocus raster point: half the sample extent's size, NOT offset by its start
    (so it is off-centre with a crop window or a wide filter; fact sheet §3.3). 0.8 halves
    the integer sizes in integer arithmetic (perspective.cpp AutoFocus), so odd sizes
    round down."""
    x0, x1, y0, y1 = (int(v) for v in sample_extent)
    return (float((x1 - x0) // 2), float((y1 - y0) // 2))


def pinhole_ray(cam, raster_x: float, raster_y: float):
    """Host copy of the perspective pinhole ray (static camera): (o, d, tmin, tmax), world."""
    return _pinhole_ray(cam, raster_x, raster_y)[:4]


def _pinhole_ray(cam, raster_x, raster_y):
    x0, x1, y0, y1 = (float(v) for v in cam.screen)
    sx = x0 + raster_x / cam.xres * (x1 - x0)
    sy = y1 - raster_y / cam.yres * (y1 - y0)
    d = np.array([sx * cam.tan_half_fov, sy * cam.tan_half_fov, 1.0])
    d /= np.linalg.norm(d)
    m = np.array(cam.world_from_camera, dtype=np.float64).reshape(4, 4)
    dw = m[:3, :3] @ d
    scale = np.linalg.norm(dw)
    return m[:3, 3].copy(), dw / scale, cam.hither / d[2] * scale, cam.yon / d[2] * scale, scale


def autofocus_distance(cam, sample_extent, trace_fn, diagnostics: Diagnostics | None = None, loc=None):
    """Focal distance from one ray at `autofocus_raster(sample_extent)`: the hit distance
    from the ray's hither-plane point. `trace_fn(o, d, tmin, tmax) -> t or None` (world
    space, t along the unit d). On a miss: warning, returns None (keep the file's value)."""
    o, d, tmin, tmax, scale = _pinhole_ray(cam, *autofocus_raster(sample_extent))
    t = trace_fn(o, d, tmin, tmax)
    if t is None or not (tmin <= t <= tmax):
        if diagnostics is not None:
            diagnostics.warning(loc, "autofocus: the centre ray hits nothing; keeping focaldistance")
        return None
    return float(t - tmin) / scale  # camera units, like focaldistance


def apply_autofocus(cam, camera, sample_extent, trace_fn, diagnostics: Diagnostics | None = None) -> bool:
    """If `camera` asks for autofocus (and has a lens), set cam.focal_distance from
    `autofocus_distance`; True when it changed. For the driver, after the accel is built."""
    if not wants_autofocus(camera):
        return False
    dist = autofocus_distance(cam, sample_extent, trace_fn, diagnostics, getattr(camera, "loc", None))
    if dist is None or dist <= 0.0:
        return False
    cam.focal_distance = dist
    return True
