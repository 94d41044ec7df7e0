"""Ctrl-C: a render without halt conditions runs until SIGINT, then writes its
images and its FLM (even without write_resume_flm, so it can be resumed) and
exits 0 (tested in a subprocess, as a user would)."""

import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CORNELL = ROOT / "scenes" / "cornell_box.lxs"

CHILD = r"""
import json, sys
from luxwarp.render import render
from luxwarp.scene.loader import load_file
files = render(load_file(sys.argv[1]), resolution=(8, 8), device="cpu", threads=2)
print(json.dumps(files))
"""


def _unbounded_scene(tmp_path):
    text = CORNELL.read_text().replace('"integer haltspp" [16]', "")
    assert "write_resume_flm" not in text
    text = text.replace('"string filename" ["cornell_box"]', '"string filename" ["stopped"]')
    path = tmp_path / "unbounded.lxs"
    path.write_text(text)
    return path


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_sigint_writes_images_and_flm_and_exits_0(tmp_path):
    scene = _unbounded_scene(tmp_path)
    proc = subprocess.Popen([sys.executable, "-c", CHILD, str(scene)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=str(tmp_path))
    try:
        # the first progress line means the pass loop (and its SIGINT handler) is running
        deadline = time.monotonic() + 120
        line = ""
        while "spp" not in line:
            assert time.monotonic() < deadline and proc.poll() is None, "render did not start"
            line = proc.stderr.readline()
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert "interrupted" in err
    files = json.loads(out.strip().splitlines()[-1])
    assert str(tmp_path / "stopped.png") in files and str(tmp_path / "stopped.flm") in files
    assert os.path.getsize(tmp_path / "stopped.png") > 0
    assert os.path.getsize(tmp_path / "stopped.flm") > 0
