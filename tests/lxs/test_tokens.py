"""The tokenizer alone: kinds, values and locations of LuxRender 0.8's tokens."""

import numpy as np
import pytest

from luxwarp.lxs.errors import Diagnostics
from luxwarp.lxs.tokens import ARRAY, EOF, IDENT, LBRACKET, NUMBER, RBRACKET, STRING, tokenize


def toks(data, diagnostics=None):
    d = diagnostics if diagnostics is not None else Diagnostics()
    if isinstance(data, str):
        data = data.encode()
    return [t for t in tokenize(data, "f.lxs", d) if t.kind is not EOF]


def values(data):
    return [(t.kind, t.value) for t in toks(data)]


@pytest.mark.parametrize("text,number", [
    ("7.06e-008", 7.06e-8), (".5", 0.5), ("-0", -0.0), ("+3", 3.0), ("1.", 1.0),
    ("-.5e+2", -50.0), ("1e5", 1e5), ("42", 42.0),
])
def test_numbers(text, number):
    (tok,) = toks(text)
    assert tok.kind is NUMBER and tok.value == number
    assert np.signbit(tok.value) == np.signbit(number)


def test_number_followed_by_letters_is_two_tokens():
    assert values("1e5e5") == [(NUMBER, 1e5), (IDENT, "e5")]
    assert values("1..2") == [(NUMBER, 1.0), (NUMBER, 0.2)]


def test_comments_anywhere_and_identifiers():
    assert values('Shape # a comment "x" [1]\n"sphere" #end') == [(IDENT, "Shape"), (STRING, "sphere")]
    assert values("Shapes _a1") == [(IDENT, "Shapes"), (IDENT, "_a1")]


def test_string_escapes_are_luxrender_08s():
    # \ddd is decimal mod 256 (\101 is 'e'), \x is x, backslash-newline continues the line
    (tok,) = toks(r'"a\n\t\"q\\\101\x' + '\\\n' + 'z"')
    assert tok.value == 'a\n\t"q\\ex' + "z"
    assert toks('""')[0].value == ""


def test_raw_newline_in_string_is_dropped_with_a_warning():
    d = Diagnostics()
    tok, after = toks('"ab\ncd" X', d)
    assert tok.value == "abcd"
    assert after.loc.line == 2 and after.loc.col == 5
    assert "newline inside a string" in d.warnings[0].message


def test_unterminated_string_is_an_error():
    d = Diagnostics()
    toks('Shape "abc', d)
    assert str(d.errors[0]) == "f.lxs:1:7: error: unterminated string"


def test_illegal_characters_are_warned_and_skipped():
    d = Diagnostics()
    assert values("[1,2]") == [(LBRACKET, None), (NUMBER, 1.0), (NUMBER, 2.0), (RBRACKET, None)]
    toks("[1,2]", d)
    assert str(d.warnings[0]) == "f.lxs:1:3: warning: illegal character ',' skipped"


def test_illegal_character_reports_are_capped():
    d = Diagnostics()
    toks(b"\x01" * 500, d)
    assert len(d.warnings) == 21


def test_locations_with_crlf_mixed_endings_and_no_final_newline():
    ts = toks('A\r\n  B\rC\n\n   "x"')
    assert [(t.loc.line, t.loc.col) for t in ts] == [(1, 1), (2, 3), (2, 5), (4, 4)]


def test_fast_numeric_array_matches_the_exact_path():
    text = "[1 2.5\n-3e-2 .5 +4 -0\r\n7.06e-008]"
    (tok,) = toks(text)
    assert tok.kind is ARRAY
    assert tok.value.tolist() == [1, 2.5, -0.03, 0.5, 4, -0.0, 7.06e-8]
    assert toks(text + " X")[1].loc.line == 3  # newlines inside the array are counted


def test_integer_array_fast_path():
    (tok,) = toks("[0 1 2 3 4 5]")
    assert tok.kind is ARRAY and tok.value.dtype == np.float64 and tok.value.tolist() == [0, 1, 2, 3, 4, 5]


@pytest.mark.parametrize("text", ["[1 # two\n 2]", '[1 "a"]', "[1-2]", "[ ]", "[1 e 2]"])
def test_unusual_arrays_take_the_exact_path(text):
    kinds = [t.kind for t in toks(text)]
    assert ARRAY not in kinds and kinds[0] is LBRACKET


