"""Camera rays (LuxRender 0.8 cameras): a continuous raster position plus lens and time
samples in [0,1) -> one world-space ray (`CameraRay`: origin, unit direction, tmin/tmax from
hither/yon, time, weight, valid). `CameraParams` is built on the host by
`luxwarp.render.camera.make_camera`. Types: perspective (thin lens, polygonal aperture),
orthographic (no lens, as 0.8), environment (0.8's lat-long, +x at 1/4 width), realistic (black, as 0.8).
"""

import warp as wp

from .features import KF_ALL, KF_CAMERA, has
from .trig import sin_cos

wp.set_module_options({"enable_backward": False})

CAMERA_PERSPECTIVE = wp.constant(0)
CAMERA_ORTHOGRAPHIC = wp.constant(1)
CAMERA_ENVIRONMENT = wp.constant(2)
CAMERA_REALISTIC = wp.constant(3)  # LuxRender 0.8 rejects every ray: renders black

# lens radius distributions for polygonal apertures (`distribution`, used only with blades >= 3)
LENS_UNIFORM = wp.constant(0)
LENS_EXPONENTIAL = wp.constant(1)
LENS_INVERSE_EXPONENTIAL = wp.constant(2)
LENS_GAUSSIAN = wp.constant(3)
LENS_INVERSE_GAUSSIAN = wp.constant(4)

SHUTTER_UNIFORM = wp.constant(0)
SHUTTER_GAUSSIAN = wp.constant(1)

PI = wp.constant(3.14159265358979323846)
SQRT2 = wp.constant(1.41421356237309504880)


@wp.struct
class CameraParams:
    type: int  # CAMERA_*
    xres: float  # full film resolution in pixels (raster space; the crop does not change it)
    yres: float
    screen: wp.vec4  # screen window (x0, x1, y0, y1); raster (0,0) = (x0, y1) (top-left)
    tan_half_fov: float  # perspective: tan(fov/2), fov across the shorter side
    hither: float  # near clip, camera units along the view axis (perspective) or the ray
    yon: float  # far clip
    lens_radius: float  # perspective thin lens; 0 = pinhole
    focal_distance: float  # distance of the (planar) focus surface along camera +z
    blades: int  # < 3: round aperture (concentric disk); n >= 3: n-gon
    distribution: int  # LENS_*, radius distribution of polygonal apertures
    power: float  # exponent of the exponential distributions
    cos_half_blade: float  # cos(pi / blades): edge-midpoint radius of the unit n-gon
    shutter_open: float  # ray times lie in [shutter_open, shutter_close]
    shutter_close: float
    shutter_distribution: int  # SHUTTER_*
    env_x_sign: float  # environment: +1 = 0.8 (+x at u = 1/4, mirrored), -1 = 1.x (+x at 3/4)
    world_from_camera: wp.mat44  # camera-to-world at shutter open (static cameras: always)
    motion: int  # 1: interpolate camera_from_world (decomposed) from open to close
    translate0: wp.vec3  # camera_from_world = T * R * S at open (0) and close (1)
    translate1: wp.vec3
    rotate0: wp.quat
    rotate1: wp.quat
    scale0: wp.mat33
    scale1: wp.mat33


@wp.struct
class CameraRay:
    o: wp.vec3  # world-space origin
    d: wp.vec3  # world-space unit direction
    tmin: float  # valid ray segment (world units along d): hither ...
    tmax: float  # ... yon
    time: float  # shutter time, for motion blur
    weight: float  # importance weight (1 for every 0.8 camera)
    valid: int  # 0: no ray (realistic camera); the sample contributes black


@wp.func
def inverse_normal_cdf(u: float) -> float:
    """Phi^-1(u), the standard normal quantile (-inf at 0)."""
    return SQRT2 * wp.erfinv(2.0 * u - 1.0)


