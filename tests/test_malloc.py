"""Entry points run on jemalloc (bin/install installs it) unless CORN_DEM_MALLOC=system (glibc's),
and write the same records on both."""
import json

import pandas as pd
import pytest

from tests.conftest import ROOT, run_script
from tests.test_inputs import check_refused

MAT = ROOT / "tests/reference/quick-material.toml"
FILL = [ROOT / "studies/fill.py", "--preset", "quick", "--distance", "60", "--no-figures"]
RUNS = {  # short runs of each kind of scene: a fill under both contact laws, both shear tests
    "fill": FILL,
    "fill-corn-rolling": FILL + ["--material", ROOT / "calibration/materials/corn-rolling.toml"],
    "direct-shear": [ROOT / "calibration/direct_shear.py", "--material", MAT, "--normal-stress", "2000",
                     "--box-length", "150", "--box-height", "80", "--max-shift", "10"],
    "simple-shear": [ROOT / "calibration/simple_shear.py", "--material", MAT, "--normal-stress", "2000",
                     "--cell", "16", "--max-strain", "0.2"],
}


def run(tmp_path, args, choice, malloc):
    """Return the output folder of `args` run with CORN_DEM_MALLOC=choice, which must have run on `malloc`."""
    out = tmp_path / choice
    res = run_script(args + ["--out", out], tmp_path, env={"CORN_DEM_MALLOC": choice})
    assert res.returncode == 0, res.stderr[-2000:]
    assert json.loads((out / "meta.json").read_text())["malloc"] == malloc
    return out


@pytest.mark.parametrize("name", RUNS)
def test_jemalloc_and_glibc_write_the_same_records(tmp_path, name):
    je, gl = run(tmp_path, RUNS[name], "jemalloc", "jemalloc"), run(tmp_path, RUNS[name], "system", "glibc")
    csvs = sorted(p.name for p in gl.glob("*.csv"))
    assert csvs and csvs == sorted(p.name for p in je.glob("*.csv"))
    for csv in csvs:  # bitwise: only the wall clock may differ
        a, b = (pd.read_csv(d / csv).drop(columns="wall_s", errors="ignore") for d in (je, gl))
        pd.testing.assert_frame_equal(a, b, check_exact=True, obj=csv)


def test_bad_malloc_choice_is_refused(tmp_path):
    out = tmp_path / "run"
    res = run_script(FILL + ["--out", out], tmp_path, env={"CORN_DEM_MALLOC": "tcmalloc"})
    check_refused(res, "CORN_DEM_MALLOC", out)
