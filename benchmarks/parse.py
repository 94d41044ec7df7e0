"""Parse-speed benchmark: a ~100 MB .lxo with one inline trianglemesh, read by `--check`.

Writes `bench.lxs` + `bench-geom.lxo` (a displaced grid: P, N, uv as exporters
write them with "%f"-style numbers, and integer indices) to a temporary folder,
then times `--check` in-process and as `python -m luxwarp --check`, and prints
MB/s (file bytes / seconds). Goal (issue 2): >= 30 MB/s on the 2-core CI box.

    python benchmarks/parse.py [--size-mb 100] [--keep DIR]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HEADER = """LookAt 0 -3 2  0 0 0  0 0 1
Camera "perspective" "float fov" [45]
Film "fleximage" "integer xresolution" [64] "integer yresolution" [64] "string filename" ["bench"]
WorldBegin
LightSource "point" "point from" [0 0 5]
Include "bench-geom.lxo"
WorldEnd
"""
BYTES_PER_VERTEX = 115.0  # measured for the format below (P, N, uv, 6 indices)


def _numbers(arr: np.ndarray, fmt: str, per_line: int) -> str:
    lines = np.asarray(arr).reshape(-1, per_line)
    return "\n".join(" ".join(fmt % v for v in row) for row in lines) if len(lines) < 2000 else \
        _fast_numbers(lines, fmt)


def _fast_numbers(lines, fmt):
    # one % over a big format string per chunk is much faster than per-number joins
    row_fmt = " ".join([fmt] * lines.shape[1])
    return "\n".join(row_fmt % tuple(row) for row in lines.tolist())


def write_scene(folder: str, size_mb: float) -> str:
    side = max(2, int(np.sqrt(size_mb * 1e6 / BYTES_PER_VERTEX)))
    u, v = np.meshgrid(np.linspace(-1, 1, side), np.linspace(-1, 1, side))
    z = 0.1 * np.sin(6 * u) * np.cos(6 * v)
    P = np.stack([u, v, z], -1).reshape(-1, 3)
    N = np.tile([0.0, 0.0, 1.0], (len(P), 1))
    UV = np.stack([(u + 1) / 2, (v + 1) / 2], -1).reshape(-1, 2)
    i = np.arange(side - 1)
    a = (i[:, None] * side + i[None, :]).reshape(-1)
    tris = np.stack([a, a + 1, a + side + 1, a, a + side + 1, a + side], -1).reshape(-1, 3)
    with open(os.path.join(folder, "bench.lxs"), "w") as f:
        f.write(HEADER)
    with open(os.path.join(folder, "bench-geom.lxo"), "w") as f:
        f.write('AttributeBegin\nMaterial "matte" "color Kd" [0.5 0.5 0.5]\nShape "trianglemesh"\n')
        f.write('"integer indices" [\n' + _numbers(tris, "%d", 3) + "\n]\n")
        f.write('"point P" [\n' + _numbers(P, "%f", 3) + "\n]\n")
        f.write('"normal N" [\n' + _numbers(N, "%f", 3) + "\n]\n")
        f.write('"float uv" [\n' + _numbers(UV, "%f", 2) + "\n]\n")
        f.write("AttributeEnd\n")
    return os.path.join(folder, "bench.lxs")


def scene_bytes(folder: str) -> int:
    return sum(os.path.getsize(os.path.join(folder, n)) for n in ("bench.lxs", "bench-geom.lxo"))


def time_in_process(path: str) -> float:
    from luxwarp.cli import main

    t0 = time.perf_counter()
    status = main([path, "--check", "-q"])
    elapsed = time.perf_counter() - t0
    if status != 0:
        raise SystemExit(f"--check failed with status {status}")
    return elapsed


def time_subprocess(path: str) -> float:
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "luxwarp", path, "--check"], capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"python -m luxwarp --check failed:\n{done.stderr}")
    print(done.stdout.rstrip())
    return elapsed


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size-mb", type=float, default=100.0)
    ap.add_argument("--keep", metavar="DIR", help="write the scene here and keep it")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.keep or tmp
        os.makedirs(folder, exist_ok=True)
        t0 = time.perf_counter()
        path = write_scene(folder, args.size_mb)
        size = scene_bytes(folder)
        print(f"wrote {size / 1e6:.1f} MB in {time.perf_counter() - t0:.1f} s: {path}")
        t_in = time_in_process(path)
        print(f"--check in-process:        {t_in:6.2f} s  {size / 1e6 / t_in:6.1f} MB/s")
        t_sub = time_subprocess(path)
        print(f"python -m luxwarp --check: {t_sub:6.2f} s  {size / 1e6 / t_sub:6.1f} MB/s")


if __name__ == "__main__":
    main()
