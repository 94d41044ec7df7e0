"""The parser against a recording builder: statement arguments, parameter-list
rules of LuxRender 0.8 (core.md 1.5), Include splicing, exact syntax errors."""

import os

import numpy as np
import pytest

from luxwarp.lxs.errors import Diagnostics
from luxwarp.lxs.parser import Lexer, Parser, decode_declaration


class Recorder:
    def __init__(self):
        self.calls = []

    def __getattr__(self, name):
        return lambda loc, *args: self.calls.append((name, loc, args))


def parse(text, path="main.lxs", base_dir=".", diagnostics=None):
    d = diagnostics if diagnostics is not None else Diagnostics()
    data = text.encode() if isinstance(text, str) else text
    rec = Recorder()
    Parser(Lexer(data, path, d, base_dir), rec, d).parse()
    return rec.calls, d


def one_param(text):
    calls, d = parse(f'Shape "x" {text}')
    (name, _, (_, params)), = calls
    return (list(params)[0] if len(params) else None), d


def messages(d):
    return [str(x) for x in d.items]


def test_statement_arguments():
    calls, d = parse('Translate 1 2 3\nTexture "t" "color" "constant" "color value" [1 0 0]\n'
                     'MotionInstance "o" 0 1 "cs"\nTransform [1 0 0 0 0 1 0 0 0 0 1 0 5 6 7 1]\nWorldBegin')
    assert not d.items
    assert [c[0] for c in calls] == ["Translate", "Texture", "MotionInstance", "Transform", "WorldBegin"]
    assert calls[0][2] == (1.0, 2.0, 3.0)
    assert calls[1][2][:3] == ("t", "color", "constant")
    assert calls[2][2] == ("o", 0.0, 1.0, "cs")
    assert calls[3][2][0].tolist()[12:15] == [5, 6, 7]
    assert (calls[1][1].line, calls[1][1].col) == (2, 1)


@pytest.mark.parametrize("decl,expected", [
    ("float fov", ("float", "fov")), ("floatfov", ("float", "fov")), ("  integer  n", ("integer", "n")),
    ("point3 P", ("point", "3 P")), ("rgb L", (None, "rgb L")), ("int x", (None, "int x")),
])
def test_type_words_are_prefix_matched(decl, expected):
    assert decode_declaration(decl) == expected


def test_unknown_type_word_is_an_error_and_the_parameter_is_dropped():
    p, d = one_param('"rgb L" [1 1 1]')
    assert p is None
    assert messages(d) == ['main.lxs:1:11: error: unknown parameter type in "rgb L" (the types are float, '
                           'integer, bool, point, vector, normal, string, texture, color)']


def test_numeric_values_and_unbracketed_numbers():
    p, d = one_param('"float radius" 2.5')
    assert p.type == "float" and p.values.tolist() == [2.5] and not p.bracketed and not d.items
    p, _ = one_param('"integer n" [640.9]')
    assert p.type == "integer" and p.values.tolist() == [640.9]  # truncated on lookup, as 0.8


def test_unbracketed_string_for_a_colour_becomes_a_texture_with_a_warning():
    p, d = one_param('"color Kd" "mytex"')
    assert (p.type, p.name, p.values) == ("texture", "Kd", ["mytex"])
    assert messages(d) == ['main.lxs:1:11: warning: "color Kd" given the unbracketed string "mytex": read as '
                           'a texture reference (write "texture Kd" ["mytex"])']


def test_unbracketed_bool_is_read_as_bool_with_a_warning():
    p, d = one_param('"bool flip" "true"')
    assert (p.type, p.values) == ("bool", ["true"])
    assert "LuxRender 0.8 ignores it" in messages(d)[0]


def test_bool_rules():
    p, d = one_param('"bool b" ["yes"]')
    assert p.values == ["false"] and 'is not "true" or "false"' in messages(d)[0]
    p, d = one_param('"bool b" ["true" "false"]')
    assert p.values == ["true", "true"]  # 0.8: every element takes the first value
    assert "first value" in messages(d)[0]


