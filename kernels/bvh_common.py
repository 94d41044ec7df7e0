"""BVH helpers shared by construction and traversal: bit tricks (clz), memory fences and
L2-coherent loads for the bottom-up pass, and the ray/box slab test.

Node layout (one BVH2 node = 64 bytes = one cache line, child boxes stored in the parent, Aila-Laine style):
  nodes[4*n+0] = (c0.lo.x, c0.lo.y, c0.lo.z, c0.hi.x)
  nodes[4*n+1] = (c0.hi.y, c0.hi.z, c1.lo.x, c1.lo.y)
  nodes[4*n+2] = (c1.lo.z, c1.hi.x, c1.hi.y, c1.hi.z)
  nodes[4*n+3] = (bits(e0), bits(e1), 0, 0): the two encoded child references stored as float bit patterns;
                 e >= 0 is inner node e; e < 0 is a leaf holding the primitive slots [first, first+cnt) of
                 the sorted order, with -e-1 = first*16 + cnt (cnt <= 15).
A tree root is one encoded reference; -1 (a leaf of zero primitives) is the empty tree.
"""

import warp as wp

wp.set_module_options({"enable_backward": False})

# Traversal stack: node references only (the entry distance is re-tested one level down, at the popped node's
# children). An ordered traversal holds at most depth - 1 entries per tree level walked, so a build keeps
# (tlas_depth - 1) + (blas_depth - 1) <= STACK_SIZE (bvh_tree.py falls back to shallower trees; accel.py
# checks): the stack never overflows. Small on purpose: the per-thread stack frame's size is what costs. On an
# H100 (session 2, 1M triangles, Mrays/s primary / incoherent), 192 (node, distance) entries traced 998 / 331,
# 64 of them 1633 / 393, 32 1869 / 411; 64 nodes only 1888 / 467, 32 nodes 1967 / 477 (wp.Mesh sah 1632 / 278).
STACK_SIZE = wp.constant(64)
StackVec = wp.types.vector(length=64, dtype=wp.int32)


# An uninitialised stack: a value-constructed vector would zero it per traced ray.
@wp.func_native(
    """
union Uninit { wp::vec_t<64, wp::int32> v; char c; CUDA_CALLABLE Uninit() {} };
Uninit u;
return u.v;
"""
)
def new_stack() -> StackVec: ...


FLT_BIG = wp.constant(3.0e38)
MAX_LEAF_SIZE = 15  # leaf counts live in 4 bits of the encoded reference
MAX_SLOTS = 1 << 27  # primitives per tree, so that first*16+cnt fits an int32
RETURN_MARK = wp.constant(-2147483647 - 1)  # stack entry: leave the current instance, back to the top level


@wp.func
def encode_ref(ref: int, cnt: int) -> int:
    if cnt == 0:
        return ref
    return -(ref * 16 + cnt) - 1


@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
return __clzll((long long)x);
#else
return x == 0ull ? 64 : __builtin_clzll(x);
#endif
"""
)
def clz64(x: wp.uint64) -> int: ...


@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
__threadfence();
#endif
"""
)
def memory_fence(): ...


# Loads that bypass the (incoherent) L1 cache: the bottom-up pass reads values other threads wrote.
@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
const float* p = (const float*)(a.data) + 3 * i;
return wp::vec3(__ldcg(p), __ldcg(p + 1), __ldcg(p + 2));
#else
return a.data[i];
#endif
"""
)
def load_vec3_coherent(a: wp.array(dtype=wp.vec3), i: int) -> wp.vec3: ...


@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
return __ldcg((const float*)(a.data) + i);
#else
return a.data[i];
#endif
"""
)
def load_float_coherent(a: wp.array(dtype=float), i: int) -> float: ...


@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
return __int_as_float(x);
#else
float f; memcpy(&f, &x, 4); return f;
#endif
"""
)
def int_bits_as_float(x: int) -> float: ...


@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
return __float_as_int(x);
#else
int i; memcpy(&i, &x, 4); return i;
#endif
"""
)
def float_bits_as_int(x: float) -> int: ...


