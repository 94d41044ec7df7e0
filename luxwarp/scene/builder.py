"""Scene builder: parser statements -> `SceneDescription`s (one per World block).

Owns LuxRender 0.8's graphics state (core.md 2): the CTM and the transform
stack shared by TransformBegin and AttributeBegin, the attribute-scoped
textures / named materials / named volumes, current material, media, area
light, light group and ReverseOrientation flag, named coordinate systems,
object definitions. Names are resolved when an entity is defined, as 0.8
does; mistakes are recorded in the `Diagnostics` and loading continues.
"""

from __future__ import annotations

import numpy as np

from ..lxs.errors import Diagnostics, FileLoc, did_you_mean
from . import registry
from . import transforms as xf
from .builder_world import TEXTURE_CLASSES, GraphicsState, WorldStatements, options_only, world_only
from .description import Camera, Entity

# option statement -> (SceneDescription field, registry category, LuxRender 0.8 default type)
OPTIONS = {
    "Camera": ("camera", "camera", "perspective"),
    "Film": ("film", "film", "fleximage"),
    "Sampler": ("sampler", "sampler", "random"),
    "PixelFilter": ("pixel_filter", "filter", "mitchell"),
    "SurfaceIntegrator": ("surface_integrator", "surfaceintegrator", "path"),
    "VolumeIntegrator": ("volume_integrator", "volumeintegrator", "emission"),
    "Accelerator": ("accelerator", "accelerator", "kdtree"),
    "Renderer": ("renderer", "renderer", "sampler"),
}