@wp.func
def concentric_disk(u1: float, u2: float) -> wp.vec2:
    """Shirley-Chiu: unit square -> unit disk, area-preserving, continuous."""
    sx = 2.0 * u1 - 1.0
    sy = 2.0 * u2 - 1.0
    if sx == 0.0 and sy == 0.0:
        return wp.vec2(0.0, 0.0)
    r = float(0.0)
    theta = float(0.0)
    if wp.abs(sx) > wp.abs(sy):
        r = sx
        theta = (PI / 4.0) * (sy / sx)
    else:
        r = sy
        theta = PI / 2.0 - (PI / 4.0) * (sx / sy)
    sico = sin_cos(theta)
    return wp.vec2(r * sico[1], r * sico[0])


@wp.func
def lens_radius_warp(distribution: int, power: float, u: float) -> float:
    """g(u) of 0.8's polygonal aperture; the radius is sqrt(g(u)) times the polygon edge."""
    g = u
    if distribution == LENS_EXPONENTIAL:
        g = wp.clamp(-wp.log(u) / power, 0.0, 1.0)
    elif distribution == LENS_INVERSE_EXPONENTIAL:
        g = wp.clamp(1.0 + wp.log(u) / power, 0.0, 1.0)
    elif distribution == LENS_GAUSSIAN:
        g = wp.clamp(inverse_normal_cdf(u), 0.0, 1.0)
    elif distribution == LENS_INVERSE_GAUSSIAN:
        g = wp.clamp(1.0 - inverse_normal_cdf(u), 0.0, 1.0)
    return g


@wp.func
def sample_lens(cam: CameraParams, u1: float, u2: float) -> wp.vec2:
    """A point of the unit aperture (multiply by lens_radius): a disk, or an n-gon whose
    edge midpoints lie at angles 2 pi m / n and vertices at (2m+1) pi / n."""
    if cam.blades < 3:
        return concentric_disk(u1, u2)  # 0.8 ignores `distribution` here
    theta = 2.0 * PI * u2
    h = PI / float(cam.blades)
    k = int(wp.floor(theta / h))
    rho = theta - float(k) * h
    if k % 2 == 1:
        rho = float(k + 1) * h - theta
    r = cam.cos_half_blade / sin_cos(rho)[1] * wp.sqrt(lens_radius_warp(cam.distribution, cam.power, u1))
    sico = sin_cos(theta)
    return wp.vec2(r * sico[1], r * sico[0])


@wp.func
def shutter_time(cam: CameraParams, u: float, kf: int) -> float:
    s = u
    if has(kf, KF_CAMERA) != 0 and cam.shutter_distribution == SHUTTER_GAUSSIAN:
        x = inverse_normal_cdf(u)
        if wp.abs(x) > 2.0:  # 0.8 folds the tails back near the centre this way
            x = inverse_normal_cdf(0.5 + u - wp.round(u))
        s = wp.clamp(x / 4.0 + 0.5, 0.0, 1.0)
    return cam.shutter_open + s * (cam.shutter_close - cam.shutter_open)


@wp.func
def camera_to_world_at(cam: CameraParams, time: float, kf: int) -> wp.mat44:
    """world_from_camera at `time`; motion interpolates the decomposed camera_from_world."""
    if has(kf, KF_CAMERA) == 0 or cam.motion == 0:
        return cam.world_from_camera
    span = cam.shutter_close - cam.shutter_open
    s = float(0.0)
    if span > 0.0:
        s = wp.clamp((time - cam.shutter_open) / span, 0.0, 1.0)
    t = wp.lerp(cam.translate0, cam.translate1, s)
    r = wp.quat_to_matrix(wp.quat_slerp(cam.rotate0, cam.rotate1, s))
    m = r * (cam.scale0 * (1.0 - s) + cam.scale1 * s)
    cfw = wp.mat44(m[0, 0], m[0, 1], m[0, 2], t[0],
                   m[1, 0], m[1, 1], m[1, 2], t[1],
                   m[2, 0], m[2, 1], m[2, 2], t[2],
                   0.0, 0.0, 0.0, 1.0)
    return wp.inverse(cfw)


