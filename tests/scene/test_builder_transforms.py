"""Transform statements, the shared transform stack and named coordinate
systems, checked against LuxRender 0.8's conventions (core.md 2.2-2.4)."""

import numpy as np
import pytest

from luxwarp.lxs.errors import Diagnostics, SceneError
from luxwarp.scene.loader import load_string

SPHERE = 'Shape "sphere" "float radius" [1]'


def load(text, d=None):
    return load_string(text, diagnostics=d if d is not None else Diagnostics())


def shape_matrix(body, options=""):
    desc = load(f"{options}\nWorldBegin\n{body}\n{SPHERE}\nWorldEnd")
    return desc.shapes[-1].world_from_object


def apply(m, p):
    return (m @ np.append(p, 1.0))[:3]


def test_statements_post_multiply():
    m = shape_matrix("Translate 1 0 0\nScale 2 2 2")
    assert np.allclose(apply(m, [1, 0, 0]), [3, 0, 0])  # the last statement acts first


def test_rotate_degrees_right_handed():
    m = shape_matrix("Rotate 90 0 0 1")
    assert np.allclose(apply(m, [1, 0, 0]), [0, 1, 0])
    m = shape_matrix("Rotate 90 0 0 7")  # the axis is normalised
    assert np.allclose(apply(m, [1, 0, 0]), [0, 1, 0])


def test_transform_is_column_major_and_replaces():
    m = shape_matrix("Translate 9 9 9\nTransform [2 0 0 0  0 2 0 0  0 0 2 0  -3 2 -1 1]")
    assert np.allclose(apply(m, [1, 1, 1]), [-1, 4, 1])


def test_concat_transform_multiplies():
    m = shape_matrix("Translate 1 0 0\nConcatTransform [0 1 0 0  -1 0 0 0  0 0 1 0  0 0 0 1]")
    assert np.allclose(apply(m, [1, 0, 0]), [1, 1, 0])


def test_identity_resets():
    assert np.allclose(shape_matrix("Translate 1 2 3\nIdentity"), np.eye(4))


def test_lookat_camera_frame_is_dir_cross_up():
    desc = load("LookAt 0 -10 0  0 0 0  0 0 1\nCamera \"perspective\"\nWorldBegin\nWorldEnd")
    c = desc.camera.world_from_camera
    assert np.allclose(c[:3, 0], [1, 0, 0])  # screen right = normalize(dir x up)
    assert np.allclose(c[:3, 1], [0, 0, 1])  # screen up
    assert np.allclose(c[:3, 2], [0, 1, 0])  # view direction
    assert np.allclose(c[:3, 3], [0, -10, 0])
    assert np.linalg.det(c) == pytest.approx(-1.0)


def test_lookat_in_world_swaps_handedness_and_flips_orientation():
    desc = load(f"WorldBegin\nLookAt 0 0 0  0 1 0  0 0 1\n{SPHERE}\nWorldEnd")
    s = desc.shapes[0]
    assert s.swaps_handedness and s.reverse_orientation


@pytest.mark.parametrize("body,reverse", [
    ("", False), ("ReverseOrientation", True), ("Scale -1 1 1", True),
    ("ReverseOrientation\nScale -1 1 1", False), ("ReverseOrientation\nReverseOrientation", False),
])
def test_reverse_orientation_xor_handedness(body, reverse):
    desc = load(f"WorldBegin\n{body}\n{SPHERE}\nWorldEnd")
    assert desc.shapes[0].reverse_orientation is reverse


def test_named_coordinate_systems():
    desc = load("Translate 0 0 5\nCamera \"perspective\"\nWorldBegin\n"
                "TransformBegin Translate 1 2 3 CoordinateSystem \"mine\" TransformEnd\n"
                f"CoordSysTransform \"mine\"\n{SPHERE}\n"
                f"CoordSysTransform \"camera\"\n{SPHERE}\n"
                f"Translate 7 7 7 CoordSysTransform \"world\"\n{SPHERE}\nWorldEnd")
    a, b, c = (s.world_from_object for s in desc.shapes)
    assert np.allclose(apply(a, [0, 0, 0]), [1, 2, 3])
    assert np.allclose(b, desc.camera.world_from_camera)  # "camera" = camera-to-world
    assert np.allclose(apply(b, [0, 0, 0]), [0, 0, -5])
    assert np.allclose(c, np.eye(4))


def test_unknown_coordinate_system_is_an_error():
    d = Diagnostics()
    with pytest.raises(SceneError):
        load('WorldBegin\nCoordSysTransform "mne"\nWorldEnd', d)
    assert str(d.errors[0]) == '<string>:2:1: error: CoordSysTransform: undefined coordinate system "mne"'


