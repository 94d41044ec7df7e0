"""Batch ray queries over arrays (tests, benchmarks, wavefront stages): intersect_closest writes one Hit per
ray, intersect_shadow one 0/1 flag per ray. Rays are (origin, direction) arrays plus tmin/tmax/time arrays.
The *_triangles variants serve scenes of static mesh instances only (Accel.triangles_only; fewer registers),
the *_flat ones scenes of one static identity mesh instance (Accel.flat; fewest).
"""

import warp as wp

from luxwarp.kernels.bvh_traverse import (Accel, Hit, trace_closest, trace_closest_flat, trace_closest_triangles,
                                          trace_shadow, trace_shadow_flat, trace_shadow_triangles)  # fmt: skip

wp.set_module_options({"enable_backward": False})


@wp.kernel
def intersect_closest(
    accel: Accel,
    origins: wp.array(dtype=wp.vec3),
    directions: wp.array(dtype=wp.vec3),
    tmin: wp.array(dtype=float),
    tmax: wp.array(dtype=float),
    time: wp.array(dtype=float),
    hits: wp.array(dtype=Hit),
):
    i = wp.tid()
    hits[i] = trace_closest(accel, origins[i], directions[i], tmin[i], tmax[i], time[i])


@wp.kernel
def intersect_shadow(
    accel: Accel,
    origins: wp.array(dtype=wp.vec3),
    directions: wp.array(dtype=wp.vec3),
    tmin: wp.array(dtype=float),
    tmax: wp.array(dtype=float),
    time: wp.array(dtype=float),
    occluded: wp.array(dtype=wp.int32),
):
    i = wp.tid()
    occluded[i] = trace_shadow(accel, origins[i], directions[i], tmin[i], tmax[i], time[i])


@wp.kernel
def intersect_closest_triangles(
    accel: Accel,
    origins: wp.array(dtype=wp.vec3),
    directions: wp.array(dtype=wp.vec3),
    tmin: wp.array(dtype=float),
    tmax: wp.array(dtype=float),
    time: wp.array(dtype=float),
    hits: wp.array(dtype=Hit),
):
    i = wp.tid()
    hits[i] = trace_closest_triangles(accel, origins[i], directions[i], tmin[i], tmax[i], time[i])


@wp.kernel
def intersect_shadow_triangles(
    accel: Accel,
    origins: wp.array(dtype=wp.vec3),
    directions: wp.array(dtype=wp.vec3),
    tmin: wp.array(dtype=float),
    tmax: wp.array(dtype=float),
    time: wp.array(dtype=float),
    occluded: wp.array(dtype=wp.int32),
):
    i = wp.tid()
    occluded[i] = trace_shadow_triangles(accel, origins[i], directions[i], tmin[i], tmax[i], time[i])



@wp.kernel
def intersect_closest_flat(
    accel: Accel,
    origins: wp.array(dtype=wp.vec3),
    directions: wp.array(dtype=wp.vec3),
    tmin: wp.array(dtype=float),
    tmax: wp.array(dtype=float),
    time: wp.array(dtype=float),
    hits: wp.array(dtype=Hit),
):
    i = wp.tid()
    hits[i] = trace_closest_flat(accel, origins[i], directions[i], tmin[i], tmax[i], time[i])


@wp.kernel
def intersect_shadow_flat(
    accel: Accel,
    origins: wp.array(dtype=wp.vec3),
    directions: wp.array(dtype=wp.vec3),
    tmin: wp.array(dtype=float),
    tmax: wp.array(dtype=float),
    time: wp.array(dtype=float),
    occluded: wp.array(dtype=wp.int32),
):
    i = wp.tid()
    occluded[i] = trace_shadow_flat(accel, origins[i], directions[i], tmin[i], tmax[i], time[i])
