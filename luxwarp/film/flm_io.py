"""A Film's buffers and settings to and from an FLM file (luxwarp.film.flm):
raw sums of the crop, per group and buffer; loading checks the shape, adds (resume)
or replaces the buffers, and overrides the tone-mapping/colour settings as 0.8 does.
"""

from __future__ import annotations

import numpy as np

from .flm import FlmData, FlmError, check_compatible, read_flm, write_flm
from .flm_params import apply_film_params, film_params


def film_to_flm(film) -> FlmData:
    nb = len(film.buffer_types)
    g = len(film.groups)
    bufs = np.zeros((g, nb, film.height, film.width, 5), np.float32)
    bufs[:, 0, ..., :4] = film.xyza
    bufs[:, 0, ..., 4] = film.weight
    if nb > 1:
        bufs[:, 1, ..., :4] = film.screen_xyza
        bufs[:, 1, ..., 4] = film.screen_weight
    params = film_params(film.settings.values, film.groups, film.gui_params)
    return FlmData(film.width, film.height, film.buffer_types, film.counts.copy(), bufs, params)


def save_film_flm(film, path) -> str:
    write_flm(path, film_to_flm(film))
    return path


def load_film_flm(film, path, add=True) -> bool:
    try:
        data = read_flm(path)
    except (OSError, FlmError) as exc:
        film._warn(f"cannot read FLM file {path}: {exc}; ignored")
        return False
    why = check_compatible(data, film.width, film.height, len(film.groups), film.buffer_types)
    if why is not None:
        if film.diagnostics is not None:
            film.diagnostics.error(film.loc, f"FLM file {path} does not fit this film: {why}; ignored")
        return False
    if not add:
        film.clear()
    b = data.buffers.astype(np.float64)
    film.xyza += b[:, 0, ..., :4]
    film.weight += b[:, 0, ..., 4]
    if b.shape[1] > 1:
        film.screen_xyza += b[:, 1, ..., :4]
        film.screen_weight += b[:, 1, ..., 4]
    film.counts += data.counts
    if data.params:
        before = dict(film.settings.values)
        film.gui_params = apply_film_params(data.params, film.settings.values, film.groups)
        changed = [k for k, v in before.items() if not _same(v, film.settings.values[k])]
        if changed:  # 0.8 does this silently; say it, or an edited scene seems ignored
            film._warn(f"FLM file {path} overrides the scene's {', '.join(changed)} (as LuxRender 0.8 "
                       "does on resume)")
    return True


def _same(a, b) -> bool:
    """Equal up to the FLM's float32 rounding."""
    if isinstance(a, (tuple, list)) and isinstance(b, (tuple, list)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return bool(np.isclose(float(a), float(b), rtol=1e-6, atol=0.0))
    return a == b