# One 16-byte read-only load per node quarter / triangle vertex on the GPU (4 scalar loads otherwise).
@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
float4 v = __ldg(reinterpret_cast<const float4*>(a.data) + i);
return wp::vec4(v.x, v.y, v.z, v.w);
#else
return a.data[i];
#endif
"""
)
def load_vec4(a: wp.array(dtype=wp.vec4), i: int) -> wp.vec4: ...


# Plain min / max for the slab test: wp.min / wp.max propagate NaNs, which costs 4 instructions each on the CPU.
@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
return fminf(a, b);
#else
return a < b ? a : b;
#endif
"""
)
def fmin(a: float, b: float) -> float: ...


@wp.func_native(
    """
#if defined(__CUDA_ARCH__)
return fmaxf(a, b);
#else
return a > b ? a : b;
#endif
"""
)
def fmax(a: float, b: float) -> float: ...


@wp.func
def safe_inverse(d: wp.vec3) -> wp.vec3:
    """1/d with zero components replaced by a huge finite value of the right sign (no NaN in the slabs)."""
    ix = wp.where(wp.abs(d[0]) > 1.0e-20, 1.0 / d[0], wp.where(d[0] >= 0.0, 1.0e20, -1.0e20))
    iy = wp.where(wp.abs(d[1]) > 1.0e-20, 1.0 / d[1], wp.where(d[1] >= 0.0, 1.0e20, -1.0e20))
    iz = wp.where(wp.abs(d[2]) > 1.0e-20, 1.0 / d[2], wp.where(d[2] >= 0.0, 1.0e20, -1.0e20))
    return wp.vec3(ix, iy, iz)


@wp.func
def slab_entry(lo: wp.vec3, hi: wp.vec3, o: wp.vec3, inv_d: wp.vec3, tmin: float, tmax: float) -> float:
    """Entry distance of the ray into box [lo, hi], or FLT_BIG when it misses within [tmin, tmax].
    Each slab distance is (plane - o) * inv_d: two roundings, so a relative error the exit widening
    below covers. (The fused form plane * inv_d - o * inv_d is one instruction cheaper, but o * inv_d
    is rounded at the size of |o / d|: for a ray nearly parallel to a slab that error is absolute and
    large, and on CUDA it dropped rays aimed exactly at vertices on a leaf's box faces.)"""
    tx0 = (lo[0] - o[0]) * inv_d[0]
    tx1 = (hi[0] - o[0]) * inv_d[0]
    ty0 = (lo[1] - o[1]) * inv_d[1]
    ty1 = (hi[1] - o[1]) * inv_d[1]
    tz0 = (lo[2] - o[2]) * inv_d[2]
    tz1 = (hi[2] - o[2]) * inv_d[2]
    t_near = fmax(fmax(fmin(tx0, tx1), fmin(ty0, ty1)), fmax(fmin(tz0, tz1), tmin))
    # 1 + 2*gamma(3) widening of the exit keeps hits on box faces robust (Ize 2013)
    t_far = fmin(fmin(fmax(tx0, tx1), fmax(ty0, ty1)), fmin(fmax(tz0, tz1), tmax)) * 1.0000004
    return wp.where(t_near <= t_far, t_near, FLT_BIG)


@wp.func
def box_area(lo: wp.vec3, hi: wp.vec3) -> float:
    """Surface area of the box [lo, hi] (0 for an empty or inverted one)."""
    e = wp.max(hi - lo, wp.vec3(0.0))
    return 2.0 * (e[0] * e[1] + e[1] * e[2] + e[2] * e[0])


@wp.func
def sah_collapse(area: float, count: int, cost0: float, cost1: float, c_trav: float, c_isect: float,
                 max_leaf: int) -> wp.vec2:
    """The SAH leaf-collapse decision for an inner node over two children: (area-weighted cost,
    1.0 if the subtree becomes one leaf). Shared by the LBVH refit and PLOC's merges."""
    split_cost = c_trav * area + cost0 + cost1
    leaf_cost = c_isect * area * float(count)
    if count <= max_leaf and leaf_cost <= split_cost:
        return wp.vec2(leaf_cost, 1.0)
    return wp.vec2(split_cost, 0.0)

