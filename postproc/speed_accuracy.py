"""Speed against accuracy, from a table of fills (benchmarks/speed_accuracy.py writes it; no YADE
needed): each setting's cost, its speedup and its paired errors against the rig-speed reference,
the Pareto front, the default the chart picks, and the chart.

  /usr/bin/python3 postproc/speed_accuracy.py DIR [--stability DIR2]
      (DIR/fills.csv and DIR/step-cost.csv -> DIR/points.csv, DIR/speed-accuracy.png; the drag-speed
      sweep -> DIR2)

fills.csv holds one row per fill: material, name (the setting), seed, draft_N (mean over 600-800
mm), fill_mass_kg (at 800 mm), wall_s and steps (the drag's), window_speed_mm_s (the drag speed at
600 mm), failure ("" if it ran; postproc/stability.failure's text if not, and nothing read),
is_reference, is_default, and the setting's columns; benchmarks/speed_accuracy.py adds the bed's
bulk density and settled surface and the largest overlaps / d (postproc.records.bed_and_overlap),
not read here. A setting's error is the paired ratio over the seeds it shares with the reference,
minus one (postproc.stats.paired_ratio_interval: its 95 % half width needs two seeds). Its cost is
its drag's steps times the wall time of one of its steps, measured in one run with the settings
alternated (step-cost.csv, benchmarks/step_cost.py), and its speedup the reference's cost over its
own. Without step-cost.csv, or if it lacks a setting of the table, every speedup is the ratio of
the fills' own wall times instead (speedup_from says which): those ran hours or days apart, on a
machine whose speed drifts.
"""
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__ if __file__.endswith(".py") else sys.argv[0]).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from postproc import stability  # noqa: E402
from postproc.stats import paired_ratio_interval  # noqa: E402
from yade_scripts import records, validate  # noqa: E402  (plain files, no YADE)

SETTING_COLUMNS = ["preset", "speed_mm_s", "dt_safety", "kn_factor"]
POINT_COLUMNS = ["material", "name", *SETTING_COLUMNS, "seeds", "wall_s", "steps", "step_s", "cost_s", "speedup",
                 "speedup_from", "draft_error_pct", "draft_95_pct", "fill_error_pct", "fill_95_pct", "within_5pct",
                 "is_reference", "is_default", "on_front"]
TOLERANCE_PCT, MIN_SEEDS = 5.0, 3
"""the default's bound on the draft and fill errors, and the paired seeds it needs (issue 32)"""
MAIN_JOB_BUDGET_S = 15 * 60.0
"""the main job's goal: at most 15 min on one core (issue 32); a setting past it is not the default"""


def step_costs(table):
    """Return {(material, setting name): the median wall time of one step (s)} of a step-cost table
    (benchmarks/step_cost.py: one row per setting, material and round)."""
    return {key: float(g.step_s.median()) for key, g in table.groupby(["material", "name"], sort=False)}


def points(fills, costs=None):
    """Return one POINT_COLUMNS row per material and setting of the fills table: the mean wall time
    and steps of one fill's drag, its cost (steps times its one-run step time, from `costs`:
    step_costs), the speedup (the reference's cost over the setting's; the ratio of the fills' wall
    times for every setting if `costs` lacks one), the draft's and fill's paired errors (%) against
    the reference's fills of the same seeds with their 95 % half widths, and whether both errors
    are within TOLERANCE_PCT over MIN_SEEDS seeds or more; on_front marks the Pareto front."""
    rows = []
    ran = fills[fills.failure.fillna("") == ""] if "failure" in fills else fills
    costs = costs or {}
    by_cost = all(key in costs for key in zip(ran.material, ran.name))
    for material, g in ran.groupby("material", sort=False):
        ref = g[g.is_reference]
        if ref.name.nunique() != 1:
            raise ValueError(f"fills.csv: material {material} needs exactly one reference setting, has "
                             f"{ref.name.nunique()}")
        for name, s in g.groupby("name", sort=False):
            pairs = ref.merge(s, on="seed", suffixes=("_ref", ""))
            if by_cost:
                step_s, cost = costs[material, name], s.steps.mean() * costs[material, name]
                speedup = ref.steps.mean() * costs[material, ref.name.iloc[0]] / cost
            else:
                step_s, cost, speedup = float("nan"), float("nan"), ref.wall_s.mean() / s.wall_s.mean()
            row = {"material": material, "name": name, **{c: s[c].iloc[0] for c in SETTING_COLUMNS if c in s},
                   "seeds": len(pairs), "wall_s": s.wall_s.mean(), "steps": s.steps.mean(), "step_s": step_s,
                   "cost_s": cost, "speedup": speedup,
                   "speedup_from": "step cost" if by_cost else "wall time",
                   "is_reference": bool(s.is_reference.iloc[0]), "is_default": bool(s.is_default.iloc[0])}
            for col, key in (("draft_N", "draft"), ("fill_mass_kg", "fill")):
                r, _, half = paired_ratio_interval(pairs[f"{col}_ref"], pairs[col]) if len(pairs) else (float("nan"),) * 3
                row[f"{key}_error_pct"], row[f"{key}_95_pct"] = 100 * (r - 1), 100 * half
            row["within_5pct"] = bool(len(pairs) >= MIN_SEEDS and abs(row["draft_error_pct"]) <= TOLERANCE_PCT
                                      and abs(row["fill_error_pct"]) <= TOLERANCE_PCT)
            rows.append(row)
    out = pd.DataFrame(rows)
    out["on_front"] = pareto_front(out)
    return out.reindex(columns=POINT_COLUMNS)


