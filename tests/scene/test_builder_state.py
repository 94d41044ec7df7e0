"""Graphics state of the builder: attribute scoping of textures, named
materials and volumes, area lights, light groups, instancing, portals, block
structure and the exact error messages (core.md 2.4-2.10)."""

import numpy as np
import pytest

from luxwarp.lxs.errors import Diagnostics, SceneError
from luxwarp.scene.loader import load_all, load_string

SPHERE = 'Shape "sphere" "float radius" [1]'


def load(text, d=None):
    return load_string(text, diagnostics=d if d is not None else Diagnostics())


def world(body, d=None):
    return load(f"WorldBegin\n{body}\nWorldEnd", d)


def errors_of(text):
    d = Diagnostics()
    with pytest.raises(SceneError):
        load(text, d)
    return [str(e) for e in d.errors]


def test_options_defaults():
    desc = world("")
    assert (desc.film.type, desc.sampler.type, desc.pixel_filter.type, desc.surface_integrator.type,
            desc.volume_integrator.type, desc.accelerator.type, desc.renderer.type) == (
        "fleximage", "random", "mitchell", "path", "emission", "kdtree", "sampler")


def test_entities_keep_their_locations():
    desc = load(f'Film "fleximage"\nWorldBegin\n  {SPHERE}\nWorldEnd')
    assert (desc.film.loc.line, desc.shapes[0].loc.line, desc.shapes[0].loc.col) == (1, 3, 3)


def test_material_and_textures_resolved_at_definition():
    desc = world('Texture "t" "color" "constant" "color value" [1 0 0]\n'
                 'Material "matte" "texture Kd" "t"\n' + SPHERE)
    shape = desc.shapes[0]
    assert shape.material.type == "matte" and shape.material.name is None
    assert shape.material.textures["Kd"] is desc.textures[0]
    assert desc.textures[0].tex_class == "color"


def test_textures_are_attribute_scoped():
    errs = errors_of('WorldBegin\nAttributeBegin\nTexture "t" "float" "constant" "float value" [1]\n'
                     'AttributeEnd\nMaterial "matte" "texture sigma" ["t"]\nWorldEnd')
    assert errs == ['<string>:5:18: error: undefined texture "t"']


def test_texture_of_the_wrong_class_is_an_error():
    errs = errors_of('WorldBegin\nTexture "t" "float" "constant" "float value" [1]\n'
                     'Material "matte" "texture Kd" ["t"]\nWorldEnd')
    assert errs == ['<string>:3:18: error: texture "t" is a float texture, but "Kd" needs a color texture']


def test_named_materials_are_scoped_and_redefinition_warns():
    d = Diagnostics()
    desc = world('MakeNamedMaterial "m" "string type" ["matte"] "color Kd" [0.1 0.2 0.3]\n'
                 'AttributeBegin\nMakeNamedMaterial "m" "string type" ["mirror"]\nNamedMaterial "m"\n'
                 f'{SPHERE}\nAttributeEnd\nNamedMaterial "m"\n{SPHERE}', d)
    assert [s.material.type for s in desc.shapes] == ["mirror", "matte"]
    assert any(w.message.startswith('named material "m" redefined') for w in d.warnings)
    assert ("string", "type") not in desc.shapes[1].material.params.params


def test_make_named_material_defaults_to_matte():
    desc = world(f'MakeNamedMaterial "m"\nNamedMaterial "m"\n{SPHERE}')
    assert desc.shapes[0].material.type == "matte" and desc.shapes[0].material.name == "m"


def test_undefined_named_material_keeps_the_current_one():
    d = Diagnostics()
    with pytest.raises(SceneError):
        world('Material "mirror"\nNamedMaterial "nope"\n' + SPHERE, d)
    assert str(d.errors[0]) == '<string>:3:1: error: undefined named material "nope"'


def test_unknown_material_type_errors_with_did_you_mean():
    errs = errors_of("WorldBegin\nMaterial \"mate\"\nWorldEnd")
    assert errs == ['<string>:2:1: error: Material: unknown material type "mate" (did you mean "matte"?)']


