"""The command line: --check summary, exit statuses, diagnostics format, no
tracebacks for bad input, --dump round trip, and the render/preview hand-off."""

import os
import re
import subprocess
import sys
import types

import pytest

from tests.conftest import ROOT
from luxwarp.cli import main
from luxwarp.scene.dump import dump_description
from luxwarp.scene.loader import load_file, load_string

SCENES = sorted((ROOT / "scenes").glob("*.lxs"))
CORNELL = ROOT / "scenes" / "cornell_box.lxs"


def run_cli(*args):
    done = subprocess.run([sys.executable, "-m", "luxwarp", *map(str, args)], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)
    return done.returncode, done.stdout, done.stderr


def test_check_cornell_box_as_a_module():
    status, out, err = run_cli(CORNELL, "--check")
    assert status == 0, err
    assert "camera: perspective (fov 40)" in out and "film: fleximage 256x256" in out
    assert "sampler: random" in out and "integrator: path" in out
    assert "shapes: 8, triangles: 32" in out and "(+ 1 area-light shapes)" in out
    assert "Traceback" not in err


@pytest.mark.parametrize("scene", SCENES, ids=lambda p: p.name)
def test_every_shipped_scene_checks_clean(scene, capsys):
    assert main([str(scene), "--check"]) == 0
    assert ": error: " not in capsys.readouterr().err