def pareto_front(pts):
    """Return a boolean Series: a point is on its material's front when no other point of that
    material is at least as fast (its speedup) and at least as accurate, and better in one. Accuracy
    is the larger of |draft error| and |fill error|, as the default must hold both within 5 %."""
    front = pd.Series(False, index=pts.index)
    for _, g in pts.groupby("material"):
        err = pd.concat([g.draft_error_pct.abs(), g.fill_error_pct.abs()], axis=1).max(axis=1)
        fast = g.speedup
        for i in g.index:
            better = (fast >= fast[i]) & (err <= err[i]) & ((fast > fast[i]) | (err < err[i]))
            front[i] = not better.any() and pd.notna(err[i])
    return front


def main_job_material():
    """Return the name of the material the main job fills (studies/presets/default.toml's file)."""
    preset = tomllib.loads((ROOT / "studies" / "presets" / "default.toml").read_text())
    return tomllib.loads((ROOT / preset["material"]).read_text())["name"]


def main_job_s(pts, material):
    """Return {setting name: the drag time (s) of its main job}: the cost of the setting's fill of
    `material` (its steps times its one-run step time), else that fill's own wall time. The main
    job's set-up and figures are not counted."""
    g = pts[pts.material == material]
    return dict(zip(g.name, g.cost_s.where(g.cost_s.notna(), g.wall_s)))


def chosen_default(pts, budget_s=MAIN_JOB_BUDGET_S, main_material=None):
    """Return (name, within) of the default the chart picks among the settings other than the
    reference whose main job (main_job_s of `main_material`, default main_job_material()) fits
    `budget_s` (None: no budget): the fastest that is within_5pct for every material (the smallest
    of its materials' speedups, the larger the better), within=True; if none is, the most accurate
    that has MIN_SEEDS paired seeds for every material (the smallest of its largest |draft error|
    and |fill error| over the materials), within=False; (None, False) if no setting qualifies."""
    pts = pts[~pts.is_reference]
    if budget_s is not None:
        t = main_job_s(pts, main_material or main_job_material())
        pts = pts[pts.name.isin([n for n, s in t.items() if s <= budget_s])]
    err = pd.concat([pts.draft_error_pct.abs(), pts.fill_error_pct.abs()], axis=1).max(axis=1)
    by = pts.assign(err=err, seeded=pts.seeds >= MIN_SEEDS).groupby("name", sort=False).agg(
        ok=("within_5pct", "all"), seeded=("seeded", "all"), n=("material", "size"), speedup=("speedup", "min"),
        err=("err", "max"))
    by = by[by.n == pts.material.nunique()] if len(pts) else by
    if by.ok.any():
        return str(by[by.ok].speedup.idxmax()), True
    by = by[by.seeded & by.err.notna()]
    return (None, False) if by.empty else (str(by.err.idxmin()), False)


def summary(pts, budget_s=MAIN_JOB_BUDGET_S):
    """Return the points as a text table and the default the chart picks, with its main job's drag time."""
    name, within = chosen_default(pts, budget_s)
    limit = "" if budget_s is None else f" inside a {budget_s / 60:.3g} min main job"
    if name is None:
        pick = f"none: no setting{limit} has {MIN_SEEDS} paired seeds for every material"
    else:
        t = main_job_s(pts, main_job_material()).get(name, float("nan"))
        g = pts[pts.name == name]
        errors = ", ".join(f"{r.material} draft {r.draft_error_pct:+.1f} %, fill {r.fill_error_pct:+.1f} %"
                           for r in g.itertuples())
        pick = (f"{name}" if within else f"none within {TOLERANCE_PCT:g} % over {MIN_SEEDS} seeds for every "
                f"material{limit}; the most accurate that fits: {name}") + f" ({errors}; main job's drag {t / 60:.1f} min)"
    return f"{pts.to_string(index=False, float_format=lambda x: f'{x:.4g}')}\nthe chart's default: {pick}"