def test_no_material_means_the_default():
    assert world(SPHERE).shapes[0].material is None


def test_mix_material_resolves_its_named_materials():
    desc = world('MakeNamedMaterial "a" "string type" ["matte"]\nMakeNamedMaterial "b" "string type" ["mirror"]\n'
                 'MakeNamedMaterial "mx" "string type" ["mix"] "string namedmaterial1" ["a"] '
                 '"string namedmaterial2" ["b"] "float amount" [0.3]\nNamedMaterial "mx"\n' + SPHERE)
    mix = desc.shapes[0].material
    assert mix.submaterials["namedmaterial1"].type == "matte"
    assert mix.submaterials["namedmaterial2"].type == "mirror"


def test_area_light_applies_to_following_shapes_in_scope():
    desc = world(f'AttributeBegin\nAreaLightSource "area" "color L" [1 1 1]\n{SPHERE}\n{SPHERE}\n'
                 f'AttributeEnd\n{SPHERE}')
    a, b, c = desc.shapes
    assert a.area_light is not None and b.area_light is not None and c.area_light is None
    assert a.area_light is not b.area_light  # one emitter per shape
    assert desc.light_groups == ["default"]


def test_area_light_inside_object_is_a_warning_and_does_not_emit():
    d = Diagnostics()
    desc = world(f'AreaLightSource "area"\nObjectBegin "o"\n{SPHERE}\nObjectEnd', d)
    assert desc.objects["o"].shapes[0].area_light is None
    assert "inside ObjectBegin" in d.warnings[0].message


def test_light_groups_in_order_of_first_appearance():
    desc = world('LightSource "point"\nLightGroup "b"\nLightSource "point"\nLightGroup "a"\n'
                 'LightGroup "default"\nLightSource "point"')
    assert desc.light_groups == ["default", "b", "a"]
    assert [l.light_group for l in desc.lights] == ["default", "b", "default"]


def test_light_takes_ctm_and_exterior():
    desc = world('MakeNamedVolume "fog" "homogeneous"\nExterior "fog"\nTranslate 1 2 3\nLightSource "point"')
    light = desc.lights[0]
    assert np.allclose(light.world_from_light[:3, 3], [1, 2, 3]) and light.exterior.name == "fog"


def test_media_scoping_and_camera_exterior():
    desc = world(f'MakeNamedVolume "w" "clear"\nAttributeBegin\nInterior "w"\n{SPHERE}\nAttributeEnd\n'
                 f'{SPHERE}\nExterior "w"')
    assert desc.shapes[0].interior.name == "w" and desc.shapes[1].interior is None
    assert desc.camera.exterior.name == "w"  # the exterior current at WorldEnd
    errs = errors_of('WorldBegin\nInterior "nope"\nWorldEnd')
    assert errs == ['<string>:2:1: error: Interior: undefined named volume "nope"']


def test_object_begin_keeps_the_ctm_and_instances_place_it():
    desc = world(f'Translate 1 0 0\nObjectBegin "o"\n{SPHERE}\nObjectEnd\nIdentity\nTranslate 0 5 0\n'
                 'ObjectInstance "o"')
    (inst,) = desc.instances
    assert np.allclose(inst.object.shapes[0].world_from_object[:3, 3], [1, 0, 0])
    assert np.allclose(inst.world_from_instance[:3, 3], [0, 5, 0])
    assert inst.motion_end is None and desc.shapes == []


def test_object_instance_material_override():
    desc = world(f'MakeNamedMaterial "m" "string type" ["mirror"]\nObjectBegin "o"\nMaterial "matte"\n{SPHERE}\n'
                 'ObjectEnd\nObjectInstance "o"\nNamedMaterial "m"\nObjectInstance "o"')
    plain, overridden = desc.instances
    assert plain.material is None and overridden.material.type == "mirror"
    assert plain.object.shapes[0].material.type == "matte"


def test_instance_errors():
    errs = errors_of('WorldBegin\nObjectInstance "nope"\nObjectBegin "a"\nObjectInstance "a"\nObjectEnd\n'
                     'ObjectEnd\nWorldEnd')
    assert errs == ['<string>:2:1: error: ObjectInstance: undefined object "nope"',
                    '<string>:4:1: error: ObjectInstance "a" inside the definition of object "a"',
                    '<string>:6:1: error: ObjectEnd without a matching ObjectBegin']


