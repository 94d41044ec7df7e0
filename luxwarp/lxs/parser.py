"""Parser: .lxs tokens -> one call on a builder per statement.

`Lexer` splices `Include`d files into the token stream (as LuxRender 0.8's
lexer does, so an Include may sit anywhere, even inside a statement),
resolving names against the main scene's folder. `Parser` reads each
statement's arguments by the signature in `STATEMENTS` and calls
`builder.<Statement>(loc, *args)`. Syntax errors are recorded
(`file:line:col: error: ...`) and parsing resumes at the next statement.
"""

from __future__ import annotations

import os

import numpy as np

from .errors import Diagnostic, Diagnostics, FileLoc, did_you_mean
from .params import Param, ParamSet, TYPE_WORDS, NUMERIC_TYPES
from .tokens import ARRAY, EOF, IDENT, LBRACKET, NUMBER, RBRACKET, STRING, Token, decode, tokenize

MAX_INCLUDE_DEPTH = 32

# Statement -> argument signature: S string, N bare number, A bracketed 16 numbers,
# P parameter list. (Which block a statement belongs to is the builder's business.)
STATEMENTS = {
    **{name: "SP" for name in (
        "Accelerator", "Camera", "Film", "PixelFilter", "Renderer", "Sampler",
        "SurfaceIntegrator", "VolumeIntegrator", "AreaLightSource", "LightSource",
        "LightGroup", "Material", "MakeNamedMaterial", "Shape", "PortalShape", "Volume")},
    "Texture": "SSSP",
    "MakeNamedVolume": "SSP",
    **{name: "S" for name in (
        "NamedMaterial", "ObjectBegin", "ObjectInstance", "PortalInstance", "Exterior",
        "Interior", "CoordinateSystem", "CoordSysTransform", "SearchPath")},
    "MotionInstance": "SNNS",
    "LookAt": "N" * 9,
    "Rotate": "NNNN",
    "Scale": "NNN",
    "Translate": "NNN",
    "Transform": "A",
    "ConcatTransform": "A",
    **{name: "" for name in (
        "Identity", "TransformBegin", "TransformEnd", "AttributeBegin", "AttributeEnd",
        "ReverseOrientation", "ObjectEnd", "WorldBegin", "WorldEnd")},
}
_ARG_NAMES = {"S": "a quoted string", "N": "a number", "A": "a bracketed array of 16 numbers"}


class SyntaxErr(Exception):
    """Internal: abandons the statement being read (already reported)."""


def read_source(path: str) -> bytes:
    """The bytes of a scene file; OSError (with a readable strerror) when it cannot be read."""
    with open(path, "rb") as f:
        return f.read()


class Lexer:
    """Token stream over the main file with Includes spliced in."""

    def __init__(self, data: bytes, path: str, diagnostics: Diagnostics, base_dir: str):
        self.diagnostics = diagnostics
        self.main_dir = "" if path.startswith("<") else os.path.dirname(path)
        self.base_dir = base_dir
        self.stack = []  # [(token iterator, resolved path for cycle checks, include loc)]
        self._push(data, path, os.path.abspath(path) if not path.startswith("<") else path, None)
        self.files = [path]  # every file read, in order
        self.included_from = {}  # shown path of an included file -> FileLoc of its (first) Include

    def _push(self, data, path, key, loc):
        self.stack.append((tokenize(data, path, self.diagnostics), key, loc))

    def next(self) -> Token:
        while True:
            tokens = self.stack[-1][0]
            tok = next(tokens)
            if tok.kind is EOF:
                if len(self.stack) == 1:
                    return tok
                self.stack.pop()
                continue
            if tok.kind is IDENT and tok.value == "Include":
                self._include(tok, tokens)
                continue
            return tok

    def _include(self, tok: Token, tokens) -> None:
        name_tok = next(tokens)
        if name_tok.kind is not STRING:
            self.diagnostics.error(tok.loc, "Include expects a quoted file name")
            if name_tok.kind is EOF:  # keep the EOF for the parser
                self.stack[-1] = (iter([name_tok]), self.stack[-1][1], self.stack[-1][2])
            return
        name = decode(name_tok.raw)  # the raw characters: no escapes in Include names
        if len(self.stack) > MAX_INCLUDE_DEPTH:
            self.diagnostics.error(name_tok.loc, f'Include "{name}": more than '
                                                 f"{MAX_INCLUDE_DEPTH} nested includes")
            return
        # LuxRender opens includes relative to the CWD, which luxconsole sets to the
        # main scene's folder: nested includes resolve against that folder too.
        fs_name = os.fsdecode(name_tok.raw)  # the file system gets the exact bytes (not latin-1 text)
        path = fs_name if os.path.isabs(fs_name) else os.path.join(self.base_dir, fs_name)
        key = os.path.realpath(path)
        chain = [entry[1] for entry in self.stack]
        if key in chain:
            cycle = " -> ".join(os.path.basename(p) for p in chain[chain.index(key):] + [key])
            self.diagnostics.error(name_tok.loc, f'include cycle: "{name}" is already being read ({cycle})')
            return
        try:
            data = read_source(path)
        except OSError as exc:
            if "\\" in name and not os.path.isabs(name):  # a Windows export: try "/" separators
                alt = os.path.join(self.base_dir, fs_name.replace("\\", "/"))
                if os.path.isfile(alt):
                    return self._open(alt, name, name_tok)
            self._missing(name, path, name_tok, exc)
            return
        self._open_data(data, path, key, name, name_tok)

    def _open(self, path, name, name_tok):
        try:
            data = read_source(path)
        except OSError as exc:
            self._missing(name, path, name_tok, exc)
            return
        self._open_data(data, path, os.path.realpath(path), name, name_tok)

    def _missing(self, name, path, name_tok, exc):
        reason = exc.strerror or str(exc)
        hint = ""
        including = self.stack[-1][1]
        beside = os.path.join(os.path.dirname(including), name) if not including.startswith("<") else None
        if beside and not os.path.isabs(name) and os.path.isfile(beside):
            hint = (" (it exists next to the including file, but LuxRender 0.8 resolves every Include "
                    "against the main scene's folder)")
        self.diagnostics.error(name_tok.loc, f'cannot open included file "{name}" ({path}): {reason}{hint}')

    def _open_data(self, data, path, key, name, name_tok):
        self.files.append(path)
        # locations name the file as the user would open it: relative to the main file's folder
        shown = name if os.path.isabs(name) else os.path.normpath(os.path.join(self.main_dir, name))
        self.included_from.setdefault(shown, name_tok.loc)
        self._push(data, shown, key, name_tok.loc)


