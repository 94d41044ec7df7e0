"""Tokenizer for .lxs scene text: bytes in, `Token`s (kind, value, FileLoc) out.

Follows LuxRender 0.8's lexer (`core/luxlex.l`): `#` comments, strings with
its escapes (`\\ddd` is *decimal*), numbers with optional sign/exponent,
brackets, keywords; any other character is warned about and skipped.
Bracketed runs of plain numbers (the bulk of an exported mesh) are found
with one `find("]")` and converted in one NumPy call into an ARRAY token;
anything unusual in the span falls back to the exact per-token path.
Include splicing is done one level up, in `luxwarp.lxs.parser.Lexer`.
"""

from __future__ import annotations

import re
from typing import NamedTuple

import numpy as np

from .errors import Diagnostics, FileLoc

# token kinds
STRING, NUMBER, LBRACKET, RBRACKET, IDENT, ARRAY, EOF = (
    "string", "number", "[", "]", "identifier", "array", "end of file")

MAX_STRING = 1023  # LuxRender 0.8's lexer buffer
SMALL_SPAN = 160  # bracket contents shorter than this are read number by number (fast_numbers)
MAX_ILLEGAL_REPORTS = 20  # per file; binary garbage would otherwise flood the output


class Token(NamedTuple):
    kind: str
    value: object  # str, float, np.ndarray (ARRAY) or None
    path: str
    line: int
    col: int
    raw: bytes = b""  # STRING: the bytes between the quotes, unescaped (Include names)

    @property
    def loc(self) -> FileLoc:  # made on demand: most tokens never need one
        return FileLoc(self.path, self.line, self.col)