def test_motion_instance():
    d = Diagnostics()
    desc = world(f'ObjectBegin "o"\n{SPHERE}\nObjectEnd\nTransformBegin\nTranslate 0 0 1\n'
                 'CoordinateSystem "end"\nTransformEnd\nMotionInstance "o" 0.5 1 "end"', d)
    (good,) = desc.instances
    assert np.allclose(good.motion_end[:3, 3], [0, 0, 1]) and (good.time_start, good.time_end) == (0.5, 1.0)
    # an undefined end: an error (0.8: SEVERE); tests/scene/test_builder_transforms.py


def test_portals_attach_to_the_current_light():
    desc = world(f'AttributeBegin\nLightSource "infinite"\nPortalShape "sphere"\nObjectBegin "p"\n{SPHERE}\n'
                 'ObjectEnd\nPortalInstance "p"\nAttributeEnd')
    (light,) = desc.lights
    assert len(light.portals) == 2 and len(desc.portals) == 2 and desc.shapes == []


def test_statements_in_the_wrong_block():
    errs = errors_of(f'{SPHERE}\nAttributeBegin\nWorldBegin\nCamera "perspective"\nWorldBegin\nWorldEnd')
    assert errs == [
        "<string>:1:1: error: Shape: scene description must be inside the world block (after WorldBegin)",
        "<string>:2:1: error: AttributeBegin: scene description must be inside the world block (after WorldBegin)",
        "<string>:4:1: error: Camera: options cannot be set inside the world block (before WorldBegin only)",
        "<string>:5:1: error: WorldBegin: options cannot be set inside the world block (before WorldBegin only)",
    ]


def test_unbalanced_blocks():
    assert errors_of("WorldBegin\nAttributeEnd\nWorldEnd") == [
        "<string>:2:1: error: AttributeEnd without a matching AttributeBegin"]
    assert errors_of("WorldBegin\n") == ["<string>:2:1: error: missing WorldEnd (WorldBegin at <string>:1:1)"]
    assert errors_of("Sampler \"random\"") == [
        "<string>:1:17: error: the scene has no WorldBegin ... WorldEnd block"]
    d = Diagnostics()
    world("AttributeBegin\nAttributeBegin", d)
    assert [w.message for w in d.warnings] == ["AttributeBegin at <string>:3:1 is not closed at WorldEnd",
                                               "AttributeBegin at <string>:2:1 is not closed at WorldEnd"]


def test_several_world_blocks_share_options():
    descs = load_all_text('Film "fleximage" "integer xresolution" [64]\nWorldBegin\nWorldEnd\n'
                          f'WorldBegin\n{SPHERE}\nWorldEnd')
    assert len(descs) == 2 and descs[1].film is descs[0].film and len(descs[1].shapes) == 1


def load_all_text(text):
    from luxwarp.scene.loader import load_string_all

    return load_string_all(text)


def test_unknown_shape_type_with_did_you_mean():
    assert errors_of('WorldBegin\nShape "sphear"\nWorldEnd') == [
        '<string>:2:1: error: Shape: unknown shape type "sphear" (did you mean "sphere"?)']


def test_unknown_parameter_warns_with_did_you_mean():
    d = Diagnostics()
    world('Shape "sphere" "float radiu" [2]', d)
    (w,) = d.warnings
    assert (w.loc.line, w.loc.col) == (2, 16)
    assert '"float radiu"' in w.message and '(did you mean "radius"?)' in w.message


def test_include_resolves_against_the_main_scene_folder(tmp_path):
    (tmp_path / "scene" / "geo").mkdir(parents=True)
    (tmp_path / "scene" / "geo" / "a.lxo").write_text('Include "geo/b.lxo"\n')
    (tmp_path / "scene" / "geo" / "b.lxo").write_text(SPHERE + "\n")
    (tmp_path / "scene" / "main.lxs").write_text('WorldBegin\nInclude "geo/a.lxo"\nWorldEnd\n')
    desc = load_all(tmp_path / "scene" / "main.lxs")[0]
    assert len(desc.shapes) == 1 and desc.shapes[0].loc.path.endswith("geo/b.lxo")


