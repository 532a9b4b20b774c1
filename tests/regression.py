"""Features of the quick fill that the regression test compares, and the command that stores them.

  /usr/bin/python3 tests/regression.py --reason "why the reference changes"

writes tests/reference/quick_fill.json from a fresh run of the quick preset. The stored
values are made by this code: they guard against unintended change, they do not show that
the code is right (test_fill_regression pairs them with physical checks).
"""
import argparse
import datetime
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
REFERENCE = ROOT / "tests" / "reference" / "quick_fill.json"
WINDOWS_MM = [(30, 90), (90, 150)]


def features(folder):
    """Return the robust features of a fill record: windowed means, peak of the moving mean, fill."""
    from postproc.records import load_fill, row_at, windowed_mean
    meta, force = load_fill(folder)
    out = {f"mean_draft_N_{a}_{b}mm": windowed_mean(force, "draft_N", a, b) for a, b in WINDOWS_MM}
    out.update({f"mean_vertical_N_{a}_{b}mm": windowed_mean(force, "vertical_N", a, b) for a, b in WINDOWS_MM})
    out["peak_draft_N_moving_mean_10"] = float(force.draft_N.rolling(10, center=True).mean().max())
    end = row_at(force, 150)
    out["fill_mass_kg_150mm"] = float(end.fill_mass_kg)
    return out


def run_quick(out):
    """Run the quick preset into `out`; raise if it fails."""
    res = subprocess.run(["/usr/bin/python3", str(ROOT / "studies/fill.py"), "--preset", "quick", "--out", str(out),
                          "--no-figures"], capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(res.stderr[-2000:])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reason", required=True, help="why the stored reference is regenerated")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        run_quick(Path(tmp) / "run")
        feats = features(Path(tmp) / "run")
        meta = json.loads((Path(tmp) / "run" / "meta.json").read_text())
    REFERENCE.parent.mkdir(exist_ok=True)
    REFERENCE.write_text(json.dumps({
        "label": "regression reference made by this code (guards against change, proves nothing)",
        "reason": args.reason, "date": datetime.date.today().isoformat(),
        "git_revision": meta["git_revision"], "yade_version": meta["yade_version"], "features": feats}, indent=2) + "\n")
    print(json.dumps(feats, indent=2))


if __name__ == "__main__":
    main()
