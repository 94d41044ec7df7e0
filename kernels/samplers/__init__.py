"""Samplers: the random numbers of each sample as a pure function of
(seed, pixel, sample index, dimension) -> [0, 1). `sampler_get` dispatches on
`SamplerParams.type` (random, lowdiscrepancy); `fill_samples` tabulates values.
Dimension layout shared by all kernels: see DIM_* in `luxwarp.kernels.samplers.sampler`.
"""