def test_mesh_index_out_of_range_is_an_error():
    errs = errors_of('WorldBegin\nShape "trianglemesh" "integer indices" [0 1 3] "point P" [0 0 0 1 0 0 0 1 0]\n'
                     'WorldEnd')
    assert errs == ['<string>:2:22: error: trianglemesh: vertex index 3 in "indices" is out of range '
                    '(the mesh has 3 vertices)']


def test_negative_resolution_is_an_error():
    errs = errors_of('Film "fleximage" "integer xresolution" [-5]\nWorldBegin\nWorldEnd')
    assert len(errs) >= 1 and all(e.startswith("<string>:1:18: error:") for e in errs)


def test_missing_ply_is_an_error(tmp_path):
    main = tmp_path / "m.lxs"
    main.write_text('WorldBegin\nShape "plymesh" "string filename" ["gone.ply"]\nWorldEnd\n')
    d = Diagnostics()
    with pytest.raises(SceneError):
        load_all(main, d)
    assert 'PLY file "gone.ply" not found' in d.errors[0].message and d.errors[0].loc.line == 2


def test_corrupt_ply_is_an_error(tmp_path):
    (tmp_path / "bad.ply").write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                       b"end_header\n1\n")
    main = tmp_path / "m.lxs"
    main.write_text('WorldBegin\nShape "plymesh" "string filename" ["bad.ply"]\nWorldEnd\n')
    d = Diagnostics()
    with pytest.raises(SceneError):
        load_all(main, d)
    assert 'cannot use "bad.ply"' in d.errors[0].message


def test_missing_image_map_is_an_error(tmp_path):
    (tmp_path / "here.png").write_bytes(b"")
    main = tmp_path / "m.lxs"
    main.write_text('WorldBegin\nTexture "a" "color" "imagemap" "string filename" ["here.png"]\n'
                    'Texture "b" "color" "imagemap" "string filename" ["maps/gone.png"]\nWorldEnd\n')
    d = Diagnostics()
    with pytest.raises(SceneError):
        load_all(main, d)
    (err,) = d.errors
    assert err.loc.line == 3 and 'file "maps/gone.png" not found' in err.message


def test_portals_do_not_leak_into_the_next_world():
    d = Diagnostics()
    from luxwarp.scene.loader import load_string_all

    worlds = load_string_all('WorldBegin\nLightSource "infinite"\nWorldEnd\nWorldBegin\nPortalShape "disk"\n'
                             'WorldEnd', diagnostics=d)
    assert worlds[0].lights[0].portals == [] and worlds[1].portals == []
    assert "portal with no current LightSource" in d.warnings[-1].message


def test_volume_regions_and_named_volumes():
    desc = world('Translate 0 0 2\nVolume "homogeneous" "color sigma_a" [1 1 1]\nMakeNamedVolume "g" "clear"')
    (region,) = desc.volumes
    assert region.kind == "volume" and region.name is None and region.world_from_volume[2, 3] == 2
    (medium,) = desc.named_volumes
    assert medium.kind == "medium" and medium.name == "g"


def test_texture_transform_and_redefinition():
    d = Diagnostics()
    desc = world('Scale 2 2 2\nTexture "t" "float" "constant" "float value" [1]\n'
                 'Texture "t" "float" "constant" "float value" [2]\nTexture "t" "color" "constant"', d)
    assert len(desc.textures) == 3 and desc.textures[0].world_from_texture[0, 0] == 2
    assert [w.message[:28] for w in d.warnings] == ['float texture "t" redefined ']
    errs = errors_of('WorldBegin\nTexture "t" "spectrum" "constant"\nWorldEnd')
    assert errs == ['<string>:2:1: error: Texture "t": unknown texture class "spectrum" (use float, color or '
                    'fresnel)']