def test_string_given_twice_is_a_syntax_error():
    calls, d = parse('Shape "x" "string a" "x" "b"\nWorldBegin')
    assert messages(d) == ['main.lxs:2:1: error: syntax error: parameter "b" has no value (found "WorldBegin")']
    assert [c[0] for c in calls] == ["WorldBegin"]  # the bad statement is dropped, parsing goes on


@pytest.mark.parametrize("text,message", [
    ('Shape "x" "float a" []', "main.lxs:1:21: error: syntax error: empty array []"),
    ('Shape "x" "float a" [1 "b"]', "main.lxs:1:21: error: syntax error: array mixes numbers and strings"),
    ('Shape "x" "float a" ["b"]', 'main.lxs:1:11: error: parameter "float a" expects numbers, got strings'),
    ('Shape "x" "string a" [1]', 'main.lxs:1:11: error: parameter "string a" expects strings, got numbers'),
    ('Shape "x" "texture a" ["b" "c"]', 'main.lxs:1:11: error: parameter "texture a" needs exactly one texture '
                                        'name, got 2'),
    ('Translate 1 2', 'main.lxs:1:14: error: syntax error: Translate expects a number, found end of file'),
    ('Translate [1 2 3]', "main.lxs:1:11: error: syntax error: Translate expects a number, found an array"),
    ('Translate ["a"]', "main.lxs:1:11: error: syntax error: Translate expects a number, found '['"),
    ('Transform [1 2 3]', "main.lxs:1:11: error: Transform expects 16 numbers, got 3 numbers"),
    ('Transform 1', "main.lxs:1:11: error: syntax error: Transform expects a bracketed array of 16 numbers, "
                    "found number 1"),
    ('Shap "x"', 'main.lxs:1:1: error: unknown statement "Shap" (did you mean "Shape"?)'),
    ('MotionBegin', 'main.lxs:1:1: error: unknown statement "MotionBegin"'),
    ('"x"', 'main.lxs:1:1: error: syntax error: expected a statement, found string "x"'),
    ('Shape "x" "float a" [1e999]', 'main.lxs:1:11: error: parameter "float a": number out of range (not finite)'),
])
def test_syntax_errors(text, message):
    _, d = parse(text)
    assert messages(d)[0] == message


def test_all_errors_of_a_file_are_reported():
    _, d = parse('Shap "x"\nTranslate 1\nWorldBegin\nFoo\nWorldEnd')
    assert [(e.loc.line, e.loc.col) for e in d.errors] == [(1, 1), (3, 1), (4, 1)]


def test_duplicate_parameter_replaces_with_a_warning():
    calls, d = parse('Shape "x" "float r" [1] "float r" [2] "integer r" [3]')
    params = calls[0][2][1]
    assert params.find_float("r") == 2.0 and params.find_int("r") == 3
    assert "given twice" in messages(d)[0]


# -- Include -------------------------------------------------------------------------
def test_include_splices_tokens_mid_statement(tmp_path):
    (tmp_path / "f.lxs").write_text('"float q" 3')
    calls, d = parse('Shape "x" "float r" [1 2] Include "f.lxs" "float s" 4', base_dir=str(tmp_path))
    params = calls[0][2][1]
    assert not d.items
    assert {p.name for p in params} == {"r", "q", "s"}


def test_nested_includes_resolve_against_the_main_folder(tmp_path):
    proj = tmp_path / "proj"
    (proj / "sub" / "deeper").mkdir(parents=True)
    (proj / "sub" / "a.lxs").write_text('Include "sub/deeper/b.lxs"')  # relative to the MAIN folder
    (proj / "sub" / "deeper" / "b.lxs").write_text('Include "../c.lxs"\nTranslate 1 2 3')
    (tmp_path / "c.lxs").write_text("\n  Foo")  # ../ of the main folder, not of b.lxs's
    calls, d = parse('Include "sub/a.lxs"', path=str(proj / "main.lxs"), base_dir=str(proj))
    assert [c[0] for c in calls] == ["Translate"]
    assert calls[0][1].path == str(proj / "sub" / "deeper" / "b.lxs")
    # errors in an included file name that file, as the user would open it
    assert messages(d) == [f'{tmp_path / "c.lxs"}:2:3: error: unknown statement "Foo"']


