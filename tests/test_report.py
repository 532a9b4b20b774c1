"""The rolling study's report (postproc/report.py) and its study folder (studies/rolling_study.py's
write_study) on synthetic fill records with known answers. No YADE, no fill."""
import gzip
import json
import math
import re
import shutil
import subprocess

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from postproc import report
from postproc.stats import difference_interval, mean_interval
from studies import batch, rolling_study
from tests.conftest import PY, ROOT
from yade_scripts.fill import load_config
from yade_scripts.records import write_csv, write_json
from yade_scripts.validate import InputError

T2 = stats.t.ppf(0.975, 2)
BED_TOP_MM, TIP_Y_MM, R_MM = 400.0, 200.0, 10.0


def lattice(x_lo, x_hi, y_lo, y_hi, r=R_MM):
    """Return touching discs of radius r on a square lattice filling x_lo..x_hi, y_lo..y_hi (mm)."""
    x, y = np.meshgrid(np.arange(x_lo + r, x_hi, 2 * r), np.arange(y_lo + r, y_hi, 2 * r))
    return pd.DataFrame(dict(x_mm=x.ravel(), y_mm=y.ravel(), r_mm=r))


def write_fill(folder, family, seed, draft_N, fill_kg_per_m, heave_rows, band_deg, dead_load_deg):
    """Write a complete synthetic fill record of the default preset with the family's calibrated
    material: a constant draft, a fill growing linearly with the drag, a mound heave_rows grains high
    over the tooth tip at every snapshot, and PDR files whose disturbed zone ahead of the tip is a
    wedge whose front rises from the tip at band_deg (PDR 0.7), behind a dead load (PDR 1) whose front
    rises from the tip at dead_load_deg, leaning back over the bucket. Return the folder."""
    cfg = load_config("default", str(rolling_study.MATERIALS[family]), {"bed": {"seed": seed}})
    folder.mkdir(parents=True)
    start = cfg["motion"]["start_x_m"] * 1e3
    disp = np.arange(1.0, 813.0)
    tip_x = start + disp
    force = dict(disp_mm=disp, time_s=disp / 200, draft_N=np.full_like(disp, draft_N),
                 vertical_N=np.full_like(disp, -draft_N / 2), draft_N_per_m=np.full_like(disp, draft_N / 0.2),
                 bucket_x_mm=tip_x, bucket_y_mm=np.full_like(disp, TIP_Y_MM), bucket_rot_deg=0.0 * disp,
                 fill_mass_kg=fill_kg_per_m * disp / 1e3, fill_volume_m3=fill_kg_per_m * disp / 1e3 / 800.0,
                 kinetic_J=0.0 * disp, dt_s=1e-5 + 0.0 * disp, steps=100 * disp, wall_s=disp)
    write_csv(folder / "force.csv", list(force), np.column_stack(list(force.values())).tolist())
    bed = lattice(0.0, 1700.0, 0.0, BED_TOP_MM)
    marks = list(range(0, 801, 100))
    for d in marks:
        x = start + d
        mound = lattice(x - 70, x + 70, BED_TOP_MM, BED_TOP_MM + 2 * R_MM * heave_rows)
        snap = bed if d == 0 else pd.concat([bed, mound])
        snap = snap.assign(vx_m_s=0.01, vy_m_s=-0.02)
        write_csv(folder / f"snap_{d}mm.csv", list(snap), snap.to_numpy().tolist())
        wedge = (bed.y_mm > TIP_Y_MM) & (bed.x_mm > x - 150) & \
            (bed.x_mm - x <= (bed.y_mm - TIP_Y_MM) / math.tan(math.radians(band_deg)))
        dx, dy = bed.x_mm - x, bed.y_mm - TIP_Y_MM
        dead = (dy > 0) & (dx > -300) & (dx * math.sin(math.radians(dead_load_deg))
                                         <= dy * math.cos(math.radians(dead_load_deg)))
        pdr = bed.assign(pdr=np.where(dead, 1.0, np.where(wedge, 0.7, 0.0)))
        write_csv(folder / f"pdr_{d}mm.csv", list(pdr), pdr.to_numpy().tolist())
    s = np.arange(10.0, 500.0, 20.0)
    write_csv(folder / "stress_800mm.csv", ["s_mm", "normal_stress_Pa", "shear_stress_Pa"],
              np.column_stack([s, draft_N * (500 - s), 0.25 * draft_N * (500 - s)]).tolist())
    write_json(folder / "meta.json", dict(kind="fill", parameters=json.loads(json.dumps(cfg, default=str)), seed=seed,
                                          yade_version="2023.02a", git_revision="0" * 40, particles=len(bed),
                                          wall_s=1.0, snapshots=marks, complete=True))
    return folder


