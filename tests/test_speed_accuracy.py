"""The speed-accuracy chart's post-processing (postproc/speed_accuracy.py) on a synthetic fills
table with known answers, and the settings file's checks (benchmarks/speed_accuracy.py)."""
import math

import numpy as np
import pandas as pd
import pytest

from benchmarks import speed_accuracy as bench
from postproc import speed_accuracy, stability
from postproc.records import bed_and_overlap, read_meta
from scipy import stats
from studies import batch
from yade_scripts import fill
from tests.conftest import ROOT, run_script
from yade_scripts.validate import InputError

SETTINGS = {  # name: (wall time of a fill in s, draft gain, fill gain)
    "rig": (1000.0, 1.00, 1.00), "fast": (100.0, 1.20, 1.10), "mid": (300.0, 1.04, 1.01), "slow-bad": (500.0, 1.30, 1.00)}
STEPS = {"rig": 100_000, "fast": 10_000, "mid": 30_000, "slow-bad": 50_000}


def fills():
    rows = []
    for material, scale in (("corn-no-rolling", 1.0), ("corn-rolling", 1.5)):
        for name, (wall, g_draft, g_fill) in SETTINGS.items():
            for seed in (1, 2, 3):
                noise = {1: -0.01, 2: 0.0, 3: 0.01}[seed] if name == "mid" else 0.0
                rows.append(dict(material=material, name=name, seed=seed, preset="default", speed_mm_s=None,
                                 dt_safety=None, kn_factor=None, draft_N=scale * (20 + seed) * (g_draft + noise),
                                 fill_mass_kg=2.0 * g_fill, wall_s=wall * scale, steps=STEPS[name],
                                 is_reference=name == "rig",
                                 is_default=name == "mid"))
    return pd.DataFrame(rows)


def test_points_are_paired_errors_and_speedups():
    pts = speed_accuracy.points(fills()).set_index(["material", "name"])
    assert list(pts.reset_index().columns) == speed_accuracy.POINT_COLUMNS
    fast = pts.loc["corn-rolling", "fast"]
    assert fast.speedup == pytest.approx(10.0) and fast.draft_error_pct == pytest.approx(20.0)
    assert fast.fill_error_pct == pytest.approx(10.0) and fast.draft_95_pct == pytest.approx(0.0, abs=1e-9)
    assert fast.seeds == 3 and pts.loc["corn-rolling", "rig"].draft_error_pct == 0.0
    mid = pts.loc["corn-no-rolling", "mid"]  # drafts 21 x 1.03, 22 x 1.04, 23 x 1.05 against 21, 22, 23
    ratio = (21 * 1.03 + 22 * 1.04 + 23 * 1.05) / 66
    resid = pd.Series([21 * 1.03, 22 * 1.04, 23 * 1.05]) - ratio * pd.Series([21, 22, 23])
    assert mid.draft_error_pct == pytest.approx(100 * (ratio - 1))
    assert mid.draft_95_pct == pytest.approx(100 * stats.t.ppf(0.975, 2) * resid.std() / math.sqrt(3) / 22)
    assert mid.is_default and not mid.is_reference


def step_cost_table():
    """Three rounds per setting and material: a step of fast 8 ms, of the others 10 ms (medians; the
    second round of each 10 % slower, as a drifting machine makes it)."""
    rows = []
    for material in ("corn-no-rolling", "corn-rolling"):
        for name in SETTINGS:
            step_s = 0.008 if name == "fast" else 0.010
            for rnd, drift in ((1, 1.0), (2, 1.1), (3, 1.0)):
                rows.append(dict(material=material, name=name, round=rnd, speed_mm_s=200.0, steps=1000,
                                 wall_s=1000 * step_s * drift, step_s=step_s * drift))
    return pd.DataFrame(rows)


def test_the_speedup_is_read_from_the_one_run_step_costs():
    costs = speed_accuracy.step_costs(step_cost_table())
    assert costs[("corn-rolling", "fast")] == pytest.approx(0.008)
    pts = speed_accuracy.points(fills(), costs).set_index(["material", "name"])
    fast, mid = pts.loc["corn-rolling", "fast"], pts.loc["corn-rolling", "mid"]
    assert fast.speedup == pytest.approx(100_000 * 0.010 / (10_000 * 0.008)) and fast.speedup_from == "step cost"
    assert mid.speedup == pytest.approx(100_000 / 30_000) and mid.cost_s == pytest.approx(30_000 * 0.010)
    lost = speed_accuracy.step_costs(step_cost_table().query("name != 'fast'"))  # no cost of fast: none is read
    pts = speed_accuracy.points(fills(), lost).set_index(["material", "name"])
    assert (pts.speedup_from == "wall time").all() and pts.cost_s.isna().all()
    assert pts.loc["corn-rolling", "fast"].speedup == pytest.approx(10.0)
    assert pts.loc["corn-rolling", "mid"].speedup == pytest.approx(1000 / 300)


