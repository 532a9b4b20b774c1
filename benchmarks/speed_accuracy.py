"""Speed against accuracy of the drag speed (benchmark, not a test): runs a preset at several
drag speeds and seeds, then charts the windowed mean draft against wall time.

  /usr/bin/python3 benchmarks/speed_accuracy.py [--speeds 10 50 200] [--seeds 1 2 3] [--out DIR]
  /usr/bin/python3 benchmarks/speed_accuracy.py --preset default --distance 100 --window 40 100 --seeds 1

The rig drags at 10 mm/s; the slowest speed is the reference. Runs go two at a time, resume
and live in the studies' fill store (studies/batch.py: the default preset's 200 mm/s, 800 mm
fill is the studies' default fill). Writes speed_accuracy-<preset>-d<distance>.csv and .png to --out.
"""
import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from postproc.records import load_fill, windowed_mean  # noqa: E402
from studies import batch  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", type=float, nargs="+", default=[10, 25, 50, 100, 200])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--preset", default="quick")
    ap.add_argument("--distance", type=float, default=150, help="drag distance in mm (default 150)")
    ap.add_argument("--window", type=float, nargs=2, default=[90, 150], help="draft window in mm (default 90 150)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"), help="folder of the table and chart")
    ap.add_argument("--runs", default=str(batch.FILLS), help="folder of the fills (shared with the studies)")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = batch.store({(v, s): dict(preset=args.preset, seed=s, distance_mm=args.distance, speed_mm_s=v)
                        for s in args.seeds for v in args.speeds}, args.runs)
    rows = []
    for (v, s), run in jobs.items():
        meta, force = load_fill(run)
        rows.append(dict(speed_mm_s=v, seed=s, wall_s=meta["wall_s"], particles=meta["particles"],
                         draft_N=windowed_mean(force, "draft_N", *args.window),
                         fill_mass_kg=float(force.fill_mass_kg.iloc[-1])))
        print(rows[-1], flush=True)
    df = pd.DataFrame(rows).sort_values(["speed_mm_s", "seed"])
    df.to_csv(out / f"speed_accuracy-{args.preset}-d{args.distance:g}.csv", index=False)
    g = df.groupby("speed_mm_s").agg(draft=("draft_N", "mean"), sd=("draft_N", "std"), wall=("wall_s", "mean"))
    ref = g.draft.iloc[0]
    g["error_vs_slowest_pct"] = 100 * (g.draft / ref - 1)
    print(g.round(2).to_string())
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.errorbar(g.wall, g.draft, yerr=g.sd.fillna(0), fmt="o-", capsize=3)  # one seed: no bar
    for v, r in g.iterrows():
        ax.annotate(f"{v:g} mm/s", (r.wall, r.draft), textcoords="offset points", xytext=(5, 5), fontsize=8)
    ax.set_xscale("log")
    ax.set_xlabel("wall time per run (s)")
    ax.set_ylabel(f"mean draft {args.window[0]:g}-{args.window[1]:g} mm (N, 200 mm width)")
    ax.set_title(f"{args.preset} preset: drag speed, {len(args.seeds)} seeds (mean +- sd)")
    ax.grid(alpha=0.3)
    fig.savefig(out / f"speed_accuracy-{args.preset}-d{args.distance:g}.png", dpi=120, bbox_inches="tight")


if __name__ == "__main__":
    main()
