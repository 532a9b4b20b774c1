"""The study: fills without and with rolling resistance, each with its calibrated material,
then the comparison report (postproc/compare.py).

  /usr/bin/python3 studies/rolling_study.py [--preset default] [--out runs/rolling-study] [--seed N]

The two fills run as concurrent single-thread processes; a fill whose record is complete is
reused and an interrupted one is resumed from its checkpoint, so the study can be killed and
started again.
"""
import argparse
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from studies import batch  # noqa: E402

MATERIALS = {"no-rolling": ROOT / "calibration/materials/corn-no-rolling.toml",
             "rolling": ROOT / "calibration/materials/corn-rolling.toml"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="default")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default=str(ROOT / "runs" / "rolling-study"))
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = batch.fills({out / name: ["--preset", args.preset, "--seed", args.seed, "--material", mat]
                        for name, mat in MATERIALS.items()})
    subprocess.run(["/usr/bin/python3", str(ROOT / "postproc/compare.py"), *map(str, runs), "--out",
                    str(out / "comparison")], check=True)


if __name__ == "__main__":
    main()
