"""Force-curve regression by ensemble: the ensemble preset's fills over many seeds, the stored
reference ensemble, and the statistical comparison of a fresh ensemble against it.

  /usr/bin/python3 tests/ensemble.py store --reason "why the reference changes"
  /usr/bin/python3 tests/ensemble.py compare --seeds 101 140 [--density-factor 1.1]

`store` runs seeds 1-50 and writes tests/reference/ensemble.csv (one row per seed) and
ensemble.json (command, reason, revision). `compare` runs a fresh ensemble on other seeds and
prints the comparison; --density-factor scales the frozen material's particle density, a
deliberate physical change (the quasi-static draft scales with rho g) to show the test's power.

The test: for each feature (mean draft and mean vertical force over the steady cut, 200-400 mm,
and the fill mass at 400 mm), Welch's t-test of the fresh seeds against the reference's, at a
family-wise 5 % (Bonferroni: each at 5 % / 3). Unlike the bitwise quick-fill reference, it
survives a new YADE, compiler or machine, which move every bit but not the means, and it fails
when the physics moves the mean. The reference is made by this code: it guards against change,
it does not show that the physics is right.
"""
import argparse
import datetime
import json
import math
import sys
import tempfile
from pathlib import Path

import pandas as pd
from scipy import stats

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
PRESET = "ensemble"
REFERENCE = ROOT / "tests" / "reference" / "ensemble.csv"
REFERENCE_SEEDS = range(1, 51)
WINDOW_MM = (200, 400)
FEATURES = ("draft_N_200_400mm", "vertical_N_200_400mm", "fill_mass_kg_400mm")
BED_REFUSED = "rained bed too low to strike off"
ALPHA = 0.05
"""family-wise significance over the features (each tested at ALPHA / len(FEATURES))"""


def features(folder):
    """Return the features of one ensemble fill record: mean draft and vertical force (N) over
    WINDOW_MM and the fill mass (kg) at its end."""
    from postproc.records import load_fill, row_at, windowed_mean
    _, force = load_fill(folder)
    return {FEATURES[0]: windowed_mean(force, "draft_N", *WINDOW_MM),
            FEATURES[1]: windowed_mean(force, "vertical_N", *WINDOW_MM),
            FEATURES[2]: float(row_at(force, WINDOW_MM[1]).fill_mass_kg)}


def material_file(density_factor, folder):
    """Return the ensemble's material file: the preset's own for a factor of 1, else a copy in
    `folder` with the particle density scaled by density_factor."""
    import tomllib
    from yade_scripts.fill import load_config
    source = ROOT / load_config(PRESET, None, {})["material"]["source_file"]
    if density_factor == 1.0:
        return source
    text = source.read_text()
    rho = tomllib.loads(text)["particles"]["density_kg_m3"]
    line = f"density_kg_m3 = {rho!r}"
    if line not in text:
        raise ValueError(f"{source}: no line '{line}' to scale")
    out = Path(folder) / f"density-x{density_factor:g}.toml"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text.replace(line, f"density_kg_m3 = {rho * density_factor!r}"))
    return out


def run(seeds, runs, density_factor=1.0, where=None):
    """Run (or reuse) the ensemble preset's fills of `seeds` in the store `runs`, one per core;
    return (their features, one row per seed (index: seed), the seeds whose bed the scene refused).

    A seed whose rained bed has a column too low to strike off (packing.make_bed refuses it, exit
    3) is left out and listed: 1 of seeds 1-50 with 20 mm grains. Any other failure raises."""
    from studies import batch, engine
    from yade_scripts.records import IncompleteRecord
    material = material_file(density_factor, runs)
    jobs = {s: dict(preset=PRESET, material=material, seed=s) for s in seeds}
    try:
        folders = batch.store(jobs, runs=runs, where=where or engine.Where())
    except RuntimeError:
        folders = {s: Path(runs) / batch.run_name(**job) for s, job in jobs.items()}
    rows, refused = {}, []
    for s, folder in folders.items():
        try:
            rows[s] = features(folder)
        except IncompleteRecord:
            if BED_REFUSED not in engine.beside(folder, ".log").read_text():
                raise
            refused.append(s)
    return pd.DataFrame(rows).T.rename_axis("seed"), refused


