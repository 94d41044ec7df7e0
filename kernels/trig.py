"""sin and cos of the bounded angles sampling makes (2 pi u, lens and blade angles, lat-long
directions): one call for both.

On CUDA, nvcc's sinf/cosf carry a slow path for huge arguments (Payne-Hanek reduction: a local table
and ~3 KB of code per inlined call). The path kernel inlines about 29 calls, which made its code
85 KB larger (227 KB of SASS for sm_90). Here the angle is reduced to [-pi, pi] and the hardware
approximation does the rest: absolute error below 1e-6 for |x| up to about 1e3, ample for a
direction. On the CPU it is sinf/cosf, as wp.sin/wp.cos.
"""

import warp as wp

wp.set_module_options({"enable_backward": False})


@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
float r = fmaf(-rintf(x * 0.15915494309189535f), 6.283185307179586f, x);
float s, c;
__sincosf(r, &s, &c);
return wp::vec2(s, c);
#else
return wp::vec2(wp::sin(x), wp::cos(x));
#endif
"""
)
def sin_cos(x: float) -> wp.vec2:
    """(sin x, cos x) for an angle of moderate size (|x| <~ 1e3)."""
    ...
