"""Build-variant sweep: benchmarks/bvh.py --build-only once per set of LUXWARP_BVH_* knobs (each a fresh
process: the knobs are read at import), so that a short GPU session settles which knobs to make the default.
Per variant and size: luxwarp's median build time against wp.Mesh's (lbvh on CUDA) measured in the same
process, and against the first variant (the defaults); the summary is each variant's geometric mean over the
sizes, best first.  Usage: python benchmarks/bvh_variants.py [--device cuda] [--triangles N ...]
[--variant NAME=KNOB=V,KNOB=V ...] [--json]"""

import argparse
import json
import math
import os
import pathlib
import subprocess
import sys

BVH = pathlib.Path(__file__).resolve().parent / "bvh.py"
# the experiment knobs still off by default (README, benchmarks row), the graph sort turned off, and the former
# defaults
DEFAULT_VARIANTS = [
    "default=",
    "split=LUXWARP_BVH_SPLIT=1",
    "block256=LUXWARP_BVH_BLOCK=256",
    "block64=LUXWARP_BVH_BLOCK=64",
    "fused=LUXWARP_BVH_FUSE_MAX=2147483647",
    "directsort=LUXWARP_BVH_SORT_GRAPH=0",
    # the defaults before session 13: the global climb in 256-thread blocks, zeroed records, fused gather
    "old=LUXWARP_BVH_LOCAL=0,LUXWARP_BVH_ZERO=1,LUXWARP_BVH_BLOCK=256,LUXWARP_BVH_FUSE_MAX=2147483647",
]


def parse_variant(text):
    """'name=K=V,K=V' -> (name, {K: V}); 'name=' is the defaults."""
    name, _, knobs = text.partition("=")
    env = {}
    for item in filter(None, knobs.split(",")):
        key, eq, value = item.partition("=")
        if not eq or not key.startswith("LUXWARP_"):
            raise SystemExit(f"bvh_variants: bad knob {item!r} in variant {text!r} (expected LUXWARP_NAME=VALUE)")
        env[key] = value
    return name, env


def run_variant(env, args):
    cmd = [sys.executable, str(BVH), "--build-only", "--json", "--build-repeats", str(args.build_repeats)]
    cmd += (["--device", args.device] if args.device else []) + (["--triangles", *map(str, args.triangles)]
                                                                  if args.triangles else [])  # fmt: skip
    proc = subprocess.run(cmd, env={**os.environ, **env}, capture_output=True, text=True, timeout=args.timeout)
    rows = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    if proc.returncode != 0:
        return rows, (proc.stderr.strip().splitlines() or [f"exit {proc.returncode}"])[-1]
    return rows, None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default=None)
    ap.add_argument("--triangles", type=int, nargs="+", default=[10_000, 100_000, 1_000_000, 5_800_000])
    ap.add_argument("--variant", action="append", default=None, help="NAME=KNOB=V,KNOB=V (repeatable; first = baseline)")
    ap.add_argument("--build-repeats", type=int, default=15)
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per variant")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    variants = [parse_variant(v) for v in (args.variant or DEFAULT_VARIANTS)]
    base_ms, summary = {}, []
    for name, env in variants:
        rows, error = run_variant(env, args)
        ours = [r for r in rows if r["builder"] == "luxwarp"]
        for r in ours:
            n = r["triangles"]
            base_ms.setdefault(n, r["build_ms_median"])
            out = {"variant": name, "env": env, "triangles": n, "build_ms_median": r["build_ms_median"],
                   "vs_wp": r["build_ratio_median"], "vs_baseline": r["build_ms_median"] / base_ms[n]}  # fmt: skip
            print(json.dumps(out) if args.json else
                  f"{name:20s} {n:>9d} tris  {out['build_ms_median']:8.3f} ms  vs wp {out['vs_wp']:6.3f}  "
                  f"vs {variants[0][0]} {out['vs_baseline']:6.3f}", flush=True)  # fmt: skip
        if error or len(ours) < len(args.triangles):
            print(f"# {name}: failed ({error or 'missing sizes'})", flush=True)
            continue
        summary.append((math.exp(sum(math.log(r["build_ratio_median"]) for r in ours) / len(ours)), name))
    for gm, name in sorted(summary):
        print(f"# {name:20s} geometric mean vs wp {gm:6.3f}", flush=True)


if __name__ == "__main__":
    main()