@wp.func
def raster_to_screen(cam: CameraParams, raster_x: float, raster_y: float) -> wp.vec2:
    """Raster (origin top-left, y down, full resolution) -> screen window coordinates."""
    sx = cam.screen[0] + (raster_x / cam.xres) * (cam.screen[1] - cam.screen[0])
    sy = cam.screen[3] - (raster_y / cam.yres) * (cam.screen[3] - cam.screen[2])
    return wp.vec2(sx, sy)


@wp.func
def generate_camera_ray(cam: CameraParams, raster_x: float, raster_y: float, lens_u: float,
                        lens_v: float, time_u: float, kf: int) -> CameraRay:
    """The eye ray through a raster position (continuous, full-image pixels). kf: the kernel's
    features (features.py); without KF_CAMERA the camera must be a static pinhole perspective."""
    ray = CameraRay()
    ray.time = shutter_time(cam, time_u, kf)
    ray.weight = 1.0
    ray.valid = 1
    o = wp.vec3(0.0, 0.0, 0.0)  # camera space
    d = wp.vec3(0.0, 0.0, 1.0)
    tmin = cam.hither
    tmax = cam.yon
    if has(kf, KF_CAMERA) == 0 or cam.type == CAMERA_PERSPECTIVE:
        s = raster_to_screen(cam, raster_x, raster_y)
        d = wp.vec3(s[0] * cam.tan_half_fov, s[1] * cam.tan_half_fov, 1.0)
        if has(kf, KF_CAMERA) != 0 and cam.lens_radius > 0.0:
            lens = cam.lens_radius * sample_lens(cam, lens_u, lens_v)
            o = wp.vec3(lens[0], lens[1], 0.0)
            # towards F = d * focal_distance (the pixel's point on the focal plane), written
            # as d - o / focal_distance so that the 1e30 default does not overflow
            d = d - o / cam.focal_distance
        d = wp.normalize(d)
        tmin = cam.hither / d[2]  # planar clipping along the view axis
        tmax = cam.yon / d[2]
    elif cam.type == CAMERA_ORTHOGRAPHIC:
        s = raster_to_screen(cam, raster_x, raster_y)
        o = wp.vec3(s[0], s[1], 0.0)
    elif cam.type == CAMERA_ENVIRONMENT:
        # 0.8's sharp lat-long mapping; theta from camera +y, image centre = +z
        theta = PI * raster_y / cam.yres
        phi = 2.0 * PI * raster_x / cam.xres
        sct = sin_cos(theta)
        scp = sin_cos(phi)
        d = wp.vec3(cam.env_x_sign * sct[0] * scp[0], sct[1], -sct[0] * scp[1])
    else:
        ray.valid = 0  # realistic: 0.8's sample function always fails
        ray.weight = 0.0
    m = camera_to_world_at(cam, ray.time, kf)
    dw = wp.transform_vector(m, d)
    scale = wp.length(dw)  # keeps the clip points where they are under scaled transforms
    ray.o = wp.transform_point(m, o)
    ray.d = dw / scale
    ray.tmin = tmin * scale
    ray.tmax = tmax * scale
    return ray


@wp.kernel
def generate_camera_rays(cam: CameraParams, raster: wp.array(dtype=wp.vec2), lens: wp.array(dtype=wp.vec2),
                         time_u: wp.array(dtype=float), out_o: wp.array(dtype=wp.vec3),
                         out_d: wp.array(dtype=wp.vec3), out_extra: wp.array(dtype=wp.vec4),
                         out_valid: wp.array(dtype=int)):
    """One ray per entry; out_extra = (tmin, tmax, time, weight). For tests and previews."""
    i = wp.tid()
    r = raster[i]
    l = lens[i]
    ray = generate_camera_ray(cam, r[0], r[1], l[0], l[1], time_u[i], KF_ALL)
    out_o[i] = ray.o
    out_d[i] = ray.d
    out_extra[i] = wp.vec4(ray.tmin, ray.tmax, ray.time, ray.weight)
    out_valid[i] = ray.valid
