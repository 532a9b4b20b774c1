"""Speed against accuracy (benchmark, not a test): runs every setting of a settings file for both
calibrated materials on its seeds, then tables and charts each setting's cost against its paired
error from the rig-speed reference, and prints the default the chart picks.

  /usr/bin/python3 benchmarks/speed_accuracy.py [--settings benchmarks/speed_accuracy.toml] [--only NAME ...]
                                                [--family both|no-rolling|rolling] [--seeds 1 2] [--jobs 2]
                                                [--runs DIR] [--out benchmarks/results/speed-accuracy]

The settings file (benchmarks/speed_accuracy.toml) names the reference, the default and the settings
(a preset and, where they depart from it, speed_mm_s, dt_safety, kn_factor). The fills run two at a
time (--jobs) in the chart's own store (--runs, default <out>/store: git keeps each fill's
meta.json, force.csv and overlap.csv there, what the chart reads, so that a complete fill is reused
on a new machine, and a running fill's last checkpoint, where it resumes), the reference's in
--reference-runs (the rig-speed reference's store, whose fills take hours each at 10 mm/s); a fill
not yet run is run, or only those of the --only settings, in the order named (seed by seed, both
materials of a seed together: a queue that starts its most needed fills first; --family runs one
family's fills only, so that two queues of --jobs 1 can share the cores as the fills' lengths
suggest), and one that fails is reported and left out. A setting's keep_at_mm keeps those checkpoints of its fills
(studies/fill.py --keep-at; the reference's 550 mm, where its 5 mm/s continuations start). Writes
<out>/fills.csv from the records of every complete fill of every setting and seed, the settings
file's and --seeds' (the mean draft over 600-800 mm, the fill at 800 mm, the drag's steps and wall
time), then points.csv and
speed-accuracy.png from it and from <out>/step-cost.csv, the one-run step times of
benchmarks/step_cost.py that give the speedups (postproc/speed_accuracy.py, which rebuilds them
alone), and the drag-speed sweep of the settings that change the reference's drag speed only:
<stability>/drag-speed-mm_s-<material>.csv, which postproc/stability.py charts and reads for the
speed past which the draft is no longer within 5 % of the rig's (its limits.csv). A fill that failed
(a guard stopped it, its bed was refused, it raised) is a row with its failure.
"""
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__ if __file__.endswith(".py") else sys.argv[0]).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import pandas as pd  # noqa: E402

from postproc import speed_accuracy, stability  # noqa: E402
from postproc.records import bed_and_overlap, drag_steps_and_wall, load_fill, row_at, windowed_mean  # noqa: E402
from studies import batch, engine, variants  # noqa: E402
from yade_scripts import materials, records, validate  # noqa: E402
from yade_scripts.fill import check_keep_at, load_config, speed_at  # noqa: E402

MATERIALS = [ROOT / "calibration/materials/corn-no-rolling.toml", ROOT / "calibration/materials/corn-rolling.toml"]
FAMILIES = ("both", "no-rolling", "rolling")
SETTING_KEYS = ["preset", "speed_mm_s", "dt_safety", "kn_factor"]
RUN_KEYS = ["keep_at_mm"]
"""a setting's keys that change how its fills run, not what they are (not in points.csv)"""
REFERENCE_RUNS = ROOT / "studies" / "results" / "rig-speed-reference" / "store"
WINDOW_MM, FILL_AT_MM = (600.0, 800.0), 800.0