DRAFTS = {"no-rolling": (40.0, 44.0), "rolling": (30.0, 33.0)}
FILLS = {"no-rolling": 4.0, "rolling": 3.0}  # kg per m of drag
HEAVE_ROWS = {"no-rolling": 1, "rolling": 2}
BANDS = {"no-rolling": 30.0, "rolling": 45.0}
DEAD_LOADS = {"no-rolling": 135.0, "rolling": 150.0}  # from the drag direction: 45 and 30 deg from the horizontal


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """Two seeds of each family, complete, in a fill store under the names studies/batch.py gives the
    default preset's fills of the calibrated materials (so the study reuses them and runs none):
    {(family, seed): folder}."""
    root = tmp_path_factory.mktemp("store")
    return {(f, s): write_fill(root / batch.run_name("default", rolling_study.MATERIALS[f], seed=s), f, s,
                               DRAFTS[f][s - 1], FILLS[f], HEAVE_ROWS[f], BANDS[f], DEAD_LOADS[f])
            for f in report.FAMILIES for s in (1, 2)}


def in_bed_table(path):
    pd.DataFrame(dict(record=["nr", "r", "r-damped"], material=["corn-no-rolling", "corn-rolling", "corn-rolling"],
                      damping=[0.0, 0.0, 0.1], phi_deg=[math.nan, 26.6, 29.0],
                      phi_mobilised_wall_friction_deg=[22.4, 29.4, 31.5], phi_flat_mobilised_deg=[13.7, 28.9, 32.5],
                      speed_mm_s=10.0)).to_csv(path, index=False)
    return path


def box_table(path):
    """Write a box summary of both families, with a periodic cell's row and a row of another dissipation model
    that the report must leave out, as calibration/independence.py writes it."""
    pd.DataFrame(dict(case=["box400_rate20", "box400_rate20", "cell30_rate0.2", "box400_rate20"],
                      script=["direct_shear", "direct_shear", "simple_shear", "direct_shear"],
                      material=["corn-no-rolling", "corn-rolling", "corn-rolling", "corn-rolling"],
                      damping=[0.0, 0.0, 0.0, 0.1], restitution=[0.318, math.nan, math.nan, math.nan],
                      normal_stress_Pa=2000.0, size=["400 x 200 mm box"] * 2 + ["30 d periodic cell", "400 x 200 mm box"],
                      rate=["20 mm/s"] * 2 + ["0.2 1/s", "20 mm/s"], seeds=4, phi_peak_deg=[24.5, 33.5, 26.0, 36.5],
                      psi_deg=[0.5, 1.5, 3.0, 2.0], phi_peak_plane_deg=[23.0, 32.0, math.nan, 35.0])).to_csv(path, index=False)
    return path


