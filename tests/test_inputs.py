"""Malformed inputs: one line naming the field, exit status 2, nothing written, no traceback."""
import os
from pathlib import Path

import pytest

from tests.conftest import ROOT, run_script

GOOD = (ROOT / "tests/reference/quick-material.toml").read_text()  # frozen: the calibrated files change
FILL = ROOT / "studies/fill.py"
SHEAR = ROOT / "calibration/direct_shear.py"
OEDO = ROOT / "calibration/oedometer.py"
BED = ROOT / "calibration/bed.py"
DRIVER = ROOT / "calibration/calibrate.py"


def bad_material(tmp, old, new):
    assert old in GOOD
    p = Path(tmp) / "bad.toml"
    p.write_text(GOOD.replace(old, new))
    return p


MATERIAL_CASES = [  # (replace, by, field named in the message)
    ("friction = ", "friction = -", "contact.friction"),
    ("kn_N_m = 1.0e5", "kn_N_m = 0.0", "contact.kn_N_m"),
    ("kn_N_m = 1.0e5", 'kn_N_m = "stiff"', "contact.kn_N_m"),
    ("density_kg_m3 = ", "density_kg_m3 = -", "particles.density_kg_m3"),
    ("ks_kn = 0.5", "ks_kn = 2.0", "contact.ks_kn"),
    ("damping = 0.0", "damping = 1.5", "contact.damping"),
    ("restitution = 0.318", "restitution = 1.5", "contact.restitution"),
    ("enabled = false\neta_roll = 0.0", "enabled = true\neta_roll = 0.0", "rolling.eta_roll"),
    ("[rolling]", "[rolling]\nroll_model = 2", "rolling.roll_model"),
    ("[contact]", "[contakt]", "contakt"),
    ("d_spread = 0.2", "d_spread = 0.9", "particles.d_spread"),
    ("name = ", "name = = ", "not valid TOML"),
    ("enabled = false", 'enabled = "no"', "rolling.enabled"),
]

FILL_CASES = [  # (arguments, text in the message)
    (["--distance", "-5"], "--distance"),
    (["--distance", "0"], "--distance"),
    (["--distance", "5000"], "--distance"),
    (["--speed", "0"], "--speed"),
    (["--speed", "-10"], "--speed"),
    (["--speed", "fast"], "--speed"),
    (["--seed", "1.5"], "--seed"),
    (["--seed", "-1"], "--seed"),
    (["--preset", "nonexistent"], "--preset"),
    (["--material", "missing.toml"], "--material"),
    (["--mode", "floating"], "--mode"),
    (["--path", "missing.csv"], "--path"),
    (["--resume", "--out", "nothing-here"], "--resume"),
    (["--pdr-step", "0.5"], "--pdr-step"),
    (["--pdr-step", "80"], "--pdr-step"),
]

CALIBRATION_CASES = [
    (SHEAR, ["--material", "M", "--normal-stress", "-5"], "--normal-stress"),
    (SHEAR, ["--material", "M", "--rate", "0"], "--rate"),
    (SHEAR, ["--material", "M", "--box-length", "30"], "--box-length"),
    (SHEAR, ["--material", "M", "--seed", "x"], "--seed"),
    (SHEAR, ["--normal-stress", "1000"], "--material"),
    (SHEAR, ["--material", "M", "--friction", "-0.2"], "contact.friction"),
    (OEDO, ["--material", "M", "--peak-stress", "100"], "--peak-stress"),
    (OEDO, ["--material", "M", "--cell-height", "1"], "--cell-height"),
    (OEDO, ["--material", "M", "--kn", "0"], "contact.kn_N_m"),
    (BED, ["--material", "M", "--preset", "nonexistent"], "--preset"),
    (BED, ["--material", "M", "--density", "-1"], "particles.density_kg_m3"),
    (DRIVER, ["--family", "granite"], "--family"),
    (DRIVER, ["--bed-preset", "nonexistent"], "--bed-preset"),
    (DRIVER, ["--jobs", "0"], "--jobs"),
]


