"""Simulated direct shear test (2D split box, constant normal stress by a servo-controlled platen).

  /usr/bin/python3 calibration/direct_shear.py --material FILE --normal-stress PA --out DIR [--seed N]
  /usr/bin/python3 studies/batch_table.py TABLE calibration/direct_shear.py   (columns named like the options)

Box: inner length 400 mm (40 mean diameters, 33 maximum diameters) and height 200 mm
(17 maximum diameters). ASTM D3080's 10 and 6 maximum particle sizes are not enough for
discs: the peak angle of the same material fell from 22.7 to 16.9 to 15.1 deg in boxes of
200, 300 and 400 mm (2 kPa, seed-mean curves; docs/calibration.md, "Box against cell"). Grains
are rained in under gravity and settled (the same functions as the bucket's bed), consolidated
by the platen at the normal stress, then gravity is switched off so that the normal stress
on the shear plane is the platen's. The lower half moves at 20 mm/s (inertial number about
1e-3 at 2 kPa) to 40 mm (10 % of the length). Shear and normal stress are forces over the
nominal area L x t; their ratio, which sets the friction angle, does not depend on the area.
Writes shear.csv and meta.json (peak, residual, dilatancy angle).
The calibrated materials' angles come from the periodic cell (simple_shear.py, no walls;
calibrate.py --shear-test cell, the default); this box reads them higher (both calibrated
materials at 2 kPa: 33.4 against 26.1 deg with rolling resistance, 23.8 against 18.1 without),
from its forced horizontal shear plane and, in smaller boxes, its walls (docs/calibration.md,
"Box against cell"); --shear-test box calibrates in this box.
"""
import math
import os
import sys
import time

SCRIPT = os.path.abspath(__file__ if __file__.endswith(".py") else sys.argv[0])  # yade -x: __file__ is the launcher
sys.path.insert(0, os.path.dirname(SCRIPT))
import common  # noqa: E402
from yade_scripts import records, runtime, validate  # noqa: E402

runtime.start_run()

COLUMNS = ["shear_disp_mm", "shear_stress_Pa", "shear_stress_lower_Pa", "normal_stress_Pa", "vertical_disp_mm",
           "time_s", "plane_shear_stress_Pa", "plane_normal_stress_Pa"]
"""shear_stress_Pa: force on the held upper half over L t; plane_*: grain-grain contact forces
across the shear plane at the sample's end (a diagnostic of the walls' share, not the record's
shear stress)."""


def options(argv=None):
    ap = common.parser(__doc__.splitlines()[0], normal_stress=True)
    ap.add_argument("--rate", type=float, default=20.0, help="shear rate in mm/s (default 20)")
    ap.add_argument("--box-length", type=float, default=400.0, help="inner box length in mm (default 400)")
    ap.add_argument("--box-height", type=float, default=200.0, help="sample height in mm (default 200)")
    ap.add_argument("--max-shift", type=float, default=40.0, help="shear displacement in mm (default 40)")
    args = common.parse(ap, argv)
    validate.number("--rate", args.rate, lo=0, lo_open=True, hi=500)
    mat = common.material(args)
    d = mat["particles"]["d_mean_m"] * 1e3
    validate.number("--box-length", args.box_length, lo=10 * d, hi=2000)
    validate.number("--box-height", args.box_height, lo=6 * d, hi=1000)
    validate.number("--max-shift", args.max_shift, lo=d, hi=0.5 * args.box_length)
    return args, mat


def main(argv=None):
    args, mat = options(argv)
    out = records.prepare_out_dir(args.out, force=args.force)
    from yade import O
    from yade_scripts import apparatus, packing
    t_wall = time.time()
    L, H, shift = args.box_length / 1e3, args.box_height / 1e3, args.max_shift / 1e3
    box = apparatus.ShearBox(O, mat, L, H / 2, shift, args.seed, log=lambda *a: None)
    target = args.normal_stress * L * box.t
    v_max = 0.05
    apparatus.consolidate(O, box.platen, target, box.k_min, v_max)
    bulk = packing.bulk_density(O, mat, 0, L, 0, box.platen.bottom(O))
    O.engines[-1].gravity = (0, 0, 0)
    apparatus.consolidate(O, box.platen, target, box.k_min, v_max)
    y0, rate = box.platen.bottom(O), args.rate / 1e3
    box.move_lower(O, rate)
    ds = 2e-4
    steps = max(1, int(round(ds / (rate * O.dt))))
    rows, n = [], int(round(shift / ds))
    servo_err, area = [], L * box.t
    for k in range(1, n + 1):
        # the servo acts at every step (a proportional servo acting every 10 steps lagged the
        # contracting sample by 12-16 % of the load); recorded forces are means over the
        # sample's steps, as the instantaneous platen force jumps by tens of % between steps
        sums = [0.0, 0.0, 0.0]
        for _ in range(steps):
            O.step()
            up, low = box.shear_force(O)
            sums[0] += up
            sums[1] += low
            sums[2] += box.platen.force(O)
            servo_err.append(box.platen.servo(O, target, box.k_min, 1, v_max))
        m = steps  # steps in this sample
        rows.append([k * rate * m * O.dt * 1e3, sums[0] / m / area, sums[1] / m / area, sums[2] / m / area,
                     (box.platen.bottom(O) - y0) * 1e3, O.time, *box.plane_stresses(O)])
        if not math.isfinite(rows[-1][1]):
            raise RuntimeError(f"unstable at {rows[-1][0]:.1f} mm: non-finite shear force; stopped")
    records.write_csv(out / "shear.csv", COLUMNS, rows)
    import numpy as np
    err = np.abs(servo_err[len(servo_err) // 10:])
    meta = dict(kind="direct_shear", material=mat, seed=args.seed, normal_stress_Pa=args.normal_stress,
                rate_mm_s=args.rate, box_length_mm=args.box_length, box_height_mm=args.box_height,
                max_shift_mm=args.max_shift, grains=len(box.grains), bulk_density_kg_m3=bulk,
                servo_error_median=float(np.median(err)), servo_error_p95=float(np.percentile(err, 95)),
                dt_s=O.dt, steps=O.iter, **records.provenance(),
                **apparatus.shear_features([[(r[0], r[1], r[3], r[4]) for r in rows]], args.max_shift),
                wall_s=time.time() - t_wall, complete=True)
    records.write_json(out / "meta.json", meta)
    print(f"direct shear {args.normal_stress:.0f} Pa: peak {meta['peak_shear_stress_Pa']:.0f} Pa "
          f"(phi {math.degrees(math.atan(meta['peak_ratio'])):.1f} deg), residual "
          f"{math.degrees(math.atan(meta['residual_ratio'])):.1f} deg, psi {meta['dilatancy_deg']:.1f} deg, "
          f"{len(box.grains)} grains, {meta['wall_s']:.0f} s")
    return 0


if __name__ in ("__main__", "builtins"):
    validate.cli_main(main)