def test_the_default_is_the_fastest_setting_within_5_pct_for_both_materials():
    costs = speed_accuracy.step_costs(step_cost_table())
    pts = speed_accuracy.points(fills(), costs)
    assert set(pts[pts.within_5pct].name) == {"rig", "mid"}  # fast is 20 % off, slow-bad 30 %
    assert speed_accuracy.chosen_default(pts) == ("mid", True)
    # never the reference; with 2 paired seeds mid is not within 5 %, nor with one material: the
    # most accurate setting with 3 seeds of both is then fast (20 % off against slow-bad's 30 %)
    two_seeds = fills().query("not (name == 'mid' and seed == 3)")
    assert speed_accuracy.chosen_default(speed_accuracy.points(two_seeds, costs)) == ("fast", False)
    one_material = fills().query("not (name == 'mid' and material == 'corn-rolling')")
    assert speed_accuracy.chosen_default(speed_accuracy.points(one_material, costs)) == ("fast", False)
    assert speed_accuracy.chosen_default(speed_accuracy.points(fills().query("name == 'rig'"), costs)) == (None, False)


def test_the_default_s_main_job_fits_the_time_budget():
    """The main job is the default preset's material's fill: mid's costs 30 000 x 10 ms = 300 s, fast's
    10 000 x 8 ms = 80 s; without step costs the fills' own wall times (300 and 100 s) count."""
    costs = speed_accuracy.step_costs(step_cost_table())
    pts = speed_accuracy.points(fills(), costs)
    assert speed_accuracy.main_job_material() == "corn-no-rolling"
    assert speed_accuracy.main_job_s(pts, "corn-no-rolling")["mid"] == pytest.approx(300.0)
    assert speed_accuracy.chosen_default(pts, budget_s=300.0) == ("mid", True)
    assert speed_accuracy.chosen_default(pts, budget_s=299.0) == ("fast", False)  # the most accurate that fits
    assert speed_accuracy.chosen_default(pts, budget_s=79.0) == (None, False)
    assert speed_accuracy.chosen_default(pts, budget_s=None) == ("mid", True)
    by_wall = speed_accuracy.points(fills())
    assert speed_accuracy.chosen_default(by_wall, budget_s=99.0) == (None, False)
    assert speed_accuracy.chosen_default(by_wall, budget_s=100.0) == ("fast", False)
    text = speed_accuracy.summary(pts, budget_s=299.0)
    assert text.endswith("the chart's default: none within 5 % over 3 seeds for every material inside a 4.98 min "
                         "main job; the most accurate that fits: fast (corn-no-rolling draft +20.0 %, fill +10.0 %, "
                         "corn-rolling draft +20.0 %, fill +10.0 %; main job's drag 1.3 min)")
    assert speed_accuracy.summary(pts).splitlines()[-1].startswith("the chart's default: mid (corn-no-rolling draft")


def test_the_pareto_front_leaves_out_a_slower_and_worse_setting():
    pts = speed_accuracy.points(fills())
    front = set(pts[pts.on_front & (pts.material == "corn-no-rolling")].name)
    assert front == {"rig", "mid", "fast"}  # slow-bad is slower than mid and fast and less accurate than both


def test_one_reference_per_material():
    bad = fills()
    bad.loc[bad.name == "fast", "is_reference"] = True
    with pytest.raises(ValueError, match="exactly one reference"):
        speed_accuracy.points(bad)


def test_rebuild_from_the_folder(tmp_path):
    fills().to_csv(tmp_path / "fills.csv", index=False)
    step_cost_table().to_csv(tmp_path / "step-cost.csv", index=False)
    res = run_script([ROOT / "postproc/speed_accuracy.py", tmp_path], tmp_path)
    assert res.returncode == 0, res.stderr
    assert "the chart's default: mid" in res.stdout
    pts = pd.read_csv(tmp_path / "points.csv")
    assert (pts.speedup_from == "step cost").all() and pts.query("name == 'fast'").speedup.iloc[0] == pytest.approx(12.5)
    assert len(pts) == 8 and (tmp_path / "speed-accuracy.png").stat().st_size > 10_000
    res = run_script([ROOT / "postproc/speed_accuracy.py", tmp_path / "none"], tmp_path)
    assert res.returncode == 2 and "holds no fills.csv" in res.stderr


