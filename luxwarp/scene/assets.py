"""Where LuxRender 0.8 finds a referenced file (PLY, STL, image map, IES...).

core.md §1.3: the path relative to the main scene's folder (luxconsole chdirs
there), else the bare file name in that folder. Include does not use this
fallback; everything a plugin opens does.
"""

from __future__ import annotations

import os


def resolve_asset(base_dir: str, name: str) -> str | None:
    """The file `name` refers to, or None if neither form exists."""
    path = name if os.path.isabs(name) else os.path.join(base_dir or ".", name)
    if os.path.isfile(path):
        return path
    bare = os.path.join(base_dir or ".", os.path.basename(name.replace("\\", "/")))
    return bare if os.path.isfile(bare) else None
