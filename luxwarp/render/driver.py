"""The pass loop: DeviceScene + halt conditions -> film sums -> image files.

Workers (one thread per core on cpu, one on cuda) each own a device film and
launch the integrator for chunks of samples per pixel; the host film adds
their sums. Halting (haltspp/halttime, CLI overrides, Ctrl-C), writeinterval /
flmwriteinterval writes and FLM resume follow the fact sheet's 4.11-4.13.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass

from luxwarp.render.progress import Progress

# Samples per launch: big enough to amortise the launch, small enough to stop
# promptly and to spread chunks over the cpu threads.
TARGET_SAMPLES_PER_LAUNCH = {"cpu": 1 << 17, "cuda": 1 << 23}
MAX_SPP_PER_LAUNCH = 256


def resolve_device(device: str, verbose: bool = False) -> str:
    """'auto' -> 'cuda:0' when warp sees a GPU, else 'cpu'."""
    import luxwarp.kernels  # noqa: F401 - sets warp's no-backward config first
    import warp as wp

    # warp 1.19 reports module loads at INFO level: shown with --verbose only; its
    # "no CUDA driver" warning at init is noise on cpu-only machines unless verbose
    wp.config.log_level = wp.LOG_INFO if verbose else wp.LOG_ERROR
    if verbose:
        wp.init()
    else:
        with _native_stderr_silenced():  # the driver warning is printed by warp's C++ code
            wp.init()
        wp.config.log_level = wp.LOG_WARNING
    if device in (None, "auto"):
        return "cuda:0" if wp.is_cuda_available() else "cpu"
    if device.startswith("cuda") and not wp.is_cuda_available():
        raise RuntimeError(f"device {device!r} requested but warp sees no CUDA device")
    return "cuda:0" if device == "cuda" else device


class _native_stderr_silenced:
    """Redirect file descriptor 2 to /dev/null for the duration (C-level prints)."""

    def __enter__(self):
        sys.stderr.flush()
        try:
            self.saved = os.dup(2)
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 2)
            os.close(devnull)
        except OSError:
            self.saved = None
        return self

    def __exit__(self, *exc):
        if self.saved is not None:
            os.dup2(self.saved, 2)
            os.close(self.saved)
        return False


def default_threads(device: str) -> int:
    if not device.startswith("cpu"):
        return 1
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)


def spp_per_launch(device: str, samples_per_pass: int, pixelsamples: int = 1) -> int:
    """A deterministic chunk size (spp per launch), so a fixed seed gives a fixed image;
    a multiple of the sampler's pixelsamples, so low-discrepancy pixel groups stay whole."""
    target = TARGET_SAMPLES_PER_LAUNCH["cpu" if device.startswith("cpu") else "cuda"]
    chunk = int(min(MAX_SPP_PER_LAUNCH, max(1, target // max(1, samples_per_pass))))
    ps = max(1, int(pixelsamples))
    return max(ps, chunk // ps * ps)


def whole_passes(halt_spp, pixelsamples: int):
    """0.8 halts at the end of a pixel pass (pixelsamples per visited pixel): the file's
    haltspp rounded up to a multiple of pixelsamples (fact sheet 4.12)."""
    if not halt_spp or halt_spp <= 0:
        return halt_spp
    ps = max(1, int(pixelsamples))
    return int(math.ceil(halt_spp / ps) * ps)


class HaltState:
    """Shared stop flag plus the reason the render stopped."""

    def __init__(self):
        self.event = threading.Event()
        self.reason = None

    def stop(self, reason: str):
        if self.reason is None:
            self.reason = reason
        self.event.set()

    @property
    def stopped(self) -> bool:
        return self.event.is_set()


class Worker(threading.Thread):
    """Renders chunks index, index + n, index + 2n, ... into its own device film.

    The static chunk assignment makes the film sums a function of the seed,
    spp and thread count only (not of thread timing).
    """

    def __init__(self, scene, index, n_workers, chunk_spp, first_sample, total_spp, halt, lock,
                 wake=None):
        super().__init__(name=f"luxwarp-render-{index}", daemon=True)
        self.wake = wake  # set when this worker ends, so the main loop need not wait a poll
        self.scene, self.index, self.n_workers = scene, index, n_workers
        self.chunk_spp, self.first_sample, self.total_spp = chunk_spp, first_sample, total_spp
        self.halt, self.lock = halt, lock
        self.film = scene.new_worker_film(n_workers)
        self.spp_done = 0  # samples per pixel rendered by this worker
        self.merge_request = threading.Event()
        self.merged = threading.Event()
        self.error = None

    def chunks(self):
        k = self.index
        while True:
            start = k * self.chunk_spp
            if self.total_spp is not None and start >= self.total_spp:
                return
            n = self.chunk_spp if self.total_spp is None else min(self.chunk_spp, self.total_spp - start)
            yield self.first_sample + start, n
            k += self.n_workers

    def run(self):
        scope = getattr(self.scene, "worker_scope", None)
        with scope() if scope is not None else contextlib.nullcontext():
            self._render()

    def _render(self):
        try:
            for sample_start, n in self.chunks():
                if self.halt.stopped:
                    break
                self.scene.launch(self.film, sample_start, n)
                self.spp_done += n
                if self.merge_request.is_set():
                    self.merge()
        except BaseException as exc:  # noqa: BLE001 - reported by the main thread
            self.error = exc
            self.halt.stop("error")
        finally:
            self.merge()
            if self.wake is not None:
                self.wake.set()

    def merge(self):
        """Add this worker's device sums into the host film (and clear them)."""
        with self.lock:
            self.scene.merge(self.film)
        self.merge_request.clear()
        self.merged.set()


class RenderLoop:
    """Runs workers until a halt condition, writing images/FLM at the intervals."""

    def __init__(self, scene, *, halt_spp=None, halt_time=None, threads=1, quiet=False,
                 write_images=None, write_flm=None, write_interval=None, flm_interval=None,
                 start_spp=0, chunk_spp=None, stream=None, poll=0.1):
        self.scene = scene
        self.halt_spp = halt_spp if halt_spp and halt_spp > 0 else None
        self.halt_time = halt_time if halt_time and halt_time > 0 else None
        self.threads = max(1, int(threads))
        self.write_images, self.write_flm = write_images, write_flm
        self.write_interval = write_interval if write_interval and write_interval > 0 else None
        self.flm_interval = flm_interval if flm_interval and flm_interval > 0 else None
        self.start_spp = int(start_spp)  # spp already in the film (resumed FLM)
        self.chunk_spp = chunk_spp or spp_per_launch(scene.device, scene.samples_per_pass,
                                                     getattr(scene, "pixelsamples", 1))
        self.progress = Progress(self.remaining_spp(), self.halt_time, quiet, stream, start_spp)
        self.poll = poll
        self.halt = HaltState()
        self.lock = threading.Lock()
        self.written = []

    def remaining_spp(self):
        if self.halt_spp is None:
            return None
        return max(0, int(math.ceil(self.halt_spp)) - self.start_spp)

    def run(self) -> dict:
        """Render; returns {'spp', 'samples', 'seconds', 'reason'}.

        halttime counts from the start of the pass loop: kernel compilation and the
        BVH build are not charged to it (0.8 counts from film creation)."""
        total = self.remaining_spp()
        wake = threading.Event()
        workers = [Worker(self.scene, i, self.threads, self.chunk_spp, self.start_spp, total,
                          self.halt, self.lock, wake) for i in range(self.threads)]
        t0 = time.monotonic()
        last_img = last_flm = t0
        with _sigint_stops(self.halt):
            for w in workers:
                w.start()
            while any(w.is_alive() for w in workers):
                if not self.halt.stopped:
                    wake.wait(self.poll)
                    wake.clear()
                now = time.monotonic()
                elapsed = now - t0
                self.progress.update(self._spp(workers), self._samples(workers), elapsed)
                if self.halt_time is not None and elapsed > self.halt_time:
                    self.halt.stop("halttime")
                if self.halt.stopped:
                    break
                due_img = self.write_interval is not None and now - last_img > self.write_interval
                due_flm = self.flm_interval is not None and now - last_flm > self.flm_interval
                if due_img or due_flm:
                    self._merge_all(workers)
                    with self.lock:  # a finishing worker merges under the same lock
                        if due_img and self.write_images:
                            self.written += self.write_images()
                            last_img = time.monotonic()
                        if due_flm and self.write_flm:
                            self.written += self.write_flm()
                            last_flm = time.monotonic()
            for w in workers:
                _join(w)
        seconds = time.monotonic() - t0
        for w in workers:
            if w.error is not None:
                raise w.error
        if self.halt.reason is None:
            self.halt.reason = "haltspp"
        spp, samples = self._spp(workers), self._samples(workers)
        self.progress.finish(spp, samples, seconds, self.halt.reason)
        return {"spp": spp, "samples": samples, "seconds": seconds, "reason": self.halt.reason}

    def _spp(self, workers):
        return sum(w.spp_done for w in workers)

    def _samples(self, workers):
        return self._spp(workers) * self.scene.samples_per_pass

    def _merge_all(self, workers, timeout=600.0):
        """Ask every live worker to merge at its next chunk boundary and wait for it."""
        live = [w for w in workers if w.is_alive()]
        for w in live:
            w.merged.clear()
            w.merge_request.set()
        for w in live:
            while w.is_alive() and not w.merged.wait(0.05):
                pass


def _join(worker):
    # join in slices so a second Ctrl-C still reaches the main thread
    while worker.is_alive():
        worker.join(0.1)


class _sigint_stops:
    """While active (main thread only), Ctrl-C stops the render instead of raising."""

    def __init__(self, halt: HaltState):
        self.halt = halt
        self.previous = None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self.previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def _handle(self, signum, frame):
        if self.halt.stopped:
            raise KeyboardInterrupt  # second Ctrl-C while finishing: give up
        self.halt.stop("interrupted")

    def __exit__(self, *exc):
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)
        return False


@dataclass
class RenderResult:
    files: list  # paths written, in order of first write
    scene: object  # the DeviceScene (scene.film holds the final sums)
    spp: int  # samples per pixel rendered by this run (without a resumed FLM's)
    start_spp: int  # spp loaded from a resume FLM
    samples: int
    seconds: float
    reason: str  # haltspp | halttime | interrupted


def render_description(description, **options) -> list:
    """luxwarp.render.render's body: the files written."""
    return render_full(description, **options).files


def render_full(description, *, output=None, spp=None, halttime=None, resolution=None,
                device="auto", seed=0, threads=None, quiet=False, verbose=False,
                diagnostics=None) -> RenderResult:
    """Compile, resume from an FLM, run the pass loop, write images (+ FLM)."""
    from luxwarp.lxs.errors import Diagnostics
    from luxwarp.render import compile as compile_mod

    diagnostics = diagnostics if diagnostics is not None else Diagnostics()
    device = resolve_device(device, verbose)
    t0 = time.monotonic()
    scene = compile_mod.compile_scene(description, device=device, seed=seed, resolution=resolution,
                                      output=output, diagnostics=diagnostics, verbose=verbose)
    t1 = time.monotonic()
    film = scene.film
    # --spp is exact; the file's haltspp ends on a whole pixel pass, as 0.8
    halt_spp = spp if spp is not None else whole_passes(film.halt_spp, scene.pixelsamples)
    halt_time = halttime if halttime is not None else film.halt_time
    start_spp = compile_mod.resume_from_flm(scene, diagnostics)
    scene.prepare()
    if verbose:
        print(f"luxwarp: {device}: scene compiled in {t1 - t0:.2f} s, kernels ready after "
              f"{time.monotonic() - t1:.2f} s more; {scene.samples_per_pass} samples per pass",
              file=sys.stderr)
    loop = RenderLoop(
        scene, halt_spp=halt_spp, halt_time=halt_time,
        threads=(threads or default_threads(device)) if device.startswith("cpu") else 1, quiet=quiet,
        write_images=lambda: compile_mod.write_images(scene, final=False),
        write_flm=lambda: compile_mod.write_flm(scene),
        write_interval=film.write_interval, flm_interval=compile_mod.flm_interval(scene),
        start_spp=start_spp)
    result = loop.run()
    interrupted = result["reason"] == "interrupted"  # Ctrl-C: keep the samples resumable
    files = list(dict.fromkeys(list(loop.written) + compile_mod.write_images(scene)
                                + compile_mod.write_flm(scene, always=interrupted)))
    if not quiet and files:
        print("wrote " + ", ".join(files), file=sys.stderr)
    return RenderResult(files, scene, result["spp"], start_spp, result["samples"],
                        result["seconds"], result["reason"])
