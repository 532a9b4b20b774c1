"""Running fills as single-thread processes that resume, as tasks of the engine: shared by the studies.

A fill whose record is complete is reused, an interrupted one resumes from its checkpoint,
anything else starts afresh; so a study can be killed and started again, and a fill whose
worker is lost is run again by the engine and resumes (studies/engine.py: one fill per core
here with no network listener by default, --scheduler ADDRESS or --slurm FILE for a cluster).
Fills live in one folder shared by the studies (FILLS), named by a hash of their parameters
(`run_name`): a fill two studies need (the domain study's default is the rolling study's
no-rolling fill) runs once, two presets that make the same scene share it, and a recalibrated
material or an edited preset gets a new folder instead of a stale record. The key holds the
parameters, not the code: after a change of the library that moves results (the regression test
tells), move the store aside.
"""
import fcntl
import hashlib
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
from studies import engine  # noqa: E402
from yade_scripts import records  # noqa: E402

FILLS = ROOT / "runs" / "fills"


def parameters_key(parameters):
    """Return the 10-hex-digit key of a fill's parameters (as saved in its meta.json): the scene
    and the material's physics, not the preset's name, the material file's place or its
    [calibration] provenance."""
    p = records.fill_physics(parameters)
    return hashlib.sha256(json.dumps(p, sort_keys=True).encode()).hexdigest()[:10]


def _overrides(seed, distance_mm, speed_mm_s, dt_safety, body_order):
    """Return fill.load_config's overrides of a seed and, if given, a drag distance, speed, time-step
    safety and body order."""
    run = {} if distance_mm is None else {"distance_m": distance_mm / 1e3}
    run.update({k: val for k, val in (("dt_safety", dt_safety), ("body_order", body_order)) if val is not None})
    return {"bed": {"seed": seed}, "run": run,
            "motion": {} if speed_mm_s is None else {"speed_m_s": speed_mm_s / 1e3}}


def job_config(preset, material=None, seed=1, distance_mm=None, speed_mm_s=None, dt_safety=None, body_order=None):
    """Return the checked configuration of a fill (material: a file, default the preset's)."""
    from yade_scripts.fill import load_config
    return load_config(preset, None if material is None else str(material),
                       _overrides(seed, distance_mm, speed_mm_s, dt_safety, body_order))


def run_name(preset, material=None, seed=1, distance_mm=None, speed_mm_s=None, dt_safety=None, body_order=None):
    """Return the folder name of a fill (material: a file, default the preset's):
    <material name>-s<seed>-<parameters_key>."""
    cfg = job_config(preset, material, seed, distance_mm, speed_mm_s, dt_safety, body_order)
    return f"{cfg['material']['name']}-s{seed}-{parameters_key(cfg)}"


def fill_args(preset, material=None, seed=1, distance_mm=None, speed_mm_s=None, dt_safety=None, body_order=None):
    """Return the fill.py arguments of that fill (no figures: the studies draw their own)."""
    args = ["--preset", preset, "--seed", seed, "--no-figures"] + ([] if material is None else ["--material", material])
    for flag, val in (("--distance", distance_mm), ("--speed", speed_mm_s), ("--dt-safety", dt_safety),
                      ("--body-order", body_order)):
        args += [] if val is None else [flag, val]
    return args


def add_options(ap, dt_safety=True, body_order=True, runs_default=str(FILLS),
                runs_help="folder of the fills (shared by the studies)"):
    """Add to the argparse parser `ap` the options of every study that runs fills: --runs (the fill
    store, `runs_default`), where they run (engine.add_options: --jobs, --scheduler, --slurm) and, unless the study
    sweeps them itself, --dt-safety and --body-order."""
    if dt_safety:
        ap.add_argument("--dt-safety", type=float, help="time-step safety factor (default: the preset's; the "
                                                         "default preset's fills stored before e30cee1, 2026-12-16: 0.6)")
    if body_order:
        from yade_scripts.fill import BODY_ORDERS
        ap.add_argument("--body-order", choices=BODY_ORDERS, help="grain ids as the bed holds them or renumbered in "
                                                                  "space (default: the preset's; the fills stored "
                                                                  "before d98a831, 2026-12-18: stored)")
    ap.add_argument("--runs", default=runs_default, help=runs_help)
    engine.add_options(ap)


def where(args):
    """Return where a study's fills run, from the options of add_options (engine.where)."""
    return engine.where(args)


def store(jobs, runs=FILLS, where=engine.Where(), keep_at_mm=()):
    """Run the fills of {label: dict(preset, material, seed, distance_mm, speed_mm_s, dt_safety, body_order)} in the
    store `runs`, where `where` says (engine.where of the study's options), each keeping its checkpoints
    at `keep_at_mm` (studies/fill.py --keep-at; not part of the fill's key); return {label: run folder}."""
    folders = {k: Path(runs) / run_name(**job) for k, job in jobs.items()}
    keep = ["--keep-at", *keep_at_mm] if keep_at_mm else []
    fills({folders[k]: fill_args(**job) + keep for k, job in jobs.items()}, where)
    return folders