class Parser:
    def __init__(self, lexer: Lexer, builder, diagnostics: Diagnostics):
        self.lexer = lexer
        self.builder = builder
        self.diagnostics = diagnostics
        self.tok = lexer.next()
        self.handlers = {name: getattr(builder, name) for name in STATEMENTS}

    def advance(self) -> Token:
        tok = self.tok
        self.tok = self.lexer.next()
        return tok

    def error(self, loc: FileLoc, message: str):
        self.diagnostics.error(loc, message)
        raise SyntaxErr

    # -- statements -----------------------------------------------------------
    def parse(self) -> None:
        while self.tok.kind is not EOF:
            if self.diagnostics.too_many():
                self.diagnostics.add(Diagnostic("note", self.tok.loc, "too many errors; "
                                                         "the rest of the scene is not read"))
                return
            tok = self.advance()
            try:
                self.statement(tok)
            except SyntaxErr:
                self.recover()

    def statement(self, tok: Token) -> None:
        if tok.kind is not IDENT:
            self.error(tok.loc, f"syntax error: expected a statement, found {describe(tok)}")
        signature = STATEMENTS.get(tok.value)
        if signature is None:
            self.error(tok.loc, f'unknown statement "{tok.value}"' + did_you_mean(tok.value, STATEMENTS))
        args = [self.argument(code, tok) for code in signature]
        self.handlers[tok.value](tok.loc, *args)

    def recover(self) -> None:
        """Skip to the next statement: a keyword, or a capitalised word (a misspelt
        statement gets its own error rather than vanishing into this one)."""
        while self.tok.kind is not EOF and not (self.tok.kind is IDENT and self.tok.value[0].isupper()):
            self.advance()

    def argument(self, code: str, stmt: Token):
        tok = self.tok
        if code == "P":
            return self.param_list()
        if code == "S" and tok.kind is STRING:
            return self.advance().value
        if code == "N" and tok.kind is NUMBER:
            if not np.isfinite(tok.value):
                self.error(tok.loc, f"{stmt.value}: number out of range (not finite)")
            return self.advance().value
        if code == "A" and tok.kind in (ARRAY, LBRACKET):
            values, strings, loc = self.bracketed()
            if strings or len(values) != 16:
                got = f"{len(values)} strings" if strings else f"{len(values)} numbers"
                self.error(loc, f"{stmt.value} expects 16 numbers, got {got}")
            values = np.asarray(values, dtype=np.float64)
            if not np.isfinite(values).all():
                self.error(loc, f"{stmt.value}: number out of range (not finite)")
            return values
        self.error(tok.loc, f"syntax error: {stmt.value} expects {_ARG_NAMES[code]}, found {describe(tok)}")

    def bracketed(self):
        """A bracketed array -> (numbers or strings, is_strings, loc of '[')."""
        tok = self.advance()
        if tok.kind is ARRAY:
            return tok.value, False, tok.loc
        numbers, strings = [], []
        while self.tok.kind in (NUMBER, STRING):
            item = self.advance()
            (numbers if item.kind is NUMBER else strings).append(item.value)
        if self.tok.kind is not RBRACKET:
            self.error(self.tok.loc, f"syntax error: expected ']' or a value, found {describe(self.tok)}")
        self.advance()
        if numbers and strings:
            self.error(tok.loc, "syntax error: array mixes numbers and strings")
        if not numbers and not strings:
            self.error(tok.loc, "syntax error: empty array []")
        if strings:
            return strings, True, tok.loc
        return np.asarray(numbers, dtype=np.float64), False, tok.loc

    def param_list(self) -> ParamSet:
        params = ParamSet()
        while self.tok.kind is STRING:
            decl = self.advance()
            tok = self.tok
            if tok.kind in (ARRAY, LBRACKET):
                values, is_strings, _ = self.bracketed()
                bracketed = True
            elif tok.kind is NUMBER:
                values, is_strings, bracketed = np.array([self.advance().value]), False, False
            elif tok.kind is STRING:
                values, is_strings, bracketed = [self.advance().value], True, False
            else:
                self.error(tok.loc, f'syntax error: parameter "{decl.value}" has no value '
                                    f"(found {describe(tok)})")
            param = make_param(decl.value, values, is_strings, bracketed, decl.loc, self.diagnostics)
            if param is not None:
                old = params.add(param)
                if old is not None:
                    self.diagnostics.warning(param.loc, f'parameter "{param.type} {param.name}" given '
                                                        f"twice; the earlier value ({old.loc}) is replaced")
        return params


