"""Calibration apparatus with known answers, and a quick regression of a tiny calibration."""
import json
import math

import pandas as pd
import pytest

from tests.conftest import ROOT, run_script

MAT = ROOT / "tests/reference/quick-material.toml"
SMALL_BOX = ["--box-length", "150", "--box-height", "80", "--max-shift", "12"]


def shear(tmp_path, name, *extra, material=MAT, box=SMALL_BOX):
    out = tmp_path / name
    res = run_script([ROOT / "calibration/direct_shear.py", "--material", material, "--out", out,
                      "--normal-stress", "2000", *box, *extra], tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    return json.loads((out / "meta.json").read_text()), pd.read_csv(out / "shear.csv")


@pytest.fixture(scope="module")
def undamped(tmp_path_factory):
    """A frictional shear test without Cundall damping (damping puts a spurious force on the
    grains that move with the lower half: with damping 0.1 the halves differed by 8 %)."""
    tmp = tmp_path_factory.mktemp("shear")
    mat = tmp / "undamped.toml"
    mat.write_text(MAT.read_text().replace("damping = 0.1", "damping = 0.0"))
    return shear(tmp, "run", "--friction", "0.3", material=mat)


def test_servo_holds_the_normal_stress(undamped):
    """During shearing the platen's normal stress stays within 8 % of 2 kPa on average (the
    sample dilates and contracts under it; measured 5.4 %), and the median servo error is small."""
    meta, df = undamped
    assert abs(df.normal_stress_Pa.mean() / 2000 - 1) < 0.08
    assert meta["servo_error_median"] < 0.1


def test_box_forces_balance(undamped):
    """The force on the held upper half equals the force on the driven lower half: their
    means over the test differ by less than 1 % (measured 0.04 %)."""
    _, df = undamped
    late = df[df.shear_disp_mm > 1]
    assert abs(late.shear_stress_Pa.mean() - late.shear_stress_lower_Pa.mean()) < 0.01 * late.shear_stress_Pa.mean()


def test_frictionless_assembly_is_weak(tmp_path):
    """Frictionless discs: only a few degrees from interlocking and no dilatancy. Critical-state
    friction of frictionless assemblies is mu* ~ 0.1 (about 6 deg; Peyneau & Roux 2008, Phys.
    Rev. E 78, 011307, for spheres; 2D discs are similar). Residual below 10 deg here."""
    meta, _ = shear(tmp_path, "frictionless", "--friction", "0",
                   box=["--box-length", "200", "--box-height", "100", "--max-shift", "30"])
    assert math.degrees(math.atan(meta["residual_ratio"])) < 10
    assert abs(meta["dilatancy_deg"]) < 3


def test_oedometer_lattice_modulus_matches_springs_in_series(tmp_path):
    """Square lattice of equal discs, n per column: n + 1 springs kn in series over a height
    n d, so M = kn n / ((n + 1) t) (t = d). Cell 120 x 80 mm with 10 mm discs: n = 8."""
    out = tmp_path / "lattice"
    res = run_script([ROOT / "calibration/oedometer.py", "--material", MAT, "--out", out, "--lattice",
                      "--cell-length", "120", "--cell-height", "80"], tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    meta = json.loads((out / "meta.json").read_text())
    kn, d = meta["material"]["contact"]["kn_N_m"], meta["material"]["particles"]["d_mean_m"]
    n = 8
    assert meta["constrained_modulus_Pa"] == pytest.approx(kn * n / ((n + 1) * d), rel=0.03)
