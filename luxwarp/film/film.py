"""The host film: a SceneDescription's Film/PixelFilter in; device films for the
integrators, host float64 buffers they are merged into, and the output files
(PNG/TGA/EXR/FLM named from `filename` as LuxRender 0.8 does) out.

Buffers per light group g (crop pixels, row 0 = top): per-pixel raw sums
xyza[g] (sum f*v*(X,Y,Z,alpha)), weight[g] (sum f*v); the per-screen buffer
(splats) likewise; sample counts per group; a depth sum/count.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from . import filters as _filters
from .settings import FilmSettings

OUTLIER_MAX_K = 16  # = kernels/film.py OUTLIER_MAX_K (the device keeps k distances in a vector)


class Film:
    def __init__(self, settings: FilmSettings, output_base: str, light_groups=None, base_dir=".",
                 camera_clip=(1e-3, 1e30), diagnostics=None, use_screen_buffer=False, loc=None):
        self.settings = settings
        self.s = settings  # short alias used by the pipeline (attribute access to values)
        self.output_base = output_base
        self.base_dir = base_dir
        self.camera_clip = camera_clip
        self.diagnostics = diagnostics
        self.loc = loc
        self.use_screen_buffer = use_screen_buffer
        names = list(light_groups or []) or ["default"]
        self.groups = [{"name": n, "enable": True, "scale": 1.0, "rgb_scale": (1.0, 1.0, 1.0),
                        "temperature": 0.0} for n in names]
        self.gui_params = {}
        self.xres, self.yres = int(settings.xresolution), int(settings.yresolution)
        c0, c1, c2, c3 = settings.cropwindow
        self.x_start = int(math.ceil(self.xres * c0))
        self.width = max(1, int(math.ceil(self.xres * c1)) - self.x_start)
        self.y_start = int(math.ceil(self.yres * c2))
        self.height = max(1, int(math.ceil(self.yres * c3)) - self.y_start)
        self.filter = settings.filter
        self.filter_table = _filters.build_table(settings.filter, settings.filterquality)
        wx, wy = self.filter_table.wx, self.filter_table.wy
        self.sample_extent = (int(math.floor(self.x_start + 0.5 - wx)),
                              int(math.floor(self.x_start + 0.5 + self.width + wx)),
                              int(math.floor(self.y_start + 0.5 - wy)),
                              int(math.floor(self.y_start + 0.5 + self.height + wy)))
        x0, x1, y0, y1 = self.sample_extent
        self.samples_per_pass = (x1 - x0) * (y1 - y0)
        self.use_zbuf = bool(settings.write_exr_ZBuf or settings.write_png_ZBuf or settings.write_tga_ZBuf)
        self._device_films = []  # (device name, FilmDevice)
        self._reject_state = {}  # device name -> (max-Y array, outlier points, outlier counts)
        self.created = time.time()
        self.last_image_write = self.created
        self.last_flm_write = self.created
        self.clear()
        self._crf = None
        self._crf_name = None
        if settings.outlierrejection_k > OUTLIER_MAX_K:
            self._warn(f"outlierrejection_k {settings.outlierrejection_k}: luxwarp uses at most "
                       f"{OUTLIER_MAX_K} neighbours")
        if settings.premultiplyalpha:
            self._warn_forced_alpha()

    # -- construction ---------------------------------------------------------------
    @classmethod
    def from_description(cls, desc, resolution_override=None, output_base=None, diagnostics=None):
        settings = FilmSettings.from_entities(desc.film, desc.pixel_filter, diagnostics)
        if resolution_override is not None:
            settings.values["xresolution"], settings.values["yresolution"] = map(int, resolution_override)
        base_dir = desc.base_dir
        if output_base is not None:
            # console -o: replaces filename, extension stripped; relative to the CWD
            base = os.path.splitext(os.path.abspath(output_base))[0]
        else:
            name = str(settings.filename)  # used verbatim: "a.png" gives a.png.png
            base = name if os.path.isabs(name) else os.path.join(base_dir, name)
        clip = (1e-3, 1e30)
        if desc.camera is not None:
            clip = (float(desc.camera.get("hither", 1e-3) or 1e-3), float(desc.camera.get("yon", 1e30) or 1e30))
        integrator = getattr(desc.surface_integrator, "type", "")
        return cls(settings, base, desc.light_groups, base_dir, clip, diagnostics,
                   use_screen_buffer=(integrator == "bidirectional"), loc=getattr(desc.film, "loc", None))

    def _warn_forced_alpha(self):
        """0.8 warns, per format, when premultiplyalpha adds an alpha channel the file's
        channels lack (whether or not that format is written)."""
        from .writer import forced_alpha

        for fmt, name in (("exr", "OpenEXR"), ("png", "PNG"), ("tga", "TGA")):
            ch = getattr(self.settings, f"write_{fmt}_channels")
            if ch not in (("Y", "RGB", "RGBA") if fmt == "tga" else ("Y", "YA", "RGB", "RGBA")):
                ch = "RGB"  # the writer's fallback for an unknown value
            if forced_alpha(fmt, ch, True) != ch:
                self._warn(f"premultiplyalpha is on but write_{fmt}_channels \"{ch}\" has no alpha: "
                           f"{name} output gets an alpha channel (as 0.8)")

    def _warn(self, message):
        if self.diagnostics is not None:
            self.diagnostics.warn_once(("film", message), self.loc, message)

    # -- accessors the driver uses ----------------------------------------------------
    @property
    def crop(self):
        """(x_start, x_end, y_start, y_end) crop pixels in raster space, end exclusive."""
        return self.x_start, self.x_start + self.width, self.y_start, self.y_start + self.height

    @property
    def halt_spp(self):
        return self.settings.haltspp

    @property
    def halt_time(self):
        return self.settings.halttime

    @property
    def write_interval(self):
        return self.settings.writeinterval

    @property
    def flm_write_interval(self):
        return self.settings.flmwriteinterval

    @property
    def spp(self) -> float:
        """Samples per pixel of the sample extent, largest over the groups."""
        return float(self.counts.max()) / self.samples_per_pass if len(self.counts) else 0.0

    def enough_samples(self) -> bool:
        hs = self.halt_spp
        return hs > 0 and bool((self.counts >= hs * self.samples_per_pass).any())

    def enough_time(self, now=None) -> bool:
        ht = self.halt_time
        return ht > 0 and ((now or time.time()) - self.created) > ht

    # -- host buffers -----------------------------------------------------------------
    def clear(self):
        g, h, w = len(self.groups), self.height, self.width
        self.xyza = np.zeros((g, h, w, 4))
        self.weight = np.zeros((g, h, w))
        self.screen_xyza = np.zeros((g, h, w, 4))
        self.screen_weight = np.zeros((g, h, w))
        self.zsum = np.zeros((h, w))
        self.zcount = np.zeros((h, w))
        self.counts = np.zeros(g)

    def add_samples(self, n, group=None):
        """Host-side sample counting (n samples taken; every group unless `group`)."""
        if group is None:
            self.counts += n
        else:
            self.counts[group] += n

    @property
    def buffer_types(self):
        return [0, 1] if self.use_screen_buffer else [0]

    # -- device films -----------------------------------------------------------------
    def reject_warmup_contributions(self) -> int:
        s = self.settings
        if s.debug or s.outlierrejection_k > 0 or s.reject_warmup <= 0:
            return 0
        return int(min(s.reject_warmup * self.samples_per_pass, 2**31 - 1))

    def outlier_k(self) -> int:
        """Neighbours of the outlier density test (0: off). `debug` does not turn it off:
        in 0.8 debug only disables the max-Y warm-up rule (core/film.cpp AddSample)."""
        s = self.settings
        return 0 if s.outlierrejection_k <= 0 else int(min(s.outlierrejection_k, OUTLIER_MAX_K))

    def device_film(self, device="cpu"):
        """A new FilmDevice on `device` (one per CPU launch thread); merged by
        accumulate_from_device. Device films on one device share the warm-up state."""
        from .device import make_device_film

        df = make_device_film(self, device)
        self._device_films.append((str(device), df))
        return df

    def accumulate_from_device(self, clear=True):
        """Add every device film's sums into the host buffers (and zero them)."""
        from .device import clear_device_film, read_device_film

        for _, df in self._device_films:
            self.add_raw(*read_device_film(df, self.use_zbuf))
            if clear:
                clear_device_film(df)

    def add_raw(self, xyza, weight, screen_xyza, screen_weight, zsum, zcount, counts):
        self.xyza += xyza
        self.weight += weight
        self.screen_xyza += screen_xyza
        self.screen_weight += screen_weight
        if zsum is not None:
            self.zsum += zsum
            self.zcount += zcount
        self.counts += counts

    def merge(self, other: "Film"):
        """Add another film's raw sums and counts (same crop, groups and buffers)."""
        if (other.width, other.height, len(other.groups)) != (self.width, self.height, len(self.groups)):
            raise ValueError("films differ in crop size or light groups")
        self.add_raw(other.xyza, other.weight, other.screen_xyza, other.screen_weight,
                     other.zsum, other.zcount, other.counts)

    # -- imaging ------------------------------------------------------------------------
    def compose(self):
        """Final XYZ (H, W, 3) and alpha (H, W) from all enabled groups and buffers."""
        from .pipeline import ColourSpace, group_matrix

        cs = ColourSpace.from_settings(self.settings)
        xyz = np.zeros((self.height, self.width, 3))
        asum = np.zeros((self.height, self.width))
        wsum = np.zeros((self.height, self.width))
        npix = self.width * self.height
        for g, info in enumerate(self.groups):
            if not info.get("enable", True):
                continue
            w = self.weight[g]
            lp = np.where(w[..., None] != 0, self.xyza[g, ..., :3] / np.where(w == 0, 1, w)[..., None], 0.0)
            if self.use_screen_buffer and self.counts[g] > 0:
                lp = lp + self.screen_xyza[g, ..., :3] * (npix / self.counts[g])
            m = group_matrix(cs, info.get("scale", 1.0), info.get("rgb_scale", (1, 1, 1)),
                             info.get("temperature", 0.0))
            xyz += lp @ m.T
            asum += self.xyza[g, ..., 3] + self.screen_xyza[g, ..., 3]
            wsum += w + self.screen_weight[g]
        alpha = np.where(wsum > 0, asum / np.where(wsum > 0, wsum, 1), 0.0)
        return xyz, alpha

    def depth(self):
        return np.where(self.zcount > 0, self.zsum / np.where(self.zcount > 0, self.zcount, 1), 0.0)

    def camera_response(self):
        from .crf import load_camera_response

        name = self.settings.cameraresponse
        if name != self._crf_name:
            self._crf_name = name
            self._crf = load_camera_response(name, self.base_dir, self.diagnostics, self.loc)
        return self._crf

    # -- output -------------------------------------------------------------------------
    def write_outputs(self, final=True, images=True, flm=None):
        """Write the enabled images (and the resume FLM when write_resume_flm, or when
        `flm` is True); returns the paths written."""
        from .writer import write_images

        written = []
        now = time.time()
        folder = os.path.dirname(self.output_base)
        if folder:
            os.makedirs(folder, exist_ok=True)
        if images:
            written += write_images(self)
            self.last_image_write = now
        if flm if flm is not None else self.settings.write_resume_flm:
            written.append(self.save_flm())
            self.last_flm_write = now
        return written

    def write_periodic(self, now=None):
        """During rendering: images after writeinterval s, FLM after flmwriteinterval s."""
        now = now or time.time()
        images = self.write_interval > 0 and now - self.last_image_write > self.write_interval
        flm = (self.settings.write_resume_flm and self.flm_write_interval > 0
               and now - self.last_flm_write > self.flm_write_interval)
        if not images and not flm:
            return []
        return self.write_outputs(final=False, images=images, flm=flm)

    # -- FLM ----------------------------------------------------------------------------
    @property
    def flm_path(self):
        return self.output_base + ".flm"

    def save_flm(self, path=None):
        from .flm_io import save_film_flm

        return save_film_flm(self, path or self.flm_path)

    def load_flm(self, path=None, add=True):
        """Add (or replace with add=False) the buffers of an FLM file; True if loaded."""
        from .flm_io import load_film_flm

        return load_film_flm(self, path or self.flm_path, add)

    def prepare_resume(self):
        """At render start: with write_resume_flm, load and add an existing FLM, or with
        restart_resume_flm move it to .flm1 and start fresh. True if one was loaded."""
        s = self.settings
        if not s.write_resume_flm or not os.path.exists(self.flm_path):
            return False
        if s.restart_resume_flm:
            old = self.output_base + ".flm1"
            if os.path.exists(old):
                os.remove(old)
            os.replace(self.flm_path, old)
            return False
        return self.load_flm(self.flm_path, add=True)
