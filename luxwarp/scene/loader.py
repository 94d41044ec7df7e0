"""The public loading API: scene file or text -> checked `SceneDescription`.

`load_all` returns one description per WorldBegin/WorldEnd block; `load_file`
and `load_string` the first. All three tokenize, parse, build and validate,
collect every diagnostic and raise `SceneError` (with all of them) when any
error was found; warnings stay in the `Diagnostics` passed in.
"""

from __future__ import annotations

import gc
import os

from ..lxs.errors import Diagnostic, Diagnostics, FileLoc, SceneError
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
    # parsing allocates millions of small, acyclic objects: the cyclic collector's passes
    # over the growing description cost ~30% of the time and free nothing
    collecting = gc.isenabled()
    gc.disable()
    try:
        parser.parse()
    finally:
        if collecting:
            gc.enable()
    worlds = []
    if not diagnostics.too_many():  # else parsing stopped early: block errors would be noise
        worlds = builder.finish(parser.tok.loc)
        for desc in worlds:
            validate_description(desc, diagnostics)
    if diagnostics.errors:
        _note_includes(diagnostics, lexer.included_from)
    diagnostics.raise_if_errors()
    return worlds


def _note_includes(diagnostics: Diagnostics, included_from: dict) -> None:
    """After the first error in each included file, a note saying where it was included
    (and from where that file was, up to the main file)."""
    out, noted = [], set()
    for d in diagnostics.items:
        out.append(d)
        path = d.loc.path if d.severity == "error" and d.loc is not None else None
        while path in included_from and path not in noted:
            noted.add(path)
            where = included_from[path]
            out.append(Diagnostic("note", where, f'"{path}" is included here'))
            path = where.path
    diagnostics.items[:] = out
