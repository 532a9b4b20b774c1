"""Bucket kinematics: free vertical motion balances the effective weight; path files are followed."""
import math

import pandas as pd
import pytest

from tests.conftest import ROOT, run_script
from yade_scripts import motion


def test_free_bucket_carries_its_effective_weight(tmp_path):
    """With the bucket free to move vertically, m y'' = Fy - W: while it digs in at a steady
    rate the mean vertical contact force equals the effective weight (150 N, rig scale)."""
    out = tmp_path / "free"
    res = run_script([ROOT / "studies/fill.py", "--preset", "quick", "--mode", "free", "--out", out, "--no-figures"],
                     tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    f = pd.read_csv(out / "force.csv")
    late = f[f.disp_mm >= 40]
    assert late.vertical_N.mean() == pytest.approx(150.0, rel=0.15)
    assert f.bucket_y_mm.iloc[-1] < f.bucket_y_mm.iloc[0]  # it digs in under its weight


def test_path_file_is_interpolated(tmp_path):
    p = tmp_path / "path.csv"
    p.write_text("disp_mm,dx_mm,dy_mm,rot_deg\n0,0,0,0\n100,100,-10,2\n")
    path = motion.PrescribedPath((1.0, 0.5), 0.01, 5.0, 0.1, path_file=p)
    x, y, rot = path.pose(0.05)
    assert (x, y) == pytest.approx((1.05, 0.495))
    assert rot == pytest.approx(math.radians(1.0))
