"""Counter-based random numbers: a pure function of (seed, pixel, sample index, dimension)
-> a uniform float in [0, 1) (24 bits, like LuxRender's (u & 0xFFFFFF) / 2^24). No state, so
every sample can be recomputed anywhere (re-render one pixel, resume, any thread count).
The mixing is the PCG output permutation ("pcg_hash", Jarzynski & Olano 2020) chained per key.
"""

import warp as wp

wp.set_module_options({"enable_backward": False})

PCG_MULTIPLIER = wp.constant(wp.uint32(747796405))
PCG_INCREMENT = wp.constant(wp.uint32(2891336453))
PCG_OUTPUT = wp.constant(wp.uint32(277803737))
GOLDEN = wp.constant(wp.uint32(0x9E3779B9))  # decorrelates the chained keys
INV_2_24 = wp.constant(1.0 / 16777216.0)


@wp.func
def hash_u32(x: wp.uint32) -> wp.uint32:
    """A bijective 32-bit mix (one PCG step + its output permutation)."""
    state = x * PCG_MULTIPLIER + PCG_INCREMENT
    word = ((state >> ((state >> wp.uint32(28)) + wp.uint32(4))) ^ state) * PCG_OUTPUT
    return (word >> wp.uint32(22)) ^ word


@wp.func
def hash_combine(h: wp.uint32, value: int) -> wp.uint32:
    """Fold one more integer key into a running hash."""
    return hash_u32(h ^ (wp.uint32(value) + GOLDEN))


@wp.func
def sample_key(seed: int, pixel: int, sample_index: int) -> wp.uint32:
    """The hash of (seed, pixel, sample index); dimensions are folded in after it."""
    return hash_combine(hash_combine(hash_u32(wp.uint32(seed)), pixel), sample_index)


@wp.func
def u32_to_unit_float(bits: wp.uint32) -> float:
    """Top 24 bits -> [0, 1 - 2^-24], exact in float32, so never 1.0."""
    return float(bits >> wp.uint32(8)) * INV_2_24


@wp.func
def random_sample(seed: int, pixel: int, sample_index: int, dim: int) -> float:
    """The `random` sampler: every dimension an independent uniform value."""
    return u32_to_unit_float(hash_combine(sample_key(seed, pixel, sample_index), dim))


@wp.func
def random_sample_keyed(key: wp.uint32, dim: int) -> float:
    """`random_sample` given key = sample_key(seed, pixel, sample_index): one hash per value."""
    return u32_to_unit_float(hash_combine(key, dim))