def compare(reference, fresh, alpha=ALPHA):
    """Return one row per feature: the two ensembles' means and sds, the fresh mean's change (%)
    and its 95 % half width (Welch), Welch's p value, and `differs` (p below alpha / features)."""
    from postproc.stats import difference_interval
    rows = []
    for f in FEATURES:
        a, b = reference[f].to_numpy(float), fresh[f].to_numpy(float)
        diff, _, half = difference_interval(a, b)
        p = float(stats.ttest_ind(b, a, equal_var=False).pvalue)
        rows.append({"feature": f, "reference_mean": a.mean(), "reference_sd": a.std(ddof=1), "fresh_mean": b.mean(),
                     "fresh_sd": b.std(ddof=1), "change_pct": 100 * diff / a.mean(),
                     "change_95_pct": 100 * half / abs(a.mean()), "p_value": p, "differs": p < alpha / len(FEATURES)})
    return pd.DataFrame(rows).set_index("feature")


def detectable_change(reference, n_fresh, alpha=ALPHA, power=0.8):
    """Return, per feature, the smallest change of the mean (as a fraction of the reference mean)
    that a fresh ensemble of n_fresh seeds detects with probability `power`: the normal
    approximation (z_(1 - alpha / 2 / features) + z_power) sd sqrt(1 / n_ref + 1 / n_fresh) / mean,
    with the reference's own sd for both ensembles."""
    z = stats.norm.ppf(1 - alpha / 2 / len(FEATURES)) + stats.norm.ppf(power)
    n_ref = len(reference)
    return {f: float(z * reference[f].std(ddof=1) * math.sqrt(1 / n_ref + 1 / n_fresh) / abs(reference[f].mean()))
            for f in FEATURES}


def read_reference():
    """Return the stored reference ensemble (one row per seed) and its metadata."""
    return (pd.read_csv(REFERENCE, index_col="seed"),
            json.loads(REFERENCE.with_suffix(".json").read_text()))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    st = sub.add_parser("store", help="run the reference seeds and store them")
    st.add_argument("--reason", required=True, help="why the stored reference is regenerated")
    cmp_ = sub.add_parser("compare", help="run a fresh ensemble and compare it with the reference")
    cmp_.add_argument("--seeds", type=int, nargs=2, metavar=("FIRST", "LAST"), required=True)
    cmp_.add_argument("--density-factor", type=float, default=1.0)
    cmp_.add_argument("--csv", help="write the comparison table here, and the fresh seeds' features beside it "
                                    "(<name>-seeds.csv)")
    from studies import engine
    for p in (st, cmp_):
        p.add_argument("--runs", help="fill store (default: a temporary folder)")
        engine.add_options(p)
    args = ap.parse_args()
    where = engine.where(args)
    with tempfile.TemporaryDirectory() as tmp:
        runs = Path(args.runs or tmp)
        if args.command == "store":
            table, refused = run(REFERENCE_SEEDS, runs, where=where)
            meta = json.loads(next(p for p in runs.glob(f"*-s{table.index[0]}-*") if p.is_dir()).joinpath("meta.json").read_text())
            table.to_csv(REFERENCE)
            REFERENCE.with_suffix(".json").write_text(json.dumps({
                "label": "regression reference made by this code (guards against change, proves nothing)",
                "reason": args.reason, "date": datetime.date.today().isoformat(),
                "command": "/usr/bin/python3 tests/ensemble.py store --reason ...", "preset": PRESET,
                "seeds": [REFERENCE_SEEDS.start, REFERENCE_SEEDS.stop - 1], "seeds_refused": refused, "git_revision": meta["git_revision"],
                "yade_version": meta["yade_version"]}, indent=2) + "\n")
            print(table.describe().to_string())
        else:
            if not 0.5 <= args.density_factor <= 2.0:
                sys.exit(f"--density-factor: {args.density_factor} outside 0.5-2.0")
            reference, _ = read_reference()
            fresh, refused = run(range(args.seeds[0], args.seeds[1] + 1), runs, args.density_factor, where)
            table = compare(reference, fresh)
            print(f"{len(fresh)} fresh seeds against {len(reference)}; beds refused: {refused or 'none'}")
            print(table.to_string(float_format=lambda x: f"{x:.4g}"))
            if args.csv:
                table.to_csv(args.csv)
                fresh.to_csv(Path(args.csv).with_name(Path(args.csv).stem + "-seeds.csv"))


if __name__ == "__main__":
    main()