def load_settings(path):
    """Return the checked settings file: {reference, default, seeds, setting: {name: {...}}}."""
    with open(path, "rb") as f:
        cfg = tomllib.load(f)
    validate.known_keys("settings", cfg, {"reference", "default", "seeds", "setting"})
    seeds = cfg.get("seeds")
    if not (isinstance(seeds, list) and seeds and all(isinstance(x, int) and x > 0 for x in seeds)):
        raise validate.InputError(f"settings.seeds: {seeds!r}: give a list of positive integers")
    names = cfg.get("setting", {})
    for key in ("reference", "default"):
        if cfg.get(key) not in names:
            raise validate.InputError(f"settings.{key}: {cfg.get(key)!r} is not a setting (settings: {', '.join(names)})")
    for name, s in names.items():
        validate.known_keys(f"setting.{name}", s, set(SETTING_KEYS + RUN_KEYS))
        if "preset" not in s:
            raise validate.InputError(f"setting.{name}.preset: missing")
        keep = s.get("keep_at_mm", [])
        if not (isinstance(keep, list) and all(isinstance(x, (int, float)) for x in keep)):
            raise validate.InputError(f"setting.{name}.keep_at_mm: {keep!r}: give a list of displacements in mm")
        try:
            check_keep_at(load_config(s["preset"]), keep)
        except validate.InputError as e:
            raise validate.InputError(f"setting.{name}.keep_at_mm: {str(e).removeprefix('--keep-at: ')}") from None
        for key, lo, hi in (("speed_mm_s", 1.0, 1000.0), ("dt_safety", 0.05, 3.0), ("kn_factor", 1e-4, 4.0)):
            if key in s:
                validate.number(f"setting.{name}.{key}", s[key], lo=lo, hi=hi)
    return cfg


def job(setting, name, base, seed, out):
    """Return the batch job of one setting's fill of material file `base`."""
    material, f = base, setting.get("kn_factor", 1.0)
    if f != 1.0:
        material = variants.kn_variant(base, f, out, f"{base.name} with kn x {f:g} (benchmarks/speed_accuracy.py "
                                                     f"setting {name}): a numerical choice, not the corn's modulus")
    return dict(preset=setting["preset"], material=material, seed=seed, speed_mm_s=setting.get("speed_mm_s"),
                dt_safety=setting.get("dt_safety"))


def queue(names, seeds, family="both"):
    """Return the (setting, material file, seed) of the fills to run, in the order they start: setting
    by setting as named, seed by seed, both materials of a seed together (a pair complete first), or
    one family's only."""
    bases = [base for base in MATERIALS if family in ("both", kind(base))]
    return [(n, base, s) for n in names for s in seeds for base in bases]


def kind(base):
    """Return the family of material file `base`: "rolling" or "no-rolling"."""
    return "rolling" if materials.load(base)["rolling"]["enabled"] else "no-rolling"


def fill_row(folder):
    """Return what the chart reads of a complete fill's records: draft_N (mean over 600-800 mm),
    fill_mass_kg (at 800 mm), wall_s and steps (the drag's: postproc.records.drag_steps_and_wall),
    and the bed's density and surface and the largest overlaps (postproc.records.bed_and_overlap:
    what a softer contact does to the bed and at the tooth)."""
    _, force = load_fill(folder)
    steps, wall = drag_steps_and_wall(force)
    return dict(draft_N=windowed_mean(force, "draft_N", *WINDOW_MM),
                fill_mass_kg=float(row_at(force, FILL_AT_MM).fill_mass_kg), wall_s=wall, steps=steps,
                **bed_and_overlap(folder), run=Path(folder).name)


def speed_mm_s_at(setting, at_mm=WINDOW_MM[0]):
    """Return a setting's drag speed (mm/s) at displacement at_mm (by default where the draft's
    window starts: a speed step's second speed)."""
    motion = load_config(setting["preset"])["motion"]
    if "speed_mm_s" in setting:
        motion["speed_m_s"] = setting["speed_mm_s"] / 1e3
    return 1e3 * speed_at(motion, at_mm / 1e3)


