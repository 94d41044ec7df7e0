"""PLY reading: ASCII and binary (both endians), quads split as LuxRender does,
normals and uv, and clear PlyError messages for damaged files."""

import numpy as np
import plyfile
import pytest

from luxwarp.geometry.ply import PlyError, ply_face_count, read_ply

VERTS = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 2, 2)]


def write_ply(path, text=True, byte_order="=", faces=None, normals=True, uv=("s", "t"), face_name="vertex_indices"):
    fields = [("x", "f4"), ("y", "f4"), ("z", "f4")]
    if normals:
        fields += [("nx", "f4"), ("ny", "f4"), ("nz", "f4")]
    if uv:
        fields += [(uv[0], "f4"), (uv[1], "f4")]
    rows = []
    for i, p in enumerate(VERTS):
        row = list(p)
        if normals:
            row += [0, 0, 1]
        if uv:
            row += [p[0] * 0.5, p[1] * 0.25]
        rows.append(tuple(row))
    v = np.array(rows, dtype=fields)
    faces = faces if faces is not None else [[0, 1, 2, 3], [0, 2, 4], [0, 1]]
    f = np.empty(len(faces), dtype=[(face_name, object)])
    f[face_name] = [np.asarray(x, "i4") for x in faces]
    els = [plyfile.PlyElement.describe(v, "vertex"), plyfile.PlyElement.describe(f, "face")]
    plyfile.PlyData(els, text=text, byte_order=byte_order).write(str(path))
    return path


@pytest.mark.parametrize("text,bo", [(True, "="), (False, "<"), (False, ">")])
def test_encodings_read_the_same(tmp_path, text, bo):
    d = read_ply(write_ply(tmp_path / "m.ply", text, bo))
    np.testing.assert_allclose(d.positions, VERTS)
    # quad (0,1,2,3) -> (0,1,2),(0,2,3); triangle kept; 2-gon skipped
    assert d.faces.tolist() == [[0, 1, 2], [0, 2, 3], [0, 2, 4]]
    assert d.faces.dtype == np.int32
    assert d.quads == 1 and d.skipped_faces == 1
    np.testing.assert_allclose(d.normals, [[0, 0, 1]] * 5)
    np.testing.assert_allclose(d.uvs[:, 0], np.array(VERTS)[:, 0] * 0.5)
    np.testing.assert_allclose(d.uvs[:, 1], np.array(VERTS)[:, 1] * 0.25)
    assert ply_face_count(tmp_path / "m.ply") == 3


def test_uv_names_and_missing_optional(tmp_path):
    d = read_ply(write_ply(tmp_path / "uv.ply", uv=("u", "v"), normals=False, face_name="vertex_index"))
    assert d.normals is None and d.uvs.shape == (5, 2)
    d = read_ply(write_ply(tmp_path / "none.ply", uv=None, normals=False))
    assert d.uvs is None and d.normals is None


def test_many_mixed_faces_keep_order(tmp_path):
    rng = np.random.default_rng(1)
    faces = [[0, 1, 2] if rng.random() < 0.5 else [0, 1, 2, 3] for _ in range(200)]
    d = read_ply(write_ply(tmp_path / "big.ply", text=False, faces=faces))
    expect = []
    for f in faces:
        expect += [[0, 1, 2]] if len(f) == 3 else [[0, 1, 2], [0, 2, 3]]
    assert d.faces.tolist() == expect


def test_missing_file(tmp_path):
    with pytest.raises(PlyError, match="not found"):
        read_ply(tmp_path / "nope.ply")
    with pytest.raises(PlyError):
        ply_face_count(tmp_path / "nope.ply")


@pytest.mark.parametrize("text", [True, False])
def test_truncated_body(tmp_path, text):
    data = write_ply(tmp_path / "t.ply", text=text, byte_order="<").read_bytes()
    bad = tmp_path / "cut.ply"
    bad.write_bytes(data[:-9])
    with pytest.raises(PlyError, match="cut.ply"):
        read_ply(bad)
    bad.write_bytes(data[:40])  # inside the header
    with pytest.raises(PlyError):
        read_ply(bad)


def test_garbage_and_out_of_range(tmp_path):
    g = tmp_path / "g.ply"
    g.write_bytes(b"\x00\x01garbage\n" * 20)
    with pytest.raises(PlyError):
        read_ply(g)
    with pytest.raises(PlyError, match="magic"):
        ply_face_count(g)
    with pytest.raises(PlyError, match="out of range"):
        read_ply(write_ply(tmp_path / "r.ply", faces=[[0, 1, 9]]))
    with pytest.raises(PlyError, match="out of range"):
        read_ply(write_ply(tmp_path / "n.ply", text=False, faces=[[0, -1, 2]]))


@pytest.mark.parametrize("text,bo", [(True, "="), (False, "<"), (False, ">")])
def test_fast_path_agrees_with_plyfile(tmp_path, text, bo, monkeypatch):
    import luxwarp.geometry.ply_fast as fast

    rng = np.random.default_rng(5)
    mixed = [[int(i) for i in rng.integers(0, 5, int(rng.integers(2, 6)))] for _ in range(80)]
    for faces in ([[int(i) for i in rng.integers(0, 5, 3)] for _ in range(50)],
                  [[int(i) for i in rng.integers(0, 5, 4)] for _ in range(50)], mixed):
        path = write_ply(tmp_path / "u.ply", text, bo, faces=faces)
        assert fast.read_fast(str(path)) is not None  # these layouts take the NumPy path
        a = read_ply(path)
        monkeypatch.setattr(fast, "read_fast", lambda p: None)
        b = read_ply(path)
        monkeypatch.undo()
        for x, y in ((a.positions, b.positions), (a.faces, b.faces), (a.normals, b.normals), (a.uvs, b.uvs)):
            np.testing.assert_array_equal(x, y)
        assert a.quads == b.quads and a.skipped_faces == b.skipped_faces


def test_fast_path_declines_odd_files(tmp_path):
    from luxwarp.geometry.ply_fast import read_fast

    # two list properties per face: left to plyfile
    v = np.array([(0, 0, 0), (1, 0, 0), (0, 1, 0)], dtype=[("x", "f4"), ("y", "f4"), ("z", "f4")])
    f = np.empty(1, dtype=[("vertex_indices", object), ("texcoord", object)])
    f["vertex_indices"] = [np.array([0, 1, 2], "i4")]
    f["texcoord"] = [np.zeros(6, "f4")]
    two = tmp_path / "two.ply"
    plyfile.PlyData([plyfile.PlyElement.describe(v, "vertex"), plyfile.PlyElement.describe(f, "face")],
                    text=False).write(str(two))
    assert read_fast(str(two)) is None
    assert read_ply(two).faces.tolist() == [[0, 1, 2]]
    data = write_ply(tmp_path / "t.ply", text=False, faces=[[0, 1, 2]] * 10).read_bytes()
    cut = tmp_path / "cut.ply"
    cut.write_bytes(data[:-5])
    assert read_fast(str(cut)) is None
    with pytest.raises(PlyError, match="cut.ply"):
        read_ply(cut)
    data = write_ply(tmp_path / "a.ply", text=True, faces=[[0, 1, 2]] * 10).read_bytes()
    cut.write_bytes(data[: data.rindex(b"3 0 1 2")])
    assert read_fast(str(cut)) is None
    with pytest.raises(PlyError):
        read_ply(cut)
