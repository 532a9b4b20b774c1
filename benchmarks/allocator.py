"""Memory allocator (benchmark, not a test): the default fill under glibc's malloc against
tcmalloc and jemalloc preloaded (LD_PRELOAD), and whether every case prints the same draft.

  /usr/bin/python3 benchmarks/allocator.py [--rounds 2] [--distance 60] [--cases glibc tcmalloc]

Each case runs benchmarks/fill_speed.py in a process of its own (a bare loop on the settled
default bed, then a fill of --distance mm), the cases alternated for --rounds rounds. The
allocators are Debian's libtcmalloc-minimal4 and libjemalloc2. Run it on an otherwise idle
machine.
"""
import argparse
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LIBS = {"glibc": None,
        "tcmalloc": "/usr/lib/x86_64-linux-gnu/libtcmalloc_minimal.so.4",
        "jemalloc": "/usr/lib/x86_64-linux-gnu/libjemalloc.so.2"}


def run_case(case, distance):
    """Return (bare particle-steps/s, fill particle-steps/s, draft repr) of one fill_speed run."""
    env = dict(os.environ, CORN_DEM_MALLOC="system")  # fill_speed would start again on jemalloc
    if LIBS[case]:
        if not os.path.exists(LIBS[case]):
            raise SystemExit(f"--cases: {case} needs {LIBS[case]} (apt-get install libtcmalloc-minimal4 libjemalloc2)")
        env["LD_PRELOAD"] = LIBS[case]
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "fill_speed.py"), "--distance", str(distance)],
                         capture_output=True, text=True, cwd=ROOT, env=env)
    if out.returncode:
        raise SystemExit(f"{case} failed:\n{out.stderr[-2000:]}")
    rates = re.findall(r"([0-9.e+]+) particle-steps/s", out.stdout)
    draft = re.search(r"last quarter: (\S+) N", out.stdout).group(1)
    return float(rates[0]), float(rates[1]), draft


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--distance", type=float, default=60.0, help="fill distance in mm (default 60)")
    ap.add_argument("--cases", nargs="+", choices=list(LIBS), default=list(LIBS))
    args = ap.parse_args()
    print(f"{'round':>5s} {'case':>9s} {'bare p-s/s':>11s} {'fill p-s/s':>11s}  mean draft, last quarter (N)")
    drafts = set()
    for k in range(1, args.rounds + 1):
        for case in args.cases:
            bare, rate, draft = run_case(case, args.distance)
            drafts.add(draft)
            print(f"{k:5d} {case:>9s} {bare:11.3g} {rate:11.3g}  {draft}", flush=True)
    print(f"same draft in every run: {len(drafts) == 1}")


if __name__ == "__main__":
    sys.exit(main())
