"""Sampler dispatch: `SamplerParams` (built by `luxwarp.render.samplers.make_sampler`) and
`sampler_get(s, pixel, sample_index, dim) -> float in [0,1)`, the one entry point kernels use.
The dimension layout below is shared by every integrator: lowdiscrepancy stratifies each
dimension and each pair (2k, 2k+1) jointly, so keep 2-D quantities on such pairs.
"""

import warp as wp

from .lowdiscrepancy import lowdiscrepancy_key, lowdiscrepancy_sample, lowdiscrepancy_sample_keyed
from .random import random_sample, random_sample_keyed, sample_key
from ..features import KF_ALL, KF_LOWDISCREPANCY, KF_RANDOM, has

wp.set_module_options({"enable_backward": False})

SAMPLER_RANDOM = wp.constant(0)
SAMPLER_LOWDISCREPANCY = wp.constant(1)

# dimension layout (Python ints: use them as literals in kernels or pass them in)
DIM_IMAGE_X = 0  # offset inside the pixel
DIM_IMAGE_Y = 1
DIM_LENS_U = 2
DIM_LENS_V = 3
DIM_TIME = 4
DIM_WAVELENGTHS = 5
DIM_FIRST_FREE = 6  # integrators: bounce b uses DIM_FIRST_FREE + b * (its dims per bounce) ...


@wp.struct
class SamplerParams:
    type: int  # SAMPLER_*
    seed: int  # the render seed
    pixelsamples: int  # samples per pixel per pass (a power of two for lowdiscrepancy)
    log2_pixelsamples: int  # lowdiscrepancy: log2(pixelsamples)


@wp.func
def sample_dimension(sampler_type: int, seed: int, pixel: int, sample_index: int, dim: int,
                     log2_pixelsamples: int) -> float:
    """Value of dimension `dim` of sample `sample_index` (counted over all passes) of `pixel`."""
    if sampler_type == SAMPLER_LOWDISCREPANCY:
        return lowdiscrepancy_sample(seed, pixel, sample_index, dim, log2_pixelsamples)
    return random_sample(seed, pixel, sample_index, dim)


@wp.func
def sampler_get(s: SamplerParams, pixel: int, sample_index: int, dim: int) -> float:
    return sample_dimension(s.type, s.seed, pixel, sample_index, dim, s.log2_pixelsamples)


@wp.func
def lowdiscrepancy_in(s: SamplerParams, kf: int) -> int:
    """1 if s is lowdiscrepancy; a constant when the kernel's features (kf) hold one sampler only."""
    if has(kf, KF_RANDOM) == 0:
        return 1
    if has(kf, KF_LOWDISCREPANCY) == 0:
        return 0
    return wp.where(s.type == SAMPLER_LOWDISCREPANCY, 1, 0)


@wp.func
def sampler_key(s: SamplerParams, pixel: int, sample_index: int, kf: int) -> wp.uint32:
    """Hash of everything but the dimension, computed once per sample (a fast path):
    sampler_get_keyed(s, sampler_key(s, p, i, kf), i, d, kf) == sampler_get(s, p, i, d).
    kf: the kernel's features (features.py)."""
    if lowdiscrepancy_in(s, kf) != 0:
        return lowdiscrepancy_key(s.seed, pixel, sample_index, s.log2_pixelsamples)
    return sample_key(s.seed, pixel, sample_index)


@wp.func
def sampler_get_keyed(s: SamplerParams, key: wp.uint32, sample_index: int, dim: int, kf: int) -> float:
    if lowdiscrepancy_in(s, kf) != 0:
        return lowdiscrepancy_sample_keyed(key, sample_index, dim, s.log2_pixelsamples)
    return random_sample_keyed(key, dim)


@wp.kernel
def fill_samples(s: SamplerParams, pixels: wp.array(dtype=int), sample_start: int,
                 out: wp.array3d(dtype=float)):
    """out[p, k, d] = sampler_get(s, pixels[p], sample_start + k, d)."""
    p, k, d = wp.tid()
    out[p, k, d] = sampler_get(s, pixels[p], sample_start + k, d)


@wp.kernel
def fill_samples_keyed(s: SamplerParams, pixels: wp.array(dtype=int), sample_start: int,
                       out: wp.array3d(dtype=float)):
    """As `fill_samples`, one key per (pixel, sample) and a loop over the dimensions."""
    p, k = wp.tid()
    index = sample_start + k
    key = sampler_key(s, pixels[p], index, KF_ALL)
    for d in range(out.shape[2]):
        out[p, k, d] = sampler_get_keyed(s, key, index, d, KF_ALL)
