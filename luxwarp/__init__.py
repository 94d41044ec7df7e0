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