def test_one_line_of_a_million_numbers():
    numbers = np.arange(1_000_000) % 977
    text = "[" + " ".join(map(str, numbers)) + "] Shape"
    ts = toks(text)
    assert ts[0].kind is ARRAY and np.array_equal(ts[0].value, numbers)
    assert ts[1].loc.line == 1 and ts[1].loc.col == len(text) - 4


def test_non_utf8_strings_are_read_as_latin1():
    (tok,) = toks(b'"caf\xe9"')
    assert tok.value == "caf\u00e9"


def test_array_token_is_located_at_its_bracket():
    ts = toks('"point P"\n  [0 0 0\n 1 1 1] X')
    assert (ts[1].loc.line, ts[1].loc.col) == (2, 3) and (ts[2].loc.line, ts[2].loc.col) == (3, 9)


@pytest.mark.parametrize("fmt", ["%f", "%.3f", "%.1f", "%.12f", "%g", "%.17g", "%d"])
def test_fast_paths_equal_strtod_bit_for_bit(fmt):
    rng = np.random.default_rng(7)
    x = rng.standard_normal(5000) * 10.0 ** rng.integers(-4, 7, 5000)
    x[:10] = [0.0, -0.0, -1e-9, 1e-9, 0.5, -0.5, 1.0, -1.0, 123456.0, -2.0]
    text = (" \n\t".join(fmt % v for v in x)).encode()
    (tok,) = toks(b"[" + text + b"]")
    want = np.array([float(w) for w in text.split()])
    assert tok.kind is ARRAY and np.array_equal(tok.value, want)
    assert np.array_equal(np.signbit(tok.value), np.signbit(want))


@pytest.mark.parametrize("text", ["1.50 2.5", "-0.000 0.000 -0.000", "1. 2.", "7 .5 -.25", "+1.5 -2.5"])
def test_mixed_decimal_counts(text):
    (tok,) = toks("[" + text + "]")
    want = [float(w) for w in text.split()]
    assert tok.kind is ARRAY and np.array_equal(tok.value, want)
    assert np.array_equal(np.signbit(tok.value), np.signbit(want))


@pytest.mark.parametrize("text", ["1.5 2.5.", "1.5.5 2", "1.5-2.5", "1.5 - 2"])
def test_malformed_numbers_take_the_exact_path(text):
    kinds = [t.kind for t in toks("[" + text + "]")]
    assert kinds[0] is LBRACKET and ARRAY not in kinds


def test_byte_order_mark_is_skipped_with_one_warning():
    d = Diagnostics()
    ts = toks(b"\xef\xbb\xbfWorldBegin", d)
    assert [(t.kind, t.value, t.loc.col) for t in ts] == [(IDENT, "WorldBegin", 1)]
    assert [w.message for w in d.warnings] == ["UTF-8 byte-order mark skipped"]


@pytest.mark.parametrize("span", [b"+3 -0 007", b"-", b"1 - 2", b"1 +", b"- 1", b"99999999999999999999"])
def test_integer_fast_path_keeps_signs_and_big_numbers(span):
    # NumPy's integer reader reads a lone sign as 0 and drops -0's sign: those spans must not use it
    from luxwarp.lxs.tokens import fast_numbers

    exact = [t.value for t in toks(b"X " + span) if t.kind is NUMBER]
    fast = fast_numbers(span)
    assert fast is None or (fast.tolist() == exact and np.signbit(fast).tolist() == np.signbit(exact).tolist())
    (array_or_bracket, *_) = toks(b"[" + span + b"]")
    if array_or_bracket.kind is ARRAY:
        assert array_or_bracket.value.tolist() == exact


@pytest.mark.parametrize("pad", [0, 200], ids=["short span", "long span"])  # float() / NumPy readers
def test_fast_path_equals_the_exact_path_on_random_number_soup(pad):
    from hypothesis import given, settings, strategies as st

    from luxwarp.lxs.tokens import SMALL_SPAN, fast_numbers

    assert pad == 0 or pad > SMALL_SPAN

    @settings(max_examples=300, deadline=None, derandomize=True)
    @given(st.text(alphabet="0123456789-+.eE \n", max_size=24))
    def check(text):
        span = text.encode() + b" 1.5" * (pad // 4)
        fast = fast_numbers(span)
        if fast is not None:
            exact = [t.value for t in toks(b"X " + span, Diagnostics()) if t.kind is NUMBER]
            assert fast.tolist() == exact and np.signbit(fast).tolist() == np.signbit(exact).tolist(), span

    check()
