"""Referenced files are found as LuxRender 0.8 finds them: relative to the main
scene's folder, else by their bare name in that folder (core.md §1.3)."""

import numpy as np
import plyfile

from luxwarp.geometry.shapes import build_shape
from luxwarp.lxs.errors import Diagnostics
from luxwarp.scene.loader import load_string


def _write_triangle_ply(path):
    verts = np.array([(0, 0, 0), (1, 0, 0), (0, 1, 0)], dtype=[("x", "f4"), ("y", "f4"), ("z", "f4")])
    faces = np.array([([0, 1, 2],)], dtype=[("vertex_indices", "i4", (3,))])
    plyfile.PlyData([plyfile.PlyElement.describe(verts, "vertex"),
                     plyfile.PlyElement.describe(faces, "face")]).write(str(path))


def test_plymesh_falls_back_to_the_bare_name_in_the_scene_folder(tmp_path):
    _write_triangle_ply(tmp_path / "tri.ply")
    text = 'WorldBegin\nShape "plymesh" "string filename" ["C:\\\\exports\\\\meshes\\\\tri.ply"]\nWorldEnd\n'
    desc = load_string(text, path=str(tmp_path / "scene.lxs"))
    diag = Diagnostics()
    parts = build_shape(desc.shapes[0], desc.base_dir, diag)
    assert not diag.errors, [str(d) for d in diag.errors]
    assert len(parts) == 1 and len(parts[0].indices) == 1


def test_missing_plymesh_error_names_the_file(tmp_path):
    text = 'WorldBegin\nShape "plymesh" "string filename" ["nowhere.ply"]\nWorldEnd\n'
    try:
        load_string(text, path=str(tmp_path / "scene.lxs"))
    except Exception as exc:  # SceneError from --check's validation
        assert "nowhere.ply" in str(exc)
    else:
        raise AssertionError("a missing PLY must be an error")