_SKIP = re.compile(rb"(?:[ \t\r\f\v]+|#[^\n]*|\n)*")
_NUMBER = re.compile(rb"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_IDENT = re.compile(rb"[A-Za-z_][A-Za-z0-9_]*")
_STRING = re.compile(rb'"((?:[^"\\]|\\.)*)"', re.DOTALL)
_ESCAPE = re.compile(rb"\\([0-9]{3}|.)|\n", re.DOTALL)
_ESCAPES = {b"n": b"\n", b"t": b"\t", b"r": b"\r", b"b": b"\b", b"f": b"\f",
            b"\n": b""}  # backslash-newline: line continuation
_NUM_CHARS = b"0123456789eE+-. \t\r\n"
_FLOAT_MARKS = (b".", b"e", b"E")
_START = {}
for _c in b"0123456789+-.":
    _START[_c] = NUMBER
for _c in b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz_":
    _START[_c] = IDENT
_START[ord('"')] = STRING
_START[ord("[")] = LBRACKET
_START[ord("]")] = RBRACKET


def decode(raw: bytes) -> str:
    """Scene text is ASCII in practice; accept UTF-8, else read bytes as latin-1."""
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


def fast_numbers(span: bytes):
    """The numbers of a bracket's contents, or None unless it holds nothing
    but plain numbers and whitespace that NumPy reads exactly as the lexer would."""
    if not span or span.isspace() or span.translate(None, _NUM_CHARS):
        return None
    if len(span) < SMALL_SPAN:
        # a colour or a transform: per-number float() beats NumPy's setup. For tokens made
        # only of these characters, float() accepts exactly the lexer's number syntax and
        # rounds as strtod does ("1-2", "1e", "-" raise: the exact path decides those)
        try:
            return np.array([float(t) for t in span.split()])
        except ValueError:
            return None
    try:
        if not any(m in span for m in _FLOAT_MARKS) and b"-" not in span and b"+" not in span:
            # unsigned integer runs (mesh indices) parse ~8x faster than floats (NumPy's integer
            # reader takes a lone sign for 0 and drops the sign of -0: signed runs go the float way)
            ints = np.fromstring(span, dtype=np.int64, sep=" ")
            if not len(ints) or ints.max() < 2 ** 53:  # (it saturates at 2^63)
                return ints.astype(np.float64)
            return np.fromstring(span, dtype=np.float64, sep=" ")
        if b"e" not in span and b"E" not in span:
            values = _fixed_point(span)
            if values is not None:
                return values
        return np.fromstring(span, dtype=np.float64, sep=" ")
    except ValueError:  # e.g. "1-2" or a lone "-": let the exact path decide
        return None


_WS = np.zeros(256, dtype=bool)
_WS[[32, 9, 10, 13]] = True


def _negative_zeros(arr, dots, values, which) -> None:
    """Give "-0.000" its sign back (integers have no negative zero): walk left from
    each zero's dot over its '0's to see whether a '-' starts it."""
    depth = 1
    while len(dots):
        pos = dots - depth
        ok = pos >= 0
        dots, which, pos = dots[ok], which[ok], pos[ok]
        c = arr[pos]
        values[which[c == 45]] = -0.0
        keep = c == 48
        dots, which = dots[keep], which[keep]
        depth += 1


def _fixed_point(span: bytes):
    """Numbers that all have the same count k of decimals ("%f" exports): read them
    as integers without their dots, then divide by 10^k -- exact (one correctly
    rounded division of integers below 2^53), and ~3x faster than float parsing.
    None when the span is not of that form."""
    first = span.find(b".")
    k = 0
    while first + 1 + k < len(span) and 48 <= span[first + 1 + k] <= 57:
        k += 1
    if not 1 <= k <= 15:
        return None
    arr = np.frombuffer(span + b" ", dtype=np.uint8)
    dots = np.flatnonzero(arr == 46)
    ints = np.fromstring(span.replace(b".", b""), dtype=np.int64, sep=" ")
    if len(ints) != len(dots) or (len(ints) and max(ints.max(), -ints.min()) >= 2 ** 53):
        return None  # some number has no dot (or two), or too many digits to be exact
    # every token holds exactly one dot, k characters before its end (they are digits:
    # the integer parse above rejected anything else inside a token)
    ws = _WS[arr]
    ends = np.flatnonzero(~ws[:-1] & ws[1:])  # last character of each token
    if len(ends) != len(dots) or not ((ends - dots) == k).all() or not (dots[1:] > ends[:-1]).all():
        return None
    values = ints / float(10 ** k)
    _negative_zeros(arr, dots[ints == 0], values, np.flatnonzero(ints == 0))
    return values


def tokenize(data: bytes, path: str, diagnostics: Diagnostics):
    """Yield the tokens of one file's bytes, ending with an EOF token."""
    pos, n = 0, len(data)
    line, line_start = 1, 0
    if data.startswith(b"\xef\xbb\xbf"):  # LuxRender warns about each byte as an illegal character
        diagnostics.warning(FileLoc(path, 1, 1), "UTF-8 byte-order mark skipped")
        pos = line_start = 3
    illegal = 0
    skip, start_of = _SKIP.match, _START.get
    while True:
        m = skip(data, pos)
        end = m.end()
        if end != pos:
            nl = data.count(b"\n", pos, end)
            if nl:
                line += nl
                line_start = data.rfind(b"\n", pos, end) + 1
            pos = end
        if pos >= n:
            yield Token(EOF, None, path, line, pos - line_start + 1)
            return
        col = pos - line_start + 1
        kind = start_of(data[pos])
        if kind is NUMBER:
            m = _NUMBER.match(data, pos)
            if m is not None:
                pos = m.end()
                yield Token(NUMBER, float(m.group()), path, line, col)
                continue
            kind = None  # a lone sign or dot
        elif kind is IDENT:
            m = _IDENT.match(data, pos)
            pos = m.end()
            yield Token(IDENT, m.group().decode("ascii"), path, line, col)
            continue
        elif kind is LBRACKET:
            close = data.find(b"]", pos + 1)
            values = fast_numbers(data[pos + 1:close]) if close > 0 else None
            if values is not None:
                token = Token(ARRAY, values, path, line, col)
                nl = data.count(b"\n", pos, close)
                if nl:
                    line += nl
                    line_start = data.rfind(b"\n", pos, close) + 1
                pos = close + 1
                yield token
                continue
            pos += 1
            yield Token(LBRACKET, None, path, line, col)
            continue
        elif kind is RBRACKET:
            pos += 1
            yield Token(RBRACKET, None, path, line, col)
            continue
        elif kind is STRING:
            m = _STRING.match(data, pos)
            if m is None:
                diagnostics.error(FileLoc(path, line, col), "unterminated string")
                pos = n
                continue
            raw, line0 = m.group(1), line
            if b"\\" in raw or b"\n" in raw or len(raw) > MAX_STRING:
                value = _unescape(raw, FileLoc(path, line, col), diagnostics)
            else:
                value = decode(raw)
            nl = raw.count(b"\n")
            if nl:
                line += nl
                line_start = data.rfind(b"\n", pos, m.end()) + 1
            pos = m.end()
            yield Token(STRING, value, path, line0, col, raw)
            continue
        # anything else: LuxRender logs "Illegal character" and skips it
        illegal += 1
        if illegal <= MAX_ILLEGAL_REPORTS:
            ch = data[pos:pos + 1]
            shown = ch.decode("ascii") if 32 < data[pos] < 127 else f"\\x{data[pos]:02x}"
            loc = FileLoc(path, line, col)
            diagnostics.warning(loc, f"illegal character '{shown}' skipped")
            if illegal == MAX_ILLEGAL_REPORTS:
                diagnostics.warning(loc, "further illegal characters in this file are not reported")
        pos += 1


def _unescape(raw: bytes, loc: FileLoc, diagnostics: Diagnostics) -> str:
    if b"\\" in raw or b"\n" in raw:
        def replace(m):
            esc = m.group(1)
            if esc is None:  # a raw newline inside a string
                diagnostics.warning(loc, "unterminated string: newline inside a string is dropped")
                return b""
            if len(esc) == 3:  # \ddd: decimal, mod 256 (0.8 quirk)
                return bytes([int(esc) % 256])
            return _ESCAPES.get(esc, esc)

        raw = _ESCAPE.sub(replace, raw)
    if len(raw) > MAX_STRING:
        diagnostics.warning(loc, f"string of {len(raw)} characters (LuxRender 0.8 truncates "
                                 f"strings to {MAX_STRING})")
    return decode(raw)
