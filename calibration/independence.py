"""Box-size and shear-rate independence of the direct shear test, run as a yade-batch sweep.

  /usr/bin/python3 calibration/independence.py --material calibration/materials/corn-rolling.toml

Writes a yade-batch table (GrainLearning style: one column per option, strings quoted, one
result folder per line) to <out>/independence.table, runs `yade-batch -j 2` on
calibration/direct_shear.py (single-thread jobs), and summarises each case in
<out>/<--summary>: the peak, residual and dilatancy angles of the mean curve of all its seeds,
and the mean and spread of the peak that the calibration reads (the mean curve of 2 seeds) over
disjoint seed pairs. Lines whose record is complete are not run again. Cases: the calibration's
box (400 x 200 mm, 20 mm/s) against boxes 1.5 and 2 x larger (600 x 300, 800 x 400 mm) and
against half the shear rate (10 mm/s), at 2 kPa.
"""
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from yade_scripts import records, validate  # noqa: E402
from yade_scripts.apparatus import read_shear_curve, shear_features  # noqa: E402

CASES = {"box400_rate20": (400, 200, 20), "box600_rate20": (600, 300, 20), "box800_rate20": (800, 400, 20),
         "box400_rate10": (400, 200, 10)}
"""name -> (box length mm, box height mm, rate mm/s)"""
COLUMNS = ["description", "material", "normal_stress", "seed", "out", "box_length", "box_height", "rate", "max_shift"]


def main(argv=None):
    ap = validate.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--material", required=True, help="material TOML")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2], help="packing seeds (default 1 2)")
    ap.add_argument("--normal-stress", type=float, default=2000.0, help="Pa (default 2000)")
    ap.add_argument("--cases", nargs="+", default=["box400_rate20", "box600_rate20", "box400_rate10"],
                    help=f"cases to run and summarise, of {', '.join(CASES)}")
    ap.add_argument("--out", help="output folder (default calibration/runs/independence/<material name>)")
    ap.add_argument("--summary", default="independence.csv", help="summary file name in the output folder")
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    for c in args.cases:
        validate.choice("--cases", c, tuple(CASES))
    validate.number("--normal-stress", args.normal_stress, lo=50, hi=1e6)
    mat = Path(args.material).resolve()
    out = Path(args.out or HERE / "runs" / "independence" / mat.stem).resolve()
    out.mkdir(parents=True, exist_ok=True)
    lines, todo = [], []
    cases = {c: CASES[c] for c in args.cases}
    for name, (length, height, rate) in cases.items():
        for s in args.seeds:
            run = out / f"{name}_seed{s}"
            lines.append([f"{name}_seed{s}", f"'{mat}'", args.normal_stress, s, f"'{run}'", length, height, rate, 40])
            try:
                records.read_meta(run)
            except records.IncompleteRecord:
                todo.append(len(lines))  # table line numbers count the header as line 1
    table = out / "independence.table"
    records.atomic_write_text(table, "\n".join(" ".join(map(str, r)) for r in [COLUMNS] + lines) + "\n")
    if todo:
        res = subprocess.run(["yade-batch", "-j", "2", "--job-threads", "1", "--log", str(out / "@.log"),
                              "-l", ",".join(str(i + 1) for i in todo), str(table), str(HERE / "direct_shear.py")],
                             capture_output=True, text=True)
        if res.returncode != 0 or any("FAILED" in ln for ln in res.stdout.splitlines()):
            raise RuntimeError(f"yade-batch failed: {res.stdout.strip().splitlines()[-3:]}")
    rows = []
    deg = lambda ratio: math.degrees(math.atan(ratio))  # noqa: E731
    for name, (length, height, rate) in cases.items():
        curves = [read_shear_curve(out / f"{name}_seed{s}") for s in args.seeds]
        f = shear_features(curves, 40)
        pairs = np.array([deg(shear_features(curves[i:i + 2], 40)["peak_ratio"]) for i in range(0, len(curves) - 1, 2)])
        rows.append([name, length, height, rate, len(args.seeds), round(deg(f["peak_ratio"]), 2),
                     round(deg(f["residual_ratio"]), 2), round(f["dilatancy_deg"], 2), len(pairs),
                     round(float(pairs.mean()), 2), round(float(pairs.std(ddof=1)), 2) if len(pairs) > 1 else math.nan])
        print(f"{name}: {len(args.seeds)}-seed mean curve: peak {rows[-1][5]:.1f} deg, residual {rows[-1][6]:.1f} deg, "
              f"psi {rows[-1][7]:.1f} deg; 2-seed peaks {rows[-1][9]:.1f} +- {rows[-1][10]:.1f} deg ({len(pairs)} pairs, "
              f"{args.normal_stress:.0f} Pa)")
    records.write_csv(out / args.summary, ["case", "box_length_mm", "box_height_mm", "rate_mm_s", "seeds",
                                           "phi_peak_deg", "phi_residual_deg", "psi_deg", "seed_pairs",
                                           "phi_peak_pairs_mean_deg", "phi_peak_pairs_sd_deg"], rows)
    return 0


if __name__ == "__main__":
    validate.cli_main(main)
