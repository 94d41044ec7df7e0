"""The `lowdiscrepancy` sampler (LuxRender 0.8, fact sheet §5.3) as a pure function of
(seed, pixel, sample index, dimension): each pass of N = pixelsamples (a power of two)
samples of a pixel is a scrambled (0,2)-sequence: in every dimension pair (2k, 2k+1) the N
points form a (0, log2 N, 2)-net (x = base-2 radical inverse, y = Sobol' 2nd dimension),
each with its own random XOR scramble and sample-order shuffle per (pixel, pass, pair).
"""

import warp as wp

from .random import hash_combine, hash_u32, sample_key, u32_to_unit_float

wp.set_module_options({"enable_backward": False})

SOBOL2_FIRST = wp.constant(wp.uint32(0x80000000))
SHUFFLE_SALT = wp.constant(wp.uint32(0x68E31DA4))


@wp.func
def radical_inverse2_bits(i: wp.uint32) -> wp.uint32:
    """Van der Corput in base 2: the bits of i mirrored (bit 0 -> bit 31)."""
    v = i
    v = ((v >> wp.uint32(1)) & wp.uint32(0x55555555)) | ((v & wp.uint32(0x55555555)) << wp.uint32(1))
    v = ((v >> wp.uint32(2)) & wp.uint32(0x33333333)) | ((v & wp.uint32(0x33333333)) << wp.uint32(2))
    v = ((v >> wp.uint32(4)) & wp.uint32(0x0F0F0F0F)) | ((v & wp.uint32(0x0F0F0F0F)) << wp.uint32(4))
    v = ((v >> wp.uint32(8)) & wp.uint32(0x00FF00FF)) | ((v & wp.uint32(0x00FF00FF)) << wp.uint32(8))
    return (v >> wp.uint32(16)) | (v << wp.uint32(16))


@wp.func
def sobol2_bits(i: wp.uint32) -> wp.uint32:
    """Sobol' second dimension: generator columns v_0 = 2^31, v_(k+1) = v_k ^ (v_k >> 1)."""
    r = wp.uint32(0)
    v = SOBOL2_FIRST
    n = i
    while n != wp.uint32(0):
        if (n & wp.uint32(1)) != wp.uint32(0):
            r = r ^ v
        n = n >> wp.uint32(1)
        v = v ^ (v >> wp.uint32(1))
    return r


@wp.func
def shuffle_index(i: wp.uint32, mask: wp.uint32, half_bits: wp.uint32, key: wp.uint32) -> wp.uint32:
    """A key-dependent bijection of [0, mask] (mask = 2^m - 1): xor, odd multiply and
    xor-shift rounds, each invertible modulo 2^m."""
    v = i
    k = key
    for _round in range(3):
        v = (v ^ k) & mask
        v = (v * (k | wp.uint32(1))) & mask
        v = v ^ (v >> half_bits)
        k = hash_u32(k)
    return v & mask


@wp.func
def lowdiscrepancy_key(seed: int, pixel: int, sample_index: int, log2_n: int) -> wp.uint32:
    """The per-(pixel, pass) key: shared by the 2^log2_n samples of one pass."""
    return sample_key(seed, pixel, int(wp.uint32(sample_index) >> wp.uint32(log2_n)))


@wp.func
def lowdiscrepancy_sample_keyed(pass_key: wp.uint32, sample_index: int, dim: int, log2_n: int) -> float:
    """Dimension `dim` of sample `sample_index`, given its pass key (`lowdiscrepancy_key`)."""
    n_bits = wp.uint32(log2_n)
    mask = (wp.uint32(1) << n_bits) - wp.uint32(1)
    s = wp.uint32(sample_index)
    pair_key = hash_combine(pass_key, dim // 2)
    half_bits = (n_bits + wp.uint32(1)) // wp.uint32(2)
    if half_bits == wp.uint32(0):
        half_bits = wp.uint32(1)
    j = shuffle_index(s & mask, mask, half_bits, hash_u32(pair_key ^ SHUFFLE_SALT))
    bits = wp.uint32(0)
    if dim % 2 == 0:
        bits = radical_inverse2_bits(j)
    else:
        bits = sobol2_bits(j)
    # a digital shift keeps the net; its low bits jitter the points inside their strata
    return u32_to_unit_float(bits ^ hash_combine(pair_key, dim % 2))


@wp.func
def lowdiscrepancy_sample(seed: int, pixel: int, sample_index: int, dim: int, log2_n: int) -> float:
    """Dimension `dim` of sample `sample_index` of `pixel`; passes of 2^log2_n samples."""
    return lowdiscrepancy_sample_keyed(lowdiscrepancy_key(seed, pixel, sample_index, log2_n),
                                       sample_index, dim, log2_n)