@pytest.fixture(scope="module")
def study(store, tmp_path_factory):
    """The study folder studies/rolling_study.py writes from the store (its fills complete), with the
    report; the report is then rebuilt from the folder alone by postproc/report.py."""
    out = tmp_path_factory.mktemp("study") / "rolling"
    bed = in_bed_table(tmp_path_factory.mktemp("bed") / "in_bed.csv")
    box = box_table(tmp_path_factory.mktemp("box") / "box400.csv")
    res = subprocess.run([PY, str(ROOT / "studies/rolling_study.py"), "--seeds", "1", "2", "--in-bed", str(bed),
                          "--box", str(box),
                          "--out", str(out), "--runs", str(next(iter(store.values())).parent)],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    shutil.rmtree(out / "report")
    res = subprocess.run([PY, str(ROOT / "postproc/report.py"), str(out)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    return out


def test_ratio_table_gives_the_ratio_of_seed_means_and_its_t_interval():
    table = pd.DataFrame(dict(family=["no-rolling"] * 3 + ["rolling"] * 2, seed=[1, 2, 3, 1, 2],
                              mean_draft_N_last_quarter=[9.0, 11.0, math.nan, 18.0, 22.0]))
    r = report.ratio_table(table, [("mean_draft_N_last_quarter", "draft")]).loc["mean_draft_N_last_quarter"]
    # means 10 and 20 with standard errors 1 and 2, both 10 %: Welch's 2 degrees of freedom; the nan seed is left out
    se = 2 * math.sqrt(0.02)
    assert (r.n_no_rolling, r.n_rolling, r.ratio) == (2, 2, 2.0)
    assert abs(r.ratio_se - se) < 1e-12
    assert abs(r.ratio_lo - (2 - T2 * se)) < 1e-9 and abs(r.ratio_hi - (2 + T2 * se)) < 1e-9


def test_mean_and_difference_intervals_are_students():
    mean, half = mean_interval([[1.0, 10.0], [2.0, 10.0], [3.0, 10.0]])
    assert np.allclose(mean, [2.0, 10.0]) and np.allclose(half, [T2 / math.sqrt(3), 0.0])
    assert np.isnan(mean_interval([[1.0, 2.0]])[1]).all()
    diff, se, half = difference_interval([9.0, 11.0], [18.0, 22.0])
    welch = stats.ttest_ind([18.0, 22.0], [9.0, 11.0], equal_var=False)
    assert diff == 10.0 and abs(se - math.sqrt(5)) < 1e-12 and abs(diff / se - welch.statistic) < 1e-12
    assert abs(half - stats.t.ppf(0.975, 25 / 17) * se) < 1e-9  # (1 + 4)^2 / (1 + 16) degrees of freedom


def test_seed_band_is_the_mean_of_the_seeds_and_its_t_band(store):
    record = pd.read_csv(store["no-rolling", 1] / "force.csv")
    forces = [record.assign(draft_N=10.0 + s) for s in (1, 2, 3)]
    x, mean, half = report.seed_band(forces, "draft_N", 800.0, smooth_mm=25.0)
    assert x[0] == 1.0 and x[-1] == 800.0  # the record's samples up to the drag's end, not the PDR step after it
    assert np.allclose(mean, 12.0) and np.allclose(half, T2 / math.sqrt(3))


def test_the_study_folder_holds_what_the_report_reads(store, study):
    listing = json.loads((study / "study.json").read_text())
    assert [(f["material"], f["seed"], f["path"]) for f in listing["fills"]] == \
        [(f, s, f"fills/{f}-s{s}") for s in (1, 2) for f in report.FAMILIES]
    assert listing["in_bed"] == "in_bed.csv" and (study / "in_bed.csv").is_file()
    assert listing["box"] == "box400.csv" and (study / "box400.csv").is_file()
    assert listing["command"] == "/usr/bin/python3 studies/rolling_study.py --preset default --seeds 1 2 --in-bed " \
        "in_bed.csv --box box400.csv --runs RUNS --out DIR"  # the tables, the fills' store and the folder outside the
    # project by name
    assert listing["git_revision"] and re.match(r"\d{4}-\d\d-\d\d$", listing["date"])
    assert json.loads((study / "seeds.json").read_text())["draft_ratio_rolling_to_no_rolling"] == 0.75
    fill = study / "fills" / "rolling-s2"
    assert sorted(p.name for p in fill.iterdir()) == sorted(
        ["meta.json", "force.csv.gz", "stress_800mm.csv.gz", *(f"snap_{d}mm.csv.gz" for d in (0, 200, 400, 600, 800)),
         *(f"pdr_{d}mm.csv.gz" for d in (100, 500, 800))])
    src = store["rolling", 2]
    meta = json.loads((fill / "meta.json").read_text())  # the record's, with a relative material path
    assert meta["parameters"]["material"]["source_file"] == "calibration/materials/corn-rolling.toml"
    assert meta["seed"] == 2 and meta["complete"] is True
    with gzip.open(fill / "snap_400mm.csv.gz", "rt") as f:  # positions and radii only, the record's own text
        assert f.read().splitlines() == [",".join(line.split(",")[:3]) for line in
                                         (src / "snap_400mm.csv").read_text().splitlines()]
    with gzip.open(fill / "force.csv.gz", "rt") as f:
        assert f.read() == (src / "force.csv").read_text()


def test_the_report_holds_the_known_answers(study):
    ratios = pd.read_csv(study / "report" / "ratios.csv", index_col="feature")
    draft = ratios.loc["mean_draft_N_last_quarter"]
    # the rolling drafts are 3/4 of the no-rolling ones seed by seed: equal relative scatter, 2 degrees of freedom
    se = 0.75 * math.sqrt(2) * (2 / 42)
    assert abs(draft.ratio - 0.75) < 1e-12 and abs(draft.ratio_se - se) < 1e-12
    assert abs(draft.ratio_hi - (0.75 + T2 * se)) < 1e-9
    assert abs(ratios.loc["draft_N_700-800mm"].ratio - 0.75) < 1e-12
    assert abs(ratios.loc["fill_mass_kg_800mm"].ratio - 0.75) < 1e-12
    assert abs(ratios.loc["fill_volume_L_800mm"].ratio - 0.75) < 1e-12
    assert abs(ratios.loc["mean_vertical_N_last_quarter"].ratio - 0.75) < 1e-12  # the vertical force is -draft / 2
    # the stresses fall linearly from the tooth, draft x (500 mm - s) on 20 mm bins from s = 10 mm: a mean of
    # draft x 250 mm over the inside and draft x 450 mm within 100 mm of the tooth, the shear a quarter of it
    for col, k in (("normal_stress_Pa", 1.0), ("shear_stress_Pa", 0.25)):
        for key, s_mean in ((f"bucket_{col}_800mm", 250.0), (f"bucket_{col}_tooth_800mm", 450.0)):
            r = ratios.loc[key]
            assert abs(r.mean_no_rolling - k * s_mean * 42.0) < 1e-9 and abs(r.ratio - 0.75) < 1e-12
    for d in (200, 400, 600, 800):
        assert ratios.loc[f"heave_mm_{d}mm"].ratio == 2.0 and ratios.loc[f"heave_mm_{d}mm"].ratio_se == 0.0
    fills = pd.read_csv(study / "report" / "fills.csv")
    for f, angle in BANDS.items():
        assert (abs(fills[fills.family == f].shear_band_deg_500mm - angle) < 3.0).all()  # 20 mm grains: coarse steps
        assert (abs(fills[fills.family == f].dead_load_band_deg_800mm - DEAD_LOADS[f]) < 3.0).all()
    text = (study / "report" / "report.md").read_text()
    answer = text.split("## The answer")[1].split("##")[0]
    assert ("over 2 seeds of each family, rolling resistance lowers the draft over 600-800 mm: 31.5 N with it "
            "against 42.0 N without, x 0.750 (95 % 0.533-0.967)") in answer  # 0.75 +- 4.303 x 0.0505
    assert "fills the bucket with x 0.750" in answer and "heaves the surface above the tooth x 2.000" in answer
    cell = rolling_study.records.read_meta(study / "fills" / "rolling-s1")["parameters"]["material"]
    assert f"| rolling | r | 26.6 | 29.4 | 28.9 | 10 | {cell['calibration']['achieved']['phi_deg']:.3g} " \
           f"({26.6 - cell['calibration']['achieved']['phi_deg']:+.1f}) |" in text
    assert "| r-damped |" not in text  # the fills run without Cundall damping: that push is not their bed
    nr = rolling_study.records.read_meta(study / "fills" / "no-rolling-s1")["parameters"]["material"]
    assert f"| no-rolling | nr | n/a | 22.4 | 13.7 | 10 | {nr['calibration']['achieved']['phi_deg']:.3g} |" in text
    box = text.split("The rained split box")[1].split("The in-bed angle")[0]
    assert f"| rolling | 400 x 200 mm box, 20 mm/s, 2000 Pa | 4 | 33.5 | 32.0 | 1.5 | " \
           f"{cell['calibration']['achieved']['phi_deg']:.3g} ({33.5 - cell['calibration']['achieved']['phi_deg']:+.1f}) |" \
           in box
    assert "| no-rolling | 400 x 200 mm box, 20 mm/s, 2000 Pa | 4 | 24.5 | 23.0 | 0.5 |" in box
    assert len([line for line in box.splitlines() if line.startswith("| rolling")]) == 1  # no cell, no damped box
    reference = text.split("## Against the reference study")[1].split("##")[0]
    row = next(line for line in reference.splitlines() if "dead-load band" in line)
    parts = [p.strip(" |") for cell in row.split(" | ") for p in cell.split("; ")]
    for f in report.FAMILIES:
        phi = rolling_study.records.read_meta(study / "fills" / f"{f}-s1")["parameters"]["material"][
            "calibration"]["achieved"]["phi_deg"]  # the cell's angle; the synthetic bands lean further
        incl = 180 - fills[fills.family == f].dead_load_band_deg_800mm.iloc[0]
        assert abs(ratios.loc["dead_load_band_incl_deg_800mm", f"mean_{f.replace('-', '_')}"] - incl) < 1e-9
        assert f"{f}: {incl:.1f} deg (95 % {incl:.1f}-{incl:.1f}) from the horizontal over 2 of 2 seeds, leaning " \
               f"back over the bucket in 2" in parts
        assert f"phi {phi:.3g} deg" in parts and f"{f}: the interval lies above phi" in parts


def test_the_report_links_its_files_by_relative_paths(study):
    page = study / "report" / "report.md"
    text = page.read_text()
    links = re.findall(r"\]\(([^)]+)\)", text)
    assert {"forces.png", "fill_mass.png", "pdr_maps.png", "free_surface.png", "bucket_stress.png"} <= set(links)
    for link in links:
        assert not link.startswith("/") and (page.parent / link).exists(), link
    assert str(study) not in text and str(ROOT) not in text
    assert not re.search(r"(^|[\s(`'\"])/(tmp|work|home|root|usr/lib)/", text)  # /usr/bin/python3 is the command


def refused(study_dir, text):
    """Check that report.write_report refuses study_dir with an InputError naming `text` and writes no report."""
    with pytest.raises(InputError, match=re.escape(text)):
        report.write_report(study_dir)
    assert not (study_dir / "report").exists() and not list(study_dir.glob(".report-*"))


def copy_study(study, dest):
    shutil.copytree(study, dest, ignore=shutil.ignore_patterns("report"))
    return dest


def test_bad_study_folders_are_refused_in_one_line_and_nothing_is_written(study, tmp_path):
    res = subprocess.run([PY, str(ROOT / "postproc/report.py"), str(tmp_path)], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 2 and res.stderr.splitlines() == [
        f"error: STUDY_DIR: {tmp_path} has no study.json (studies/rolling_study.py writes it)"], res.stderr
    bad = copy_study(study, tmp_path / "missing-fill")
    listing = json.loads((bad / "study.json").read_text())
    listing["fills"][3]["path"] = "fills/rolling-s9"
    (bad / "study.json").write_text(json.dumps(listing))
    refused(bad, "study.json fills[3].path: fills/rolling-s9 is not in the study folder")
    listing["fills"][3]["path"] = str(bad / "fills" / "rolling-s2")
    (bad / "study.json").write_text(json.dumps(listing))
    refused(bad, "is not a relative path")
    bad = copy_study(study, tmp_path / "missing-table")
    (bad / "fills" / "no-rolling-s1" / "pdr_500mm.csv.gz").unlink()
    refused(bad, "study.json fills[0].path: fills/no-rolling-s1 has no pdr_500mm.csv")
    bad = copy_study(study, tmp_path / "missing-in-bed")
    (bad / "in_bed.csv").unlink()
    refused(bad, "study.json in_bed: in_bed.csv is not in the study folder")
    bad = copy_study(study, tmp_path / "box-without-angles")
    pd.read_csv(bad / "box400.csv").drop(columns="phi_peak_deg").to_csv(bad / "box400.csv", index=False)
    refused(bad, "study.json box: box400.csv has no column phi_peak_deg (calibration/independence.py --summary writes one)")


def test_a_study_with_an_incomplete_fill_writes_nothing(store, tmp_path):
    broken = dict(store)
    unfinished = tmp_path / "unfinished"
    unfinished.mkdir()
    (unfinished / "meta.json").write_text(json.dumps(dict(kind="fill")))
    broken["rolling", 2] = unfinished
    with pytest.raises(rolling_study.records.IncompleteRecord):
        rolling_study.write_study(tmp_path / "study", broken, [1, 2], "cmd")
    assert not (tmp_path / "study").exists()
    src = shutil.copytree(store["rolling", 1], tmp_path / "gappy")
    (src / "snap_200mm.csv").unlink()
    with pytest.raises(InputError, match="no snap_200mm.csv"):
        rolling_study.export_fill(src, tmp_path / "export")


def test_the_study_refuses_a_missing_or_columnless_strength_table_before_any_fill(tmp_path):
    out, runs = tmp_path / "study", tmp_path / "fills"
    res = subprocess.run([PY, str(ROOT / "studies/rolling_study.py"), "--in-bed", str(tmp_path / "none.csv"), "--out",
                          str(out), "--runs", str(runs)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and res.stderr.startswith("error: --in-bed: ") and len(res.stderr.splitlines()) == 1
    assert not out.exists() and not runs.exists()
    box = tmp_path / "box.csv"
    box.write_text("case,material,script\nbox400_rate20,corn-rolling,direct_shear\n")
    res = subprocess.run([PY, str(ROOT / "studies/rolling_study.py"), "--box", str(box), "--out", str(out), "--runs",
                          str(runs)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and res.stderr.splitlines() == [
        f"error: --box: {box} has no column phi_peak_deg (calibration/independence.py --summary writes one)"]
    assert not out.exists() and not runs.exists()


def test_the_answer_counts_its_seeds_in_english():
    assert report._seeds(1) == "1 seed"
    assert report._seeds(3, "rolling") == "3 rolling seeds"
