"""Source locations and diagnostics shared by every front-end layer.

The library never prints and never exits: it records `Diagnostic`s in a
`Diagnostics` collector and, when errors were found, raises `SceneError`
carrying all of them. `luxwarp.__main__` prints them compiler-style
(`file:line:col: error: message`) and picks the exit status.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field


@dataclass(frozen=True)
class FileLoc:
    """A position in a scene file: 1-based line and column."""

    path: str
    line: int = 0
    col: int = 0

    def __str__(self) -> str:
        if self.line <= 0:
            return self.path
        return f"{self.path}:{self.line}:{self.col}"


@dataclass(frozen=True)
class Diagnostic:
    severity: str  # "error" | "warning" | "note"
    loc: FileLoc | None
    message: str

    def __str__(self) -> str:
        where = f"{self.loc}: " if self.loc is not None else ""
        return f"{where}{self.severity}: {self.message}"


class SceneError(Exception):
    """Raised once at the end of loading when any error was recorded."""

    def __init__(self, diagnostics: list[Diagnostic]):
        self.diagnostics = list(diagnostics)
        errors = [d for d in self.diagnostics if d.severity == "error"]
        super().__init__("\n".join(str(d) for d in errors) or "scene error")


@dataclass
class Diagnostics:
    """Collects errors and warnings; loading continues after an error so that
    all of a file's errors are reported, up to `max_errors`."""

    max_errors: int = 100
    items: list[Diagnostic] = field(default_factory=list)
    _seen_once: set = field(default_factory=set)
    # Called with each diagnostic as it is recorded (the CLI prints render-time
    # warnings as they happen rather than after a long render); None: collect only.
    listener: object = None

    def add(self, diagnostic: Diagnostic) -> None:
        self.items.append(diagnostic)
        if self.listener is not None:
            self.listener(diagnostic)

    def error(self, loc: FileLoc | None, message: str) -> None:
        self.add(Diagnostic("error", loc, message))

    def warning(self, loc: FileLoc | None, message: str) -> None:
        self.add(Diagnostic("warning", loc, message))

    def warn_once(self, key, loc: FileLoc | None, message: str) -> None:
        """A warning issued at most once per `key` (e.g. one per substituted type)."""
        if key not in self._seen_once:
            self._seen_once.add(key)
            self.warning(loc, message)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == "error"]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == "warning"]

    def too_many(self) -> bool:
        return len(self.errors) >= self.max_errors

    def raise_if_errors(self) -> None:
        if self.errors:
            raise SceneError(self.items)


def did_you_mean(name: str, candidates) -> str:
    """' (did you mean "x"?)' for the closest candidate, or ''."""
    close = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    if not close:
        lowered = {c.lower(): c for c in candidates}
        if name.lower() in lowered:
            close = [lowered[name.lower()]]
    return f' (did you mean "{close[0]}"?)' if close else ""