def test_search_path_is_ignored_and_light_group_params_warn():
    d = Diagnostics()
    desc = load('SearchPath "/somewhere"\nWorldBegin\nLightGroup "g" "float gain" [2]\nLightSource "point"\n'
                'WorldEnd', d)
    assert desc.lights[0].light_group == "g"
    assert [w.message for w in d.warnings] == ['LightGroup takes no parameters; "float gain" ignored']


@pytest.mark.parametrize("params,message", [
    ('"integer indices" [0 1 2 0] "point P" [0 0 0 1 0 0 0 1 0]',
     '"integer indices" has 4 values, not a multiple of 3'),
    ('"integer indices" [0 1 2] "point P" [0 0 0 1 0 0 0 1]', '"point P" [0 0 0 1 0 0 ...] of shape "trianglemesh": '
     'expected a multiple of 3 numbers (points), got 8 numbers'),
    ('"integer indices" [0 1 2] "point P" [0 0 0 1 0 0 0 1 0] "normal N" [0 0 1]',
     '"normal N" has 3 numbers for 3 vertices (expected 9)'),
    ('"integer indices" [0 1 2] "point P" [0 0 0 1 0 0 0 1 0] "float uv" [0 0 1 0]',
     '"float uv" has 4 values for 3 vertices (expected 6)'),
    ('"integer indices" [0 1 -1] "point P" [0 0 0 1 0 0 0 1 0]', 'vertex index -1 in "indices" is out of range'),
    ('"point P" [0 0 0 1 0 0 0 1 0]', 'missing vertex indices "integer indices"'),
])
def test_mesh_count_errors(params, message):
    errs = errors_of(f'WorldBegin\nShape "trianglemesh" {params}\nWorldEnd')
    assert any(message in e for e in errs), errs


def test_count_and_resolution_errors_are_reported_once():
    errs = errors_of('Film "fleximage" "integer xresolution" [-5] "integer yresolution" [0]\nWorldBegin\n'
                     'Shape "trianglemesh" "integer indices" [0 1 1] "point P" [0 0 0 1 0 0 0 1]\nWorldEnd')
    assert errs == [
        '<string>:1:18: error: "integer xresolution" of film "fleximage" must be >= 1, got -5',
        '<string>:1:45: error: "integer yresolution" of film "fleximage" must be >= 1, got 0',
        '<string>:3:48: error: wrong number of values for "point P" [0 0 0 1 0 0 ...] of shape "trianglemesh": '
        'expected a multiple of 3 numbers (points), got 8 numbers']


def test_errors_in_included_files_note_the_include_chain(tmp_path):
    (tmp_path / "a.lxs").write_text('\nInclude "b.lxs"\n')
    (tmp_path / "b.lxs").write_text('NamedMaterial "nope"\n')
    main = tmp_path / "m.lxs"
    main.write_text('WorldBegin\nInclude "a.lxs"\nWorldEnd\n')
    d = Diagnostics()
    with pytest.raises(SceneError):
        load_all(main, d)
    assert [str(x) for x in d.items] == [
        f'{tmp_path / "b.lxs"}:1:1: error: undefined named material "nope"',
        f'{tmp_path / "a.lxs"}:2:9: note: "{tmp_path / "b.lxs"}" is included here',
        f'{main}:2:9: note: "{tmp_path / "a.lxs"}" is included here']


def test_heightfield_nurbs_and_stlmesh_errors_are_found_by_check(tmp_path):
    (tmp_path / "bad.stl").write_bytes(b"garbage")
    main = tmp_path / "m.lxs"
    main.write_text('WorldBegin\nShape "heightfield" "integer nu" [2] "integer nv" [2] "float Pz" [0 0 0]\n'
                    'Shape "nurbs" "integer nu" [2] "integer uorder" [2] "float uknots" [0 0 1 1]\n'
                    'Shape "stlmesh" "string filename" "bad.stl"\nWorldEnd\n')
    d = Diagnostics()
    with pytest.raises(SceneError):
        load_all(main, d)
    assert [str(x) for x in d.errors] == [
        f'{main}:2:55: error: "float Pz" has 3 values, nu*nv = 4; shape ignored',
        f'{main}:3:1: error: Shape "nurbs" needs "integer nv", "integer vorder" and "float vknots"; '
        "shape ignored",
        f"{main}:4:17: error: {tmp_path / 'bad.stl'}: not an STL file (binary size mismatch, no 'solid' "
        "header); shape ignored"]


