"""Every real scene of /work/shared/scenes-real (MANIFEST.tsv) renders at 16x16,
1 spp on the cpu: an image is written, the film is finite, and each substitute
(unsupported type rendered as a supported one) is warned about once.
Skipped when the shared folder is absent; scenes with missing files are skipped."""

import collections
import os

import numpy as np
import pytest

from tests.conftest import real_scene_main_file, real_scene_rows

ROWS = real_scene_rows()


@pytest.mark.skipif(not ROWS, reason="shared real scenes absent")
@pytest.mark.parametrize("row", ROWS, ids=[r["dir"] for r in ROWS])
def test_real_scene_renders_with_one_warning_per_substitute(row, tmp_path):
    from luxwarp.lxs.errors import Diagnostics
    from luxwarp.render.driver import render_full
    from luxwarp.scene.loader import load_file

    if not row["complete"].startswith("yes"):
        pytest.skip(f"scene incomplete: {row['complete'][:80]}")
    path = real_scene_main_file(row)
    diagnostics = Diagnostics()
    desc = load_file(str(path), diagnostics)
    result = render_full(desc, output=str(tmp_path / "out"), resolution=(16, 16), spp=1, device="cpu",
                         quiet=True, diagnostics=diagnostics, threads=1)
    assert result.spp == 1
    images = [f for f in result.files if f.endswith((".png", ".tga", ".exr"))]
    fs = result.scene.film.settings
    if fs.write_png or fs.write_tga or fs.write_exr:  # (luxmax_preview writes none)
        assert images
    assert all(os.path.getsize(f) > 0 for f in images)
    xyz, alpha = result.scene.film.compose()
    assert np.isfinite(xyz).all() and np.isfinite(alpha).all()

    warnings = diagnostics.warnings
    repeated = [k for k, n in collections.Counter((str(w.loc), w.message) for w in warnings).items() if n > 1]
    assert not repeated, f"the same warning twice: {repeated[:3]}"
    substitutes = collections.Counter(w.message for w in warnings if "instead" in w.message
                                      or "rendering with" in w.message)
    assert all(n == 1 for n in substitutes.values()), substitutes.most_common(3)
