"""Running fills as concurrent single-thread processes that resume: shared by the studies.

A fill whose record is complete is reused, an interrupted one resumes from its checkpoint,
anything else starts afresh; so a study can be killed and started again. Fills are named by
what makes them (`run_name`) in one folder shared by the studies (FILLS), so a fill two studies
need (the domain study's default is the rolling study's no-rolling fill) runs once.
"""
import concurrent.futures as cf
import fcntl
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
from yade_scripts import records  # noqa: E402

FILLS = ROOT / "runs" / "fills"


def run_name(preset, material, seed):
    """Return the folder name of the fill of `preset` with the material file `material` and `seed`."""
    return f"{preset}-{Path(material).stem}-s{seed}"


def fill_args(preset, material, seed):
    """Return the fill.py arguments of that fill (no figures: the studies draw their own)."""
    return ["--preset", preset, "--material", material, "--seed", seed, "--no-figures"]


def fill(run, args):
    """Run (or resume, or reuse) `studies/fill.py args --out run`; return the run folder.
    Its console output goes to <run>.log. A lock (<run>.lock) makes a second study that needs
    the same fill wait for it rather than run it twice at once."""
    run = Path(run)
    run.parent.mkdir(parents=True, exist_ok=True)
    with open(run.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            records.read_meta(run)
            return run
        except records.IncompleteRecord:
            pass
        extra = ["--resume"] if (run / "checkpoint.json").exists() else (["--force"] if run.exists() else [])
        cmd = ["/usr/bin/python3", str(ROOT / "studies/fill.py"), *map(str, args), "--out", str(run)] + extra
        with open(run.with_suffix(".log"), "a") as log:
            subprocess.run(cmd, check=True, stdout=log, stderr=subprocess.STDOUT)
    return run


def fills(jobs, workers=2):
    """Run {run folder: fill.py arguments} with `workers` concurrent processes; return the folders in order."""
    with cf.ThreadPoolExecutor(workers) as pool:
        return list(pool.map(lambda item: fill(*item), jobs.items()))
