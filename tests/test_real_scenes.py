"""`--check` over every real scene in ../shared/scenes-real (skipped when absent):
complete scenes load with exit 0; scenes whose MANIFEST marks files missing fail
with an error naming the missing file. In-process, to keep it to seconds."""

import pytest

from luxwarp.cli import main
from tests.conftest import real_scene_main_file as _main_file
from tests.conftest import real_scene_rows

ROWS = real_scene_rows()
pytestmark = pytest.mark.skipif(not ROWS, reason="../shared/scenes-real is absent")


@pytest.mark.parametrize("row", [r for r in ROWS if r["complete"].startswith("yes")], ids=lambda r: r["dir"])
def test_complete_scene_checks_clean(row, capsys):
    status = main([str(_main_file(row)), "--check"])
    out, err = capsys.readouterr()
    assert status == 0, err
    assert "error:" not in err and "Traceback" not in err
    assert "scene:" in out and "shapes:" in out


@pytest.mark.parametrize("row", [r for r in ROWS if r["complete"].startswith("missing")], ids=lambda r: r["dir"])
def test_incomplete_scene_names_the_missing_file(row, capsys):
    missing = row["complete"].split(":", 1)[1].split("(")[0].strip()
    status = main([str(_main_file(row)), "--check"])
    err = capsys.readouterr().err
    assert status == 1
    errors = [line for line in err.splitlines() if ": error: " in line]
    name = missing.rsplit("/", 1)[-1]
    assert errors and any(name in line for line in errors), err
