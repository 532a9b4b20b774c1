"""Where the methods fail (benchmark, not a test): sweeps one numerical setting of a fill away from
the material's own until the fill fails or its draft moves by more than 5 %, and charts it with
its limit as a number.

  /usr/bin/python3 benchmarks/stability.py SWEEP [--material FILE] [--values ...] [--seeds 1 2 3]
                                           [--preset ensemble] [--out benchmarks/results/stability]

SWEEP is one of SWEEPS: dt-safety (the time step, both laws), alpha-kr (the rolling law's
rotational stiffness at the time step of the material's alphaKr), kn-factor (the contact
stiffness), cundall (Cundall damping added to the material's model in the drag), restitution (the
dashpot's coefficient, maize-steel scaled with it; the linear law only). Each value is a material
variant written to <out>/materials/ (studies/variants.py) or a fill option; the fills run two at
a time in the studies' fill store. A fill fails when a runtime guard stops it (yade_scripts/guards.py:
runaway energy, or a mean overlap over guards.OVERLAP_LIMIT) or when its bed is refused (too
compacted to strike off at its depth); the table says which. The draft and fill changes against
the sweep's reference value are paired by seed (postproc.stats.change_table). Writes
<sweep>-<material>.csv (one row per fill, with the bed's bulk density and the largest mean and
99th-percentile overlap of its overlap.csv, over the scene and near the tooth), then from that
table alone -summary.csv, .png and the sweep's rows of limits.csv (postproc/stability.py, which
rebuilds them: `/usr/bin/python3 postproc/stability.py DIR`).
"""
import math
import sys
from pathlib import Path

ROOT = Path(__file__ if __file__.endswith(".py") else sys.argv[0]).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import pandas as pd  # noqa: E402

from postproc import stability  # noqa: E402
from postproc.records import bed_and_overlap  # noqa: E402
from studies import batch, variants  # noqa: E402
from yade_scripts import materials, records, validate  # noqa: E402
from yade_scripts.fill import load_config  # noqa: E402

MATERIALS = [ROOT / "calibration/materials/corn-no-rolling.toml", ROOT / "calibration/materials/corn-rolling.toml"]
SWEEPS = {
    "dt-safety": dict(values=[0.8, 1.2, 1.6, 2.0, 2.4, 2.8], reference=None),
    "alpha-kr": dict(values=[2.0, 4.0, 8.0, 16.0, 32.0], reference="material", law="rolling"),
    "kn-factor": dict(values=[1.0, 0.25, 0.0625, 0.015625, 0.00390625], reference=1.0),
    "cundall": dict(values=[0.0, 0.02, 0.05, 0.1, 0.2, 0.5], reference=0.0),
    "restitution": dict(values=[0.1, 0.318, 0.6, 0.9], reference="material", law="linear"),
}
"""The values each sweep runs by default and its reference (None: the preset's, "material": the
material file's). alpha-kr stops at 32: holding the step of alphaKr 0.5 at the ensemble preset's
safety 0.6 takes a safety of 2.2 there, and the fills accept at most 3."""


def reference_value(sweep, mat, preset):
    """Return the sweep's reference value for this material and preset."""
    ref = SWEEPS[sweep]["reference"]
    if ref is None:
        return load_config(preset)["run"]["dt_safety"]
    if ref == "material":
        return mat["rolling"]["alpha_kr"] if sweep == "alpha-kr" else mat["contact"]["restitution"]
    return ref


def job(sweep, x, base, mat, preset, seed, out):
    """Return the batch job of the fill at value x of the sweep."""
    safety = load_config(preset)["run"]["dt_safety"]
    name = variants.variant_name(mat, sweep, x)
    note = f"{base.name} with {sweep} = {x:g} (benchmarks/stability.py)"
    c = mat["contact"]
    if sweep == "dt-safety":
        return dict(preset=preset, material=base, seed=seed, dt_safety=x)
    if sweep == "alpha-kr":  # the step of the material's alphaKr: stable_dt's k grows as 1 + 2 ks/kn (1 + alphaKr)
        a0 = mat["rolling"]["alpha_kr"]
        safety *= math.sqrt((1 + 2 * c["ks_kn"] * (1 + x)) / (1 + 2 * c["ks_kn"] * (1 + a0)))
        return dict(preset=preset, seed=seed, dt_safety=round(safety, 6),
                    material=variants.material_variant(base, name, note, out, rolling={"alpha_kr": x}))
    if sweep == "kn-factor":
        return dict(preset=preset, seed=seed, material=variants.kn_variant(base, x, out, note))
    if sweep == "cundall":
        changes = dict(contact={"damping": x})
    else:
        e0 = c["restitution"]  # the steel's scaled with the grains', within what a grain restitution x allows
        steel = min(materials.steel_restitution_max(x), c.get("steel_restitution", e0) * x / e0)
        changes = dict(contact={"restitution": x, "steel_restitution": math.floor(steel * 1e6) / 1e6})
    return dict(preset=preset, seed=seed, material=variants.material_variant(base, name, note, out, **changes))


def main():
    ap = validate.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep", choices=list(SWEEPS))
    ap.add_argument("--material", help="material file (default: both calibrated families the sweep applies to)")
    ap.add_argument("--values", type=float, nargs="+", help="values to run (default: the sweep's)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--preset", default="ensemble")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "stability"))
    batch.add_options(ap, dt_safety=False, body_order=False)
    args = ap.parse_args()
    spec, out = SWEEPS[args.sweep], Path(args.out)
    law = spec.get("law")
    bases = [Path(args.material)] if args.material else MATERIALS
    for base in bases:
        mat = materials.load(base)
        if law and (law == "rolling") != mat["rolling"]["enabled"]:
            if args.material:
                raise validate.InputError(f"--material: the {args.sweep} sweep applies to the {law} law only")
            continue
        ref = reference_value(args.sweep, mat, args.preset)
        values = sorted(set((args.values or spec["values"]) + [ref]))
        jobs = [(x, s, job(args.sweep, x, base, mat, args.preset, s, out)) for x in values for s in args.seeds]
        rows = batch.result_rows([j for _, _, j in jobs], args.runs, batch.where(args))
        table = []
        for (x, s, j), row in zip(jobs, rows):
            row = dict(sweep=args.sweep, material=mat["name"], value=x, reference=ref, dt_safety=j.get("dt_safety"), **row)
            row["failure"] = stability.failure(row, Path(args.runs) / batch.run_name(**j))
            if row["stable"]:
                row.update(bed_and_overlap(Path(args.runs) / row["run"]))
            table.append(row)
        out.mkdir(parents=True, exist_ok=True)
        path = out / f"{args.sweep}-{mat['name']}.csv"
        records.atomic_write_text(path, pd.DataFrame(table).to_csv(index=False))
        summary, limit = stability.rebuild_sweep(path)
        print(summary.round(4).to_string(index=False))
        print(limit.to_string(index=False))
    return 0


if __name__ == "__main__":
    validate.cli_main(main)
