"""Box-size and shear-rate independence of the direct shear test, and the box-free answer of a
periodic simple shear cell, run as batch-table sweeps.

  /usr/bin/python3 calibration/independence.py --material calibration/materials/corn-rolling.toml [-j N]
                                               [--scheduler tcp://HOST:PORT | --slurm FILE]

Writes one batch table per script in yade-batch's format (GrainLearning style: one column per
option, strings quoted, one result folder per line) to <out>/<script>.table, runs its lines as
single-thread tasks of the engine (studies/batch_table.py: on this machine's cores with no
network listener, or on a running Dask scheduler or Slurm jobs; logs <out>/<line's description>.log), and
summarises each case in <out>/<--summary> (one row per case, naming the test script, the
material's name and dissipation and the normal stress, so that a report can match it to a
family): the peak, residual and dilatancy angles of the mean
curve of all its seeds, the mean and spread of the peak that the calibration reads (the mean
curve of 2 seeds) over disjoint seed pairs, and for boxes whose records have them the peak and
residual angles of the stresses across the shear plane. Lines whose record is complete are not
run again. Cases: the calibration's box (400 x 200 mm, 20 mm/s) against
boxes 1.5 and 2 x larger (600 x 300, 800 x 400 mm) and half the shear rate (10 mm/s); periodic
cells without walls (calibration/simple_shear.py) of 30 and 50 mean diameters at 0.2 /s and
of 30 at 0.1 /s; all at --normal-stress (default 2 kPa).
"""
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__ if __file__.endswith(".py") else sys.argv[0]).resolve().parent
sys.path.insert(0, str(HERE.parent))
from studies import batch_table, engine  # noqa: E402
from yade_scripts import materials, records, validate  # noqa: E402
from yade_scripts.apparatus import cell_features, read_cell_curve, read_shear_curve, shear_features  # noqa: E402

CASES = {"box400_rate20": ("direct_shear", dict(box_length=400, box_height=200, rate=20)),
         "box600_rate20": ("direct_shear", dict(box_length=600, box_height=300, rate=20)),
         "box800_rate20": ("direct_shear", dict(box_length=800, box_height=400, rate=20)),
         "box400_rate10": ("direct_shear", dict(box_length=400, box_height=200, rate=10)),
         "cell30_rate0.2": ("simple_shear", dict(cell=30, rate=0.2)),
         "cell50_rate0.2": ("simple_shear", dict(cell=50, rate=0.2)),
         "cell30_rate0.1": ("simple_shear", dict(cell=30, rate=0.1))}
"""name -> (script, its options): split boxes (mm, mm/s) and periodic cells (mean diameters, 1/s)"""
SCRIPTS = {"direct_shear": dict(columns=["box_length", "box_height", "rate", "max_shift"], fixed=dict(max_shift=40),
                                read=read_shear_curve, features=lambda c: shear_features(c, 40)),
           "simple_shear": dict(columns=["cell", "rate", "max_strain"], fixed=dict(max_strain=0.5),
                                read=read_cell_curve, features=lambda c: cell_features(c, 0.5))}
"""script -> its table columns after COMMON, fixed options, record reader and features (strains for the cell)"""
COMMON = ["description", "material", "normal_stress", "seed", "out"]


def run_batch(out, script, lines, where=engine.Where()):
    """Write <out>/<script>.table and run its lines whose record is incomplete as single-thread tasks
    where `where` says (default: this machine's cores)."""
    todo = []
    for k, line in enumerate(lines):
        try:
            records.read_meta(line[4].strip("'"))
        except records.IncompleteRecord:
            todo.append(k + 2)  # table line numbers count the header as line 1
    table = out / f"{script}.table"
    rows = [COMMON + SCRIPTS[script]["columns"]] + lines
    records.atomic_write_text(table, "\n".join(" ".join(map(str, r)) for r in rows) + "\n")
    if todo:
        done = batch_table.run(batch_table.jobs(table, HERE / f"{script}.py", ",".join(map(str, todo)),
                                                str(out / "@.log")), where)
        failed = [r for r in done if r["exit"] != 0]
        if failed:
            raise RuntimeError(f"{len(failed)} of {len(done)} {script} runs failed (line {failed[0]['line']}: "
                               f"exit {failed[0]['exit']}, log {failed[0]['log']})")


