"""The ray-casting functions integrators call (H3's two-level BVH traversal),
imported in one place so path.py and direct.py share them."""

from ..bvh_traverse import Accel, Hit, trace_closest, trace_shadow  # noqa: F401
