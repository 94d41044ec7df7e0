"""benchmarks/render.py stays runnable: its Cornell box (.lxs + .ply walls) loads
and renders through the driver, and --device cuda without a GPU answers with a
clear error instead of a traceback."""

import importlib.util
import json
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BENCH = ROOT / "benchmarks" / "render.py"


def _bench_module():
    spec = importlib.util.spec_from_file_location("bench_render", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_benchmark_scene_renders_with_luxwarp(tmp_path):
    bench = _bench_module()
    lxs = bench.write_scene(str(tmp_path), 16, 16, 8)
    assert sorted(p.name for p in tmp_path.glob("*.ply")) == sorted(n + ".ply" for n, *_ in bench._quads())
    result = bench.bench_luxwarp(lxs, "cpu", 2, 2, None)
    assert result["spp"] == 2 and result["msamples_per_s"] > 0 and result["msamples_per_cpu_s"] > 0

    from luxwarp.scene.loader import load_file

    desc = load_file(lxs)
    assert len(desc.shapes) == 6 and sum(s.area_light is not None for s in desc.shapes) == 1
    assert desc.surface_integrator.get("maxdepth") == 8


def test_cuda_without_gpu_is_a_clear_error():
    import warp as wp

    wp.init()
    if wp.is_cuda_available():
        pytest.skip("a GPU is present")
    proc = subprocess.run([sys.executable, str(BENCH), "--device", "cuda", "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "no CUDA device" in json.loads(proc.stdout)["error"]
