"""`--dump`: a SceneDescription written back as canonical .lxs text.

Everything is flattened into one file: options, then the world block with every
texture, named volume and material defined once at top level under a unique
name, and each shape, light, object and instance in its own AttributeBegin
block with an absolute `Transform`. Parsing the dump gives an equal description
(dump(load(dump(d))) == dump(d)); numbers are written with repr() precision.
"""

from __future__ import annotations

from . import transforms as xf

_OPTION_FIELDS = (("Renderer", "renderer"), ("Sampler", "sampler"), ("Film", "film"),
                  ("PixelFilter", "pixel_filter"), ("SurfaceIntegrator", "surface_integrator"),
                  ("VolumeIntegrator", "volume_integrator"), ("Accelerator", "accelerator"))


def quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _number(v) -> str:
    f = float(v)
    return str(int(f)) if f.is_integer() and abs(f) < 1e15 else repr(f)


def params_text(params, skip=()) -> str:
    out = []
    for p in sorted(params, key=lambda p: (p.name, p.type)):
        if (p.type, p.name) in skip:
            continue
        if p.type in ("string", "texture", "bool"):
            values = " ".join(quote(v) for v in p.values)
        else:
            values = " ".join(_number(v) for v in p.values)
        out.append(f" {quote(p.type + ' ' + p.name)} [{values}]")
    return "".join(out)


def _transform(m) -> str:
    return "Transform [" + " ".join(_number(v) for v in xf.to_column_major(m)) + "]"


class _Names:
    """Unique names for objects that may share a name in different scopes."""

    def __init__(self):
        self.by_id, self.used = {}, set()

    def __call__(self, obj, wanted: str) -> str:
        if id(obj) not in self.by_id:
            name, k = wanted, 1
            while name in self.used:
                k += 1
                name = f"{wanted}#{k}"
            self.used.add(name)
            self.by_id[id(obj)] = name
        return self.by_id[id(obj)]


def dump_description(desc) -> str:
    lines = [f"# luxwarp --dump of {desc.path}"]
    from .builder import OPTIONS

    for statement, field in _OPTION_FIELDS:
        entity = getattr(desc, field)
        # 0.8's default with no parameters is what an absent statement gives: left out, so that
        # the dump does not gain the warnings an explicit (substituted) default draws
        if entity is not None and (entity.type != OPTIONS[statement][2] or len(entity.params)):
            lines.append(f"{statement} {quote(entity.type)}{params_text(entity.params)}")
    cam = desc.camera
    if cam is not None:
        end = getattr(cam, "world_from_camera_end", None)
        end_name = cam.params.find_string("endtransform", "")
        if end is not None and end_name:  # the shutter-close transform, as the named system it was
            lines += [_transform(xf.inverse(end)), f"CoordinateSystem {quote(end_name)}"]
        camera_from_world = xf.inverse(cam.world_from_camera)
        lines.append(_transform(camera_from_world if camera_from_world is not None else cam.world_from_camera))
        lines.append(f"Camera {quote(cam.type)}{params_text(cam.params)}")
    lines.append("WorldBegin")
    w = _World(lines)
    if desc.light_groups:  # register the groups in order without changing the top-level group
        lines += ["AttributeBegin"] + [f"LightGroup {quote(g)}" for g in desc.light_groups] + ["AttributeEnd"]
    for volume in desc.named_volumes:
        w.medium(volume)
    for texture in desc.textures:
        w.texture(texture)
    for material in desc.materials:
        w.material(material)
    for light in desc.lights:
        w.light(light)
    for shape in desc.shapes:
        w.shape(shape, "Shape")
    for obj in desc.objects.values():
        lines.append(f"ObjectBegin {quote(obj.name)}")
        for shape in obj.shapes:
            w.shape(shape, "Shape", in_object=True)
        lines.append("ObjectEnd")
    for k, inst in enumerate(desc.instances):
        w.instance(inst, k)
    for volume in desc.volumes:
        lines += ["AttributeBegin", _transform(volume.world_from_volume),
                  f"Volume {quote(volume.type)}{params_text(volume.params)}", "AttributeEnd"]
    if cam is not None and cam.exterior is not None:
        lines.append(f"Exterior {quote(w.names(cam.exterior, cam.exterior.name or 'volume'))}")
    lines.append("WorldEnd")
    return "\n".join(lines) + "\n"


