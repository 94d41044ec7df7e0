"""luxwarp.kernels: the Warp device code (BVH, rays, sampling, integrators).

Installed as ``luxwarp.kernels``. Importing it imports warp and turns off the
backward (adjoint) passes before any kernel is defined: luxwarp never
differentiates, and adjoints multiply CPU compile time about fivefold.
"""

import warp as wp

wp.config.enable_backward = False
wp.config.quiet = True
