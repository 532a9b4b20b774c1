"""The study: fills without and with rolling resistance, each with its calibrated material, their
records in the study's folder, the scatter over seeds and the report (postproc/report.py).

  /usr/bin/python3 studies/rolling_study.py [--preset default] [--out runs/rolling-study] [--seeds 1 2 3]
                                            [--speed MM_S] [--kn-factor X] [--in-bed CSV] [--box CSV]
                                            [--speed-accuracy PNG] [--keep-at MM] [--runs runs/fills]

Each seed makes its own bed for each material. --kn-factor runs both materials with their contact
stiffness times X (the variants of studies/variants.kn_variant, written to <out>/materials/ under
the names the speed-accuracy chart gives them, so that its fills are reused from its store): a
setting of the chart, a numerical choice, not the corn's modulus. The fills run as concurrent single-thread processes;
a fill whose record is complete is reused and an interrupted one is resumed from its checkpoint, so
the study can be killed and started again; the fills live in --runs, shared with the domain study
(its default fills are this study's no-rolling ones). After them the study folder gets what the
report reads of each fill, <out>/fills/<family>-s<seed>/ (meta.json and gzip-compressed tables:
postproc/report.needed_tables), copies of the in-bed table, the direct shear box table and the
speed-accuracy chart if given (EXTRAS), and <out>/study.json (the command, the git revision, the
date, the fills by relative path), so that `postproc/report.py <out>` rebuilds <out>/report/ from
the folder alone. <out>/seeds.csv holds every seed's draft over the last quarter of the drag and, at
the end, its fill, shear-band angle, upheave above the tooth and PDR zone areas; <out>/seeds.json
the seed means, their standard deviations and the draft ratio (rolling / no rolling) with its
standard error and 95 % interval.
"""
import datetime
import gzip
import math
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__ if __file__.endswith(".py") else sys.argv[0]).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from postproc import report  # noqa: E402
from postproc.compare import summarise  # noqa: E402
from postproc.stats import ratio_interval  # noqa: E402
from studies import batch, variants  # noqa: E402
from yade_scripts import records, validate  # noqa: E402
from yade_scripts.validate import InputError  # noqa: E402

MATERIALS = dict(zip(report.FAMILIES, (ROOT / "calibration/materials/corn-no-rolling.toml",
                                        ROOT / "calibration/materials/corn-rolling.toml")))
FEATURES = ("mean_draft_N_last_quarter", "fill_mass_kg_end", "shear_band_deg_800mm", "dead_load_band_deg_800mm",
            "heave_mm_800mm", "moving_area_m2_800mm", "shear_zone_area_m2_800mm")


def seed_table(runs, seeds, out):
    """Write seeds.csv and seeds.json from the fill records {(material, seed): folder}; return the summary."""
    rows = []
    for s in seeds:
        feats = {name: summarise(runs[name, s])[2] for name in MATERIALS}
        rows.append([s] + [feats[name].get(f, math.nan) for name in MATERIALS for f in FEATURES])
    cols = ["seed"] + [f"{f}_{name}" for name in MATERIALS for f in FEATURES]
    records.write_csv(out / "seeds.csv", cols, rows)
    table = np.array(rows, float)
    frame = pd.DataFrame(table, columns=cols)  # a feature undefined on a seed (nan) is left out of its mean
    mean, sd = frame.mean().to_numpy(), frame.std(ddof=1).to_numpy()
    col = {c: i for i, c in enumerate(cols)}
    a, b = (col[f"mean_draft_N_last_quarter_{n}"] for n in MATERIALS)
    ratio, ratio_se, half = ratio_interval(table[:, a], table[:, b])  # independent: each material has its own beds
    summary = dict(seeds=list(seeds), mean={c: float(mean[i]) for c, i in col.items() if c != "seed"},
                   seed_sd={c: float(sd[i]) for c, i in col.items() if c != "seed"},
                   draft_ratio_rolling_to_no_rolling=float(ratio), draft_ratio_standard_error=float(ratio_se),
                   draft_ratio_ci95_half_width=half)
    records.write_json(out / "seeds.json", summary)
    print(f"draft over the last quarter, {len(seeds)} seeds: no rolling {mean[a]:.1f} +- {sd[a]:.1f} N, rolling "
          f"{mean[b]:.1f} +- {sd[b]:.1f} N (seed sd); ratio {ratio:.3f} +- {ratio_se:.3f} (standard error; 95 % "
          f"interval +- {half:.3f})")
    return summary