class _World:
    def __init__(self, lines):
        self.lines, self.names = lines, _Names()

    def _refs(self, entity, skip=()):
        """Parameters with texture references renamed to the dumped texture names."""
        text = params_text(entity.params, skip=set(skip) | {("texture", n) for n in entity.textures})
        for slot, tex in sorted(entity.textures.items()):
            if ("texture", slot) in entity.params.params:
                text += f" {quote('texture ' + slot)} [{quote(self.names(tex, tex.name))}]"
        return text

    def medium(self, volume):
        name = self.names(volume, volume.name or "volume")
        self.lines += ["TransformBegin", _transform(volume.world_from_volume),
                       f"MakeNamedVolume {quote(name)} {quote(volume.type)}{self._refs(volume)}",
                       "TransformEnd"]

    def texture(self, tex):
        name = self.names(tex, tex.name)
        self.lines += ["TransformBegin", _transform(tex.world_from_texture),
                       f"Texture {quote(name)} {quote(tex.tex_class)} {quote(tex.type)}{self._refs(tex)}",
                       "TransformEnd"]

    def material(self, mat):
        name = self.names(mat, mat.name if mat.name is not None else "material")
        skip = [("string", k) for k in mat.submaterials]
        subs = "".join(f" {quote('string ' + k)} [{quote(self.names(m, m.name or 'material'))}]"
                       for k, m in sorted(mat.submaterials.items()))
        self.lines += ["TransformBegin", _transform(mat.world_from_material),
                       f"MakeNamedMaterial {quote(name)} \"string type\" [{quote(mat.type)}]"
                       f"{self._refs(mat, skip)}{subs}", "TransformEnd"]

    def _state(self, material, interior, exterior, group=None):
        out = []
        if material is not None:
            out.append(f"NamedMaterial {quote(self.names(material, material.name or 'material'))}")
        for statement, vol in (("Interior", interior), ("Exterior", exterior)):
            if vol is not None:
                out.append(f"{statement} {quote(self.names(vol, vol.name or 'volume'))}")
        if group is not None and group != "default":
            out.append(f"LightGroup {quote(group)}")
        return out

    def shape(self, shape, statement, in_object=False):
        body = ["AttributeBegin", _transform(shape.world_from_object)]
        if shape.reverse_orientation != shape.swaps_handedness:
            body.append("ReverseOrientation")
        body += self._state(shape.material, shape.interior, shape.exterior)
        if shape.area_light is not None and not in_object:
            al = shape.area_light  # its group is the one current at AreaLightSource
            body.append(f"LightGroup {quote(al.light_group)}")
            body.append(f"AreaLightSource {quote(al.type)}{self._refs(al)}")
        if shape.light_group != "default" or shape.area_light is not None:
            body.append(f"LightGroup {quote(shape.light_group)}")
        body.append(f"{statement} {quote(shape.type)}{self._refs(shape)}")
        self.lines += body + ["AttributeEnd"]

    def light(self, light):
        body = ["AttributeBegin", _transform(light.world_from_light)]
        body += self._state(None, None, light.exterior, light.light_group)
        body.append(f"LightSource {quote(light.type)}{self._refs(light)}")
        for portal in light.portals:
            body += ["AttributeBegin", _transform(portal.world_from_object),
                     f"PortalShape {quote(portal.type)}{self._refs(portal)}", "AttributeEnd"]
        self.lines += body + ["AttributeEnd"]

    def instance(self, inst, k):
        body = ["AttributeBegin"]
        if inst.motion_end is not None:
            body += ["TransformBegin", _transform(inst.motion_end), f'CoordinateSystem "@motion{k}"',
                     "TransformEnd"]
        body.append(_transform(inst.world_from_instance))
        body += self._state(inst.material, inst.interior, inst.exterior)
        name = quote(inst.object.name)
        if inst.motion_end is None:
            body.append(f"ObjectInstance {name}")
        else:
            body.append(f'MotionInstance {name} {_number(inst.time_start)} {_number(inst.time_end)} "@motion{k}"')
        self.lines += body + ["AttributeEnd"]
