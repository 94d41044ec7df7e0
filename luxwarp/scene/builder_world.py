"""World-block statements of the scene builder (split from builder.py for size).

`WorldStatements` is mixed into `luxwarp.scene.builder.Builder`: shapes,
lights, area lights, portals, materials, textures, volumes, media, object
definitions and instances, and WorldBegin/WorldEnd. Also the
`GraphicsState` that AttributeBegin saves, and the block-check decorators.
"""

from __future__ import annotations

import copy
import functools

import numpy as np

from ..lxs.errors import did_you_mean
from . import transforms as xf
from .description import (AreaLight, Camera, Entity, Instance, Light, Material, ObjectDefinition,
                          SceneDescription, Shape, Texture, Volume)

TEXTURE_CLASSES = ("color", "float", "fresnel")


class GraphicsState:
    """What AttributeBegin saves and AttributeEnd restores (core.md 2.4)."""

    def __init__(self):
        self.textures = {}  # (class, name) -> Texture
        self.named_materials = {}  # name -> Material
        self.named_volumes = {}  # name -> Volume
        self.material = None
        self.exterior = None
        self.interior = None
        self.area_light = None  # AreaLight prototype from AreaLightSource
        self.current_lights = []  # lights of the last LightSource, for PortalShape
        self.light_group = "default"
        self.reverse_orientation = False

    def copy(self) -> "GraphicsState":
        state = copy.copy(self)
        state.textures = dict(self.textures)
        state.named_materials = dict(self.named_materials)
        state.named_volumes = dict(self.named_volumes)
        return state


def _block(required):
    """Decorator: the statement is only valid in the options or the world block."""

    def wrap(method):
        @functools.wraps(method)
        def checked(self, loc, *args):
            if (self.world is not None) != (required == "world"):
                name = checked.__name__
                if required == "world":
                    self.diag.error(loc, f"{name}: scene description must be inside the world block "
                                         "(after WorldBegin)")
                else:
                    self.diag.error(loc, f"{name}: options cannot be set inside the world block "
                                         "(before WorldBegin only)")
                return None
            return method(self, loc, *args)

        return checked

    return wrap


world_only, options_only = _block("world"), _block("options")


