"""FLM resume through the render driver (fact sheet 4.13): a render stopped at
half its samples and resumed from its FLM matches an uninterrupted one (same
counts, same mean, and, because the resumed run continues the sample indices,
nearly the same pixels); restart_resume_flm moves the old FLM to .flm1."""

import pathlib

import numpy as np

from luxwarp.render.driver import render_full
from luxwarp.scene.loader import load_file

ROOT = pathlib.Path(__file__).resolve().parents[2]
CORNELL = ROOT / "scenes" / "cornell_box.lxs"


def _scene(tmp_path, name, extra=""):
    text = CORNELL.read_text().replace('"integer haltspp" [16]', "")
    text = text.replace('"string filename" ["cornell_box"]', f'"string filename" ["{name}"] {extra}')
    path = tmp_path / f"{name}.lxs"
    path.write_text(text)
    return path


def _run(path, spp, **kw):
    return render_full(load_file(str(path)), resolution=(10, 10), spp=spp, device="cpu", quiet=True,
                       seed=5, threads=2, **kw)


def _mean_y(film):
    xyz, _ = film.compose()
    return xyz[..., 1].mean()


def test_stopped_and_resumed_render_equals_uninterrupted(tmp_path):
    whole = _run(_scene(tmp_path, "whole"), 8).scene.film
    resumable = _scene(tmp_path, "part", '"bool write_resume_flm" ["true"]')
    first = _run(resumable, 4)
    assert (tmp_path / "part.flm").exists() and str(tmp_path / "part.flm") in first.files
    second = _run(resumable, 8)  # loads 4 spp, renders sample indices 4..7
    assert second.start_spp == 4 and second.spp == 4
    film = second.scene.film
    np.testing.assert_array_equal(film.counts, whole.counts)
    assert abs(_mean_y(film) - _mean_y(whole)) <= 0.02 * abs(_mean_y(whole)) + 1e-9
    # same samples; only float32 FLM rounding differs
    np.testing.assert_allclose(film.weight, whole.weight, rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(film.xyza, whole.xyza, rtol=1e-3, atol=1e-4 * np.abs(whole.xyza).max())


def test_resume_with_reached_haltspp_renders_nothing_more(tmp_path):
    path = _scene(tmp_path, "done", '"bool write_resume_flm" ["true"]')
    _run(path, 3)
    again = _run(path, 3)
    assert again.start_spp == 3 and again.spp == 0
    assert again.scene.film.counts[0] == 3 * again.scene.samples_per_pass


def test_restart_resume_flm_moves_the_old_file(tmp_path):
    path = _scene(tmp_path, "fresh", '"bool write_resume_flm" ["true"] "bool restart_resume_flm" ["true"]')
    _run(path, 2)
    old = (tmp_path / "fresh.flm").read_bytes()
    again = _run(path, 2)
    assert again.start_spp == 0 and again.spp == 2
    assert (tmp_path / "fresh.flm1").read_bytes() == old
    assert again.scene.film.counts[0] == 2 * again.scene.samples_per_pass
