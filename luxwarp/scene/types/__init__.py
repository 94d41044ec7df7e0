"""The registry's tables: every plugin type of the LuxRender 0.8 scene format (plus the
LuxRender 1.x and older names found in real files), one module per category group.
Each module exports `TYPES`, a list of TypeSpecs built from compact row tables
(see `registry_types.spec_rows`). Defaults follow luxrender-08-core.md / -scene.md
where they disagree with the 0.8 wiki document. Support status lives in `..support`."""

from . import cameras, film, integrators, lights, materials, samplers, shapes, textures, volumes

MODULES = (cameras, film, samplers, integrators, lights, shapes, materials, textures, volumes)


def all_types():
    for module in MODULES:
        yield from module.TYPES
