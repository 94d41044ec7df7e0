"""Command line: `python -m luxwarp SCENE.lxs [options]`.

Loads the scene (all its World blocks), prints diagnostics compiler-style
(`file:line:col: error: ...`), then checks (`--check`), dumps (`--dump`),
previews (`--preview`) or renders it. Exit status: 0 ok, 1 scene errors,
2 usage errors, 3 internal errors; never a Python traceback (unless -v).
"""

from __future__ import annotations

import argparse
import sys
import time


class UsageError(Exception):
    pass


def _resolution(text: str):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, e.g. 640x480, got {text!r}") from None
    if w <= 0 or h <= 0:
        raise argparse.ArgumentTypeError(f"resolution must be positive, got {text!r}")
    return w, h


def _positive(kind):
    def convert(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if value <= 0:
            raise argparse.ArgumentTypeError(f"must be positive, got {text!r}")
        return value

    return convert


def make_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m luxwarp", description="Render LuxRender 0.8 scenes with Warp.")
    p.add_argument("scene", nargs="?", help="the .lxs scene file")
    p.add_argument("--list", nargs="?", const="all", metavar="CATEGORY",
                   help="print the supported types and their parameters (optionally of one category)")
    p.add_argument("--check", action="store_true", help="parse, build and validate only; print a summary")
    p.add_argument("--dump", action="store_true", help="print the scene description in canonical .lxs form")
    p.add_argument("-o", "--output", metavar="BASE", help="output file base name (replaces Film filename)")
    p.add_argument("--spp", type=_positive(int), metavar="N", help="samples per pixel (overrides haltspp)")
    p.add_argument("--halttime", type=_positive(float), metavar="S", help="stop after S seconds")
    p.add_argument("--resolution", type=_resolution, metavar="WxH", help="override the film resolution")
    p.add_argument("--device", choices=("cpu", "cuda", "auto"), default="auto")
    p.add_argument("--seed", type=int, default=0, metavar="N")
    p.add_argument("--threads", type=_positive(int), metavar="N", help="CPU render threads")
    p.add_argument("--preview", action="store_true", help="show the scene in an interactive pyvista window")
    p.add_argument("--screenshot", metavar="FILE.png", help="with --preview: save a screenshot and exit")
    p.add_argument("-q", "--quiet", action="store_true", help="only errors")
    p.add_argument("-v", "--verbose", action="store_true", help="more output (tracebacks on internal errors)")
    return p


def main(argv=None) -> int:
    parser = make_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse printed the usage message
        return 0 if exc.code == 0 else 2
    try:
        return run(args)
    except UsageError as exc:
        print(f"luxwarp: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("luxwarp: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `--dump | head`: stop quietly
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception as exc:  # noqa: BLE001 - the last line of defence: no tracebacks for users
        if args.verbose:
            import traceback

            traceback.print_exc()
        print(f"luxwarp: internal error: {type(exc).__name__}: {exc} "
              f"{'' if args.verbose else '(run with -v for the traceback)'}".rstrip(), file=sys.stderr)
        return 3


def run(args) -> int:
    from .lxs.errors import Diagnostics, SceneError
    from .scene.loader import load_all

    if args.list:
        return _list(args.list)
    if args.scene is None:
        raise UsageError("the scene file is missing (python -m luxwarp SCENE.lxs [options])")
    if args.screenshot and not args.preview:
        raise UsageError("--screenshot needs --preview")
    diagnostics = Diagnostics()
    started = time.perf_counter()
    try:
        worlds = load_all(args.scene, diagnostics)
    except SceneError as exc:
        report(exc.diagnostics, args.quiet)
        n = sum(d.severity == "error" for d in exc.diagnostics)
        print(f"{args.scene}: {n} error{'s' if n != 1 else ''}", file=sys.stderr)
        return 1
    report(diagnostics.items, args.quiet)
    if args.verbose:
        print(f"luxwarp: loaded {len(worlds)} world block{'s' if len(worlds) != 1 else ''} in "
              f"{time.perf_counter() - started:.2f} s", file=sys.stderr)
    if args.dump:
        from .scene.dump import dump_description

        for desc in worlds:
            sys.stdout.write(dump_description(desc))
    if args.check:
        if not args.quiet:
            from .scene.summary import summary

            for desc in worlds:
                print(summary(desc))
        return 0
    if args.dump:
        return 0
    if args.preview:
        return _preview(worlds[0], args)
    return _render(worlds, args, diagnostics)


def _list(category: str) -> int:
    from .scene import registry

    if category != "all" and category not in registry.CATEGORIES:
        raise UsageError(f'unknown category "{category}" (one of: {", ".join(registry.CATEGORIES)})')
    print(registry.describe(None if category == "all" else category))
    return 0


def report(items, quiet=False) -> None:
    for d in items:
        if quiet and d.severity == "warning":  # errors and their notes always show
            continue
        print(str(d), file=sys.stderr)


def _preview(desc, args) -> int:
    try:
        from .preview import show
    except ImportError as exc:
        print(f"luxwarp: error: the preview is not available ({exc})", file=sys.stderr)
        return 1
    show(desc, screenshot=args.screenshot)
    return 0


def _render(worlds, args, diagnostics) -> int:
    from .lxs.errors import SceneError

    try:
        from .render import render
    except ImportError as exc:
        print(f"luxwarp: error: rendering is not available ({exc}); use --check", file=sys.stderr)
        return 1
    # render-time diagnostics are printed as they are recorded, not after the render
    diagnostics.listener = lambda d: report([d], args.quiet)
    for desc in worlds:
        count = len(diagnostics.items)
        try:
            render(desc, output=args.output, spp=args.spp, halttime=args.halttime,
                   resolution=args.resolution, device=args.device, seed=args.seed,
                   threads=args.threads, quiet=args.quiet, verbose=args.verbose, diagnostics=diagnostics)
        except SceneError as exc:
            printed = len(diagnostics.items)
            report(exc.diagnostics[printed:] if exc.diagnostics[:printed] == diagnostics.items[:printed]
                   else exc.diagnostics, args.quiet)
            return 1
        if any(d.severity == "error" for d in diagnostics.items[count:]):  # e.g. a shape not built
            return 1
    return 0
