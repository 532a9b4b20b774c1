"""The study: fills without and with rolling resistance, each with its calibrated material,
then the comparison report (postproc/compare.py).

  /usr/bin/python3 studies/rolling_study.py [--preset default] [--out runs/rolling-study] [--seed N]

The two fills run as concurrent single-thread processes; a fill whose record is complete is
reused and an interrupted one is resumed from its checkpoint, so the study can be killed and
started again.
"""
import argparse
import concurrent.futures as cf
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from yade_scripts import records  # noqa: E402

MATERIALS = {"no-rolling": ROOT / "calibration/materials/corn-no-rolling.toml",
             "rolling": ROOT / "calibration/materials/corn-rolling.toml"}


def fill(name, preset, seed, out):
    """Run (or resume, or reuse) one fill; return its folder."""
    run = out / name
    try:
        records.read_meta(run)
        return run
    except records.IncompleteRecord:
        pass
    extra = ["--resume"] if (run / "checkpoint.json").exists() else (["--force"] if run.exists() else [])
    cmd = ["/usr/bin/python3", str(ROOT / "studies/fill.py"), "--preset", preset, "--seed", str(seed),
           "--material", str(MATERIALS[name]), "--out", str(run)] + extra
    with open(out / f"{name}.log", "a") as log:
        subprocess.run(cmd, check=True, stdout=log, stderr=subprocess.STDOUT)
    return run


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="default")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default=str(ROOT / "runs" / "rolling-study"))
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with cf.ThreadPoolExecutor(2) as pool:
        runs = list(pool.map(lambda n: fill(n, args.preset, args.seed, out), MATERIALS))
    subprocess.run(["/usr/bin/python3", str(ROOT / "postproc/compare.py"), *map(str, runs), "--out",
                    str(out / "comparison")], check=True)


if __name__ == "__main__":
    main()
