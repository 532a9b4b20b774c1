"""Running fills as concurrent single-thread processes that resume: shared by the studies.

A fill whose record is complete is reused, an interrupted one resumes from its checkpoint,
anything else starts afresh; so a study can be killed and started again.
"""
import concurrent.futures as cf
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
from yade_scripts import records  # noqa: E402


def fill(run, args):
    """Run (or resume, or reuse) `studies/fill.py args --out run`; return the run folder.
    Its console output goes to <run>.log."""
    run = Path(run)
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
