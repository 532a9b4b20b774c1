"""Per-step cost of the speed-accuracy chart's settings (benchmark, not a test): the wall time of one
drag step of each setting and material, measured in one run with the settings alternated, so that a
setting's speedup against the rig-speed reference is a ratio from one run, not from fills that ran
hours or days apart on a machine whose speed drifts by x 1.2-1.8 within hours (docs/performance.md).

  /usr/bin/python3 benchmarks/step_cost.py [--only NAME ...] [--rounds 2] [--out benchmarks/results/speed-accuracy]

Each setting's fill (its preset, material variant, time step and speed, seed 1, its bed from the
cache) is dragged in a temporary folder over about STEPS steps at its first speed (at least one
sample) and a last PDR step of one sample, not the presets' 12 mm (41 000 steps at 10 mm/s), so that every setting is timed over as many steps at its own
speed: the recorders' Python runs once a millimetre, so a step at 200 mm/s carries more of it than
one at 10 mm/s. Its cost is the wall time per step from the first force sample to the last. A speed
step's setting is timed at its first speed. The rounds run the settings forward, then backward, so
that a drift of the machine's speed falls on all alike. Run it as the chart's fills ran (beside one
other fill) or alone: only its ratios are read. Writes <out>/step-cost.csv, one row per setting,
material and round (material, name, round, speed_mm_s, steps, wall_s, step_s), which
postproc/speed_accuracy.py reads for the speedups; nothing if a fill fails.
"""
import math
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__ if __file__.endswith(".py") else sys.argv[0]).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import pandas as pd  # noqa: E402

from benchmarks.speed_accuracy import MATERIALS, job, load_settings  # noqa: E402
from postproc.records import drag_steps_and_wall, load_fill  # noqa: E402
from studies import batch, engine  # noqa: E402
from yade_scripts import materials, records, validate  # noqa: E402
from yade_scripts.fill import speed_at  # noqa: E402
from yade_scripts.packing import stable_dt  # noqa: E402

STEPS = 5000
"""the steps of a timed drag"""


def drag_mm(cfg):
    """Return the timed drag (mm) of a fill of configuration `cfg` (batch.job_config): STEPS of its
    time step at its first speed, in whole samples, at least one."""
    ds = cfg["run"]["sample_m"]
    drag = STEPS * stable_dt(cfg["material"], cfg["run"]["dt_safety"]) * speed_at(cfg["motion"], 0.0)
    return 1e3 * ds * max(1, math.ceil(drag / ds))


def step_cost(args, distance_mm, pdr_mm):
    """Run one fill of fill.py arguments `args` over distance_mm and a last PDR step of pdr_mm in a
    temporary folder; return (steps, wall_s) of its drag (postproc.records.drag_steps_and_wall)."""
    with tempfile.TemporaryDirectory(prefix="step-cost-") as tmp:
        out = Path(tmp) / "fill"
        cmd = engine.WITH_PARENT + ["/usr/bin/python3", str(ROOT / "studies/fill.py"), *map(str, args),
                                    "--distance", str(distance_mm), "--pdr-step", str(pdr_mm), "--out", str(out)]
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode:
            tail = (done.stdout + done.stderr).strip().splitlines()[-1:] or [""]
            raise RuntimeError(f"step-cost fill {' '.join(map(str, args))} failed (exit {done.returncode}): {tail[0]}")
        return drag_steps_and_wall(load_fill(out)[1])


def main():
    ap = validate.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--settings", default=str(ROOT / "benchmarks" / "speed_accuracy.toml"))
    ap.add_argument("--only", nargs="+", metavar="NAME", help="these settings (default: every setting in "
                                                                   "<out>/fills.csv)")
    ap.add_argument("--rounds", type=int, default=2, help="rounds over the settings, forward then backward (default 2)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "speed-accuracy"))
    args = ap.parse_args()
    cfg, out = load_settings(args.settings), Path(args.out)
    validate.number("--rounds", args.rounds, lo=1, hi=20, integer=True)
    if args.only:
        for name in args.only:
            validate.choice("--only", name, list(cfg["setting"]))
        names = list(dict.fromkeys(args.only))
    elif (out / "fills.csv").is_file():
        names = list(dict.fromkeys(pd.read_csv(out / "fills.csv").name))
    else:
        raise validate.InputError(f"--only: not given, and {out / 'fills.csv'} does not exist to name the settings")
    rows = []
    for r in range(args.rounds):
        for name in (names if r % 2 == 0 else names[::-1]):
            setting = cfg["setting"][name]
            for base in MATERIALS:
                j = job(setting, name, base, 1, out)
                cfg = batch.job_config(**j)
                steps, wall = step_cost(batch.fill_args(**j), drag_mm(cfg), 1e3 * cfg["run"]["sample_m"])
                rows.append(dict(material=materials.load(base)["name"], name=name, round=r + 1,
                                 speed_mm_s=1e3 * speed_at(cfg["motion"], 0.0), steps=steps, wall_s=wall, step_s=wall / steps))
                print(f"round {r + 1} {rows[-1]['material']} {name}: {steps} steps, {1e3 * wall / steps:.2f} ms/step",
                      flush=True)
    out.mkdir(parents=True, exist_ok=True)
    records.atomic_write_text(out / "step-cost.csv", pd.DataFrame(rows).to_csv(index=False))
    return 0


if __name__ == "__main__":
    validate.cli_main(main)
