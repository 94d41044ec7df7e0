"""`--check`'s short summary of a SceneDescription (text, a few lines)."""

from __future__ import annotations

from .validate import triangle_count


def option(entity, name, type_word, default=None):
    """A single option value as written in the file, else the registry default, else `default`."""
    if entity is None:
        return default
    p = entity.params.params.get((type_word, name))
    if p is not None and len(p.values) == 1:
        v = p.values[0]
        return int(v) if type_word == "integer" else v
    value = entity.get(name)
    return default if value is None else value


def film_size(film):
    return option(film, "xresolution", "integer", 800), option(film, "yresolution", "integer", 600)


def summary(desc) -> str:
    cam = desc.camera
    fov = option(cam, "fov", "float", 90.0) if cam is not None and cam.type == "perspective" else None
    w, h = film_size(desc.film)
    shapes = list(desc.shapes)
    instanced = [s for obj in desc.objects.values() for s in obj.shapes]
    triangles = sum(triangle_count(s, desc.base_dir) for s in shapes)
    per_object = {name: sum(triangle_count(s, desc.base_dir) for s in obj.shapes)
                  for name, obj in desc.objects.items()}
    instance_tris = sum(per_object[i.object.name] for i in desc.instances if i.object.name in per_object)
    area = sum(1 for s in shapes if s.area_light is not None)
    sampler = desc.sampler.type if desc.sampler else "?"
    lines = [
        f"scene: {desc.path}",
        f"camera: {cam.type if cam else '?'}" + (f" (fov {fov:g})" if fov is not None else ""),
        f"film: {desc.film.type if desc.film else '?'} {w}x{h}",
        f"sampler: {sampler}, filter: {desc.pixel_filter.type if desc.pixel_filter else '?'}",
        f"integrator: {desc.surface_integrator.type if desc.surface_integrator else '?'}"
        f" (volume: {desc.volume_integrator.type if desc.volume_integrator else '?'}), "
        f"renderer: {desc.renderer.type if desc.renderer else '?'}",
        f"shapes: {len(shapes)}, triangles: {triangles}",
        f"lights: {len(desc.lights)} (+ {area} area-light shapes), light groups: "
        f"{', '.join(desc.light_groups) or '-'}",
        f"materials: {len(desc.materials)}, textures: {len(desc.textures)}, "
        f"volumes: {len(desc.named_volumes) + len(desc.volumes)}",
        f"instances: {len(desc.instances)} of {len(desc.objects)} objects "
        f"({len(instanced)} shapes, {instance_tris} instanced triangles)",
    ]
    return "\n".join(lines)