def check_refused(res, text, out):
    assert res.returncode == 2, (res.returncode, res.stderr[-1500:])
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith("error: ") and text in lines[0], lines[0]
    assert "Traceback" not in res.stderr + res.stdout
    assert not Path(out).exists(), "something was written"


@pytest.mark.parametrize("old,new,field", MATERIAL_CASES, ids=[c[2] for c in MATERIAL_CASES])
def test_fill_refuses_bad_material(tmp_path, old, new, field):
    out = tmp_path / "run"
    res = run_script([FILL, "--material", bad_material(tmp_path, old, new), "--out", out], tmp_path)
    check_refused(res, field, out)


@pytest.mark.parametrize("args,text", FILL_CASES, ids=[" ".join(c[0]) for c in FILL_CASES])
def test_fill_refuses_bad_option(tmp_path, args, text):
    out = tmp_path / "run"
    if "--out" not in args:
        args = args + ["--out", str(out)]
    res = run_script([FILL] + args, tmp_path)
    check_refused(res, text, out if "--resume" not in args else tmp_path / "nothing-here")


@pytest.mark.parametrize("script,args,text", CALIBRATION_CASES, ids=[f"{c[0].stem} {' '.join(c[1])}" for c in CALIBRATION_CASES])
def test_calibration_refuses_bad_input(tmp_path, script, args, text):
    out = tmp_path / "run"
    mat = tmp_path / "m.toml"
    mat.write_text(GOOD)
    args = [str(mat) if a == "M" else a for a in args]
    if script != DRIVER:
        args += ["--out", str(out)]
    else:
        args += ["--workdir", str(out)]
    res = run_script([script] + args, tmp_path)
    check_refused(res, text, out)


@pytest.mark.parametrize("study", ["rolling_study", "domain_study"])
def test_study_refuses_bad_speed(tmp_path, study):
    """A study checks every fill's parameters before it runs any, and makes no folder."""
    out = tmp_path / "study"
    res = run_script([ROOT / f"studies/{study}.py", "--speed", "0", "--out", out, "--runs", tmp_path / "fills"],
                     tmp_path)
    check_refused(res, "--speed", out)
    assert not (tmp_path / "fills").exists()


@pytest.mark.parametrize("args, field", [(["--kn-factor", "0"], "--kn-factor"),
                                         (["--kn-factor", "0.25", "--speed", "0"], "--speed")])
def test_the_rolling_study_refuses_a_bad_stiffness_factor_before_it_writes_a_variant(tmp_path, args, field):
    out = tmp_path / "study"
    res = run_script([ROOT / "studies/rolling_study.py", *args, "--out", out, "--runs", tmp_path / "fills"], tmp_path)
    check_refused(res, field, out)
    assert not (tmp_path / "fills").exists()


def test_bed_state_refuses_an_unknown_preset(tmp_path):
    out = tmp_path / "state"
    res = run_script([ROOT / "studies/bed_state.py", "--presets", "default", "nosuch", "--out", out], tmp_path)
    check_refused(res, "--presets", out)


def test_existing_output_is_not_overwritten(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "keep.txt").write_text("precious")
    res = run_script([FILL, "--out", out], tmp_path)
    assert res.returncode == 2 and "--force" in res.stderr
    assert (out / "keep.txt").read_text() == "precious"
    assert os.listdir(out) == ["keep.txt"]


def test_bad_path_file_is_refused(tmp_path):
    p = tmp_path / "path.csv"
    p.write_text("disp_mm,dx_mm,dy_mm,rot_deg\n0,0,0,0\n50,50,-5,0\n40,60,-6,0\n")
    out = tmp_path / "run"
    res = run_script([FILL, "--path", p, "--out", out], tmp_path)
    check_refused(res, "path.disp_mm", out)