def test_errors_are_compiler_style_and_exit_1(tmp_path, capsys):
    bad = tmp_path / "bad.lxs"
    bad.write_text('WorldBegin\n  Shape "sphear"\nNamedMaterial "x"\nWorldEnd\n')
    assert main([str(bad), "--check"]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err == [f'{bad}:2:3: error: Shape: unknown shape type "sphear" (did you mean "sphere"?)',
                   f'{bad}:3:1: error: undefined named material "x"',
                   f"{bad}: 2 errors"]


def test_warnings_are_printed_and_exit_0(tmp_path, capsys):
    scene = tmp_path / "w.lxs"
    scene.write_text('WorldBegin\nShape "sphere" "float radiu" [1]\nWorldEnd\n')
    assert main([str(scene), "--check"]) == 0
    assert f"{scene}:2:16: warning:" in capsys.readouterr().err


@pytest.mark.parametrize("content", [
    os.urandom(4096),
    b"\x00\xff\xfe" * 100,
    b'WorldBegin\nShape "sph\xe9re"\n\xff\xfeWorldEnd\n',
    b"Shape " * 10000,
    b"[" * 5000 + b"]" * 3,
    b'"' * 7 + b"\\",
])
def test_garbage_never_gives_a_traceback(tmp_path, capsys, content):
    scene = tmp_path / "g.lxs"
    scene.write_bytes(content)
    assert main([str(scene), "--check"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err
    assert f"{scene}:" in err


def test_unreadable_paths(tmp_path, capsys):
    assert main([str(tmp_path / "missing.lxs"), "--check"]) == 1
    assert main([str(tmp_path), "--check"]) == 1
    err = capsys.readouterr().err
    assert f"{tmp_path / 'missing.lxs'}: error: cannot read scene file: No such file or directory" in err
    assert f"{tmp_path}: error: cannot read scene file: is a directory" in err


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root can read anything")
def test_permission_denied(tmp_path, capsys):
    scene = tmp_path / "locked.lxs"
    scene.write_text("WorldBegin\nWorldEnd\n")
    scene.chmod(0)
    assert main([str(scene), "--check"]) == 1
    assert "Permission denied" in capsys.readouterr().err


@pytest.mark.parametrize("args", [[], ["x.lxs", "--resolution", "64"], ["x.lxs", "--spp", "-1"],
                                  ["x.lxs", "--device", "tpu"], ["x.lxs", "--screenshot", "a.png"]])
def test_usage_errors_exit_2(args, capsys):
    assert main(args) == 2


def test_internal_errors_are_one_line(monkeypatch, capsys):
    import luxwarp.scene.loader as loader

    def broken(*a, **k):
        raise RuntimeError("boom")

    monkeypatch.setattr(loader, "load_all", broken)
    assert main([str(CORNELL), "--check"]) == 3
    err = capsys.readouterr().err
    assert err.strip() == "luxwarp: internal error: RuntimeError: boom (run with -v for the traceback)"
    assert main([str(CORNELL), "--check", "-v"]) == 3
    assert "Traceback" in capsys.readouterr().err


def test_render_is_handed_the_options(monkeypatch, tmp_path):
    calls = []
    fake = types.ModuleType("luxwarp.render")
    fake.render = lambda desc, **kw: calls.append((desc, kw)) or []
    monkeypatch.setitem(sys.modules, "luxwarp.render", fake)
    assert main([str(CORNELL), "-o", str(tmp_path / "out"), "--spp", "4", "--halttime", "2.5",
                 "--resolution", "32x24", "--device", "cpu", "--seed", "7", "--threads", "2", "-q"]) == 0
    (desc, kw), = calls
    assert desc.film.type == "fleximage"
    assert kw == dict(output=str(tmp_path / "out"), spp=4, halttime=2.5, resolution=(32, 24), device="cpu",
                      seed=7, threads=2, quiet=True, verbose=False, diagnostics=kw["diagnostics"])


def test_preview_is_handed_the_description(monkeypatch):
    calls = []
    fake = types.ModuleType("luxwarp.preview")
    fake.show = lambda desc, screenshot=None: calls.append((desc, screenshot))
    monkeypatch.setitem(sys.modules, "luxwarp.preview", fake)
    assert main([str(CORNELL), "--preview", "--screenshot", "shot.png"]) == 0
    assert calls[0][1] == "shot.png" and len(calls[0][0].shapes) == 8


def _rounded(text):
    # the camera is dumped as the inverse of its matrix: compare at 12 significant digits
    return re.sub(r"-?\d+\.\d+(e-?\d+)?", lambda m: f"{float(m.group()):.12g}", text.split("\n", 1)[1])


@pytest.mark.parametrize("scene", SCENES, ids=lambda p: p.name)
def test_dump_round_trip(scene):
    first = dump_description(load_file(scene))
    again = dump_description(load_string(first, path=str(scene)))
    assert _rounded(again) == _rounded(first)
    assert "WorldBegin" in first and first.rstrip().endswith("WorldEnd")


def test_dump_keeps_the_camera_end_transform_and_adds_no_warnings():
    from luxwarp.lxs.errors import Diagnostics

    text = ('Translate 0 0 5\nCoordinateSystem "end"\nIdentity\nTranslate 0 0 2\n'
            'Camera "perspective" "string endtransform" ["end"]\nWorldBegin\nWorldEnd')
    d = Diagnostics()
    desc = load_string(text, diagnostics=d)
    dumped = dump_description(desc)
    assert "VolumeIntegrator" not in dumped  # 0.8's default, no parameters: left implicit
    back = load_string(dumped, diagnostics=d)
    assert not d.items
    assert (abs(back.camera.world_from_camera_end - desc.camera.world_from_camera_end) < 1e-12).all()


def test_dump_preserves_the_description():
    desc = load_file(ROOT / "scenes" / "instances.lxs")
    back = load_string(dump_description(desc), path=desc.path)
    assert len(back.instances) == len(desc.instances) == 5
    assert back.instances[3].material.name == "blue" and back.instances[4].motion_end is not None
    assert back.light_groups == desc.light_groups
    for a, b in zip(desc.instances, back.instances):
        assert (abs(a.world_from_instance - b.world_from_instance) < 1e-12).all()


def test_importing_luxwarp_is_light():
    code = ("import sys, luxwarp; luxwarp.load_string('WorldBegin WorldEnd');"
            "bad = [m for m in ('warp', 'pyvista') if m in sys.modules]; print(bad); sys.exit(bool(bad))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert done.returncode == 0, done.stdout + done.stderr


def test_list_prints_the_registry(capsys):
    assert main(["--list", "shape"]) == 0
    out = capsys.readouterr().out
    assert '"sphere"' in out and "radius" in out
    assert main(["--list", "nonsense"]) == 2
