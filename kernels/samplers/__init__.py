"""Samplers: the random numbers of each sample as a pure function of
(seed, pixel, sample index, dimension) -> [0, 1). `sampler_get` dispatches on
`SamplerParams.type` (random, lowdiscrepancy); `fill_samples` tabulates values.
The dimension layout shared by all kernels is DIM_* (see `sampler.py`).
"""

from .sampler import (DIM_FIRST_FREE, DIM_IMAGE_X, DIM_IMAGE_Y, DIM_LENS_U, DIM_LENS_V, DIM_TIME,  # noqa: F401
                      DIM_WAVELENGTHS, SAMPLER_LOWDISCREPANCY, SAMPLER_RANDOM, SamplerParams, sample_dimension,
                      sampler_get, sampler_get_keyed, sampler_key)
