"""The scene description: what a .lxs file says, as plain typed Python data.

Produced by `luxwarp.scene.builder` from the parser's statements; consumed by
the scene compiler (description -> device arrays), the pyvista preview and
`--check`. No Warp here. Every entity keeps the `FileLoc` of its statement.

Transforms are 4x4 float64 NumPy arrays acting on column vectors
(p_world = world_from_object @ [x, y, z, 1]), named AFromB as in pbrt.

Entities hold their `ParamSet` unchanged, plus the registry's `TypeSpec`
for their type; `Entity.get(name)` returns the value given in the file or the
LuxRender 0.8 default from the registry, so consumers never repeat defaults.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..lxs.errors import FileLoc
from ..lxs.params import ParamSet


def identity() -> np.ndarray:
    return np.eye(4, dtype=np.float64)


@dataclass
class Entity:
    """One plugin statement: `Camera "perspective" ...`, `Shape "sphere" ...`."""

    kind: str  # registry category: camera, film, sampler, pixelsampler, filter, accelerator,
    #            surfaceintegrator, volumeintegrator, renderer, light, arealight, shape,
    #            material, texture, volume
    type: str  # the type string as written ("perspective")
    params: ParamSet
    loc: FileLoc
    spec: object = None  # luxwarp.scene.registry.TypeSpec, None for an unknown type

    def get(self, name: str, default=None):
        """The parameter's value as given, else the registry default, else `default`.

        Single-valued types come back as Python scalars (float, int, bool, str)
        or 3-element arrays (point/vector/normal/color); array parameters as
        NumPy arrays or lists of str. Texture references come back as the
        referenced `Texture` where the builder resolved one (see `textures`).
        """
        spec = self.spec.params.get(name) if self.spec is not None else None
        if spec is None:
            return default
        value = spec.lookup(self.params, name)
        if value is not None:
            return value
        return spec.default if spec.default is not None else default

    @property
    def is_1x(self) -> bool:
        """True for types that LuxRender 0.8 lacks (1.x names found in real files)."""
        return bool(self.spec is not None and getattr(self.spec, "lux_1x", False))


@dataclass
class Texture(Entity):
    name: str = ""
    tex_class: str = "color"  # float | color | fresnel
    world_from_texture: np.ndarray = field(default_factory=identity)
    # parameter name -> Texture, for every "texture x" parameter resolved at definition time
    textures: dict = field(default_factory=dict)


@dataclass
class Material(Entity):
    name: str | None = None  # None for an anonymous `Material` statement
    world_from_material: np.ndarray = field(default_factory=identity)
    textures: dict = field(default_factory=dict)  # parameter name -> Texture
    # mix: "namedmaterial1"/"namedmaterial2" -> Material (resolved at definition time)
    submaterials: dict = field(default_factory=dict)


@dataclass
class Volume(Entity):
    """A named medium (MakeNamedVolume) or a volume region (Volume statement)."""

    name: str | None = None
    world_from_volume: np.ndarray = field(default_factory=identity)
    textures: dict = field(default_factory=dict)


@dataclass
class AreaLight(Entity):
    """The AreaLightSource in effect for a shape (one emitter per shape)."""

    light_group: str = "default"
    textures: dict = field(default_factory=dict)


@dataclass
class Shape(Entity):
    world_from_object: np.ndarray = field(default_factory=identity)
    # True when the normal must be flipped: ReverseOrientation XOR the transform swaps handedness
    reverse_orientation: bool = False
    swaps_handedness: bool = False
    material: Material | None = None  # None = LuxRender's default matte (Kd 0.9)
    area_light: AreaLight | None = None
    interior: Volume | None = None
    exterior: Volume | None = None
    light_group: str = "default"
    textures: dict = field(default_factory=dict)  # e.g. a heightfield's or mesh displacement map


@dataclass
class Light(Entity):
    world_from_light: np.ndarray = field(default_factory=identity)
    light_group: str = "default"
    exterior: Volume | None = None
    portals: list = field(default_factory=list)  # list[Shape] (PortalShape / PortalInstance)
    textures: dict = field(default_factory=dict)


@dataclass
class ObjectDefinition:
    """ObjectBegin ... ObjectEnd: shapes in the object's own (CTM-baked) space."""

    name: str
    loc: FileLoc
    shapes: list = field(default_factory=list)  # list[Shape]; world_from_object = object-local


@dataclass
class Instance:
    """ObjectInstance (motion is None) or MotionInstance."""

    object: ObjectDefinition
    loc: FileLoc
    world_from_instance: np.ndarray = field(default_factory=identity)
    # Material / media current at ObjectInstance override the object's own (None: keep theirs)
    material: Material | None = None
    interior: Volume | None = None
    exterior: Volume | None = None
    # MotionInstance: transform at time t1 (world_from_instance is the one at t0)
    motion_end: np.ndarray | None = None
    time_start: float = 0.0
    time_end: float = 1.0


@dataclass
class Camera(Entity):
    world_from_camera: np.ndarray = field(default_factory=identity)
    exterior: Volume | None = None  # the exterior current at WorldEnd
    # camera motion ("string endtransform"): world_from_camera at shutterclose, None if static
    world_from_camera_end: np.ndarray | None = None


@dataclass
class SceneDescription:
    """One WorldBegin/WorldEnd block and the options in effect for it."""

    path: str  # main scene file
    camera: Camera | None = None
    film: Entity | None = None
    sampler: Entity | None = None
    pixel_filter: Entity | None = None
    surface_integrator: Entity | None = None
    volume_integrator: Entity | None = None
    accelerator: Entity | None = None
    renderer: Entity | None = None

    shapes: list = field(default_factory=list)  # list[Shape], world space
    lights: list = field(default_factory=list)  # list[Light]
    instances: list = field(default_factory=list)  # list[Instance]
    objects: dict = field(default_factory=dict)  # name -> ObjectDefinition
    volumes: list = field(default_factory=list)  # list[Volume], `Volume` regions
    portals: list = field(default_factory=list)  # list[Shape], all portal shapes
    materials: list = field(default_factory=list)  # list[Material], every one defined
    textures: list = field(default_factory=list)  # list[Texture], every one defined
    named_volumes: list = field(default_factory=list)  # list[Volume], MakeNamedVolume
    light_groups: list = field(default_factory=list)  # names, in order of first appearance
    named_coordinate_systems: dict = field(default_factory=dict)  # name -> 4x4, at WorldEnd

    @property
    def base_dir(self) -> str:
        """Folder that relative paths in the scene resolve against (the main file's)."""
        import os

        return os.path.dirname(os.path.abspath(self.path))
