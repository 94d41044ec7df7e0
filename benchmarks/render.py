"""Render speed: a matte Cornell box path traced at maxdepth 8, in Msamples/s,
luxwarp next to other renderers measured in the same command.

GPU (--device cuda, 1024x1024): luxwarp and Mitsuba 3 (cuda_ad_rgb).
CPU (--device cpu, 256x256): luxwarp (one launch thread per core) and LuxCore
PATHCPU (pyluxcore 2.11.2, own subprocess) with the same thread count, each for
--seconds, plus Mitsuba 3 llvm_ad_rgb (64 spp) when installed; the 1-minute load
average is reported. Renderers that are not installed are
reported as absent. The scene is written by this script (.lxs + .ply walls).

    python benchmarks/render.py --device cpu [--json] [--seconds 10]
    python benchmarks/render.py --device cuda --json
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

# --------------------------------------------------------------------------------------------
# the scene: a 2 m box (z up, front open), a 0.5 m square light under the ceiling, all matte
# --------------------------------------------------------------------------------------------

WHITE, RED, GREEN = (0.75, 0.75, 0.75), (0.75, 0.12, 0.1), (0.12, 0.6, 0.12)
EYE, TARGET, UP, FOV = (0.0, -3.6, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 40.0
LIGHT_L = (12.0, 12.0, 12.0)


def _quads():
    """(name, four corners counter-clockwise seen from inside the box, rgb, emitter)."""
    a = 1.0
    s = 0.25
    return [
        ("floor", [(-a, -a, -a), (a, -a, -a), (a, a, -a), (-a, a, -a)], WHITE, False),
        ("ceiling", [(-a, -a, a), (-a, a, a), (a, a, a), (a, -a, a)], WHITE, False),
        ("back", [(-a, a, -a), (a, a, -a), (a, a, a), (-a, a, a)], WHITE, False),
        ("left", [(-a, -a, -a), (-a, a, -a), (-a, a, a), (-a, -a, a)], RED, False),
        ("right", [(a, -a, -a), (a, -a, a), (a, a, a), (a, a, -a)], GREEN, False),
        ("light", [(-s, -s, a - 0.01), (-s, s, a - 0.01), (s, s, a - 0.01), (s, -s, a - 0.01)],
         WHITE, True),
    ]


def _numbers(values):
    return " ".join(f"{v:g}" for v in values)


def write_scene(folder, width, height, depth) -> str:
    """The .lxs for luxwarp and LuxCore, and one .ply per quad for Mitsuba; returns the .lxs path."""
    lines = [
        f"LookAt {_numbers(EYE)} {_numbers(TARGET)} {_numbers(UP)}",
        f'Camera "perspective" "float fov" [{FOV:g}]',
        f'Film "fleximage" "integer xresolution" [{width}] "integer yresolution" [{height}]',
        '  "string filename" ["bench"] "bool write_png" ["false"]',
        'PixelFilter "box"',
        'Sampler "random" "integer pixelsamples" [1] "string pixelsampler" ["linear"]',
        f'SurfaceIntegrator "path" "integer maxdepth" [{depth}]',
        "WorldBegin",
    ]
    for name, corners, rgb, emitter in _quads():
        pts = [c for p in corners for c in p]
        lines += ["AttributeBegin", f'Material "matte" "color Kd" [{_numbers(rgb)}]']
        if emitter:
            lines.append(f'AreaLightSource "area" "color L" [{_numbers(LIGHT_L)}]')
        lines += [f'Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [{_numbers(pts)}]',
                  "AttributeEnd"]
        with open(os.path.join(folder, name + ".ply"), "w") as fh:
            fh.write("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                     "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
                     "end_header\n")
            fh.writelines(f"{_numbers(p)}\n" for p in corners)
            fh.write("3 0 1 2\n3 0 2 3\n")
    lines.append("WorldEnd")
    path = os.path.join(folder, "cornell_matte.lxs")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return path


# --------------------------------------------------------------------------------------------
# luxwarp
# --------------------------------------------------------------------------------------------

def bench_luxwarp(lxs, device, spp, threads, seconds):
    """Msamples/s of the pass loop alone (kernels compiled first; no image writes)."""
    from luxwarp.render import compile as compile_mod
    from luxwarp.render import driver
    from luxwarp.scene.loader import load_file

    device = driver.resolve_device(device)
    desc = load_file(lxs)
    scene = compile_mod.compile_scene(desc, device=device, seed=0)
    scene.prepare()
    threads = threads or driver.default_threads(device)
    # warm-up pass (first launches allocate), then the timed run
    driver.RenderLoop(scene, halt_spp=1, threads=threads, quiet=True).run()
    cpu0 = time.process_time()  # all threads of this process
    result = driver.RenderLoop(scene, halt_spp=spp, halt_time=seconds, threads=threads,
                               quiet=True).run()
    cpu = time.process_time() - cpu0
    return {"renderer": "luxwarp", "device": device, "threads": threads,
            "spp": result["spp"], "seconds": result["seconds"],
            "msamples_per_s": result["samples"] / result["seconds"] / 1e6,
            "msamples_per_cpu_s": result["samples"] / cpu / 1e6 if device.startswith("cpu") else None,
            "image_mean_y": float(scene.film.compose()[0][..., 1].mean())}  # sanity: not black


# --------------------------------------------------------------------------------------------
# Mitsuba 3 (same triangles from the .ply files, same camera, depth and resolution)
# --------------------------------------------------------------------------------------------

MITSUBA_SCRIPT = r'''
import json, resource, sys, time
import mitsuba as mi
import drjit as dr
folder, variant, width, height, depth, spp, threads = sys.argv[1:8]
mi.set_variant(variant)
if variant.startswith("llvm"):
    dr.set_thread_count(int(threads))
quads = json.loads(sys.argv[8])
scene = {"type": "scene",
         "integrator": {"type": "path", "max_depth": int(depth) + 1},
         "sensor": {"type": "perspective", "fov": %(fov)r, "fov_axis": "smaller",
                    "to_world": mi.ScalarTransform4f().look_at(origin=%(eye)r, target=%(target)r, up=%(up)r),
                    "film": {"type": "hdrfilm", "width": int(width), "height": int(height),
                             "rfilter": {"type": "box"}},
                    "sampler": {"type": "independent", "sample_count": int(spp)}}}
for name, rgb, emitter in quads:
    shape = {"type": "ply", "filename": f"{folder}/{name}.ply",
             "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": rgb}}}
    if emitter:
        shape["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": %(light)r}}
    scene[name] = shape
scene = mi.load_dict(scene)
# a few million paths per call: one 1024x1024x256 call would need GBs of per-lane state
spp = int(spp)
chunk = max(1, min(spp, (1 << 24) // (int(width) * int(height))))
img = mi.render(scene, spp=chunk); dr.eval(img); dr.sync_thread()  # JIT compile + warm up
best = None
cpu_of = lambda: sum(resource.getrusage(resource.RUSAGE_SELF)[:2])
for _ in range(2):
    t, c = time.perf_counter(), cpu_of()
    done, seed = 0, 1
    while done < spp:
        n = min(chunk, spp - done)
        img = mi.render(scene, spp=n, seed=seed)
        dr.eval(img); dr.sync_thread()
        done, seed = done + n, seed + 1
    dt, dc = time.perf_counter() - t, cpu_of() - c
    if best is None or dt < best:
        best, best_cpu = dt, dc
mean = [float(v) for v in dr.mean(mi.TensorXf(img), axis=(0, 1)).numpy()[:3]]  # sanity: not black
print(json.dumps({"seconds": best, "cpu_seconds": best_cpu, "samples": int(width) * int(height) * spp,
                  "image_mean_rgb": mean}))
''' % {"fov": FOV, "eye": EYE, "target": TARGET, "up": UP, "light": LIGHT_L}


def bench_mitsuba(folder, variant, width, height, depth, spp, threads):
    quads = [(n, list(rgb), e) for n, _, rgb, e in _quads()]
    cmd = [sys.executable, "-c", MITSUBA_SCRIPT, folder, variant, str(width), str(height),
           str(depth), str(spp), str(threads), json.dumps(quads)]
    env = dict(os.environ)
    if variant.startswith("llvm") and "DRJIT_LIBLLVM_PATH" not in env and _newest_llvm():
        env["DRJIT_LIBLLVM_PATH"] = _newest_llvm()  # drjit 1.5 fails to codegen with LLVM <= 15
    out = _run(cmd, env=env)
    if "error" in out:
        return {"renderer": f"mitsuba3 {variant}", **out}
    return {"renderer": f"mitsuba3 {variant}", "threads": threads if variant.startswith("llvm") else None,
            "spp": spp, "seconds": out["seconds"],
            "msamples_per_s": out["samples"] / out["seconds"] / 1e6,
            "msamples_per_cpu_s": (out["samples"] / out["cpu_seconds"] / 1e6
                                   if variant.startswith("llvm") and out["cpu_seconds"] > 0 else None),
            "image_mean_rgb": out.get("image_mean_rgb")}


# --------------------------------------------------------------------------------------------
# LuxCore PATHCPU (pyluxcore 2.11.2; own process: importing numpy after pyluxcore aborts)
# --------------------------------------------------------------------------------------------

LUXCORE_SCRIPT = r'''
import json, math, resource, sys, time
import pyluxcore
lxs, width, height, depth, threads, seconds = sys.argv[1:7]
pyluxcore.Init(lambda msg: None)
config_props, scene_props = pyluxcore.Properties(), pyluxcore.Properties()
pyluxcore.ParseLXS(lxs, config_props, scene_props)
# 2.11.2 writes the camera under "scene.GetCamera()."; LuxCore only reads "scene.camera."
text = scene_props.ToString().replace("scene.GetCamera().", "scene.camera.")
scene_props = pyluxcore.Properties()
scene_props.SetFromString(text)
# the importer applies fov to the longer side; 0.8 applies it to the shorter one
w, h = int(width), int(height)
fov = scene_props.Get("scene.camera.fieldofview").GetFloat()
if w != h:
    fov = math.degrees(2 * math.atan(math.tan(math.radians(fov) / 2) * max(w, h) / min(w, h)))
scene_props.Set(pyluxcore.Property("scene.camera.fieldofview", [fov]))
config_props.Set(pyluxcore.Property("renderengine.type", ["PATHCPU"]))
config_props.Set(pyluxcore.Property("native.threads.count", [int(threads)]))
config_props.Set(pyluxcore.Property("path.pathdepth.total", [int(depth)]))
config_props.Set(pyluxcore.Property("path.pathdepth.diffuse", [int(depth)]))
config_props.Set(pyluxcore.Property("film.width", [w]))
config_props.Set(pyluxcore.Property("film.height", [h]))
config_props.Set(pyluxcore.Property("sampler.type", ["RANDOM"]))
config_props.Set(pyluxcore.Property("film.filter.type", ["BOX"]))
config_props.Set(pyluxcore.Property("batch.halttime", [0]))
config_props.Set(pyluxcore.Property("batch.haltspp", [0]))
scene = pyluxcore.Scene()
scene.Parse(scene_props)
config = pyluxcore.RenderConfig(config_props, scene)
session = pyluxcore.RenderSession(config)
session.Start()
time.sleep(1.0)  # warm-up
session.UpdateStats()
s0 = session.GetStats()
c0 = sum(resource.getrusage(resource.RUSAGE_SELF)[:2])
n0 = s0.Get("stats.renderengine.pass").GetFloat() * w * h
t0 = s0.Get("stats.renderengine.time").GetFloat()
time.sleep(float(seconds))
session.UpdateStats()
s1 = session.GetStats()
c1 = sum(resource.getrusage(resource.RUSAGE_SELF)[:2])
n1 = s1.Get("stats.renderengine.pass").GetFloat() * w * h
t1 = s1.Get("stats.renderengine.time").GetFloat()
rate = s1.Get("stats.renderengine.total.samplesec").GetFloat()
session.Stop()
print(json.dumps({"samples": n1 - n0, "seconds": t1 - t0, "cpu_seconds": c1 - c0, "reported_samplesec": rate,
                  "version": pyluxcore.Version()}), flush=True)
import os
os._exit(0)  # pyluxcore 2.11.2 aborts in interpreter shutdown
'''


def bench_luxcore(lxs, width, height, depth, threads, seconds):
    out = _run([sys.executable, "-c", LUXCORE_SCRIPT, lxs, str(width), str(height), str(depth),
                str(threads), str(seconds)])
    if "error" in out:
        return {"renderer": "luxcore PATHCPU", **out}
    return {"renderer": f"luxcore {out['version']} PATHCPU", "threads": threads,
            "seconds": out["seconds"], "msamples_per_s": out["samples"] / out["seconds"] / 1e6,
            "msamples_per_cpu_s": out["samples"] / out["cpu_seconds"] / 1e6 if out["cpu_seconds"] > 0 else None,
            "luxcore_reported_msamples_per_s": out["reported_samplesec"] / 1e6}


# --------------------------------------------------------------------------------------------
# driver
# --------------------------------------------------------------------------------------------

def _installed(module):
    import importlib.util

    return importlib.util.find_spec(module) is not None


def _newest_llvm():
    """The newest system libLLVM-N.so with N >= 16 (apt install libllvm19), or None."""
    import glob
    import re

    found = []
    for path in glob.glob("/usr/lib/*/libLLVM-*.so*") + glob.glob("/usr/lib/libLLVM-*.so*"):
        m = re.search(r"libLLVM-(\d+)", path)
        if m and int(m.group(1)) >= 16:
            found.append((int(m.group(1)), path))
    return max(found)[1] if found else None


def _run(cmd, timeout=900, env=None):
    """Run a helper process; its last stdout line is JSON. Errors come back as {'error': ...}."""
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return {"error": "timed out"}
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    if proc.returncode != 0 or not lines:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
        return {"error": f"exit {proc.returncode}: " + " | ".join(tail)}
    return json.loads(lines[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="auto", help="cpu, cuda or auto")
    ap.add_argument("--resolution", type=int, default=None, help="square size (cpu 256, gpu 1024)")
    ap.add_argument("--depth", type=int, default=8)
    ap.add_argument("--spp", type=int, default=None,
                    help="luxwarp/mitsuba spp (gpu 256; cpu 1024, i.e. --seconds decides, as for LuxCore)")
    ap.add_argument("--seconds", type=float, default=10.0, help="time limit per cpu renderer")
    ap.add_argument("--threads", type=int, default=None, help="cpu threads (default: cores)")
    ap.add_argument("--repeat", type=int, default=2, help="interleaved rounds; the best of each is kept")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--only-luxwarp", action="store_true", help="skip the other renderers")
    args = ap.parse_args(argv)

    from luxwarp.render import driver

    try:
        device = driver.resolve_device(args.device)
    except RuntimeError as exc:  # --device cuda without a GPU
        print(json.dumps({"error": str(exc)}) if args.json else f"error: {exc}")
        return 2
    gpu = not device.startswith("cpu")
    res = args.resolution or (1024 if gpu else 256)
    # cpu: luxwarp halts at --seconds like LuxCore (a 1 s run is at the mercy of the other jobs
    # on a shared machine); Mitsuba renders spp / 4 per round
    spp = args.spp or (256 if gpu else 1024)
    threads = args.threads or driver.default_threads("cpu")
    folder = tempfile.mkdtemp(prefix="luxwarp-bench-")
    lxs = write_scene(folder, res, res, args.depth)

    runs = [lambda: bench_luxwarp(lxs, device, spp, None if gpu else threads, None if gpu else args.seconds)]
    absent = []
    if args.only_luxwarp:
        pass
    elif gpu:
        if _installed("mitsuba"):
            runs.append(lambda: bench_mitsuba(folder, "cuda_ad_rgb", res, res, args.depth, spp, threads))
        else:
            absent.append({"renderer": "mitsuba3 cuda_ad_rgb",
                           "error": "not installed (pip install mitsuba==3.9.1 drjit==1.5.0)"})
    else:
        if _installed("pyluxcore"):
            runs.append(lambda: bench_luxcore(lxs, res, res, args.depth, threads, args.seconds))
        else:
            absent.append({"renderer": "luxcore PATHCPU", "error": "not installed (pip install pyluxcore==2.11.2)"})
        if _installed("mitsuba"):
            runs.append(lambda: bench_mitsuba(folder, "llvm_ad_rgb", res, res, args.depth,
                                              max(1, min(spp // 4, 64)), threads))
    load_before = os.getloadavg()[0]  # other jobs on the machine (the benchmark adds ~threads)
    # interleaved repeats, best of each: a busy machine slows whichever runs at the time
    best = [None] * len(runs)
    for _ in range(max(1, args.repeat)):
        for i, run in enumerate(runs):
            r = run()
            if best[i] is None or r.get("msamples_per_s", -1) > best[i].get("msamples_per_s", -1):
                best[i] = r
    results = best + absent
    base = results[0].get("msamples_per_s")
    base_cpu = results[0].get("msamples_per_cpu_s")
    for r in results[1:]:
        if "msamples_per_s" in r and base:
            r["luxwarp_ratio"] = base / r["msamples_per_s"]
        if r.get("msamples_per_cpu_s") and base_cpu:
            # per CPU-second of work: robust when other processes share the cores
            r["luxwarp_ratio_per_cpu_s"] = base_cpu / r["msamples_per_cpu_s"]
    report = {"scene": "matte cornell box", "resolution": [res, res], "maxdepth": args.depth,
              "device": device, "load_average_1min": {"before": load_before, "after": os.getloadavg()[0]}, "results": results}
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(f"matte Cornell box {res}x{res}, maxdepth {args.depth}, device {device}, "
              f"load average (1 min) {load_before:.2f} before, {os.getloadavg()[0]:.2f} after")
        for r in results:
            if "error" in r:
                print(f"  {r['renderer']:<28} absent: {r['error']}")
            else:
                ratio = f"  (luxwarp = {r['luxwarp_ratio']:.2f}x)" if "luxwarp_ratio" in r else ""
                per_cpu = (f"  {r['msamples_per_cpu_s']:.3f} Msamples/CPU-s"
                           if r.get("msamples_per_cpu_s") else "")
                print(f"  {r['renderer']:<28} {r['msamples_per_s']:8.3f} Msamples/s{ratio}{per_cpu}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
