"""luxwarp.film: LuxRender 0.8's fleximage film on the host: settings, pixel
filters, the imaging pipeline (colour space, tone mappers, clamp, CRF, gamma),
PNG/TGA/EXR outputs and FLM resume files. `Film.from_description(desc)` is the
entry point; `film.device_film(device)` gives the kernels' FilmDevice
(kernels/film.py). Importing this package imports neither Warp nor OpenEXR.
"""

from .film import Film
from .settings import FilmSettings, FilterSettings

__all__ = ["Film", "FilmSettings", "FilterSettings"]