def export_fill(src, dest):
    """Write into the new folder dest what the report reads of the fill record src
    (report.needed_tables): its meta.json (the material file's path relative to the project, where
    it lies in it), and each table gzip-compressed, a snapshot with only the columns the report
    reads; the kept columns' text is the record's, to the last digit."""
    src, dest = Path(src), Path(dest)
    meta = records.read_meta(src)
    dest.mkdir(parents=True)
    material = meta.get("parameters", {}).get("material", {})
    if material.get("source_file") and Path(material["source_file"]).is_relative_to(ROOT):
        material["source_file"] = str(Path(material["source_file"]).relative_to(ROOT))
    records.write_json(dest / "meta.json", meta)
    for name, columns in report.needed_tables(meta).items():
        if not (src / name).is_file():
            raise InputError(f"fill {src.name}: no {name} (the report reads it)")
        lines = (src / name).read_text().splitlines()
        if columns:
            keep = [lines[0].split(",").index(c) for c in columns]
            lines = [",".join(cells[i] for i in keep) for cells in (line.split(",") for line in lines)]
        (dest / f"{name}.gz").write_bytes(gzip.compress(("\n".join(lines) + "\n").encode(), 9, mtime=0))


def write_study(out, runs, seeds, command, extras=None):
    """Write the study folder `out` from the fills {(family, seed): store folder}: fills/<family>-s<seed>/
    (export_fill), the files of extras {study.json key: source file} copied beside them, then
    study.json. Every fill is checked complete first; the fills are written to a temporary folder
    and replace fills/ whole, so a failure leaves the folder as it was."""
    for src in runs.values():
        records.read_meta(src)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=out, prefix=".fills-"))
    entries = []
    try:
        for s in seeds:
            for family in MATERIALS:
                name = f"{family}-s{s}"
                export_fill(runs[family, s], tmp / name)
                entries.append(dict(material=family, seed=s, path=f"fills/{name}",
                                    store_name=Path(runs[family, s]).name))
        if (out / "fills").exists():
            shutil.rmtree(out / "fills")
        tmp.rename(out / "fills")
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    named = {}
    for key, src in (extras or {}).items():
        shutil.copyfile(src, out / Path(src).name)
        named[key] = Path(src).name
    records.write_json(out / "study.json", dict(kind="rolling-study", command=command,
                                                git_revision=records.git_revision(),
                                                date=datetime.date.today().isoformat(), seeds=list(seeds),
                                                fills=entries, **named))
    return out


def _portable(path, elsewhere):
    """Return a path as the project names it (relative to its root), or `elsewhere` outside the project."""
    try:
        return str(Path(path).resolve().relative_to(ROOT))
    except ValueError:
        return elsewhere


EXTRAS = (("in_bed", "--in-bed"), ("box", "--box"), ("speed_accuracy", "--speed-accuracy"))
"""(study.json key, option) of the files a study copies for its report (the tables' columns: report.TABLES)"""


def command_line(args):
    """Return the study's command, with the project's paths relative to its root and the folder outside it as DIR."""
    parts = ["/usr/bin/python3", "studies/rolling_study.py", "--preset", args.preset, "--seeds", *map(str, args.seeds)]
    for flag, val in (("--speed", args.speed), ("--kn-factor", args.kn_factor), ("--dt-safety", args.dt_safety),
                      ("--body-order", args.body_order)):
        parts += [] if val is None else [flag, f"{val:g}" if isinstance(val, float) else str(val)]
    parts += ["--keep-at", *(f"{mm:g}" for mm in args.keep_at)] if args.keep_at else []
    for key, flag in EXTRAS:
        path = getattr(args, key)
        parts += [] if path is None else [flag, _portable(path, Path(path).name)]
    if Path(args.runs).resolve() != batch.FILLS.resolve():  # the store the fills resume from
        parts += ["--runs", _portable(args.runs, "RUNS")]
    return " ".join(parts + ["--out", _portable(args.out, "DIR")])