def test_the_settings_file_is_checked(tmp_path):
    cfg = bench.load_settings(ROOT / "benchmarks/speed_accuracy.toml")
    assert cfg["setting"][cfg["reference"]] == {"preset": "default", "speed_mm_s": 10.0, "keep_at_mm": [550]}
    for text, field in (('seeds = [1]\nreference = "x"\ndefault = "a"\n[setting.a]\npreset = "default"\n', "settings.reference"),
                        ('seeds = [1]\nreference = "a"\ndefault = "a"\n[setting.a]\npreset = "default"\nspeed_mm_s = 0.1\n',
                         "setting.a.speed_mm_s"),
                        ('seeds = [1]\nreference = "a"\ndefault = "a"\n[setting.a]\npreset = "default"\nkn = 1\n', "setting.a.kn"),
                        ('seeds = [1]\nreference = "a"\ndefault = "a"\n[setting.a]\npreset = "default"\nkeep_at_mm = [555]\n',
                         "setting.a.keep_at_mm: 555 mm"),
                        ('seeds = [1]\nreference = "a"\ndefault = "a"\n[setting.a]\npreset = "default"\nkeep_at_mm = 550\n',
                         "setting.a.keep_at_mm")):
        (tmp_path / "s.toml").write_text(text)
        with pytest.raises(InputError, match=field.replace(".", r"\.")):
            bench.load_settings(tmp_path / "s.toml")


def speed_fills():
    """Fills of one material at 10 (the reference), 20, 50, 100 and 200 mm/s (the default, its
    preset's speed), whose draft rises by the known gains with the speed, scattered by +-0.5 %
    between seeds; seed 3 at 200 mm/s stopped by a guard; and three fills that are not of the speed
    sweep: a kn setting, a time-step setting and another preset at 200 mm/s."""
    gains = {10.0: 1.0, 20.0: 1.01, 50.0: 1.02, 100.0: 1.10, 200.0: 1.25}
    rows = []
    for speed, gain in gains.items():
        for seed in (1, 2, 3):
            noise = 0.005 * (seed - 2) if speed != 10.0 else 0.0
            rows.append(dict(material="corn-no-rolling", name=f"v{speed:g}", seed=seed, preset="default",
                             speed_mm_s=None if speed == 200.0 else speed, dt_safety=None, kn_factor=None,
                             draft_N=(20 + seed) * (gain + noise), fill_mass_kg=2.0, wall_s=2000.0 / speed,
                             steps=int(1e6 / speed), window_speed_mm_s=speed, failure="", is_reference=speed == 10.0,
                             is_default=speed == 200.0, run=f"run-{speed:g}-{seed}"))
    stopped = dict(rows[-1], draft_N=None, fill_mass_kg=None, wall_s=None, steps=None,
                   failure="guard: time step too large")
    others = [dict(rows[-2], name="kn4", kn_factor=0.25, draft_N=50.0, is_default=False),
              dict(rows[-2], name="dt09", dt_safety=0.9, draft_N=50.0, is_default=False),
              dict(rows[-2], name="d20", preset="coarse-20", draft_N=50.0, is_default=False)]
    return pd.DataFrame([*rows[:-1], stopped, *others])


def test_the_drag_speed_sweep_gives_the_quasi_static_limit(tmp_path):
    fills = speed_fills()
    sweep = speed_accuracy.speed_sweeps(fills)["corn-no-rolling"]
    assert sorted(sweep.value.unique()) == [10.0, 20.0, 50.0, 100.0, 200.0]  # the other settings are not speeds
    assert (sweep.reference == 10.0).all() and len(sweep) == 15 and (sweep.draft_N != 50.0).all()
    fills.to_csv(tmp_path / "fills.csv", index=False)
    speed_accuracy.rebuild(tmp_path, tmp_path / "stability")
    path = tmp_path / "stability" / "drag-speed-mm_s-corn-no-rolling.csv"
    summary, lim = stability.rebuild_sweep(path)
    row = lim.iloc[0]
    assert row.side == "above" and row.last_within_5pct == 50.0 and row.first_not_within == 100.0
    assert row.first_over_5pct == 100.0 and row.draft_change_pct == pytest.approx(10.0, abs=0.5)
    assert row.last_all_ran == 100.0 and row.first_failure == 200.0 and row.failure == "guard"
    assert path.with_suffix(".png").stat().st_size > 10_000
    pts = pd.read_csv(tmp_path / "points.csv").set_index("name")
    assert pts.loc["v200", "seeds"] == 2  # the stopped fill is not a point's


