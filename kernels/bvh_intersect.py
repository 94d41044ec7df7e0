"""Batch ray queries over arrays (tests, benchmarks, wavefront stages): intersect_closest* write one Hit per
ray, intersect_shadow* one 0/1 flag per ray. Rays are (origin, direction) arrays plus tmin/tmax/time arrays.
One kernel per traversal mode (bvh_traverse MODE_*): the plain names compile everything in (quadrics,
motion), *_triangles serve scenes of static mesh instances only (Accel.triangles_only; fewer registers),
*_flat scenes of one static identity mesh instance (Accel.flat; fewest), *_static scenes without
MotionInstance (quadrics kept).
"""

import warp as wp

from luxwarp.kernels.bvh_traverse import MODE_FLAT, MODE_GENERAL, MODE_STATIC, MODE_TRIANGLES, Hit, Accel, traverse

wp.set_module_options({"enable_backward": False})


def _closest_kernel(mode: int):
    MODE = wp.constant(mode)

    @wp.kernel
    def intersect_closest(accel: Accel, origins: wp.array(dtype=wp.vec3), directions: wp.array(dtype=wp.vec3),
                          tmin: wp.array(dtype=float), tmax: wp.array(dtype=float), time: wp.array(dtype=float),
                          hits: wp.array(dtype=Hit)):  # fmt: skip
        i = wp.tid()
        hits[i] = traverse(accel, origins[i], directions[i], tmin[i], tmax[i], time[i], 0, MODE)

    return intersect_closest


def _shadow_kernel(mode: int):
    MODE = wp.constant(mode)

    @wp.kernel
    def intersect_shadow(accel: Accel, origins: wp.array(dtype=wp.vec3), directions: wp.array(dtype=wp.vec3),
                         tmin: wp.array(dtype=float), tmax: wp.array(dtype=float), time: wp.array(dtype=float),
                         occluded: wp.array(dtype=wp.int32)):  # fmt: skip
        i = wp.tid()
        occluded[i] = traverse(accel, origins[i], directions[i], tmin[i], tmax[i], time[i], 1, MODE).hit

    return intersect_shadow


intersect_closest = _closest_kernel(int(MODE_GENERAL))
intersect_shadow = _shadow_kernel(int(MODE_GENERAL))
intersect_closest_triangles = _closest_kernel(int(MODE_TRIANGLES))
intersect_shadow_triangles = _shadow_kernel(int(MODE_TRIANGLES))
intersect_closest_flat = _closest_kernel(int(MODE_FLAT))
intersect_shadow_flat = _shadow_kernel(int(MODE_FLAT))
intersect_closest_static = _closest_kernel(int(MODE_STATIC))
intersect_shadow_static = _shadow_kernel(int(MODE_STATIC))