def main():
    ap = validate.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--settings", default=str(ROOT / "benchmarks" / "speed_accuracy.toml"))
    ap.add_argument("--only", nargs="+", metavar="NAME", help="run these settings only (the table takes every "
                                                                   "setting whose fills are complete)")
    ap.add_argument("--seeds", type=int, nargs="+", help="seeds to run (default: the settings file's; the tables "
                                                          "take every complete fill of these and the file's seeds)")
    ap.add_argument("--family", choices=FAMILIES, default="both",
                    help="run the fills of this family only (the tables take every complete fill)")
    ap.add_argument("--reference-runs", default=str(REFERENCE_RUNS),
                    help="fill store of the reference setting (default: the rig-speed reference's)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "speed-accuracy"))
    ap.add_argument("--stability", default=str(ROOT / "benchmarks" / "results" / "stability"),
                    help="where the drag-speed sweep's tables, charts and limits go (postproc/stability.py)")
    batch.add_options(ap, dt_safety=False, body_order=False, runs_default=None,
                      runs_help="folder of the chart's fills (default: <out>/store; fills of the studies' store "
                                "are not reused)")
    args = ap.parse_args()
    args.runs = args.runs or str(Path(args.out) / "store")
    cfg = load_settings(args.settings)
    names = list(cfg["setting"])
    for name in args.only or []:
        validate.choice("--only", name, names)
    if args.only and len(set(args.only)) < len(args.only):
        raise validate.InputError(f"--only: {' '.join(args.only)} names a setting twice")
    seeds, out = args.seeds or cfg["seeds"], Path(args.out)
    family = {base: materials.load(base)["name"] for base in MATERIALS}
    tabled = sorted(set(cfg["seeds"]) | set(seeds))  # a command that runs some seeds tables them all
    jobs = {(n, base, s): job(cfg["setting"][n], n, base, s, out) for n, base, s in queue(names, tabled)}
    store = {key: Path(args.reference_runs if key[0] == cfg["reference"] else args.runs) / batch.run_name(**j)
             for key, j in jobs.items()}
    todo = queue(args.only or names, seeds, args.family)
    keep = {n: ["--keep-at", *setting["keep_at_mm"]] if setting.get("keep_at_mm") else []
            for n, setting in cfg["setting"].items()}
    failed = dict(zip(todo, engine.run([(_run, store[k], batch.fill_args(**jobs[k]) + keep[k[0]]) for k in todo],
                                       batch.where(args))))
    rows, window_speeds = [], {n: speed_mm_s_at(setting) for n, setting in cfg["setting"].items()}
    for (n, base, s), folder in store.items():
        note = failed.get((n, base, s), "")
        if complete(folder):
            result = dict(fill_row(folder), failure="")
        elif note or records.stopped(folder):  # failed now, or stopped by a guard before
            result = dict(failure=stability.failure({"stable": False, "note": note}, folder), run=folder.name)
            print(f"{n} {family[base]} seed {s}: {result['failure']}", flush=True)
        else:
            continue  # not run (--only)
        setting = cfg["setting"][n]
        rows.append(dict(material=family[base], name=n, seed=s, **{k: setting.get(k) for k in SETTING_KEYS},
                         window_speed_mm_s=window_speeds[n], is_reference=n == cfg["reference"],
                         is_default=n == cfg["default"], **result))
    for base in MATERIALS:
        if not any(r["is_reference"] and r["material"] == family[base] and not r["failure"] for r in rows):
            raise RuntimeError(f"the reference setting {cfg['reference']!r} has no complete fill of {family[base]} "
                               f"in {args.reference_runs}: no error can be paired")
    out.mkdir(parents=True, exist_ok=True)
    records.atomic_write_text(out / "fills.csv", pd.DataFrame(rows).to_csv(index=False))
    print(speed_accuracy.summary(speed_accuracy.rebuild(out, args.stability)))
    return 0


def _run(folder, args):
    """Run one fill in the store; return "" or, if it failed, why (the other fills run on)."""
    try:
        batch.fill(folder, args)
        return ""
    except RuntimeError as e:
        return str(e)


def complete(folder):
    """Return whether `folder` holds a complete fill record."""
    try:
        records.read_meta(folder)
        return True
    except records.IncompleteRecord:
        return False


if __name__ == "__main__":
    validate.cli_main(main)
