"""The public loading API: scene file or text -> checked `SceneDescription`.

`load_all` returns one description per WorldBegin/WorldEnd block; `load_file`
and `load_string` the first. All three tokenize, parse, build and validate,
collect every diagnostic and raise `SceneError` (with all of them) when any
error was found; warnings stay in the `Diagnostics` passed in.
"""

from __future__ import annotations

import os

from ..lxs.errors import Diagnostics, FileLoc, SceneError
from ..lxs.parser import Lexer, Parser, read_source
from .builder import Builder


def load_all(path, diagnostics: Diagnostics | None = None) -> list:
    """Every World block of the scene file at `path`."""
    diagnostics = diagnostics if diagnostics is not None else Diagnostics()
    path = os.fspath(path)
    try:
        if os.path.isdir(path):
            raise IsADirectoryError(21, "is a directory")
        data = read_source(path)
    except OSError as exc:
        diagnostics.error(FileLoc(path), f"cannot read scene file: {exc.strerror or exc}")
        raise SceneError(diagnostics.items) from None
    return _load(data, path, os.path.dirname(os.path.abspath(path)), diagnostics)


def load_string_all(text, path: str = "<string>", diagnostics: Diagnostics | None = None) -> list:
    """Every World block of scene text (str or bytes); includes resolve against
    the folder of `path` (the current folder for "<string>")."""
    diagnostics = diagnostics if diagnostics is not None else Diagnostics()
    data = text.encode("utf-8") if isinstance(text, str) else bytes(text)
    base = os.getcwd() if path.startswith("<") else os.path.dirname(os.path.abspath(path))
    return _load(data, path, base, diagnostics)


def load_file(path, diagnostics: Diagnostics | None = None):
    """The (first) World block of the scene file at `path`."""
    return _first(load_all(path, diagnostics), diagnostics)


def load_string(text, path: str = "<string>", diagnostics: Diagnostics | None = None):
    return _first(load_string_all(text, path, diagnostics), diagnostics)


def _first(worlds, diagnostics):
    return worlds[0]


def _load(data: bytes, path: str, base_dir: str, diagnostics: Diagnostics) -> list:
    from .validate import validate_description

    lexer = Lexer(data, path, diagnostics, base_dir)
    builder = Builder(path, diagnostics)
    parser = Parser(lexer, builder, diagnostics)
    parser.parse()
    if diagnostics.too_many():  # parsing stopped early: block-structure errors would be noise
        diagnostics.raise_if_errors()
    worlds = builder.finish(parser.tok.loc)
    for desc in worlds:
        validate_description(desc, diagnostics)
    diagnostics.raise_if_errors()
    return worlds