def test_named_coordinate_systems_are_cleared_at_world_end():
    d = Diagnostics()
    with pytest.raises(SceneError):
        load('Camera "perspective"\nWorldBegin\nCoordinateSystem "a"\nWorldEnd\n'
             'WorldBegin\nCoordSysTransform "a"\nWorldEnd', d)
    assert "undefined coordinate system" in d.errors[0].message


def test_transform_begin_end_restore_the_ctm():
    desc = load(f"WorldBegin\nTranslate 1 0 0\nTransformBegin\nTranslate 5 0 0\nTransformEnd\n{SPHERE}\nWorldEnd")
    assert np.allclose(apply(desc.shapes[0].world_from_object, [0, 0, 0]), [1, 0, 0])


def test_transform_and_attribute_share_one_stack():
    d = Diagnostics()
    desc = load(f"WorldBegin\nAttributeBegin\nTranslate 1 0 0\nTransformBegin\nTranslate 5 0 0\n"
                f"AttributeEnd\n{SPHERE}\nTransformEnd\n{SPHERE}\nWorldEnd", d)
    first, second = (apply(s.world_from_object, [0, 0, 0]) for s in desc.shapes)
    assert np.allclose(first, [1, 0, 0])  # AttributeEnd popped TransformBegin's CTM
    assert np.allclose(second, [0, 0, 0])  # and TransformEnd the AttributeBegin's
    assert any("closes the TransformBegin" in w.message for w in d.warnings)


def test_unmatched_transform_end_is_an_error():
    d = Diagnostics()
    with pytest.raises(SceneError):
        load("TransformEnd\nWorldBegin\nWorldEnd", d)
    assert str(d.errors[0]) == "<string>:1:1: error: TransformEnd without a matching TransformBegin"


def test_world_begin_resets_the_ctm_and_stores_camera():
    desc = load(f"Translate 1 2 3\nCamera \"perspective\"\nWorldBegin\n{SPHERE}\nWorldEnd")
    assert np.allclose(desc.shapes[0].world_from_object, np.eye(4))
    assert np.allclose(apply(desc.camera.world_from_camera, [0, 0, 0]), [-1, -2, -3])


def test_no_camera_statement_gives_the_default_camera():
    desc = load("WorldBegin\nWorldEnd")
    assert desc.camera.type == "perspective" and np.allclose(desc.camera.world_from_camera, np.eye(4))


def test_camera_endtransform_is_resolved_at_camera():
    from luxwarp.lxs.errors import Diagnostics
    from luxwarp.scene.loader import load_string

    d = Diagnostics()
    desc = load_string('Translate 0 0 5\nCoordinateSystem "end"\nIdentity\nTranslate 0 0 2\n'
                       'Camera "perspective" "string endtransform" ["end"]\nWorldBegin\nWorldEnd', diagnostics=d)
    assert not d.items
    assert np.allclose(desc.camera.world_from_camera[:3, 3], [0, 0, -2])
    assert np.allclose(desc.camera.world_from_camera_end[:3, 3], [0, 0, -5])  # camera-to-world at close
    desc = load_string('Camera "perspective"\nWorldBegin\nWorldEnd')
    assert desc.camera.world_from_camera_end is None


def test_camera_endtransform_undefined_warns():
    from luxwarp.lxs.errors import Diagnostics
    from luxwarp.scene.loader import load_string

    d = Diagnostics()
    desc = load_string('CoordinateSystem "end"\nCamera "perspective" "string endtransform" ["ned"]\n'
                       'WorldBegin\nWorldEnd', diagnostics=d)
    assert [str(w) for w in d.warnings] == [
        '<string>:2:22: warning: camera "endtransform": undefined coordinate system "ned"; the camera does '
        'not move (did you mean "end"?)']
    assert desc.camera.world_from_camera_end is None


def test_motion_instance_with_undefined_end_is_an_error():
    from luxwarp.lxs.errors import Diagnostics, SceneError
    from luxwarp.scene.loader import load_string

    d = Diagnostics()
    with pytest.raises(SceneError):
        load_string('WorldBegin\nObjectBegin "o"\nShape "sphere"\nObjectEnd\nCoordinateSystem "end"\n'
                    'MotionInstance "o" 0 1 "edn"\nWorldEnd', diagnostics=d)
    assert [str(e) for e in d.errors] == [
        '<string>:6:1: error: MotionInstance: undefined coordinate system "edn" (did you mean "end"?)']
