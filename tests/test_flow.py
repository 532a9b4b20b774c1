"""Known answers of the record measures in postproc/flow.py, postproc/records.py and postproc/stats.py (no YADE)."""
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from postproc.flow import dead_load_band_angle, disturbed_gaps, heave, packing_fraction, shear_band_angle
from postproc.records import row_at, windowed_mean
from tests.conftest import ROOT


def lattice(r_mm, length_mm, height_mm):
    """Return a square lattice of discs of radius r_mm touching each other (area fraction pi/4)."""
    x, y = np.meshgrid(np.arange(r_mm, length_mm, 2 * r_mm), np.arange(r_mm, height_mm, 2 * r_mm))
    return pd.DataFrame(dict(x_mm=x.ravel(), y_mm=y.ravel(), r_mm=r_mm))


def test_packing_fraction_of_a_square_lattice_is_pi_over_4():
    snap = lattice(5.0, 1000.0, 300.0)
    assert abs(packing_fraction(snap, 0.0, 1000.0, 25, 125) - math.pi / 4) < 1e-9


def test_heave_is_the_height_of_a_mound_over_the_tooth():
    bed = lattice(5.0, 1000.0, 200.0)
    mound = lattice(5.0, 200.0, 30.0).assign(x_mm=lambda d: d.x_mm + 400.0, y_mm=lambda d: d.y_mm + 200.0)
    snap = pd.concat([bed, mound])  # a 30 mm (3-grain) mound over x = 400..600 mm on a 200 mm bed
    assert heave(snap, 500.0, 200.0) == 30.0
    assert heave(snap, 800.0, 200.0) == 0.0


def test_disturbed_gaps_are_the_distances_of_the_moving_grains_to_floor_and_end_wall():
    snap = lattice(5.0, 1000.0, 300.0)
    box = (snap.x_mm > 300) & (snap.x_mm < 700) & (snap.y_mm > 120)  # grain centres 305-695, 125-295 mm
    pdr = snap.assign(pdr=np.where(box, 0.5, 0.05))  # the rest moved, but less than the 0.1 threshold
    assert disturbed_gaps(pdr, 1000.0, nth=1) == dict(floor_gap_mm=125.0, wall_gap_mm=305.0)
    # two rattlers at the floor and at the wall do not read as the zone: its 5th nearest grain does
    loose = pdr.index[(pdr.y_mm == 5.0) & (pdr.x_mm.isin([495.0, 505.0]))].tolist() + \
        pdr.index[(pdr.x_mm == 995.0) & (pdr.y_mm.isin([15.0, 25.0]))].tolist()
    pdr.loc[loose, "pdr"] = 0.45
    assert disturbed_gaps(pdr, 1000.0, nth=1) == dict(floor_gap_mm=5.0, wall_gap_mm=5.0)
    # the lattice has 39 grains in a row of the box: its 5th nearest are still in the bottom row / last column
    assert disturbed_gaps(pdr, 1000.0) == dict(floor_gap_mm=125.0, wall_gap_mm=305.0)


def test_shear_band_angle_finds_the_front_of_a_wedge():
    snap = lattice(5.0, 600.0, 250.0)
    for angle in (30.0, 45.0):
        # grains left of a line rising from the tip (0, 0) at `angle` move, the rest stand still
        pdr = snap.assign(pdr=np.where(snap.x_mm <= snap.y_mm / math.tan(math.radians(angle)), 1.0, 0.0))
        assert abs(shear_band_angle(pdr, 0.0, 0.0) - angle) < 2.0  # one-diameter bands and lattice steps


def dead_load(angle, tip=(300.0, 50.0)):
    """Return a lattice whose grains behind a line rising from the tip at `angle` (deg from +x)
    move with the bucket (PDR 1) back to x = 100 mm, the rest at PDR 0.3, and one loose grain at
    PDR 1 far ahead of the tip (a grain tumbling down the heap)."""
    snap = lattice(5.0, 600.0, 250.0)
    dx, dy = snap.x_mm - tip[0], snap.y_mm - tip[1]
    behind = (dy > 0) & (dx * math.sin(math.radians(angle)) <= dy * math.cos(math.radians(angle))) & (snap.x_mm > 100)
    pdr = snap.assign(pdr=np.where(behind, 1.0, 0.3))
    pdr.loc[(pdr.x_mm == 545.0) & (pdr.y_mm == 205.0), "pdr"] = 1.0
    return pdr


