"""benchmarks/bvh.py stays runnable on the CPU, in both modes, with the JSON keys the issue names: the full
rows (build, SAH and the three ray kinds, luxwarp's hits checked against wp.Mesh's) and --build-only (the
builds alone, alternating, best and median)."""

import json
import pathlib
import subprocess
import sys

BENCH = pathlib.Path(__file__).resolve().parents[2] / "benchmarks" / "bvh.py"
KEYS = ["builder", "device", "triangles", "build_ms", "sah_cost", "primary_mrays_s", "incoherent_mrays_s",
        "shadow_mrays_s"]  # fmt: skip


def run_bench(*args):
    out = subprocess.run([sys.executable, str(BENCH), "--device", "cpu", "--json", *args], capture_output=True,
                         text=True, timeout=600, check=True).stdout  # fmt: skip
    return [json.loads(line) for line in out.splitlines()]


def test_full_rows():
    rows = run_bench("--triangles", "3000", "--repeats", "1", "--primary-side", "24", "--random-rays", "500")
    assert [r["builder"] for r in rows] == ["luxwarp", "luxwarp/general", "luxwarp/triangles", "wp.Mesh/sah"]
    for r in rows:
        assert list(r)[: len(KEYS)] == KEYS and r["device"] == "cpu" and 2700 < r["triangles"] <= 3000
        assert r["build_ms"] > 0 and 1.0 < r["sah_cost"] < 100.0 and min(r[k] for k in KEYS[5:]) > 0
    # the same closest hits and occlusion as wp.Mesh on (nearly) every ray
    assert min(rows[0]["agree"].values()) > 0.99


def test_build_only_rows():
    rows = run_bench("--triangles", "3000", "20000", "--build-only", "--build-repeats", "3")
    assert [(r["builder"], r["triangles"] // 1000) for r in rows] == [
        ("luxwarp", 2), ("wp.Mesh/sah", 2), ("luxwarp", 19), ("wp.Mesh/sah", 19)]
    for r in rows:
        assert 0 < r["build_ms"] <= r["build_ms_median"] and 1.0 < r["sah_cost"] < 100.0
    for ours, theirs in zip(rows[::2], rows[1::2]):
        ratio = ours["build_ms_median"] / theirs["build_ms_median"]
        assert abs(ours["build_ratio_median"] - ratio) < 1e-9
        assert ours["sah_cost"] < 1.2 * theirs["sah_cost"]  # a tree of about SAH-builder quality


def test_variant_sweep():
    """benchmarks/bvh_variants.py: one process per set of knobs, ratios against wp.Mesh and against the first
    variant, a failing variant (a knob value the import rejects) reported by its error and left out of the
    summary."""
    script = BENCH.parent / "bvh_variants.py"
    out = subprocess.run([sys.executable, str(script), "--device", "cpu", "--triangles", "3000", "--build-repeats", "2",
                          "--variant", "default=", "--variant", "lbvh=LUXWARP_BVH_METHOD=lbvh", "--variant",
                          "bad=LUXWARP_BVH_LOCAL=1,LUXWARP_BVH_BLOCK=7", "--json"], capture_output=True, text=True,
                         timeout=600, check=True).stdout.splitlines()  # fmt: skip
    rows = [json.loads(line) for line in out if line.startswith("{")]
    assert [(r["variant"], r["env"]) for r in rows] == [("default", {}), ("lbvh", {"LUXWARP_BVH_METHOD": "lbvh"})]
    assert rows[0]["vs_baseline"] == 1.0 and rows[1]["vs_baseline"] > 0 and min(r["vs_wp"] for r in rows) > 0
    notes = [line for line in out if line.startswith("#")]
    assert "bad: failed" in notes[0] and "multiple of 32" in notes[0]
    assert sorted(line.split()[1] for line in notes[1:]) == ["default", "lbvh"]