def test_include_name_in_a_legacy_encoding_opens_the_file_of_those_bytes(tmp_path):
    # a cp1252 export: the name's bytes are not UTF-8; the file of exactly those bytes is opened
    (tmp_path / os.fsdecode(b"f\xfcr.lxs")).write_text("Translate 1 2 3")
    calls, d = parse(b'Include "f\xfcr.lxs"', base_dir=str(tmp_path))
    assert not d.items and [c[0] for c in calls] == ["Translate"]


def test_missing_include_is_an_error_naming_the_file(tmp_path):
    _, d = parse('Include "nope.lxo"\nWorldBegin', base_dir=str(tmp_path))
    assert messages(d) == [f'main.lxs:1:9: error: cannot open included file "nope.lxo" '
                           f'({tmp_path / "nope.lxo"}): No such file or directory']


def test_include_cycle_is_an_error_not_a_hang(tmp_path):
    (tmp_path / "a.lxs").write_text('Include "b.lxs"')
    (tmp_path / "b.lxs").write_text('Include "a.lxs"')
    _, d = parse('Include "a.lxs"', path=str(tmp_path / "main.lxs"), base_dir=str(tmp_path))
    assert len(d.errors) == 1 and "include cycle" in d.errors[0].message
    assert "a.lxs -> b.lxs -> a.lxs" in d.errors[0].message


def test_include_nesting_limit(tmp_path):
    for i in range(40):
        (tmp_path / f"{i}.lxs").write_text(f'Include "{i + 1}.lxs"')
    (tmp_path / "40.lxs").write_text("Identity")
    calls, d = parse('Include "0.lxs"', base_dir=str(tmp_path))
    assert len(d.errors) == 1 and "more than 32 nested includes" in d.errors[0].message
    assert calls == []


def test_include_without_a_name():
    _, d = parse("Include 3")
    assert messages(d)[0] == "main.lxs:1:1: error: Include expects a quoted file name"


def test_numbers_match_between_fast_and_exact_paths():
    calls, _ = parse('Shape "x" "float a" [1 2.5 -3e-2] "float b" [1 2.5 -3e-2 # c\n]')
    params = calls[0][2][1]
    assert np.array_equal(params.find_floats("a"), params.find_floats("b"))


def test_include_next_to_the_including_file_gets_a_hint(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "a.lxs").write_text('Include "b.lxs"')
    (tmp_path / "sub" / "b.lxs").write_text("Identity")
    _, d = parse('Include "sub/a.lxs"', path=str(tmp_path / "main.lxs"), base_dir=str(tmp_path))
    (err,) = d.errors
    assert 'cannot open included file "b.lxs"' in err.message
    assert "resolves every Include against the main scene's folder" in err.message


def test_include_with_windows_separators(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "a.lxs").write_text("Identity")
    calls, d = parse('Include "sub\\a.lxs"', path=str(tmp_path / "main.lxs"), base_dir=str(tmp_path))
    assert not d.items and [c[0] for c in calls] == ["Identity"]


def test_each_misspelt_statement_is_reported_and_errors_are_capped():
    _, d = parse('Atributebegin\nShape "sphere"\nAtributeEnd "x" 1 [2]\nShape "y"')
    assert [str(e) for e in d.errors] == ['main.lxs:1:1: error: unknown statement "Atributebegin" (did you mean "AttributeBegin"?)',
                                          'main.lxs:3:1: error: unknown statement "AtributeEnd" '
                                          '(did you mean "AttributeEnd"?)']
    _, d = parse("Foo\n" * 500)
    assert len(d.errors) == 100 and d.items[-1].severity == "note"
