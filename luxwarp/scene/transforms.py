"""4x4 transform matrices of the .lxs transform statements (column vectors, float64).

Conventions are LuxRender 0.8's (`core/geometry/transform.cpp`, core.md 2.2):
Rotate in degrees with the right-hand rule, `Transform` data column-major,
LookAt camera x = normalize(dir x up) (det -1).
"""

from __future__ import annotations

import numpy as np


def translate(dx, dy, dz) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (dx, dy, dz)
    return m


def scale(sx, sy, sz) -> np.ndarray:
    return np.diag([sx, sy, sz, 1.0])


def rotate(angle_degrees, x, y, z) -> np.ndarray:
    axis = np.array([x, y, z], dtype=np.float64)
    with np.errstate(all="ignore"):
        length = np.linalg.norm(axis)
        n = axis / length
    m = np.eye(4)
    if length == 0.0 or not np.isfinite(n).all():
        return m
    a = np.radians(angle_degrees)
    cross = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    m[:3, :3] = np.cos(a) * np.eye(3) + (1 - np.cos(a)) * np.outer(n, n) + np.sin(a) * cross
    return m


def look_at(eye, look, up) -> np.ndarray | None:
    """camera_from_world for LookAt, or None when dir and up are degenerate."""
    eye, look, up = (np.asarray(v, dtype=np.float64) for v in (eye, look, up))
    with np.errstate(all="ignore"):
        d = look - eye
        d = d / np.linalg.norm(d)
        r = np.cross(d, up)
        r = r / np.linalg.norm(r)
        u = np.cross(r, d)
    if not (np.isfinite(d).all() and np.isfinite(r).all() and np.isfinite(u).all()):
        return None
    world_from_camera = np.eye(4)
    world_from_camera[:3, 0], world_from_camera[:3, 1] = r, u
    world_from_camera[:3, 2], world_from_camera[:3, 3] = d, eye
    return inverse(world_from_camera)


def from_column_major(values) -> np.ndarray:
    """`Transform [m0..m15]`: M[row i][col j] = m[4j + i]."""
    return np.asarray(values, dtype=np.float64).reshape(4, 4).T.copy()


def to_column_major(m: np.ndarray) -> list:
    return [float(v) for v in np.asarray(m).T.reshape(16)]


def inverse(m: np.ndarray) -> np.ndarray | None:
    try:
        with np.errstate(all="ignore"):
            inv = np.linalg.inv(m)
    except np.linalg.LinAlgError:
        return None
    return inv if np.isfinite(inv).all() else None


def swaps_handedness(m: np.ndarray) -> bool:
    """det of the upper 3x3 < 0 (written out: np.linalg.det costs 10x more per shape)."""
    (a, b, c), (d, e, f), (g, h, i) = m[:3, :3].tolist()
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g) < 0.0