def test_rotate_about_no_axis_warns_and_is_ignored():
    d = Diagnostics()
    desc = world(f"Translate 1 0 0\nRotate 30 0 0 0\n{SPHERE}", d)
    assert [str(w) for w in d.warnings] == ["<string>:3:1: warning: Rotate: the axis (0 0 0) has no direction; "
                                            "ignored"]
    assert np.array_equal(desc.shapes[0].world_from_object[:3, 3], [1, 0, 0])


def test_check_summary_counts_box_and_plane_triangles():
    from luxwarp.scene.summary import summary

    desc = world('Shape "box"\nShape "plane"')
    assert "shapes: 2, triangles: 14" in summary(desc)


def test_texture_names_are_only_looked_up_for_texture_slots():
    # 0.8 never reads a texture parameter that is unknown or not a texture slot: warnings, no error
    d = Diagnostics()
    desc = world('Shape "sphere" "float radius" "t"\nMaterial "matte" "texture foo" "nosuch"', d)
    assert desc.shapes[0].textures == {} and d.errors == []
    assert [str(w) for w in d.warnings] == [
        '<string>:2:16: warning: "float radius" given the unbracketed string "t": read as a texture reference '
        '(write "texture radius" ["t"])',
        '<string>:2:16: warning: "texture radius" is ignored: shape "sphere" reads radius as a float '
        '("float radius")',
        '<string>:3:18: warning: unknown parameter "texture foo" for material "matte"']
    errs = errors_of('WorldBegin\nTexture "a" "float" "constant"\n'
                     'Texture "b" "color" "band" "texture tex1" "a" "texture tex2" "zz" "float offsets" [0 1]\n'
                     'WorldEnd')
    assert errs == ['<string>:3:28: error: texture "a" is a float texture, but "tex1" needs a color texture',
                    '<string>:3:47: error: undefined texture "zz"']


@pytest.mark.parametrize("params", ['"integer nu" [2] "integer nv" [2] "float Pz" [0 0 0]',
                                    '"integer nu" [1] "integer nv" [2] "float Pz" [0 0]',
                                    '"integer nu" [2] "float Pz" [0 0]'])
def test_heightfield_check_says_what_geometry_says(params):
    # --check does not tessellate heightfields (millions of heights would cost GBs): its own
    # count rules must stay those of luxwarp.geometry.heightfield
    from luxwarp.geometry.heightfield import build_heightfield

    from luxwarp.lxs.parser import Lexer, Parser
    from luxwarp.scene.builder import Builder

    text = f'WorldBegin\nShape "heightfield" {params}\nWorldEnd'
    errs = errors_of(text)
    d = Diagnostics()
    b = Builder("<string>", d)
    Parser(Lexer(text.encode(), "<string>", d, "."), b, d).parse()  # built, not validated
    geometry = Diagnostics()
    build_heightfield(b.worlds[0].shapes[0], geometry)
    if "[1]" in params:  # the registry's range error stands for geometry's
        assert errs == ['<string>:2:21: error: "integer nu" of shape "heightfield" must be >= 2, got 1']
        assert [e.message for e in geometry.errors] == ["heightfield needs nu >= 2 and nv >= 2; shape ignored"]
    else:
        assert errs == [str(e) for e in geometry.errors]


def test_degenerate_nurbs_check_prints_no_numpy_warnings(capfd):
    errors_of('WorldBegin\nShape "nurbs" "integer nu" [2] "integer uorder" [2] "float uknots" [0 0 1 1] '
              '"integer nv" [2] "integer vorder" [2] "float vknots" [0 0 1 1] '
              '"point P" [0 0 0 1 0 0 0 1 0 1 1 0] "float u0" [0] "float u1" [1e9]\nFoo\nWorldEnd')
    assert "Warning" not in capfd.readouterr().err
