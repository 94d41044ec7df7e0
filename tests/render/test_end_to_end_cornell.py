"""scenes/cornell_box.lxs end to end on the cpu at tiny sizes: files written next
to the requested base, finite plausible film values, haltspp from the film and
from the CLI override, halttime, and a fixed seed giving the identical image."""

import pathlib
import time

import numpy as np
import pytest

from luxwarp.render.driver import render_full
from luxwarp.scene.loader import load_file, load_string

ROOT = pathlib.Path(__file__).resolve().parents[2]
CORNELL = ROOT / "scenes" / "cornell_box.lxs"


def _render(path, tmp_path, name="cb", **kw):
    kw.setdefault("resolution", (12, 12))
    return render_full(load_file(str(path)), output=str(tmp_path / name), device="cpu", quiet=True, **kw)


def _without_haltspp(tmp_path):
    text = CORNELL.read_text().replace('"integer haltspp" [16]', "")
    assert "haltspp" not in text
    path = tmp_path / "cornell_nohalt.lxs"
    path.write_text(text)
    return path


def test_cornell_box_renders_png_with_plausible_values(tmp_path):
    r = _render(CORNELL, tmp_path, spp=2)
    png = tmp_path / "cb.png"
    assert str(png) in r.files and png.stat().st_size > 100
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    film = r.scene.film
    assert (film.width, film.height) == (12, 12)
    assert r.spp == 2 and film.counts[0] == 2 * r.scene.samples_per_pass
    xyz, alpha = film.compose()
    assert np.isfinite(xyz).all()  # (Mitchell's negative lobes may make single pixels < 0)
    y = xyz[..., 1]
    assert 0 < y.mean() < 1e4
    # the image centre sees walls only (every sample alpha 1, whatever the filter weights);
    # the top and bottom rows look past the box's open front
    np.testing.assert_allclose(alpha[4:8, 4:8], 1.0, atol=1e-5)
    assert (y > 0).mean() > 0.5  # lit walls almost everywhere, even at 2 spp


def test_haltspp_from_the_film_statement(tmp_path):
    r = _render(CORNELL, tmp_path, resolution=(6, 6))  # the file says haltspp 16
    assert r.spp == 16 and r.reason == "haltspp"
    assert r.scene.film.counts[0] == 16 * r.scene.samples_per_pass


def test_file_haltspp_rounds_up_to_whole_pixel_passes(tmp_path):
    path = tmp_path / "five.lxs"
    path.write_text(CORNELL.read_text().replace('"integer haltspp" [16]', '"integer haltspp" [5]'))
    assert _render(path, tmp_path, resolution=(4, 4)).spp == 8  # pixelsamples 4, as 0.8
    assert _render(path, tmp_path, resolution=(4, 4), spp=5).spp == 5  # --spp is exact


def test_halttime_stops_in_time(tmp_path):
    t0 = time.monotonic()
    r = _render(_without_haltspp(tmp_path), tmp_path, resolution=(8, 8), halttime=1.0)
    assert r.reason == "halttime"
    assert 1.0 <= r.seconds < 4.0  # stops at the next chunk end (generous: shared CI cores)
    assert time.monotonic() - t0 < 30  # compile (cached) + 1 s + writes
    assert r.spp > 0 and r.scene.film.counts[0] == r.spp * r.scene.samples_per_pass


def test_fixed_seed_gives_identical_image(tmp_path, monkeypatch):
    from luxwarp.render import driver

    # small launches: 16 spp = 4 chunks of 4 (pixelsamples), spread over both threads
    monkeypatch.setitem(driver.TARGET_SAMPLES_PER_LAUNCH, "cpu", 512)
    a = _render(CORNELL, tmp_path, "a", spp=16, seed=7, threads=2).scene.film
    b = _render(CORNELL, tmp_path, "b", spp=16, seed=7, threads=2).scene.film
    c = _render(CORNELL, tmp_path, "c", spp=16, seed=8, threads=2).scene.film
    np.testing.assert_array_equal(a.xyza, b.xyza)
    np.testing.assert_array_equal(a.weight, b.weight)
    assert not np.array_equal(a.xyza, c.xyza)
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def test_thread_count_changes_nothing_but_float_order(tmp_path, monkeypatch):
    from luxwarp.render import driver

    monkeypatch.setitem(driver.TARGET_SAMPLES_PER_LAUNCH, "cpu", 512)
    one = _render(CORNELL, tmp_path, "one", spp=16, seed=1, threads=1).scene.film
    two = _render(CORNELL, tmp_path, "two", spp=16, seed=1, threads=2).scene.film
    np.testing.assert_allclose(one.xyza, two.xyza, rtol=1e-4, atol=1e-6)
    np.testing.assert_array_equal(one.counts, two.counts)


def test_output_defaults_to_the_film_filename_next_to_the_scene(tmp_path):
    text = CORNELL.read_text().replace('"string filename" ["cornell_box"]',
                                       '"string filename" ["named_out"]')
    scene = tmp_path / "sub" / "s.lxs"
    scene.parent.mkdir()
    scene.write_text(text)
    r = render_full(load_file(str(scene)), resolution=(4, 4), spp=1, device="cpu", quiet=True)
    assert r.files == [str(scene.parent / "named_out.png")]


def test_progress_line_on_stderr(tmp_path, capfd):
    render_full(load_string(CORNELL.read_text(), path=str(tmp_path / "p.lxs")), resolution=(4, 4),
                spp=2, device="cpu")
    err = capfd.readouterr().err
    assert "spp" in err and "samples/s" in err and "(haltspp)" in err


def test_writeinterval_writes_images_during_the_render(tmp_path, monkeypatch):
    from luxwarp.render import compile as compile_mod

    calls = []
    real = compile_mod.write_images

    def spy(scene, final=True):
        calls.append((final, float(scene.film.counts[0])))
        return real(scene, final)

    monkeypatch.setattr(compile_mod, "write_images", spy)
    path = tmp_path / "interval.lxs"
    path.write_text(CORNELL.read_text().replace('"integer haltspp" [16]', '"integer writeinterval" [1]'))
    r = _render(path, tmp_path, resolution=(8, 8), halttime=2.6)
    interim = [count for final, count in calls if not final]
    assert 1 <= len(interim) <= 3  # after > 1 s and > 2 s
    assert 0 < interim[0] and interim == sorted(interim)
    assert calls[-1] == (True, float(r.scene.film.counts[0]))


def test_cli_renders_the_readme_command(tmp_path):
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "luxwarp", str(CORNELL), "--resolution", "8x8",
                           "--spp", "2", "--device", "cpu", "-o", str(tmp_path / "cli")],
                          capture_output=True, text=True, timeout=300, cwd=str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "cli.png").stat().st_size > 0
    assert "2.0/2 spp" in proc.stderr and f"wrote {tmp_path / 'cli.png'}" in proc.stderr
    assert "Traceback" not in proc.stderr and "CUDA" not in proc.stderr
