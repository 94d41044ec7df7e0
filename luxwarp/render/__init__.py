"""luxwarp.render: from a SceneDescription to image files.

render(description, ...) compiles the description into a DeviceScene
(compile.py), runs the pass loop (driver.py) and writes the film's outputs.
Import-light on purpose: warp and the kernels are imported inside functions,
so `import luxwarp.render.<module>` stays cheap for everyone.
"""


def render(description, *, output=None, spp=None, halttime=None, resolution=None,
           device="auto", seed=0, threads=None, quiet=False, verbose=False,
           diagnostics=None):
    """Render a SceneDescription; returns the list of files written.

    output: base name replacing the film's `filename` (extension stripped, as
    luxconsole -o); spp / halttime override haltspp / halttime; resolution:
    (w, h) override; device: "auto" (cuda if present, else cpu), "cpu",
    "cuda"; seed: the sampler seed (same seed, same cpu image); threads: cpu
    launch threads (default: one per core).
    """
    from luxwarp.render.driver import render_description

    return render_description(
        description, output=output, spp=spp, halttime=halttime,
        resolution=resolution, device=device, seed=seed, threads=threads,
        quiet=quiet, verbose=verbose, diagnostics=diagnostics)


__all__ = ["render"]
