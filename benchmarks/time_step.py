"""Time step against accuracy and stability (benchmark, not a test): runs a preset at several
time-step safety factors and seeds, and charts the windowed mean draft and wall time.

  /usr/bin/python3 benchmarks/time_step.py [--safety 0.4 0.6 0.8 1.0 1.4 2.0] [--seeds 1 2 3]

dt = safety x sqrt(m_min / k), k = kn_max (1 + 2 ks/kn (1 + alphaKr)) (packing.stable_dt). A run
that goes unstable stops itself (yade_scripts/recorders.stable) and is listed as such, with
where it stopped. Writes time_step-<preset>.csv and .png to --out; complete runs are reused.
"""
import argparse
import concurrent.futures as cf
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from postproc.records import IncompleteRecord, load_fill, windowed_mean  # noqa: E402


def run(preset, safety, seed, out):
    """Return one result row; runs the fill unless its record is complete."""
    folder = out / f"{preset}-dt{safety:g}-s{seed}"
    try:
        load_fill(folder)
    except IncompleteRecord:
        res = subprocess.run(["/usr/bin/python3", str(ROOT / "studies/fill.py"), "--preset", preset, "--dt-safety",
                              str(safety), "--seed", str(seed), "--out", str(folder), "--force", "--no-figures"],
                             capture_output=True, text=True)
        if res.returncode != 0:
            why = (res.stderr.strip().splitlines() or ["?"])[-1]
            return dict(safety=safety, seed=seed, stable=False, note=why[:160])
    meta, force = load_fill(folder)
    lo, hi = meta["summary"]["window_mm"]
    return dict(safety=safety, seed=seed, stable=True, dt_s=meta["dt_s"], steps=meta["steps"], wall_s=meta["wall_s"],
                draft_N=windowed_mean(force, "draft_N", lo, hi), window_mm=f"{lo:g}-{hi:g}", note="")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--safety", type=float, nargs="+", default=[0.4, 0.6, 0.8, 1.0, 1.4, 2.0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--preset", default="quick")
    ap.add_argument("--out", default=str(ROOT / "runs" / "time_step"))
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with cf.ThreadPoolExecutor(2) as pool:
        rows = list(pool.map(lambda a: run(args.preset, *a, out), [(x, s) for x in args.safety for s in args.seeds]))
    df = pd.DataFrame(rows)
    df.to_csv(out / f"time_step-{args.preset}.csv", index=False)
    print(df.to_string(index=False))
    ok = df[df.stable]
    g = ok.groupby("safety").agg(draft=("draft_N", "mean"), sd=("draft_N", "std"), wall=("wall_s", "mean"), n=("seed", "size"))
    print(g.round(3).to_string())
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    a1.errorbar(g.index, g.draft, yerr=g.sd, fmt="o-", capsize=3)
    for x in df[~df.stable].safety.unique():
        a1.axvline(x, color="r", ls=":", lw=1)
    a1.set(xlabel="time step safety factor", ylabel="mean draft (N, 200 mm width)",
           title=f"{args.preset}: draft vs time step (red: a seed went unstable)")
    a2.plot(g.index, g.wall, "o-")
    a2.set(xlabel="time step safety factor", ylabel="wall time per run (s)", title="cost")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.savefig(out / f"time_step-{args.preset}.png", dpi=120, bbox_inches="tight")


if __name__ == "__main__":
    main()
