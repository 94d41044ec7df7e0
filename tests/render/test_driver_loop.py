"""The pass loop (luxwarp.render.driver.RenderLoop) against a fake DeviceScene:
haltspp is met exactly with every sample index rendered once, halttime stops
in time, threads really overlap, intervals write during the render, resumed
renders continue the sample sequence, and Ctrl-C stops a render cleanly."""

import threading
import time

import numpy as np
import pytest

from luxwarp.render import driver
from luxwarp.render.progress import Progress, format_seconds, time_left


class FakeFilm:
    def __init__(self):
        self.sums = np.zeros(4)


class FakeScene:
    """launch() records (sample_start, nspp) and adds sample indices into the film."""

    device = "cpu"
    samples_per_pass = 4

    def __init__(self, launch_seconds=0.0):
        self.film = FakeFilm()
        self.launches = []
        self.lock = threading.Lock()
        self.launch_seconds = launch_seconds
        self.active = 0
        self.max_active = 0

    def new_worker_film(self, n_workers=1):
        return np.zeros(4)

    def launch(self, dev_film, sample_start, nspp):
        with self.lock:
            self.launches.append((sample_start, nspp))
            self.active += 1
            self.max_active = max(self.max_active, self.active)
        if self.launch_seconds:
            time.sleep(self.launch_seconds)
        dev_film += np.arange(sample_start, sample_start + nspp).sum()
        with self.lock:
            self.active -= 1

    def merge(self, dev_film):
        self.film.sums += dev_film
        dev_film[:] = 0


def _samples(scene):
    out = []
    for start, n in scene.launches:
        out.extend(range(start, start + n))
    return sorted(out)


@pytest.mark.parametrize("threads,chunk", [(1, 3), (2, 3), (2, 1), (3, 5)])
def test_haltspp_renders_each_sample_index_once(threads, chunk):
    scene = FakeScene()
    result = driver.RenderLoop(scene, halt_spp=10, threads=threads, chunk_spp=chunk, quiet=True).run()
    assert _samples(scene) == list(range(10))
    assert result["spp"] == 10 and result["reason"] == "haltspp"
    assert result["samples"] == 10 * scene.samples_per_pass
    np.testing.assert_array_equal(scene.film.sums, np.full(4, sum(range(10))))


def test_resumed_render_continues_sample_indices():
    scene = FakeScene()
    result = driver.RenderLoop(scene, halt_spp=10, threads=2, chunk_spp=2, start_spp=6, quiet=True).run()
    assert _samples(scene) == [6, 7, 8, 9]  # haltspp counts the loaded 6 spp
    assert result["spp"] == 4


def test_halttime_stops_in_time():
    scene = FakeScene(launch_seconds=0.02)
    t0 = time.monotonic()
    result = driver.RenderLoop(scene, halt_time=0.3, threads=2, chunk_spp=1, quiet=True, poll=0.02).run()
    elapsed = time.monotonic() - t0
    assert result["reason"] == "halttime"
    assert 0.3 <= elapsed < 0.6
    assert result["spp"] > 5
    # the film holds exactly what the workers rendered
    assert scene.film.sums[0] == sum(_samples(scene))


def test_worker_threads_overlap():
    scene = FakeScene(launch_seconds=0.05)
    driver.RenderLoop(scene, halt_spp=8, threads=2, chunk_spp=1, quiet=True).run()
    assert scene.max_active == 2


def test_write_interval_writes_during_render():
    scene = FakeScene(launch_seconds=0.01)
    writes = []

    def write_images():
        writes.append(scene.film.sums[0])
        return ["img.png"]

    loop = driver.RenderLoop(scene, halt_time=0.5, threads=2, chunk_spp=1, quiet=True, poll=0.02,
                             write_images=write_images, write_interval=0.1)
    loop.run()
    assert 2 <= len(writes) <= 6
    assert writes == sorted(writes) and writes[-1] > 0  # merged sums grow between writes
    assert loop.written.count("img.png") == len(writes)


def test_stop_request_ends_unbounded_render():
    scene = FakeScene(launch_seconds=0.01)
    loop = driver.RenderLoop(scene, threads=2, chunk_spp=1, quiet=True, poll=0.02)
    threading.Timer(0.2, loop.halt.stop, args=("interrupted",)).start()
    result = loop.run()
    assert result["reason"] == "interrupted"
    assert scene.film.sums[0] == sum(_samples(scene))


def test_worker_error_is_raised():
    class Broken(FakeScene):
        def launch(self, dev_film, sample_start, nspp):
            raise ValueError("kernel failed")

    with pytest.raises(ValueError, match="kernel failed"):
        driver.RenderLoop(Broken(), halt_spp=4, threads=2, chunk_spp=1, quiet=True).run()


def test_chunk_size_is_deterministic_and_bounded():
    assert driver.spp_per_launch("cpu", 256 * 256) == 2
    assert driver.spp_per_launch("cpu", 16 * 16) == driver.MAX_SPP_PER_LAUNCH
    assert driver.spp_per_launch("cuda:0", 1024 * 1024) == 8
    assert driver.spp_per_launch("cpu", 10 ** 7) == 1
    assert driver.spp_per_launch("cpu", 16 * 16, pixelsamples=3) == 255
    assert driver.spp_per_launch("cpu", 10 ** 7, pixelsamples=4) == 4
    assert driver.spp_per_launch("cpu", 256 * 256, pixelsamples=8) == 8


def test_file_haltspp_ends_on_a_whole_pixel_pass():
    assert driver.whole_passes(5, 4) == 8 and driver.whole_passes(16, 4) == 16
    assert driver.whole_passes(1, 1) == 1 and driver.whole_passes(-1, 4) == -1


def test_progress_line_and_time_left():
    p = Progress(halt_spp=64, stream=None, quiet=True)
    line = p.line(16, 16 * 1000, 2.0)
    assert line.startswith("16.0/64 spp") and "8.0 ksamples/s" in line and "6.0 s left" in line
    assert "until stopped" in Progress(quiet=True).line(3, 300, 1.0)
    assert time_left(16, 2.0, 64, None) == pytest.approx(6.0)
    assert time_left(16, 2.0, 64, 3.0) == pytest.approx(1.0)
    assert time_left(1, 1.0, None, None) is None
    assert format_seconds(125) == "2 min 05 s" and format_seconds(7500) == "2 h 05 min"
