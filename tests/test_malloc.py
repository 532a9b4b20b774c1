"""The fill's malloc: jemalloc (bin/install installs it) unless CORN_DEM_MALLOC=system (glibc's),
and the same records on both."""
import json

import pandas as pd
import pytest

from tests.conftest import ROOT, run_script
from tests.test_inputs import check_refused

FILL = [ROOT / "studies/fill.py", "--preset", "quick", "--distance", "60", "--no-figures"]


def fill(tmp_path, choice, malloc, material):
    """Return the output folder of a short quick fill run with CORN_DEM_MALLOC=choice, which
    must have run on `malloc`."""
    out = tmp_path / choice
    res = run_script(FILL + material + ["--out", out], tmp_path, env={"CORN_DEM_MALLOC": choice})
    assert res.returncode == 0, res.stderr[-2000:]
    assert json.loads((out / "meta.json").read_text())["malloc"] == malloc
    return out


@pytest.mark.parametrize("material", [[], ["--material", ROOT / "calibration/materials/corn-rolling.toml"]],
                         ids=["quick-material", "corn-rolling"])
def test_jemalloc_and_glibc_write_the_same_records(tmp_path, material):
    je, gl = fill(tmp_path, "jemalloc", "jemalloc", material), fill(tmp_path, "system", "glibc", material)
    # bitwise: only the wall clock may differ
    a, b = (pd.read_csv(d / "force.csv").drop(columns="wall_s") for d in (je, gl))
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    names = sorted(p.name for p in gl.glob("*.csv") if p.name != "force.csv")
    assert names and names == sorted(p.name for p in je.glob("*.csv") if p.name != "force.csv")
    for name in names:
        assert (je / name).read_bytes() == (gl / name).read_bytes(), name


def test_bad_malloc_choice_is_refused(tmp_path):
    out = tmp_path / "run"
    res = run_script(FILL + ["--out", out], tmp_path, env={"CORN_DEM_MALLOC": "tcmalloc"})
    check_refused(res, "CORN_DEM_MALLOC", out)
