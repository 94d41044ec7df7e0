"""The registry against the real scenes in shared/scenes-real: every parameter they write
is known to the registry, except the few that LuxRender itself does not read (listed),
and the registry raises no error on any complete scene."""

import csv

import pytest

from luxwarp.lxs.errors import Diagnostics, SceneError
from tests.conftest import SCENES_REAL

MANIFEST = SCENES_REAL / "MANIFEST.tsv"
# parameters real files write that no LuxRender version reads for that type
NOT_LUXRENDER = {
    'unknown parameter "color L" for light "sunsky"',
    'unknown parameter "color Kr" for material "metal2"',
    'unknown parameter "texture Kr" for material "metal2"',
    'unknown parameter "texture Kd" for material "mirror"',
}


def _scenes():
    if not MANIFEST.exists():
        return []
    rows = csv.DictReader(MANIFEST.open(), delimiter="\t")
    return [(r["dir"], r["main lxs (relative to dir)"], r["complete"].startswith("yes")) for r in rows]


@pytest.mark.skipif(not MANIFEST.exists(), reason="shared/scenes-real not present")
def test_real_scenes_use_only_registered_parameters():
    loader = pytest.importorskip("luxwarp.scene.loader")
    unknown, errors = set(), []
    for folder, main, complete in _scenes():
        d = Diagnostics(max_errors=1000)
        try:
            loader.load_file(str(SCENES_REAL / folder / main), d)
        except SceneError:
            pass
        for item in d.items:
            if item.message.startswith("unknown parameter"):
                unknown.add(item.message.split(" (")[0])
            # the registry's own errors (counts, values, unknown types) on complete scenes
            registry_error = any(w in item.message for w in ("wrong number of values", "must be",
                                                             "not a finite", "unknown", "cannot be"))
            if complete and item.severity == "error" and registry_error:
                errors.append(str(item))
    assert unknown <= NOT_LUXRENDER, sorted(unknown - NOT_LUXRENDER)
    assert not errors