def check_extras(args):
    """Return {study.json key: file} of the files named by EXTRAS' options, refusing a missing file,
    a table without its columns, or two files of one name."""
    extras = {}
    for key, flag in EXTRAS:
        path = getattr(args, key)
        if path is None:
            continue
        columns, writer = report.TABLES.get(key, ((), None))
        if not Path(path).is_file():
            raise InputError(f"{flag}: {path!r} is not a file")
        header = Path(path).read_text().partition("\n")[0].split(",") if columns else []
        missing = [c for c in columns if c not in header]
        if missing:
            raise InputError(f"{flag}: {path} has no column {missing[0]} ({writer} writes one)")
        extras[key] = Path(path)
    names = [p.name for p in extras.values()]
    if len(set(names)) < len(names) or set(names) & {"study.json", "seeds.csv", "seeds.json"}:
        raise InputError(f"{', '.join(flag for key, flag in EXTRAS if key in extras)}: {', '.join(names)}: they "
                         "are copied into --out, so give files of different names, none of study.json, seeds.csv or "
                         "seeds.json")
    return extras


def main():
    ap = validate.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="default")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1])
    ap.add_argument("--speed", type=float, help="drag speed in mm/s (default: the preset's)")
    ap.add_argument("--kn-factor", type=float, metavar="X", help="both materials' contact stiffness times X "
                                                                 "(a numerical choice; default: as calibrated)")
    ap.add_argument("--out", default=str(ROOT / "runs" / "rolling-study"), help="the study's folder")
    ap.add_argument("--in-bed", metavar="CSV", help="an in-bed angle table (postproc/in_bed.py --csv) for the report")
    ap.add_argument("--box", metavar="CSV", help="a direct shear box table (calibration/independence.py's summary) "
                    "for the report")
    ap.add_argument("--speed-accuracy", metavar="PNG", help="the speed-accuracy chart for the report")
    ap.add_argument("--keep-at", type=float, nargs="+", metavar="MM", default=[],
                    help="keep each fill's checkpoints at these displacements (studies/fill.py --keep-at)")
    batch.add_options(ap)
    args = ap.parse_args()
    if len(set(args.seeds)) < len(args.seeds):
        raise InputError(f"--seeds: {' '.join(map(str, args.seeds))} names a seed twice")
    extras = check_extras(args)
    from yade_scripts.fill import check_keep_at, load_config
    check_keep_at(load_config(args.preset), args.keep_at)  # once, before any fill starts
    out, runs = Path(args.out), Path(args.runs)
    mats = MATERIALS
    if args.kn_factor is not None:
        validate.number("--kn-factor", args.kn_factor, lo=1e-4, hi=4.0)
        for name in MATERIALS:  # the scene's checks before a variant is written
            batch.job_config(args.preset, MATERIALS[name], 1, None, args.speed, args.dt_safety, args.body_order)
        mats = {name: variants.kn_variant(path, args.kn_factor, out, f"{path.name} with kn x {args.kn_factor:g} "
                                          "(studies/rolling_study.py --kn-factor): a numerical choice, not the "
                                          "corn's modulus")
                for name, path in MATERIALS.items()}
    jobs = batch.store({(name, s): dict(preset=args.preset, material=mats[name], seed=s,
                                             speed_mm_s=args.speed, dt_safety=args.dt_safety,
                                             body_order=args.body_order)
                        for s in args.seeds for name in MATERIALS}, runs, batch.where(args), args.keep_at)
    write_study(out, jobs, args.seeds, command_line(args), extras)
    seed_table({k: out / "fills" / f"{k[0]}-s{k[1]}" for k in jobs}, args.seeds, out)
    print(f"wrote {report.write_report(out)}")


if __name__ == "__main__":
    validate.cli_main(main)
