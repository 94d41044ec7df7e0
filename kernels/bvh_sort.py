"""One-block sort of a small build's Morton keys (LUXWARP_BVH_TILE_SORT, an experiment): one launch instead of
the radix sort's five or six, for builds that are host bound. compute_morton_codes writes each key with its
primitive index in the low 32 bits, complemented (bvh_build.packed_key), so the keys are unique (the order is
the radix sort's stable one, whatever order tile_sort leaves equal keys in) and the zeros that tile_load
fills in past the end become the largest keys."""

import os

import warp as wp

wp.set_module_options({"enable_backward": False})

SORT_TILE = int(os.environ.get("LUXWARP_BVH_SORT_TILE", "16384"))  # keys one launch sorts (a compile-time tile)
SORT_BLOCK = 1024  # threads of the sorting block (CUDA); the tile sits in shared memory: 8 B a key, 1 B a dummy


@wp.func
def complement(x: wp.uint64) -> wp.uint64:
    return ~x


@wp.func
def key_of(x: wp.uint64) -> wp.uint64:
    """The Morton key of a packed key (not complemented)."""
    return x >> wp.uint64(32)


@wp.func
def index_of(x: wp.uint64) -> wp.int32:
    """The primitive index of a packed key (not complemented)."""
    return wp.int32(x & wp.uint64(0xFFFFFFFF))


@wp.kernel
def tile_sort_pairs(packed: wp.array(dtype=wp.uint64), keys: wp.array(dtype=wp.uint64),
                    values: wp.array(dtype=wp.int32)):  # fmt: skip
    """packed: n <= SORT_TILE complemented packed keys; writes keys[0:n] (Morton keys, ascending, equal keys by
    index) and values[0:n] (their primitive indices). Launch tiled, one block; slots n .. SORT_TILE - 1 of keys
    and values, where they exist, get the padding (scratch only)."""
    t = wp.tile_map(complement, wp.tile_load(packed, shape=SORT_TILE))  # (padding zeros -> the largest keys)
    dummy = wp.tile_zeros(shape=SORT_TILE, dtype=wp.int8)
    wp.tile_sort(t, dummy)
    wp.tile_store(keys, wp.tile_map(key_of, t))
    wp.tile_store(values, wp.tile_map(index_of, t))
