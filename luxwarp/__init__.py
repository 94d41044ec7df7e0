"""luxwarp: a renderer for LuxRender 0.8 scene files (.lxs) on NVIDIA Warp.

Public API (imported lazily, so `import luxwarp` pulls in neither Warp nor
pyvista): `load_file(path)`, `load_string(text)`, `load_all(path)`, and
`SceneError` / `Diagnostics` for the errors and warnings they report.
"""

__all__ = ["load_file", "load_string", "load_all", "SceneError", "Diagnostics"]

_LAZY = {
    "load_file": ("luxwarp.scene.loader", "load_file"),
    "load_string": ("luxwarp.scene.loader", "load_string"),
    "load_all": ("luxwarp.scene.loader", "load_all"),
    "SceneError": ("luxwarp.lxs.errors", "SceneError"),
    "Diagnostics": ("luxwarp.lxs.errors", "Diagnostics"),
}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(f"module 'luxwarp' has no attribute {name!r}")


def _map_kernels_in_a_source_checkout():
    """kernels/ sits beside this package in the repository; an install maps it to
    luxwarp.kernels (setup.py). Run from a plain checkout (PYTHONPATH=repo), the
    subpackage is found through the repository root as an extra search path."""
    import os

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    if os.path.isfile(os.path.join(root, "kernels", "__init__.py")) and root not in __path__:
        __path__.append(root)


_map_kernels_in_a_source_checkout()
