"""Sampler factory: the scene's `Sampler` entity -> `SamplerSettings` (what luxwarp runs,
samples per pixel per pass, the pixel visit order, the seed) and its device struct
`luxwarp.kernels.samplers.sampler.SamplerParams`. Warnings go to a `Diagnostics`.

Parameters read (Lux type, 0.8 default):
  random:         pixelsamples integer 4 (>= 1); deprecated xsamples/ysamples integer 2 (product)
  lowdiscrepancy: pixelsamples integer 4, rounded up to a power of two (warning, as 0.8)
  both:           pixelsampler string "vegas" (hilbert linear vegas lowdiscrepancy tile grid random)
  metropolis, erpt: not implemented yet -> random with the defaults above (warning)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..lxs.errors import Diagnostics
from ..scene.registry_types import SUBSTITUTED
from .camera import _value
from .pixelsamplers import PIXEL_SAMPLERS, pixel_order

SAMPLER_TYPES = {"random": 0, "lowdiscrepancy": 1}
FALLBACK_TO_RANDOM = ("metropolis", "erpt")


@dataclass
class SamplerSettings:
    type: str  # what luxwarp runs: "random" | "lowdiscrepancy"
    pixelsamples: int  # samples per visited pixel per pass
    pixelsampler: str  # pixel visit order, a key of pixelsamplers.PIXEL_SAMPLERS
    seed: int = 0
    requested: str = ""  # the type named in the file (differs when substituted)

    @property
    def log2_pixelsamples(self) -> int:
        return max(int(self.pixelsamples).bit_length() - 1, 0)

    def device_params(self):
        """The SamplerParams struct for kernels (imports warp)."""
        from luxwarp.kernels.samplers.sampler import SamplerParams

        s = SamplerParams()
        s.type = SAMPLER_TYPES[self.type]
        s.seed = int(self.seed) & 0x7FFFFFFF
        s.pixelsamples = int(self.pixelsamples)
        s.log2_pixelsamples = self.log2_pixelsamples
        return s

    def pixel_order(self, sample_extent, pass_index: int = 0) -> np.ndarray:
        """Visit order of one pass: int32 indices (y - y0) * width + (x - x0) into the extent."""
        return pixel_order(self.pixelsampler, sample_extent, seed=self.seed, pass_index=pass_index)


def _reported(diag, entity, name, value) -> bool:
    """True if the loader's registry check already warned about this string value (a
    warning at the parameter's own place naming it): it is not said twice."""
    p = entity.params.get(name, "string") if entity is not None else None
    return p is not None and any(d.loc == p.loc and f'"{value}"' in d.message for d in diag.items)


def make_sampler(sampler, diagnostics: Diagnostics | None = None, seed: int = 0) -> SamplerSettings:
    """SamplerSettings for a `Sampler` entity (None: 0.8's default random sampler)."""
    diag = diagnostics if diagnostics is not None else Diagnostics()
    loc = getattr(sampler, "loc", None)
    requested = sampler.type if sampler is not None else "random"
    kind = requested
    if kind in FALLBACK_TO_RANDOM:
        # the registry's validate already warns about types it marks substituted
        if getattr(getattr(sampler, "spec", None), "status", None) != SUBSTITUTED:
            diag.warn_once(("sampler-substitute", kind), loc,
                           f'sampler "{kind}" is not implemented yet; using "random" instead')
        kind = "random"
    elif kind not in SAMPLER_TYPES:
        diag.warning(loc, f'unknown sampler "{kind}"; using "random"')
        kind = "random"

    substituted = kind != requested
    pixelsamples = 4 if substituted else _value(sampler, "pixelsamples", "integer", 4)
    if kind == "random" and not substituted and sampler is not None:
        xs = sampler.params.get("xsamples", "integer")
        ys = sampler.params.get("ysamples", "integer")
        if xs is not None or ys is not None:
            diag.warning(loc, '"xsamples"/"ysamples" are deprecated; use "pixelsamples" '
                              "(using their product, as 0.8)")
            pixelsamples = _value(sampler, "xsamples", "integer", 2) * _value(sampler, "ysamples", "integer", 2)
    if pixelsamples < 1:
        diag.warning(loc, f"pixelsamples {pixelsamples} < 1; using 1")
        pixelsamples = 1
    if kind == "lowdiscrepancy" and pixelsamples & (pixelsamples - 1):
        rounded = 1 << (pixelsamples - 1).bit_length()
        diag.warning(loc, f"lowdiscrepancy: pixelsamples {pixelsamples} is not a power of two; "
                          f"using {rounded} (as 0.8)")
        pixelsamples = rounded

    order = "vegas" if substituted else _value(sampler, "pixelsampler", "string", "vegas")
    if order not in PIXEL_SAMPLERS:
        if not _reported(diag, sampler, "pixelsampler", order):
            diag.warning(loc, f'unknown pixelsampler "{order}"; using "linear" (as 0.8)')
        order = "linear"
    return SamplerSettings(type=kind, pixelsamples=int(pixelsamples), pixelsampler=order,
                           seed=int(seed), requested=requested)