def chart(pts, path):
    """Draw the cost of one fill (log; the fills' wall times if a step cost is missing) against the
    draft error, both materials, 95 % bars, each material's Pareto front, the reference and the
    default marked, and the +-5 % band."""
    x = "wall_s" if (pts.speedup_from == "wall time").any() else "cost_s"
    fig, ax = plt.subplots(figsize=(7.5, 5))
    for (material, g), colour in zip(pts.groupby("material", sort=False), ("C0", "C3", "C2", "C1")):
        ax.errorbar(g[x], g.draft_error_pct, yerr=g.draft_95_pct.fillna(0), fmt="o", color=colour, capsize=3,
                    label=material)
        f = g[g.on_front].sort_values(x)
        ax.plot(f[x], f.draft_error_pct, "-", color=colour, lw=1, alpha=0.7)
        for _, r in g.iterrows():
            ax.annotate(r["name"], (r[x], r.draft_error_pct), textcoords="offset points", xytext=(4, 3), fontsize=7)
        for flag, marker, label in (("is_reference", "*", "reference"), ("is_default", "D", "default")):
            m = g[g[flag]]
            ax.plot(m[x], m.draft_error_pct, marker, ms=14, mfc="none", color=colour, label=f"{material}: {label}")
    ax.axhspan(-5, 5, color="g", alpha=0.1, label="+-5 %")
    ax.set_xscale("log")
    ax.set(xlabel="one fill's drag: steps x one step's wall time measured in one run (s, log)" if x == "cost_s"
           else "wall time of one fill's drag (s, log)", ylabel="draft error against the rig-speed reference (%, 95 %)",
           title="Speed against accuracy (lines: Pareto front in the larger of the draft and fill errors)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


SWEEP = "drag-speed-mm_s"
"""The drag-speed sweep's name in the stability tables: its values are speeds in mm/s."""


def speed_sweeps(fills):
    """Return {material: the drag-speed sweep's table}, in postproc/stability.py's form (sweep,
    material, reference, value, seed, failure, draft_N, fill_mass_kg, drag_steps, drag_wall_s):
    the fills, complete or failed, of the settings that differ from the reference only in their
    drag speed (the reference's preset, no dt_safety or kn_factor; value = window_speed_mm_s), so
    that the stability post-processing reads the speed past which the draft leaves 5 % of the rig's."""
    out = {}
    for material, g in fills.groupby("material", sort=False):
        ref = g[g.is_reference & (g.failure.fillna("") == "")]
        if ref.empty or ref.dt_safety.notna().any() or ref.kn_factor.notna().any():
            continue  # no reference fill, or not its preset's own scene: no sweep of the speed alone
        s = g[(g.preset == ref.preset.iloc[0]) & g.dt_safety.isna() & g.kn_factor.isna()]
        out[material] = pd.DataFrame(dict(
            sweep=SWEEP, material=material, reference=ref.window_speed_mm_s.iloc[0], value=s.window_speed_mm_s,
            seed=s.seed,
            failure=s.failure.fillna(""), draft_N=s.draft_N, fill_mass_kg=s.fill_mass_kg, drag_steps=s.steps,
            drag_wall_s=s.wall_s, run=s.run))
    return out


def write_speed_sweeps(fills, stability_dir):
    """Write <stability_dir>/drag-speed-mm_s-<material>.csv (speed_sweeps of the fills table) for
    each material with a speed besides the reference's; return their paths."""
    paths = []
    for material, table in speed_sweeps(fills).items():
        if table.value.nunique() < 2:
            continue
        path = Path(stability_dir) / f"{SWEEP}-{material}.csv"
        path.parent.mkdir(parents=True, exist_ok=True)
        records.atomic_write_text(path, table.sort_values(["value", "seed"]).to_csv(index=False))
        paths.append(path)
    return paths


def rebuild(folder, stability_dir=None):
    """Write points.csv and speed-accuracy.png in `folder` from its fills.csv and, if
    `stability_dir` is given, the drag-speed sweep's tables there with their summaries, charts and
    limits (postproc/stability.py); return the points."""
    folder = Path(folder)
    fills = pd.read_csv(folder / "fills.csv")
    costs = step_costs(pd.read_csv(folder / "step-cost.csv")) if (folder / "step-cost.csv").is_file() else None
    pts = points(fills, costs)
    records.atomic_write_text(folder / "points.csv", pts.to_csv(index=False))
    chart(pts, folder / "speed-accuracy.png")
    if stability_dir is not None:
        for path in write_speed_sweeps(fills, stability_dir):
            stability.rebuild_sweep(path)
    return pts


def main():
    ap = validate.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", help="folder holding fills.csv")
    ap.add_argument("--stability", metavar="DIR", help="also write the drag-speed sweep's tables, charts and limits "
                                                       "there (benchmarks/results/stability)")
    args = ap.parse_args()
    if not (Path(args.folder) / "fills.csv").is_file():
        raise validate.InputError(f"folder: {args.folder} holds no fills.csv")
    print(summary(rebuild(args.folder, args.stability)))
    return 0


if __name__ == "__main__":
    validate.cli_main(main)