def test_a_fill_row_reads_the_committed_default_fill():
    """The stored seed-1 default fill (studies/results/rolling-vs-no-rolling-model-seed1): the
    table.csv beside it, written by another path (studies/rolling_study.py), gives the same draft
    and fill."""
    folder = ROOT / "studies/results/rolling-vs-no-rolling-model-seed1/no-rolling"
    table = pd.read_csv(folder.parent / "table.csv").set_index("family").loc["no-rolling"]
    row = bench.fill_row(folder)
    assert row["draft_N"] == pytest.approx(table.draft_N_600_800mm, rel=1e-12)
    assert row["fill_mass_kg"] == pytest.approx(table.fill_mass_kg_800mm, rel=1e-12)
    assert 0 < row["steps"] < table.steps and row["wall_s"] > 0
    assert row["bulk_density_kg_m3"] == read_meta(folder)["bed"]["bulk_density_kg_m3"] > 700
    assert np.isnan(row["p99_overlap_d"])  # made before overlap.csv


def test_bed_and_overlap_takes_the_largest_overlaps_of_a_fill(tmp_path):
    import json
    (tmp_path / "meta.json").write_text(json.dumps({"complete": True, "bed": {"bulk_density_kg_m3": 776.5, "surface_m": 0.4625}}))
    pd.DataFrame(dict(disp_mm=[10, 20, 30], mean_overlap_d=[1e-4, 3e-4, 2e-4], p99_overlap_d=[1e-3, 2e-3, 4e-3],
                      tooth_p99_overlap_d=[5e-3, 1e-3, 2e-3])).to_csv(tmp_path / "overlap.csv", index=False)
    got = bed_and_overlap(tmp_path)
    assert got == dict(bulk_density_kg_m3=776.5, bed_surface_mm=462.5, mean_overlap_d=3e-4, p99_overlap_d=4e-3, tooth_p99_overlap_d=5e-3)


def test_the_window_speed_is_the_speed_step_s_second():
    assert bench.speed_mm_s_at({"preset": "default"}) == 200.0
    assert bench.speed_mm_s_at({"preset": "default", "speed_mm_s": 10.0}) == 10.0
    assert bench.speed_mm_s_at({"preset": "rig-speed-step"}) == 10.0
    assert bench.speed_mm_s_at({"preset": "rig-speed-step"}, 0.0) == 50.0


def test_the_fills_queue_setting_by_setting_as_named_then_seed_by_seed():
    nr, r = bench.MATERIALS
    assert bench.queue(["v50", "rig"], [1, 2]) == [("v50", nr, 1), ("v50", r, 1), ("v50", nr, 2), ("v50", r, 2),
                                                   ("rig", nr, 1), ("rig", r, 1), ("rig", nr, 2), ("rig", r, 2)]
    assert bench.queue(["rig"], [2, 3], "rolling") == [("rig", r, 2), ("rig", r, 3)]
    assert bench.queue(["rig"], [3], "no-rolling") == [("rig", nr, 3)]


def test_every_setting_makes_a_valid_fill(tmp_path):
    """Each setting of the shipped settings file gives, for both materials, a fill the checks accept
    (the preset, its overrides and the material variant), and no two settings the same fill."""
    cfg = bench.load_settings(ROOT / "benchmarks/speed_accuracy.toml")
    for base in bench.MATERIALS:
        names = {n: batch.run_name(**bench.job(s, n, base, 1, tmp_path)) for n, s in cfg["setting"].items()}
        assert len(set(names.values())) == len(names), names


def test_the_step_cost_benchmark_drags_each_setting_a_few_thousand_steps_at_its_own_speed(tmp_path):
    """The timed drag is step_cost.STEPS steps of the time step the committed reference fill ran at
    (its meta.json's dt_s; x 4 at kn / 16), at the setting's first speed, in whole mm."""
    from benchmarks import step_cost
    cfg = bench.load_settings(ROOT / "benchmarks/speed_accuracy.toml")
    dt = read_meta(ROOT / "studies/results/rig-speed-reference/store/corn-no-rolling-s1-4e1d74936b")["dt_s"]
    for name, dt_s, mm_s in (("rig", dt, 10.0), ("default", dt, 200.0), ("v100-kn16", 4 * dt, 100.0),
                             ("step-50-10", dt, 50.0)):
        j = batch.job_config(**bench.job(cfg["setting"][name], name, bench.MATERIALS[0], 1, tmp_path))
        assert step_cost.drag_mm(j) == pytest.approx(math.ceil(step_cost.STEPS * dt_s * mm_s)), name
    rig = batch.job_config(**bench.job(cfg["setting"]["rig"], "rig", bench.MATERIALS[0], 1, tmp_path))
    assert step_cost.drag_mm(rig) == pytest.approx(2.0)