class Builder(WorldStatements):
    def __init__(self, path: str, diagnostics: Diagnostics):
        self.path = path
        self.diag = diagnostics
        self.ctm = np.eye(4)
        self.transform_stack = []  # [(ctm, statement, loc)], shared by Transform/AttributeBegin
        self.attribute_stack = []  # [(GraphicsState, statement, loc)]
        self.gs = GraphicsState()
        self.named_coords = {}
        self.options = {}  # SceneDescription field -> Entity
        self.world = None  # the SceneDescription being built, None in the options block
        self.world_loc = None
        self.current_object = None  # ObjectDefinition being recorded
        self.worlds = []  # finished SceneDescriptions

    # -- entities ---------------------------------------------------------------
    @staticmethod
    def _registry_lookup(category, type_name, tex_class=None):
        if category == "texture" and tex_class is not None and hasattr(registry, "lookup_texture"):
            return registry.lookup_texture(type_name, tex_class)  # slots made concrete for the class
        return registry.lookup(category, type_name)

    def _spec(self, category, type_name, loc, statement, tex_class=None):
        """(ok, TypeSpec|None): an unknown type is an error with a did-you-mean."""
        spec = self._registry_lookup(category, type_name, tex_class)
        known = registry.types_of(category) if spec is None else ()
        if spec is None and known:  # (an empty table means the registry is not loaded: accept)
            word = getattr(registry, "category_word", lambda c: c)(category)
            self.diag.error(loc, f'{statement}: unknown {word} type "{type_name}"'
                                 + did_you_mean(type_name, known))
            return False, None
        return True, spec

    def _make(self, cls, category, type_name, params, loc, statement, **fields):
        ok, spec = self._spec(category, type_name, loc, statement, fields.get("tex_class"))
        if not ok:
            return None
        entity = cls(kind=category, type=type_name, params=params, loc=loc, spec=spec, **fields)
        if hasattr(entity, "textures"):
            self._resolve_textures(entity)
        registry.validate(entity, self.diag)
        return entity

    def _resolve_textures(self, entity) -> None:
        tex_class = getattr(entity, "tex_class", None)
        for p in entity.params:
            if p.type != "texture":
                continue
            want = None
            if entity.spec is not None:
                slots = [c for c in entity.spec.params.candidates(p.name) if c.accepts_type("texture", tex_class)]
                if not slots:  # unknown, or not a texture slot: 0.8 never looks the name up
                    continue  # (the registry warns that the parameter is ignored)
                want = slots[0].texture_class
            tex = self._find_texture(p.values[0], want, p.loc, p.name)
            if tex is not None:
                entity.textures[p.name] = tex
        if entity.kind == "shape":  # shapes name their displacement texture with a string
            name = entity.params.find_string("displacementmap")
            if name:
                tex = self._find_texture(name, "float", entity.loc, "displacementmap")
                if tex is not None:
                    entity.textures["displacementmap"] = tex

    def _find_texture(self, name, want, loc, slot):
        classes = (want,) if want in TEXTURE_CLASSES else TEXTURE_CLASSES
        for cls in classes:
            tex = self.gs.textures.get((cls, name))
            if tex is not None:
                return tex
        others = [cls for cls in TEXTURE_CLASSES if (cls, name) in self.gs.textures]
        if others:
            self.diag.error(loc, f'texture "{name}" is a {others[0]} texture, but "{slot}" needs a '
                                 f"{want} texture")
        else:
            known = {n for (_, n) in self.gs.textures}
            self.diag.error(loc, f'undefined texture "{name}"' + did_you_mean(name, known))
        return None

    def _use_group(self, name):
        if self.world is not None and name not in self.world.light_groups:
            self.world.light_groups.append(name)

    # -- options ------------------------------------------------------------------
    def _option(self, statement, loc, type_name, params):
        field, category, _ = OPTIONS[statement]
        entity = self._make(Camera if statement == "Camera" else Entity, category, type_name, params,
                            loc, statement)
        if entity is not None:
            self.options[field] = entity
        return entity

    @options_only
    def Camera(self, loc, type_name, params):
        world_from_camera = xf.inverse(self.ctm)
        if world_from_camera is None:
            self.diag.error(loc, "Camera: the current transform is singular")
            world_from_camera = np.eye(4)
        camera = self._option("Camera", loc, type_name, params)
        if camera is not None:
            camera.world_from_camera = world_from_camera
            camera.world_from_camera_end = self._camera_end(camera)
        self.named_coords["camera"] = world_from_camera

    def _camera_end(self, camera):
        """The shutter-close camera-to-world from "string endtransform" (a named coordinate system
        holding the world-to-camera CTM, resolved now, as 0.8 does); None when there is none."""
        name = camera.params.find_string("endtransform", "")
        if not name:
            return None
        p = camera.params.get("endtransform", "string")
        if name not in self.named_coords:  # 0.8 silently keeps the camera still
            self.diag.warning(p.loc, f'camera "endtransform": undefined coordinate system "{name}"; '
                                     "the camera does not move" + did_you_mean(name, self.named_coords))
            return None
        end = xf.inverse(self.named_coords[name])
        if end is None:
            self.diag.error(p.loc, f'camera "endtransform": coordinate system "{name}" is singular')
        return end

    def _option_statement(name):  # noqa: N805 - a class-body helper
        def statement(self, loc, type_name, params):
            self._option(name, loc, type_name, params)

        statement.__name__ = name
        return options_only(statement)

    Film = _option_statement("Film")
    Sampler = _option_statement("Sampler")
    PixelFilter = _option_statement("PixelFilter")
    SurfaceIntegrator = _option_statement("SurfaceIntegrator")
    VolumeIntegrator = _option_statement("VolumeIntegrator")
    Accelerator = _option_statement("Accelerator")
    Renderer = _option_statement("Renderer")
    del _option_statement

    def SearchPath(self, loc, path):
        """Accepted and ignored, as in 0.8."""

    # -- transforms -----------------------------------------------------------------
    def Identity(self, loc):
        self.ctm = np.eye(4)

    def _concat(self, loc, statement, m):
        with np.errstate(all="ignore"):
            ctm = self.ctm @ m
        if not np.isfinite(ctm).all():
            self.diag.error(loc, f"{statement}: the transform overflows (not finite)")
            return
        self.ctm = ctm

    def Translate(self, loc, dx, dy, dz):
        self._concat(loc, "Translate", xf.translate(dx, dy, dz))

    def Scale(self, loc, sx, sy, sz):
        self._concat(loc, "Scale", xf.scale(sx, sy, sz))

    def Rotate(self, loc, angle, x, y, z):
        if x == y == z == 0.0:  # 0.8 normalises the axis and its CTM becomes NaN
            self.diag.warning(loc, "Rotate: the axis (0 0 0) has no direction; ignored")
            return
        self._concat(loc, "Rotate", xf.rotate(angle, x, y, z))

    def LookAt(self, loc, ex, ey, ez, lx, ly, lz, ux, uy, uz):
        m = xf.look_at((ex, ey, ez), (lx, ly, lz), (ux, uy, uz))
        if m is None:
            self.diag.warning(loc, "LookAt: the view direction is zero or parallel to the up vector; "
                                   "ignored")
            return
        self._concat(loc, "LookAt", m)

    def Transform(self, loc, values):
        self.ctm = xf.from_column_major(values)

    def ConcatTransform(self, loc, values):
        self._concat(loc, "ConcatTransform", xf.from_column_major(values))

    def CoordinateSystem(self, loc, name):
        self.named_coords[name] = self.ctm.copy()

    def CoordSysTransform(self, loc, name):
        if name not in self.named_coords:
            self.diag.error(loc, f'CoordSysTransform: undefined coordinate system "{name}"'
                                 + did_you_mean(name, self.named_coords))
            return
        self.ctm = self.named_coords[name].copy()

    def TransformBegin(self, loc):
        self.transform_stack.append((self.ctm.copy(), "TransformBegin", loc))

    def TransformEnd(self, loc):
        self._pop_transform(loc, "TransformEnd", "TransformBegin")

    def _pop_transform(self, loc, statement, opener):
        if not self.transform_stack:
            self.diag.error(loc, f"{statement} without a matching {opener}")
            return False
        self.ctm, kind, begin_loc = self.transform_stack.pop()
        if kind != opener:
            self.diag.warning(loc, f"{statement} closes the {kind} at {begin_loc} (LuxRender shares "
                                   "one transform stack between TransformBegin and AttributeBegin)")
        return True

    # -- attributes -------------------------------------------------------------------
    @world_only
    def AttributeBegin(self, loc, statement="AttributeBegin"):
        self.transform_stack.append((self.ctm.copy(), statement, loc))
        self.attribute_stack.append((self.gs.copy(), statement, loc))

    @world_only
    def AttributeEnd(self, loc, statement="AttributeEnd"):
        if not self.attribute_stack:
            self.diag.error(loc, f"{statement} without a matching "
                                 f"{'ObjectBegin' if statement == 'ObjectEnd' else 'AttributeBegin'}")
            return
        self.gs, opener, _ = self.attribute_stack.pop()
        if self.transform_stack:
            self._pop_transform(loc, statement, opener)

    @world_only
    def ReverseOrientation(self, loc):
        self.gs.reverse_orientation = not self.gs.reverse_orientation

    # -- end of input ---------------------------------------------------------------------
    def finish(self, eof_loc: FileLoc) -> list:
        if self.world is not None:
            self.diag.error(eof_loc, f"missing WorldEnd (WorldBegin at {self.world_loc})")
        elif not self.worlds:
            self.diag.error(eof_loc, "the scene has no WorldBegin ... WorldEnd block")
        return self.worlds
