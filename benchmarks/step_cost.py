"""Per-step cost of the speed-accuracy chart's scenes (benchmark, not a test): the wall time of one
drag step of each scene and material, measured in one run with the scenes alternated, so that a
setting's speedup against the rig-speed reference is a ratio from one run, not from fills that ran
hours or days apart on a machine whose speed drifts by x 1.2-1.8 within hours (docs/performance.md).

  /usr/bin/python3 benchmarks/step_cost.py [--only NAME ...] [--rounds 2] [--distance 30]
                                           [--out benchmarks/results/speed-accuracy]

A scene is a setting's preset, contact stiffness (kn_factor) and time-step safety
(postproc.speed_accuracy.SCENE_COLUMNS). Its drag speed sets how many steps a fill takes, not what
one costs, so every scene is dragged here at 200 mm/s over --distance mm (a fresh fill in a
temporary folder, its bed from the cache), and its cost is the wall time per step from its first
force sample to its last. The rounds run the scenes forward, then backward, so that a drift of the
machine's speed falls on every scene alike. Run it as the chart's fills ran (beside one other
fill), or alone: only its ratios are read. Writes <out>/step-cost.csv, one row per scene,
material and round (material, the scene's columns, settings, round, steps, wall_s, step_s), which
postproc/speed_accuracy.py reads for each setting's speedup.
"""
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__ if __file__.endswith(".py") else sys.argv[0]).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import pandas as pd  # noqa: E402

from benchmarks.speed_accuracy import MATERIALS, job, load_settings  # noqa: E402
from postproc.records import load_fill  # noqa: E402
from postproc.speed_accuracy import SCENE_COLUMNS  # noqa: E402
from studies import batch  # noqa: E402
from yade_scripts import materials, records, validate  # noqa: E402

SPEED_MM_S = 200.0


def scenes(cfg, names):
    """Return {scene tuple (SCENE_COLUMNS): [setting names]} of the named settings, in the order named."""
    out = {}
    for n in names:
        s = cfg["setting"][n]
        out.setdefault(tuple(s.get(c) for c in SCENE_COLUMNS), []).append(n)
    return out


def step_cost(args, distance_mm):
    """Run one fill of fill.py arguments `args` over distance_mm in a temporary folder; return
    (steps, wall_s) of its drag from its first force sample to its last."""
    with tempfile.TemporaryDirectory(prefix="step-cost-") as tmp:
        out = Path(tmp) / "fill"
        cmd = ["/usr/bin/python3", str(ROOT / "studies/fill.py"), *map(str, args), "--distance", str(distance_mm),
               "--speed", str(SPEED_MM_S), "--out", str(out)]
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode:
            tail = (done.stdout + done.stderr).strip().splitlines()[-1:] or [""]
            raise RuntimeError(f"step-cost fill {' '.join(map(str, args))} failed (exit {done.returncode}): {tail[0]}")
        _, force = load_fill(out)
    first, last = force.iloc[0], force.iloc[-1]
    return int(last.steps - first.steps), float(last.wall_s - first.wall_s)


def main():
    ap = validate.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--settings", default=str(ROOT / "benchmarks" / "speed_accuracy.toml"))
    ap.add_argument("--only", nargs="+", metavar="NAME", help="these settings' scenes (default: those of every "
                                                                   "setting in <out>/fills.csv)")
    ap.add_argument("--rounds", type=int, default=2, help="rounds over the scenes, forward then backward (default 2)")
    ap.add_argument("--distance", type=float, default=30.0, metavar="MM", help="drag of each fill (default 30 mm)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "speed-accuracy"))
    args = ap.parse_args()
    cfg, out = load_settings(args.settings), Path(args.out)
    validate.number("--rounds", args.rounds, lo=1, hi=20)
    validate.number("--distance", args.distance, lo=5.0, hi=200.0)
    if args.only:
        for name in args.only:
            validate.choice("--only", name, list(cfg["setting"]))
        names = args.only
    elif (out / "fills.csv").is_file():
        names = list(dict.fromkeys(pd.read_csv(out / "fills.csv").name))
    else:
        raise validate.InputError(f"--only: not given, and {out / 'fills.csv'} does not exist to name the settings")
    order = list(scenes(cfg, names).items())
    rows = []
    for r in range(args.rounds):
        for scene, settings in (order if r % 2 == 0 else order[::-1]):
            setting = cfg["setting"][settings[0]]
            for base in MATERIALS:
                j = job(setting, settings[0], base, 1, out)
                steps, wall = step_cost(batch.fill_args(**{**j, "speed_mm_s": None}), args.distance)
                rows.append(dict(material=materials.load(base)["name"], **dict(zip(SCENE_COLUMNS, scene)),
                                 settings=" ".join(settings), round=r + 1, steps=steps, wall_s=wall,
                                 step_s=wall / steps))
                print(f"round {r + 1} {rows[-1]['material']} {rows[-1]['settings']}: {steps} steps, "
                      f"{1e3 * wall / steps:.2f} ms/step", flush=True)
    out.mkdir(parents=True, exist_ok=True)
    records.atomic_write_text(out / "step-cost.csv", pd.DataFrame(rows).to_csv(index=False))
    return 0


if __name__ == "__main__":
    validate.cli_main(main)