def test_the_step_cost_benchmark_refuses_bad_input(tmp_path):
    for args, field in ((["--rounds", "0", "--only", "rig"], "--rounds"), (["--only", "nope"], "--only"),
                        ([], "--only")):
        res = run_script([ROOT / "benchmarks/step_cost.py", *args, "--out", tmp_path / "out"], tmp_path)
        assert res.returncode == 2 and res.stderr.strip().startswith(f"error: {field}:"), res.stderr
        assert not (tmp_path / "out").exists()


def test_the_rolling_study_s_kn_variants_are_the_chart_s_fills(tmp_path):
    """studies/rolling_study.py --kn-factor writes its variants as the chart does (another note, the
    same physics), so that a study at a chart setting reuses the chart's fills from its store."""
    from studies import variants
    cfg = bench.load_settings(ROOT / "benchmarks/speed_accuracy.toml")
    for base in bench.MATERIALS:
        chart = bench.job(cfg["setting"]["v100-kn16"], "v100-kn16", base, 2, tmp_path / "chart")
        study = variants.kn_variant(base, 0.0625, tmp_path / "study", "another note")
        assert batch.run_name(**chart) == batch.run_name("default", study, seed=2, speed_mm_s=100.0)
        assert batch.run_name(**chart) != batch.run_name("default", base, seed=2, speed_mm_s=100.0)


def test_a_preset_s_kn_factor_is_the_chart_s_kn_variant(tmp_path, monkeypatch):
    """A preset's [contact] kn_factor runs any material as the chart's kn variant of it (name and
    stiffness), so that a preset at a chart setting is that setting's fill in the store; a factor
    out of range or an unknown key is refused, naming the field."""
    import shutil
    for f in fill.PRESETS.glob("*.toml"):
        shutil.copy(f, tmp_path)
    (tmp_path / "soft.toml").write_text('base = "default"\n[motion]\nspeed_m_s = 0.1\n[contact]\nkn_factor = 0.0625\n')
    cfg = bench.load_settings(ROOT / "benchmarks/speed_accuracy.toml")
    charts = {base: bench.job(cfg["setting"]["v100-kn16"], "v100-kn16", base, 2, tmp_path / "chart")
              for base in bench.MATERIALS}
    monkeypatch.setattr(fill, "PRESETS", tmp_path)
    for base, chart in charts.items():
        soft = fill.load_config("soft", base)
        assert soft["material"]["contact"]["kn_N_m"] == 0.0625 * fill.load_config("default", base)["material"]["contact"]["kn_N_m"]
        assert "contact" not in soft
        assert batch.run_name("soft", base, seed=2) == batch.run_name(**chart)
    for text, field in (("kn_factor = 0.0", "contact.kn_factor"), ("kn_factor = 5.0", "contact.kn_factor"),
                        ("kn = 0.5", "contact.kn")):
        (tmp_path / "bad.toml").write_text(f'base = "default"\n[contact]\n{text}\n')
        with pytest.raises(fill.v.InputError, match=f"^{field}:"):
            fill.load_config("bad")


def test_a_command_that_runs_one_seed_tables_every_seed(tmp_path):
    """benchmarks/speed_accuracy.py --seeds 2 runs seed 2's fills only, but its tables take every
    complete fill of the settings file's seeds too: here the committed stores' fills, all complete
    for the reference's seeds 1 and 2, so that nothing runs."""
    out = tmp_path / "chart"
    res = run_script([ROOT / "benchmarks/speed_accuracy.py", "--only", "rig", "--seeds", "2", "--jobs", "1",
                      "--runs", ROOT / "benchmarks/results/speed-accuracy/store", "--out", out,
                      "--stability", tmp_path / "stability"], tmp_path)
    assert res.returncode == 0, res.stderr
    fills = pd.read_csv(out / "fills.csv")
    for material in ("corn-no-rolling", "corn-rolling"):
        assert set(fills[(fills.name == "rig") & (fills.material == material)].seed) >= {1, 2}
        assert 1 in set(fills[(fills.name == "kn16") & (fills.material == material)].seed)
    pts = pd.read_csv(out / "points.csv")
    assert (pts[pts.name == "rig"].seeds >= 2).all()
