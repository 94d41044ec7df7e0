"""Property test: mutated and truncated scene files only ever give luxwarp's own
errors (SceneError from the loader, exit 1 from the CLI), never another exception."""

import tempfile

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from luxwarp.cli import main
from luxwarp.lxs.errors import Diagnostics, SceneError
from luxwarp.scene.loader import load_string_all
from tests.conftest import ROOT

BASE = b"\n".join((ROOT / "scenes" / name).read_bytes() for name in ("instances.lxs", "furnace_sphere.lxs"))
BASE += b"""
WorldBegin
Texture "t" "float" "constant" "float value" [0.5]
Texture "c" "color" "mix" "texture amount" ["t"] "color tex1" [1 0 0]
MakeNamedMaterial "m0" "string type" ["matte"]
MakeNamedMaterial "m" "string type" ["mix"] "string namedmaterial1" ["m0"] "string namedmaterial2" ["m0"]
MakeNamedVolume "fog" "homogeneous" "color sigma_a" [1 1 1]
Exterior "fog"
AttributeBegin
  CoordSysTransform "world"
  LightSource "point" "point from" [0 0 0]
  PortalShape "disk" "float radius" [1]
AttributeEnd
Shape "mesh" "integer triindices" [0 1 2] "point P" [0 0 0 1 0 0 0 1 0] "float uv" [0 0 1 0 0 1]
WorldEnd
"""
TOKENS = [b"[", b"]", b'"', b"#", b"\\", b"\n", b"\r", b"\x00", b"\xff", b"1e999", b"-", b".", b"WorldBegin",
          b"WorldEnd", b"AttributeBegin", b"AttributeEnd", b"ObjectBegin", b"ObjectEnd", b"TransformEnd",
          b'Include "nowhere.lxs"', b'"integer indices" [7]', b'"bool b" "x"', b'"texture Kd" "nope"',
          b'"rgb L"', b"[]", b'Transform [1 2]', b'Shape "trianglemesh"', b'NamedMaterial "m"', b"Rotate 1 0 0 0"]


@st.composite
def mutated(draw):
    data = bytearray(BASE)
    for _ in range(draw(st.integers(1, 6))):
        kind = draw(st.sampled_from(["truncate", "delete", "insert", "token", "duplicate"]))
        at = draw(st.integers(0, len(data)))
        if kind == "truncate":
            del data[at:]
        elif kind == "delete":
            del data[at:at + draw(st.integers(1, 40))]
        elif kind == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=8))
        elif kind == "token":
            data[at:at] = b" " + draw(st.sampled_from(TOKENS)) + b" "
        else:
            data[at:at] = data[at:at + draw(st.integers(1, 200))]
    return bytes(data)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_mutated_scenes_only_raise_scene_error(data):
    d = Diagnostics()
    try:
        worlds = load_string_all(data, diagnostics=d)
    except SceneError as exc:
        assert exc.diagnostics and any(x.severity == "error" for x in exc.diagnostics)
        assert all(x.loc is not None for x in d.errors)
    else:
        assert worlds and not d.errors


@settings(max_examples=15, deadline=None)
@given(mutated())
def test_mutated_scenes_exit_cleanly_from_the_cli(data):
    with tempfile.NamedTemporaryFile(suffix=".lxs") as f:
        f.write(data)
        f.flush()
        assert main([f.name, "--check", "-q"]) in (0, 1)


ARGS = [b'"a"', b'"sphere"', b'"matte"', b'"mix"', b'"float"', b'"color"', b'"constant"', b'"camera"', b'"world"',
        b'"area"', b'"point"', b'"clear"', b'""', b"1", b"-2.5", b"0", b"[1 2 3]", b"[0 0 0 1 0 0 0 1 0]",
        b'"float radius" [2]', b'"texture Kd" ["a"]', b'"string type" ["mix"]', b'"string namedmaterial1" ["a"]',
        b'"integer indices" [0 1 2]', b'"point P" [0 0 0 1 0 0 0 1 0]', b"[" + b"1 " * 16 + b"]",
        b'"color L" [1 1 1]', b'"bool x" "true"']


@st.composite
def statement_soup(draw):
    from luxwarp.lxs.parser import STATEMENTS

    names = sorted(STATEMENTS)
    out = []
    for _ in range(draw(st.integers(1, 40))):
        out.append(draw(st.sampled_from(names)).encode())
        out += [draw(st.sampled_from(ARGS)) for _ in range(draw(st.integers(0, 4)))]
    return b" ".join(out)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(statement_soup())
def test_random_statement_sequences_only_raise_scene_error(data):
    try:
        load_string_all(data, diagnostics=Diagnostics())
    except SceneError as exc:
        assert any(x.severity == "error" for x in exc.diagnostics)