@pytest.mark.parametrize("angle", [60.0, 90.0, 120.0, 150.0])
def test_dead_load_band_angle_is_the_front_of_the_body_moving_with_the_bucket(angle):
    # leaning forward, upright and back over the bucket; the loose grain ahead is not the dead load
    assert abs(dead_load_band_angle(dead_load(angle), 300.0, 50.0) - angle) < 3.0  # lattice steps of 10 mm


def test_dead_load_band_angle_is_nan_without_a_dead_load_at_the_tooth():
    assert math.isnan(dead_load_band_angle(dead_load(120.0).assign(pdr=0.5), 300.0, 50.0))  # nothing moves with it
    assert math.isnan(dead_load_band_angle(dead_load(120.0), 590.0, 50.0))  # the body is 29 diameters away
    flat = dead_load(120.0)
    flat.loc[flat.y_mm > 65.0, "pdr"] = 0.3  # a body one band high above the tip
    assert math.isnan(dead_load_band_angle(flat, 300.0, 50.0))


def test_a_larger_body_away_from_the_tooth_does_not_hide_the_dead_load():
    pdr = dead_load(120.0)
    pdr.loc[(pdr.x_mm < 200) | (pdr.y_mm > 200), "pdr"] = 0.3  # the dead load cut to 15 bands, 200 mm < x
    slab = (pdr.x_mm > 400.0) & (pdr.y_mm < 50.0)  # 20 x 5 grains sliding 10 diameters ahead, below the tip
    pdr.loc[slab, "pdr"] = 1.0
    assert (pdr.pdr == 1.0).sum() - 1 < 2 * slab.sum()  # the dead load (and the loose grain) is the smaller body
    assert abs(dead_load_band_angle(pdr, 300.0, 50.0) - 120.0) < 3.0


def test_a_mark_is_read_at_its_own_sample_not_at_the_end_of_the_pdr_step():
    """A fill's record runs 12 mm past its last mark (the PDR step); a value "at 800 mm" is the
    800 mm sample's (domain tables made before de26f12, 2026-12-18, hold the 812 mm one as fill_kg_800)."""
    force = pd.DataFrame(dict(disp_mm=np.arange(1.0, 813.0)))
    force["fill_mass_kg"] = np.where(force.disp_mm <= 800, force.disp_mm / 800, 0.99)
    assert row_at(force, 800).fill_mass_kg == 1.0
    assert row_at(force, 799.6).disp_mm == 800.0
    assert windowed_mean(force, "fill_mass_kg", 800, 800) == 1.0


def test_ratio_of_means_and_its_standard_error():
    from postproc.stats import ratio_of_means
    r, se = ratio_of_means([9.0, 11.0], [18.0, 22.0])
    # means 10 and 20 with standard errors 1 and 2: both 10 % relative, so 2 * sqrt(0.1^2 + 0.1^2)
    assert r == 2.0 and abs(se - 2 * math.sqrt(0.02)) < 1e-12
    assert math.isnan(ratio_of_means([10.0], [20.0])[1])


def test_ratio_interval_widens_with_few_seeds():
    from postproc.stats import ratio_interval
    # equal relative scatter on both sides: Welch's degrees of freedom are n_a + n_b - 2
    r, se, half = ratio_interval([9.0, 11.0], [18.0, 22.0])
    assert r == 2.0 and abs(half / se - 4.302653) < 1e-5  # t(0.975, 2)
    r, se, half = ratio_interval([9.0, 11.0, 10.0, 9.0, 11.0], [18.0, 22.0, 20.0, 18.0, 22.0])
    assert abs(half / se - 2.306004) < 1e-5  # t(0.975, 8)
    assert math.isnan(ratio_interval([10.0], [20.0])[2])
    assert all(math.isnan(x) for x in ratio_interval([0.0, 0.0], [1.0, 2.0]))  # a zone absent without rolling