def _named(path):
    """Return `path` relative to the working directory, where the table's lines run, if it lies
    under it (so that a table and its records name no machine's folders), else absolute."""
    path = Path(path).resolve()
    return path.relative_to(Path.cwd()) if path.is_relative_to(Path.cwd()) else path


def main(argv=None):
    ap = validate.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--material", required=True, help="material TOML")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2], help="packing seeds (default 1 2)")
    ap.add_argument("--normal-stress", type=float, default=2000.0, help="Pa (default 2000)")
    ap.add_argument("--cases", nargs="+", default=["box400_rate20", "box600_rate20", "box400_rate10"],
                    help=f"cases to run and summarise, of {', '.join(CASES)}")
    ap.add_argument("--out", help="output folder (default calibration/runs/independence/<material name>)")
    ap.add_argument("--summary", default="independence.csv", help="summary file name in the output folder")
    engine.add_options(ap)
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    where = engine.where(args)
    for c in args.cases:
        validate.choice("--cases", c, tuple(CASES))
    validate.number("--normal-stress", args.normal_stress, lo=50, hi=1e6)
    mat = _named(args.material)
    material = materials.load(mat)
    out = _named(args.out or HERE / "runs" / "independence" / mat.stem)
    out.mkdir(parents=True, exist_ok=True)
    cases = {c: CASES[c] for c in args.cases}
    for script, sc in SCRIPTS.items():
        lines = [[f"{name}_seed{s}", f"'{mat}'", args.normal_stress, s, f"'{out / f'{name}_seed{s}'}'"]
                 + [{**opts, **sc["fixed"]}[c] for c in sc["columns"]]
                 for name, (scr, opts) in cases.items() if scr == script for s in args.seeds]
        if lines:
            run_batch(out, script, lines, where)
    rows = []
    deg = lambda ratio: math.degrees(math.atan(ratio))  # noqa: E731
    for name, (script, opts) in cases.items():
        sc = SCRIPTS[script]
        curves = [sc["read"](out / f"{name}_seed{s}") for s in args.seeds]
        f = sc["features"](curves)
        pairs = np.array([deg(sc["features"](curves[i:i + 2])["peak_ratio"]) for i in range(0, len(curves) - 1, 2)])
        size = (f"{opts['box_length']} x {opts['box_height']} mm box" if script == "direct_shear"
                else f"{opts['cell']} d periodic cell")
        rate = f"{opts['rate']} mm/s" if script == "direct_shear" else f"{opts['rate']} 1/s"
        planes = [read_shear_curve(out / f"{name}_seed{s}", plane=True) for s in args.seeds] if script == "direct_shear" else [None]
        fp = sc["features"](planes) if all(c is not None for c in planes) else dict(peak_ratio=math.nan, residual_ratio=math.nan)
        row = dict(case=name, script=script, material=material["name"], damping=material["contact"]["damping"],
                   restitution=material["contact"].get("restitution", math.nan),
                   normal_stress_Pa=args.normal_stress, size=size, rate=rate,
                   seeds=len(args.seeds), phi_peak_deg=round(deg(f["peak_ratio"]), 2),
                   phi_residual_deg=round(deg(f["residual_ratio"]), 2), psi_deg=round(f["dilatancy_deg"], 2),
                   seed_pairs=len(pairs), phi_peak_pairs_mean_deg=round(float(pairs.mean()), 2),
                   phi_peak_pairs_sd_deg=round(float(pairs.std(ddof=1)), 2) if len(pairs) > 1 else math.nan,
                   phi_peak_plane_deg=round(deg(fp["peak_ratio"]), 2),
                   phi_residual_plane_deg=round(deg(fp["residual_ratio"]), 2))
        rows.append(row)
        print(f"{name}: {len(args.seeds)}-seed mean curve: peak {row['phi_peak_deg']:.1f} deg, residual "
              f"{row['phi_residual_deg']:.1f} deg, psi {row['psi_deg']:.1f} deg; 2-seed peaks "
              f"{row['phi_peak_pairs_mean_deg']:.1f} +- {row['phi_peak_pairs_sd_deg']:.1f} deg ({len(pairs)} pairs, "
              f"{args.normal_stress:.0f} Pa)")
    records.write_csv(out / args.summary, list(rows[0]), [list(r.values()) for r in rows])
    return 0


if __name__ == "__main__":
    validate.cli_main(main)
