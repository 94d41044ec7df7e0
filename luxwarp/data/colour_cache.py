"""Tables computed by colour-science, kept in the user's cache directory.

Importing colour-science costs 1-2 s per process (its package __init__ loads
matplotlib through colour.plotting), so each table it computes for us (CIE
CMFs, colour-space matrices) is computed once and stored as .npy, keyed by
name and colour-science version. Nothing here is committed or shipped.
"""

from __future__ import annotations

import os
import tempfile

import numpy as np


def cache_dir() -> str:
    """$LUXWARP_CACHE_DIR, else $XDG_CACHE_HOME/luxwarp, else ~/.cache/luxwarp."""
    return os.environ.get("LUXWARP_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "luxwarp")


def colour_version() -> str | None:
    from importlib import metadata

    try:
        return metadata.version("colour-science")
    except metadata.PackageNotFoundError:
        return None


def cache_path(name: str) -> str | None:
    """Where table `name` lives; None without colour-science's version (never cached)."""
    version = colour_version()
    return None if version is None else os.path.join(cache_dir(), f"{name}_colour-{version}.npy")


def cached_table(name: str, shape: tuple, compute) -> np.ndarray:
    """The float64 table `name` of `shape`: from the cache, else `compute()` (stored)."""
    path = cache_path(name)
    if path is not None:
        try:
            cached = np.load(path, allow_pickle=False)
            if cached.shape == tuple(shape) and np.all(np.isfinite(cached)):
                return cached.astype(np.float64)
        except (OSError, ValueError):
            pass
    table = np.asarray(compute(), dtype=np.float64)
    if path is not None:
        store(path, table)
    return table


def store(path: str, table: np.ndarray) -> None:
    """Write atomically (concurrent renders may race); a read-only cache is not an error."""
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path), suffix=".npy")
        with os.fdopen(fd, "wb") as fh:
            np.save(fh, table)
        os.replace(tmp, path)
    except OSError:
        pass
