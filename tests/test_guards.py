"""The runtime guards stop a failing fill with one line and exit status 3, keeping the records to
the stop and the last good checkpoint (yade_scripts/guards.py).

The quick preset at time-step safety 2.4 blows up at 62 mm on this build (2.3 runs through, 2.6
blows up in the first sample): single-threaded YADE is deterministic, so the stop is fixed here
and moves only with the build, as the bitwise regression does. Its material at kn 600 N/m (1/167
of its own) settles into a bed whose mean overlap is 1.6 % of d, past guards.OVERLAP_LIMIT."""
import json
import re

import numpy as np
import pandas as pd
import pytest

from studies import batch, engine
from yade_scripts import collision, guards, materials, packing
from tests.conftest import ROOT, run_script
from tests.test_dissipation import plain_material


def test_overlaps_are_the_pair_overlap_over_the_mean_diameter(yade_O):
    mat = plain_material()
    g, _ = collision.scene(yade_O, mat, 0.05 * packing.stable_dt(mat))
    collision.disc(yade_O, g, (0.0, 0.0), 0.005), collision.disc(yade_O, g, (0.00995, 0.0), 0.005)  # 0.05 mm into each other
    assert guards.overlaps(yade_O)[0].size == 0  # no contact before the collider has run
    assert guards.overlap(guards.overlap_row(yade_O, 0.0)) is None
    yade_O.step()
    row = guards.overlap_row(yade_O, 0.0, tip=(0.005 + guards.TOOTH_RADIUS_M - 0.001, 0.0))
    assert row[4] == 1 and row[1] == row[2] == row[3] == pytest.approx(0.00005 / 0.010, rel=1e-3)
    assert row[7] == 1 and row[5] == row[1]  # the contact point, x 4.975 mm, is within the tooth's radius
    far = guards.overlap_row(yade_O, 0.0, tip=(0.005 + guards.TOOTH_RADIUS_M + 0.001, 0.0))
    assert far[7] == 0 and np.isnan(far[5])
    assert guards.overlap(row) is None
    assert "exceeds 0.001 d" in guards.overlap(row, limit=0.001)


def stopped_fill(tmp_path, *args):
    res = run_script([ROOT / "studies/fill.py", "--preset", "quick", "--no-figures", "--out", tmp_path / "run", *args],
                     tmp_path)
    assert res.returncode == 3, res.stderr[-2000:]
    err = res.stderr.strip().splitlines()[-1]  # before it, the bed's preparation may warn
    assert err.startswith("error: stopped at"), err
    meta = json.loads((tmp_path / "run" / "meta.json").read_text())
    force = pd.read_csv(tmp_path / "run" / "force.csv")
    assert meta["complete"] is False and force.disp_mm.iloc[-1] == meta["stopped"]["at_mm"]
    return err, meta


def test_a_time_step_too_large_stops_the_fill_and_keeps_the_checkpoint(tmp_path):
    err, meta = stopped_fill(tmp_path, "--dt-safety", "2.4")
    assert meta["stopped"]["at_mm"] == 62 and "time step is too large" in err
    ckpt = json.loads((tmp_path / "run" / "checkpoint.json").read_text())
    assert ckpt["k"] * 2 == 50 and (tmp_path / "run" / ckpt["state"]).exists()  # the last good one, at 50 mm
    assert "the checkpoint at 50 mm kept" in err
    # the store does not run a stopped fill again: it says why, and writes no log
    run = tmp_path / "run"
    with pytest.raises(RuntimeError, match="stopped at 62 mm: kinetic energy"):
        batch.fill(run, batch.fill_args("quick", dt_safety=2.4))
    assert not engine.beside(run, ".log").exists()


def test_a_contact_stiffness_too_low_stops_the_fill(tmp_path):
    soft = tmp_path / "soft.toml"
    soft.write_text(re.sub(r"(?m)^kn_N_m = .*$", "kn_N_m = 600.0", (ROOT / "tests/reference/quick-material.toml").read_text()))
    assert materials.load(soft)["contact"]["kn_N_m"] == 600.0
    err, meta = stopped_fill(tmp_path, "--material", soft)
    assert meta["stopped"]["at_mm"] == 10 and f"exceeds {guards.OVERLAP_LIMIT:g} d" in err and "stiffness" in err
    ov = pd.read_csv(tmp_path / "run" / "overlap.csv")  # the row that stopped it is recorded
    assert list(ov.disp_mm) == [10] and ov.mean_overlap_d.iloc[0] > guards.OVERLAP_LIMIT
    assert "no checkpoint kept" in err