def describe(tok: Token) -> str:
    if tok.kind is IDENT:
        return f'"{tok.value}"'
    if tok.kind is STRING:
        return f'string "{tok.value}"'
    if tok.kind is NUMBER:
        return f"number {tok.value:g}"
    if tok.kind is ARRAY:
        return "an array"
    return f"'{tok.kind}'" if tok.kind in (LBRACKET, RBRACKET) else tok.kind


def decode_declaration(decl: str):
    """'"type name"' -> (type word, name) by LuxRender's prefix matching, or (None, decl)."""
    text = decl.lstrip()
    for word in TYPE_WORDS:
        if text.startswith(word):
            return word, text[len(word):].lstrip()
    return None, text


def make_param(decl, values, is_strings, bracketed, loc, diagnostics) -> Param | None:
    """One parsed `"type name" value` -> Param, applying LuxRender 0.8's rules (core.md 1.5)."""
    type_word, name = decode_declaration(decl)
    if type_word is None:
        diagnostics.error(loc, f'unknown parameter type in "{decl}" (the types are '
                               f'{", ".join(TYPE_WORDS)})')
        return None
    if type_word in NUMERIC_TYPES:
        if not is_strings:
            return _numeric(type_word, name, values, bracketed, loc, diagnostics)
        if bracketed:
            diagnostics.error(loc, f'parameter "{type_word} {name}" expects numbers, got strings')
            return None
        # unbracketed single string: LuxRender 0.8 turns it into a texture reference
        diagnostics.warning(loc, f'"{type_word} {name}" given the unbracketed string "{values[0]}": '
                                 f'read as a texture reference (write "texture {name}" ["{values[0]}"])')
        return Param("texture", name, list(values), loc, bracketed)
    if not is_strings:
        diagnostics.error(loc, f'parameter "{type_word} {name}" expects strings, got numbers')
        return None
    if type_word == "texture" and len(values) != 1:
        diagnostics.error(loc, f'parameter "texture {name}" needs exactly one texture name, got {len(values)}')
        return None
    if type_word == "bool":
        return _bool(name, values, bracketed, loc, diagnostics)
    return Param(type_word, name, list(values), loc, bracketed)


def _numeric(type_word, name, values, bracketed, loc, diagnostics):
    values = np.asarray(values, dtype=np.float64)
    if not np.isfinite(values).all():
        diagnostics.error(loc, f'parameter "{type_word} {name}": number out of range (not finite)')
        return None
    return Param(type_word, name, values, loc, bracketed)


def _bool(name, values, bracketed, loc, diagnostics):
    first = values[0]
    if first not in ("true", "false"):
        diagnostics.warning(loc, f'"bool {name}": "{first}" is not "true" or "false"; read as false')
        first = "false"
    if not bracketed:
        # 0.8 would turn this into a texture reference and lose the value (core.md 9.1)
        diagnostics.warning(loc, f'"bool {name}" "{values[0]}" is unbracketed: LuxRender 0.8 ignores it, '
                                 f'luxwarp reads it as a bool (write ["{values[0]}"])')
    if len(values) > 1 and any(v != values[0] for v in values):
        diagnostics.warning(loc, f'"bool {name}": LuxRender 0.8 gives every element of a bool array '
                                 f'the first value ("{values[0]}")')
    return Param("bool", name, [first] * len(values), loc, True)