def fill(run, args):
    """Run (or resume, or reuse) `studies/fill.py args --out run`; return the run folder.
    Its console output goes to <run>.log. A lock (<run>.lock) makes a second study that needs
    the same fill wait for it rather than run it twice at once; the fill process dies with the
    thread that waits for it (engine.WITH_PARENT), so a lost worker leaves no fill running on. A
    fill that a runtime guard stopped (yade_scripts/guards.py) is not run again. A fill that fails
    raises a RuntimeError with the last line of its log (the other fills of the batch run on)."""
    run = Path(run)
    run.parent.mkdir(parents=True, exist_ok=True)
    with open(engine.beside(run, ".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            records.read_meta(run)
            return run
        except records.IncompleteRecord:
            stopped = records.stopped(run)
            if stopped:  # a guard stopped it: running it again would stop it again
                raise RuntimeError(f"fill {run.name} stopped at {stopped['at_mm']:.0f} mm: {stopped['reason']}")
        extra = ["--resume"] if (run / "checkpoint.json").exists() else (["--force"] if run.exists() else [])
        cmd = engine.WITH_PARENT + ["/usr/bin/python3", str(ROOT / "studies/fill.py"), *map(str, args), "--out",
                                    str(run)] + extra
        log = engine.beside(run, ".log")
        with open(log, "a") as out:
            code = subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT).returncode
        if code:
            last = next((line for line in reversed(log.read_text().splitlines()) if line.strip()), "")
            raise RuntimeError(f"fill {run.name} failed (exit {code}; {log}): {last}")
    return run


def result_row(job, runs=FILLS):
    """Return a fill job's result, running the fill unless its record is complete: seed, stable, dt_s,
    the drag's steps and wall time, the mean draft (N) over the record's summary window, the fill
    (kg), the run folder; a fill that stopped (one that went unstable says so) gives stable=False
    and the last line of its log in `note`."""
    from postproc.records import drag_steps_and_wall, load_fill, windowed_mean
    row = dict(seed=job["seed"])
    folder = Path(runs) / run_name(**job)
    try:
        fill(folder, fill_args(**job))
    except RuntimeError as e:
        return dict(row, stable=False, note=str(e)[-160:])
    meta, force = load_fill(folder)
    lo, hi = meta["summary"]["window_mm"]
    steps, wall = drag_steps_and_wall(force)
    return dict(row, stable=True, dt_s=meta["dt_s"], drag_steps=steps, drag_wall_s=wall,
                draft_N=windowed_mean(force, "draft_N", lo, hi),
                fill_mass_kg=meta["summary"]["fill_mass_kg"], window_mm=f"{lo:g}-{hi:g}", run=folder.name, note="")


def table_fills(path, preset, seeds, dt_safety=None, body_order=None, material=None):
    """Return result_row's rows of the fills of `preset` and `seeds` in a domain study table (CSV,
    studies/domain_study.py): their mean draft over 600-800 mm and fill at 800 mm; no steps or wall
    time. Raises InputError unless each row's run is the fill this store would make of today's
    preset with `material` (a file; default the preset's) at that time-step safety and body order
    (default: the preset's): the same parameters key, so the same scene, material, speed, distance,
    time step and body order."""
    import math

    import pandas as pd

    from yade_scripts.validate import InputError
    path = Path(path)
    if not path.is_file():
        raise InputError(f"--reference-table: {str(path)!r} is not a file")
    t = pd.read_csv(path)
    t = t[t.preset == preset]
    missing = sorted(set(seeds) - set(t.seed))
    if missing:
        raise InputError(f"--reference-table: no {preset} fill of seed {missing[0]} (it has seeds "
                         f"{', '.join(map(str, sorted(set(t.seed)))) or 'none'})")
    t = t[t.seed.isin(seeds)]
    setting = ", ".join(x for x in (dt_safety and f"safety {dt_safety:g}", body_order and f"body order {body_order}") if x)
    for r in t.itertuples():
        today = run_name(preset, material, seed=int(r.seed), dt_safety=dt_safety, body_order=body_order)
        if r.run != today:
            raise InputError(f"--reference-table: its seed-{r.seed} fill {r.run} is not today's {preset}"
                             + (f" at {setting}" if setting else "") + f" ({today})")
    return [dict(seed=int(r.seed), stable=True, dt_s=math.nan, drag_steps=math.nan, drag_wall_s=math.nan,
                 draft_N=r.mean_draft_N_600_800, fill_mass_kg=r.fill_kg_800, window_mm="600-800", run=r.run,
                 note=f"from {path.name}") for r in t.itertuples()]


def fills(jobs, where=engine.Where()):
    """Run {run folder: fill.py arguments} as tasks of the engine, where `where` says (default: one
    fill per core here); return the folders in order."""
    return engine.run([(fill, run, args) for run, args in jobs.items()], where)


def result_rows(jobs, runs=FILLS, where=engine.Where()):
    """Return result_row of each job of the list `jobs`, its fill run as a task of the engine."""
    return engine.run([(result_row, job, runs) for job in jobs], where)
