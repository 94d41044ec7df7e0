"""Kernel features: which optional parts of the sample code a render kernel variant compiles.

A render kernel is generated per variant (integrators/path.py make_render_path), and the feature
mask is a constant of its code, so the compiler drops every part the mask leaves out. On CUDA that
is what keeps registers (occupancy) and code size down; on sm_90 (local ptxas) the Cornell box's path
kernel needs 118 registers and 95 KiB of code with its exact mask against 148 and 142 KiB with
KF_ALL. Each part still tests its own run-time condition, so KF_ALL renders every scene (the CPU uses
it: one compiled kernel for all scenes, and registers do not matter there), and a narrower mask
renders the scenes it was made for identically.
"""

import warp as wp

wp.set_module_options({"enable_backward": False})

KF_CAMERA = wp.constant(1)  # cameras beyond a static pinhole perspective: lens, motion, gaussian
# shutter, orthographic, environment, realistic
KF_RANDOM = wp.constant(2)  # the random sampler
KF_LOWDISCREPANCY = wp.constant(4)  # the lowdiscrepancy sampler
KF_OUTLIERS = wp.constant(8)  # the film's outlier rejection (outlierrejection_k > 0)
KF_ALL = wp.constant(15)


@wp.func
def has(kf: int, feature: int) -> int:
    return wp.where((kf & feature) != 0, 1, 0)
