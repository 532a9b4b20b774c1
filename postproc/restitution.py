"""The restitution a contact law gives at a time step, from the table of
benchmarks/restitution_dt.py (records only, no YADE): a summary per material, contact, grain size
and time-step safety, and its chart.

  /usr/bin/python3 postproc/restitution.py DIR   (rebuilds DIR/restitution-dt-summary.csv and .png)
"""
import sys
from pathlib import Path

ROOT = Path(__file__ if __file__.endswith(".py") else sys.argv[0]).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from yade_scripts import records, validate  # noqa: E402

TABLE, SUMMARY, CHART = "restitution-dt.csv", "restitution-dt-summary.csv", "restitution-dt.png"
KEYS = ["material", "contact", "radius_m", "safety"]


def summary(table):
    """Return per material, contact, radius and safety: dt_s, the target, the mean, lowest and highest
    restitution over the phases of first touch, the mean's error against the target (%) and the
    mean steps a contact lasts."""
    g = table.groupby(KEYS, sort=True)
    s = g.agg(dt_s=("dt_s", "first"), target=("target_restitution", "first"), phases=("phase", "size"),
              mean=("restitution", "mean"), lowest=("restitution", "min"), highest=("restitution", "max"),
              contact_steps=("contact_steps", "mean")).reset_index()
    s["mean_error_pct"] = 100 * (s["mean"] / s["target"] - 1)
    return s


def chart(s, path):
    """Draw each material's restitution (mean over the phases, the band their range) against the
    time-step safety, a line per contact and grain size, the target dashed."""
    mats = list(dict.fromkeys(s.material))
    fig, axes = plt.subplots(1, len(mats), figsize=(5.5 * len(mats), 4), squeeze=False)
    for ax, m in zip(axes[0], mats):
        d = s[s.material == m]
        for (contact, r), c in d.groupby(["contact", "radius_m"]):
            line, = ax.plot(c.safety, c["mean"], "o-", label=f"{contact}, r = {1e3 * r:g} mm")
            ax.fill_between(c.safety, c.lowest, c.highest, color=line.get_color(), alpha=0.15)
        for t in sorted(set(d.target)):
            ax.axhline(t, color="k", ls="--", lw=1)
        ax.set(xlabel="time-step safety (packing.stable_dt)", ylabel="restitution (mean; band: phases of touch)",
               title=f"{m}: head-on collisions", ylim=(0, max(1.6, min(3.0, d.highest.max() * 1.05))))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


def rebuild(folder):
    """Rebuild the summary and chart in `folder` from its table; return the summary."""
    folder = Path(folder)
    s = summary(pd.read_csv(folder / TABLE))
    records.atomic_write_text(folder / SUMMARY, s.to_csv(index=False))
    chart(s, folder / CHART)
    return s


def main():
    ap = validate.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", help=f"a folder holding {TABLE}")
    args = ap.parse_args()
    if not (Path(args.folder) / TABLE).is_file():
        raise validate.InputError(f"folder: {args.folder} holds no {TABLE}")
    print(rebuild(args.folder).round(4).to_string(index=False))
    return 0


if __name__ == "__main__":
    validate.cli_main(main)
