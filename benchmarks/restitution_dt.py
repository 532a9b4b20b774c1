"""The restitution each calibrated material's contact law gives at the fills' time steps (benchmark,
not a test): head-on collisions of two grains (smallest, mean and largest) and of a grain on the
steel, at each time-step safety (packing.stable_dt, as the fills set it) and at evenly spaced phases
of first touch within a step. Without gravity or numerical damping, so that only the integration
of the contact is measured.

  /usr/bin/python3 benchmarks/restitution_dt.py [--safety 0.2 0.4 0.8 1.2 1.6 2.0] [--phases 8]
                                                [--out benchmarks/results/time-step/restitution]

Writes <out>/restitution-dt.csv (one row per collision: material, contact, radius_m, safety, dt_s,
phase, restitution, target_restitution, contact_steps), and from it (postproc/restitution.py)
restitution-dt-summary.csv and restitution-dt.png. Seconds of one core.
"""
import sys
from pathlib import Path

ROOT = Path(__file__ if __file__.endswith(".py") else sys.argv[0]).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from yade_scripts import runtime  # noqa: E402

runtime.start_run()
import pandas as pd  # noqa: E402

from postproc import restitution  # noqa: E402
from yade_scripts import collision, materials, packing, records, validate  # noqa: E402

MATERIALS = [ROOT / "calibration/materials/corn-no-rolling.toml", ROOT / "calibration/materials/corn-rolling.toml"]


def collisions(mat, safeties, phases):
    """Return the table's rows of one material: every contact, grain size, safety and phase."""
    from yade import O
    r_min, r_mean, r_max = packing.radius_range(mat)
    cases = [("grain-grain", r, False) for r in (r_min, r_mean, r_max)] + [("grain-steel", r_mean, True)]
    rows = []
    for contact, r, steel in cases:
        for safety in safeties:
            dt = packing.stable_dt(mat, safety)
            for k in range(phases):
                e, steps = collision.rebound(O, mat, dt, r, phase=k / phases, steel=steel)
                rows.append(dict(material=mat["name"], contact=contact, radius_m=r, safety=safety, dt_s=dt,
                                 phase=k / phases, restitution=e,
                                 target_restitution=collision.target_restitution(mat, steel), contact_steps=steps))
    return rows


def main():
    ap = validate.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--safety", type=float, nargs="+", default=[0.2, 0.4, 0.8, 1.2, 1.6, 2.0])
    ap.add_argument("--phases", type=int, default=8, help="phases of first touch within a step (1-100)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "time-step" / "restitution"))
    args = ap.parse_args()
    for s in args.safety:
        validate.number("--safety", s, lo=0.01, hi=4.0)
    validate.number("--phases", args.phases, lo=1, hi=100, integer=True)
    rows = [row for path in MATERIALS for row in collisions(materials.load(path), args.safety, args.phases)]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    records.atomic_write_text(out / restitution.TABLE, pd.DataFrame(rows).to_csv(index=False))
    print(restitution.rebuild(out).round(4).to_string(index=False))
    return 0


if __name__ == "__main__":
    validate.cli_main(main)