def test_paired_ratio_interval_cancels_what_pairs_share():
    from postproc.stats import paired_ratio_interval, ratio_interval
    a = np.array([70.0, 80.0, 75.0, 72.0, 78.0])  # seed-to-seed scatter of 4 N
    b = 1.03 * a + np.array([0.2, -0.2, 0.1, -0.1, 0.0])  # + 3 % and a scatter of 0.2 N within pairs
    r, se, half = paired_ratio_interval(a, b)
    assert abs(r - 1.03) < 1e-3 and abs(half / se - 2.776445) < 1e-5  # t(0.975, 4)
    assert se < 0.003 < ratio_interval(a, b)[1] / 5  # unpaired, the seeds' scatter swamps the 3 %
    assert math.isnan(paired_ratio_interval([10.0], [20.0])[1])
    assert paired_ratio_interval(-a, -b)[1:] == pytest.approx((se, half))  # a negative force (the vertical)
    with pytest.raises(ValueError, match="not pairs"):
        paired_ratio_interval([1.0, 2.0], [1.0])


def test_least_squares_recovers_a_plane_and_its_scatter():
    from postproc.stats import least_squares
    rng = np.random.default_rng(3)
    L, D = rng.uniform(1.5, 2.2, 400), rng.uniform(0.3, 0.6, 400)
    y = 60.0 + 10.0 * L - 20.0 * D + rng.normal(0, 2.0, 400)
    coef, cov, sd = least_squares(np.column_stack([np.ones(400), L, D]), y)
    se = np.sqrt(np.diag(cov))
    assert np.all(np.abs(coef - [60.0, 10.0, -20.0]) < 3 * se)   # within 3 standard errors
    assert abs(sd - 2.0) < 0.2                                  # 400 samples: sd known to 3.5 %


def test_domain_pool_fits_length_and_depth_from_stored_tables(tmp_path):
    """studies/domain_study.py --pool: a draft that grows with length only gives a length effect
    of 25 % x length x slope / mean draft and no depth effect, whatever each table's own offset
    (another material); tables at two speeds, or whose beds never differ in one size, are refused."""
    from studies.domain_study import boundary_effects
    from yade_scripts.validate import InputError
    tables = {"a": ([(1.7, 0.375), (2.125, 0.46875)], 0.0), "b": ([(1.7, 0.375), (2.125, 0.375)], 5.0),
              "c": ([(1.7, 0.375), (2.125, 0.375)], 0.0)}
    rows = {}
    for name, (beds, offset) in tables.items():
        rows[name] = [dict(length_m=L, depth_m=D, seed=s, mean_draft_N_600_800=40.0 + offset + 20.0 * L + (-0.5, 0.5)[s])
                      for L, D in beds for s in (0, 1)]
        pd.DataFrame(rows[name]).to_csv(tmp_path / f"{name}.csv", index=False)
        (tmp_path / f"{name}.json").write_text(json.dumps(dict(speed_mm_s=50.0 if name == "c" else None)))
    fit = boundary_effects([tmp_path / "a.csv", tmp_path / "b.csv"])
    mean = np.mean([r["mean_draft_N_600_800"] for r in rows["a"] + rows["b"]])
    assert math.isclose(fit["change_per_25pc_length"], 0.25 * 1.7 * 20.0 / mean, rel_tol=1e-9)
    assert abs(fit["change_per_25pc_depth"]) < 1e-9
    # the criterion's bed, 25 % longer and deeper: the sum, its error from the fit's covariance
    assert math.isclose(fit["change_per_25pc_both"], fit["change_per_25pc_length"] + fit["change_per_25pc_depth"])
    assert fit["change_per_25pc_both_se"] < fit["change_per_25pc_length_se"] + fit["change_per_25pc_depth_se"]
    assert math.isclose(fit["residual_sd_N"], math.sqrt(8 * 0.25 / 4), rel_tol=1e-9)  # 8 fills, 4 coefficients
    # beds of one table that differ in one size only: table b's, in length
    assert list(fit["one_size_steps"]) == ["b: 1.7x0.375 -> 2.125x0.375"]
    assert math.isclose(fit["one_size_steps"]["b: 1.7x0.375 -> 2.125x0.375"][0], (45 + 20 * 2.125) / (45 + 20 * 1.7) - 1)
    for bad in ([tmp_path / "a.csv", tmp_path / "c.csv"], [tmp_path / "a.csv", tmp_path / "missing.csv"],
                [tmp_path / "a.csv"]):
        with pytest.raises(InputError, match="--pool"):
            boundary_effects(bad)


