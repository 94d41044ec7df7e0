"""Shared fixtures: the Warp devices every kernel test runs on (cpu always,
cuda when present), the shared fact-sheet folder, and scene-writing helpers."""

import csv
import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"
SCENES_REAL = SHARED / "scenes-real"


def real_scene_rows():
    """The rows of ../shared/scenes-real/MANIFEST.tsv ([] when the folder is absent)."""
    manifest = SCENES_REAL / "MANIFEST.tsv"
    if not manifest.is_file():
        return []
    with open(manifest, newline="") as fh:
        return list(csv.DictReader(fh, delimiter="\t"))


def real_scene_main_file(row):
    return SCENES_REAL / row["dir"] / row["main lxs (relative to dir)"]


def _devices():
    devices = ["cpu"]
    if os.environ.get("LUXWARP_TEST_CUDA", "1") != "0":
        try:
            import warp as wp

            wp.init()
            if wp.is_cuda_available():
                devices.append("cuda:0")
        except Exception:  # noqa: BLE001 - no warp or no driver: cpu only
            pass
    return devices


DEVICES = _devices()


@pytest.fixture(params=DEVICES)
def device(request):
    """A Warp device name; every kernel test runs once per available device."""
    return request.param


@pytest.fixture
def write_scene(tmp_path):
    """write_scene("name.lxs", text) -> path, for scenes written inside a test."""

    def write(name, text):
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text)
        return path

    return write