class WorldStatements:
    # -- world block --------------------------------------------------------------
    @options_only
    def WorldBegin(self, loc):
        from .builder import OPTIONS

        desc = SceneDescription(path=self.path)
        for statement, (field, category, default) in OPTIONS.items():
            entity = self.options.get(field)
            if entity is None:  # LuxRender 0.8's default plug-in (core.md 2.1)
                cls = Camera if field == "camera" else Entity
                entity = cls(kind=category, type=default, params=_empty(), loc=loc,
                             spec=self._registry_lookup(category, default))
            setattr(desc, field, entity)
        self.world, self.world_loc = desc, loc
        self.ctm = np.eye(4)
        self.named_coords["world"] = np.eye(4)

    @world_only
    def WorldEnd(self, loc):
        if self.current_object is not None:
            self.diag.warning(loc, f'ObjectBegin "{self.current_object.name}" at '
                                   f"{self.current_object.loc} is not closed at WorldEnd")
            self.current_object = None
        while self.attribute_stack:
            _, statement, begin_loc = self.attribute_stack[-1]
            self.diag.warning(loc, f"{statement} at {begin_loc} is not closed at WorldEnd")
            self.AttributeEnd(loc)
        while self.transform_stack:
            _, statement, begin_loc = self.transform_stack.pop()
            self.diag.warning(loc, f"{statement} at {begin_loc} is not closed at WorldEnd")
        desc = self.world
        # the camera takes the exterior current at WorldEnd (core.md 2.8)
        desc.camera = copy.copy(desc.camera)
        desc.camera.exterior = self.gs.exterior
        desc.named_coordinate_systems = dict(self.named_coords)
        self.worlds.append(desc)
        self.world = None
        self.ctm = np.eye(4)
        self.named_coords = {}
        self.gs.current_lights = []  # lights belong to the finished world

    # -- shapes -------------------------------------------------------------------------
    def _shape(self, loc, type_name, params, statement):
        swaps = xf.swaps_handedness(self.ctm)
        return self._make(Shape, "shape", type_name, params, loc, statement,
                          world_from_object=self.ctm.copy(),
                          reverse_orientation=self.gs.reverse_orientation != swaps,
                          swaps_handedness=swaps, material=self.gs.material,
                          interior=self.gs.interior, exterior=self.gs.exterior,
                          light_group=self.gs.light_group)

    @world_only
    def Shape(self, loc, type_name, params):
        shape = self._shape(loc, type_name, params, "Shape")
        if shape is None:
            return
        proto = self.gs.area_light
        if self.current_object is not None:
            if proto is not None:
                self.diag.warn_once(("arealight-in-object", self.current_object.name), loc,
                                    f'AreaLightSource inside ObjectBegin "{self.current_object.name}" '
                                    "is not supported (as in LuxRender 0.8): the shape does not emit")
            self.current_object.shapes.append(shape)
            return
        if proto is not None:
            shape.area_light = copy.copy(proto)  # one emitter per shape
            self._use_group(proto.light_group)
        self.world.shapes.append(shape)

    @world_only
    def PortalShape(self, loc, type_name, params):
        shape = self._shape(loc, type_name, params, "PortalShape")
        if shape is not None:
            self._attach_portals(loc, [shape])

    def _attach_portals(self, loc, shapes):
        if not self.gs.current_lights:
            self.diag.warning(loc, "portal with no current LightSource in this attribute block; ignored")
            return
        for light in self.gs.current_lights:
            light.portals.extend(shapes)
        self.world.portals.extend(shapes)

    # -- lights ---------------------------------------------------------------------------
    @world_only
    def LightSource(self, loc, type_name, params):
        light = self._make(Light, "light", type_name, params, loc, "LightSource",
                           world_from_light=self.ctm.copy(), light_group=self.gs.light_group,
                           exterior=self.gs.exterior)
        if light is None:
            return
        self._use_group(light.light_group)
        self.world.lights.append(light)
        self.gs.current_lights = [light]

    @world_only
    def AreaLightSource(self, loc, type_name, params):
        proto = self._make(AreaLight, "arealight", type_name, params, loc, "AreaLightSource",
                           light_group=self.gs.light_group)
        self.gs.area_light = proto

    @world_only
    def LightGroup(self, loc, name, params):
        for p in params:
            self.diag.warning(p.loc, f'LightGroup takes no parameters; "{p.type} {p.name}" ignored')
        self.gs.light_group = name
        self._use_group(name)

    # -- materials and textures -----------------------------------------------------------
    def _material(self, loc, type_name, params, statement, name=None):
        material = self._make(Material, "material", type_name, params, loc, statement, name=name,
                              world_from_material=self.ctm.copy())
        if material is None:
            return None
        for key in ("namedmaterial1", "namedmaterial2"):  # mix
            sub = params.params.get(("string", key))
            if sub is None:
                continue
            found = self.gs.named_materials.get(sub.values[0])
            if found is None:
                self.diag.error(sub.loc, f'undefined named material "{sub.values[0]}"'
                                         + did_you_mean(sub.values[0], self.gs.named_materials))
            else:
                material.submaterials[key] = found
        self.world.materials.append(material)
        return material

    @world_only
    def Material(self, loc, type_name, params):
        # an unknown type leaves no current material: later shapes get the default matte
        self.gs.material = self._material(loc, type_name, params, "Material")

    @world_only
    def MakeNamedMaterial(self, loc, name, params):
        params = params.copy()
        type_param = params.remove("string", "type")
        type_name = type_param.values[0] if type_param is not None else "matte"
        type_loc = type_param.loc if type_param is not None else loc
        material = self._material(type_loc, type_name, params, "MakeNamedMaterial", name=name)
        if material is None:
            return
        material.loc = loc
        if name in self.gs.named_materials:
            self.diag.warning(loc, f'named material "{name}" redefined (earlier definition at '
                                   f"{self.gs.named_materials[name].loc})")
        self.gs.named_materials[name] = material

    @world_only
    def NamedMaterial(self, loc, name):
        material = self.gs.named_materials.get(name)
        if material is None:
            self.diag.error(loc, f'undefined named material "{name}"'
                                 + did_you_mean(name, self.gs.named_materials))
            return
        self.gs.material = material

    @world_only
    def Texture(self, loc, name, tex_class, type_name, params):
        if tex_class not in TEXTURE_CLASSES:
            self.diag.error(loc, f'Texture "{name}": unknown texture class "{tex_class}" (use float, '
                                 "color or fresnel)" + did_you_mean(tex_class, TEXTURE_CLASSES))
            return
        texture = self._make(Texture, "texture", type_name, params, loc, "Texture", name=name,
                             tex_class=tex_class, world_from_texture=self.ctm.copy())
        if texture is None:
            return
        old = self.gs.textures.get((tex_class, name))
        if old is not None:
            self.diag.warning(loc, f'{tex_class} texture "{name}" redefined (earlier definition at {old.loc})')
        self.gs.textures[(tex_class, name)] = texture
        self.world.textures.append(texture)

    # -- volumes and media -------------------------------------------------------------------
    @world_only
    def MakeNamedVolume(self, loc, name, type_name, params):
        volume = self._make(Volume, "medium", type_name, params, loc, "MakeNamedVolume", name=name,
                            world_from_volume=self.ctm.copy())
        if volume is None:
            return
        if name in self.gs.named_volumes:
            self.diag.warning(loc, f'named volume "{name}" redefined (earlier definition at '
                                   f"{self.gs.named_volumes[name].loc})")
        self.gs.named_volumes[name] = volume
        self.world.named_volumes.append(volume)

    @world_only
    def Volume(self, loc, type_name, params):
        volume = self._make(Volume, "volume", type_name, params, loc, "Volume",
                            world_from_volume=self.ctm.copy())
        if volume is not None:
            self.world.volumes.append(volume)

    def _medium(self, loc, name, statement):
        if name == "":
            return True, None
        volume = self.gs.named_volumes.get(name)
        if volume is None:
            self.diag.error(loc, f'{statement}: undefined named volume "{name}"'
                                 + did_you_mean(name, self.gs.named_volumes))
            return False, None
        return True, volume

    @world_only
    def Exterior(self, loc, name):
        ok, volume = self._medium(loc, name, "Exterior")
        if ok:
            self.gs.exterior = volume

    @world_only
    def Interior(self, loc, name):
        ok, volume = self._medium(loc, name, "Interior")
        if ok:
            self.gs.interior = volume

    # -- instancing -------------------------------------------------------------------------
    @world_only
    def ObjectBegin(self, loc, name):
        self.AttributeBegin(loc, "ObjectBegin")
        if self.current_object is not None:
            self.diag.error(loc, f'ObjectBegin "{name}" inside ObjectBegin "{self.current_object.name}" '
                                 f"(at {self.current_object.loc})")
        if name in self.world.objects:
            self.diag.warning(loc, f'object "{name}" redefined (earlier definition at '
                                   f"{self.world.objects[name].loc})")
        self.current_object = ObjectDefinition(name=name, loc=loc)
        self.world.objects[name] = self.current_object

    @world_only
    def ObjectEnd(self, loc):
        if self.current_object is None:
            self.diag.error(loc, "ObjectEnd without a matching ObjectBegin")
            return
        self.current_object = None
        self.AttributeEnd(loc, "ObjectEnd")

    def _object(self, loc, name, statement):
        if self.current_object is not None:
            self.diag.error(loc, f'{statement} "{name}" inside the definition of object '
                                 f'"{self.current_object.name}"')
            return None
        obj = self.world.objects.get(name)
        if obj is None:
            self.diag.error(loc, f'{statement}: undefined object "{name}"'
                                 + did_you_mean(name, self.world.objects))
        return obj

    def _instance(self, loc, obj):
        # a current material / medium overrides the object's own (core.md 2.9)
        return Instance(object=obj, loc=loc, world_from_instance=self.ctm.copy(),
                        material=self.gs.material, interior=self.gs.interior,
                        exterior=self.gs.exterior)

    @world_only
    def ObjectInstance(self, loc, name):
        obj = self._object(loc, name, "ObjectInstance")
        if obj is not None:
            self.world.instances.append(self._instance(loc, obj))

    @world_only
    def MotionInstance(self, loc, name, t0, t1, coordsys):
        obj = self._object(loc, name, "MotionInstance")
        if obj is None:
            return
        end = self.named_coords.get(coordsys)
        if end is None:  # 0.8: SEVERE (then it interpolates towards identity)
            self.diag.error(loc, f'MotionInstance: undefined coordinate system "{coordsys}"'
                                 + did_you_mean(coordsys, self.named_coords))
            return
        instance = self._instance(loc, obj)
        instance.motion_end = end.copy()
        instance.time_start, instance.time_end = float(t0), float(t1)
        self.world.instances.append(instance)

    @world_only
    def PortalInstance(self, loc, name):
        obj = self._object(loc, name, "PortalInstance")
        if obj is None:
            return
        shapes = []
        for shape in obj.shapes:
            placed = copy.copy(shape)
            placed.world_from_object = self.ctm @ shape.world_from_object
            shapes.append(placed)
        self._attach_portals(loc, shapes)


def _empty():
    from ..lxs.params import ParamSet

    return ParamSet()