def test_domain_study_refuses_a_comparison_it_cannot_make(tmp_path):
    """studies/domain_study.py: --paired with a bed it cannot cut (only the length is cut) is refused
    before any fill."""
    from studies.domain_study import main
    from yade_scripts.validate import InputError
    with pytest.raises(InputError, match="--paired"):
        main(["--paired", "--larger", "domain-long", "domain-deep", "--out", str(tmp_path), "--runs", str(tmp_path)])
    assert not any(tmp_path.iterdir())


def fake_domain_fills(monkeypatch, table, against, factor):
    """Make studies/domain_study.py's fills "draw" `factor` x the stored `against` row of their seed in
    `table`, without YADE; return the dict that collects the fills asked for."""
    from studies import domain_study
    stored = pd.read_csv(table).set_index(["preset", "seed"])
    asked = {}
    monkeypatch.setattr(domain_study.batch, "store", lambda jobs, runs, where: asked.update(jobs) or {k: k for k in jobs})
    monkeypatch.setattr(domain_study, "row", lambda preset, case: dict(
        stored.loc[against, case[1]].to_dict(), preset=preset, seed=case[1],
        mean_draft_N_600_800=factor * stored.loc[against, case[1]].mean_draft_N_600_800))
    return asked


def test_domain_default_from_takes_stored_rows(tmp_path, monkeypatch):
    """studies/domain_study.py --default-from: the default bed's rows come from the stored table and
    only the larger bed's fills are run. A row is found by its fill's scene, not its preset label:
    in this table (made with the 0.375 m default) the fills labelled domain-deep are those of
    today's 0.469 m default in the bed's stored body order (--body-order stored; the default renumbers
    its grains in space). A seed the table lacks, another speed,
    another body order, or a table without the default's fills (one made before the default's depth
    changed) is refused first. The table's fills ran the Cundall-0.1 material, so the study takes
    that material here."""
    from studies import domain_study
    from yade_scripts.validate import InputError
    monkeypatch.setattr(domain_study, "MATERIAL", ROOT / "studies/results/materials-cundall-0.1/corn-no-rolling.toml")
    table = str(ROOT / "studies/results/domain-size/domain-size-1.7x0.375-deep-only-8seeds.csv")
    # the former table, of 1.7 x 0.375 and 2.125 x 0.469 m beds
    former = str(ROOT / "studies/results/domain-size/domain-size-1.7x0.375-bed-density-8seeds.csv")
    stored = ["--body-order", "stored"]
    for extra, field in ((["--seeds", "1", "9"], "no row of the fill of default seed 9"), (["--speed", "50"], "--speed"),
                         (["--default-from", former], "no row of the fill of default seed 1"),
                         (["--body-order", "space"], "no row of the fill of default seed 1")):
        with pytest.raises(InputError, match=field):
            domain_study.main(["--default-from", table, "--out", str(tmp_path / "out"), "--runs", str(tmp_path)]
                              + stored + extra)
    assert not any(tmp_path.iterdir())
    asked = fake_domain_fills(monkeypatch, table, "domain-deep", 1.02)  # the larger bed draws 2 % more
    domain_study.main(["--default-from", table, "--larger", "domain-deep", "--seeds", "1", "2", "3",
                       "--out", str(tmp_path / "out"), "--runs", str(tmp_path)] + stored)
    assert sorted(asked) == [("domain-deep", s) for s in (1, 2, 3)]
    summary = json.loads((tmp_path / "out/domain-size.json").read_text())
    assert summary["default_from"] == Path(table).name
    assert summary["larger"]["domain-deep"]["change"] == pytest.approx(0.02)
    written = pd.read_csv(tmp_path / "out/domain-size.csv")
    assert list(written.preset) == ["domain-deep"] * 3 + ["default"] * 3
    assert written[written.preset == "default"].mean_draft_N_600_800.tolist() == [78.04, 76.44, 74.51]
