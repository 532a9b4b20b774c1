"""The mean draft per displacement window of fill records, complete or still running (their
force.csv so far), side by side: to follow a long fill against another on the same bed.

  /usr/bin/python3 postproc/windows.py RUN_DIR [RUN_DIR ...] [--step MM] [--column draft_N] [--csv FILE]

Prints one column per record (its folder name) and one row per window (window_mm, e.g. "0-100");
a window the record has not finished is left out of it; --csv also writes the table.
"""
import sys
from pathlib import Path

ROOT = Path(__file__ if __file__.endswith(".py") else sys.argv[0]).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import pandas as pd  # noqa: E402

from postproc.flow import windowed_table  # noqa: E402
from postproc.records import read_table  # noqa: E402
from yade_scripts import records, validate  # noqa: E402  (plain files, no YADE)


def windows(folders, step_mm=100.0, column="draft_N"):
    """Return a DataFrame indexed by window_mm with one column per folder: the mean of `column`
    over each whole window (lo, hi] its force.csv covers (flow.windowed_table), nan past its end."""
    cols = {}
    for folder in map(Path, folders):
        force = read_table(folder, "force.csv")
        if column not in force:
            raise validate.InputError(f"--column: {column!r} is not a column of {folder}/force.csv")
        cols[folder.name] = windowed_table(force, step_mm, column).set_index("window_mm")["mean"]
    return pd.concat(cols, axis=1)


def main():
    ap = validate.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", metavar="RUN_DIR")
    ap.add_argument("--step", type=float, default=100.0, metavar="MM", help="window width in mm (default 100)")
    ap.add_argument("--column", default="draft_N", help="force.csv column (default draft_N)")
    ap.add_argument("--csv", help="also write the table here")
    args = ap.parse_args()
    validate.number("--step", args.step, lo=1.0, hi=1000.0)
    if len({Path(r).name for r in args.runs}) < len(args.runs):
        raise validate.InputError("RUN_DIR: two folders of the same name (the table's columns are the names)")
    for r in args.runs:
        if not (Path(r) / "force.csv").is_file() and not (Path(r) / "force.csv.gz").is_file():
            raise validate.InputError(f"RUN_DIR: {r} holds no force.csv")
    table = windows(args.runs, args.step, args.column)
    if args.csv:
        records.atomic_write_text(Path(args.csv), table.to_csv())
    print(table.round(2).to_string())
    return 0


if __name__ == "__main__":
    validate.cli_main(main)
