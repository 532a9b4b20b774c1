"""Ship the default preset's bed with the project, or check that the shipped bed is what the code rains.

  yade -n -x studies/ship_bed.py [--check]        (or /usr/bin/python3 studies/ship_bed.py ...)

packing.make_bed reads a bed from studies/beds/ when the cache lacks it, so that a clean clone's
first fill loads its bed instead of raining it (about 100 s of the main job). Its key hashes the
material, the bed's size and seed, the settling criterion, the library's code and YADE's version:
a change to any of them leaves the shipped bed unused (tests/test_shipped_bed.py then fails) until
it is shipped again. Both modes rain the bed anew (saved in the cache as a fill would save it).
Without --check: write it to studies/beds/, replacing the bed shipped before. With --check:
compare it with the shipped bed, body by body and contact by contact, to the last bit
(scene.state); exit 1 if it differs or none is shipped for the current key.
"""
import json
import os
import shutil
import sys

SCRIPT = os.path.abspath(__file__ if __file__.endswith(".py") else sys.argv[0])  # yade -x: __file__ is the launcher
sys.path.insert(0, os.path.dirname(os.path.dirname(SCRIPT)))
from yade_scripts import runtime, validate  # noqa: E402

runtime.start_run()

PRESET = "default"


def main(argv=None):
    ap = validate.ArgumentParser(prog="studies/ship_bed.py", description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare a bed rained anew with the shipped one")
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    from yade import O
    from yade_scripts import fill, packing, scene
    cfg = fill.load_config(PRESET)
    info = packing.bed_of(O, cfg["material"], cfg["bed"], cache=False)
    name = f"bed-{info['key']}.yade.gz"
    shipped = packing.SHIPPED_DIR / name
    if args.check and not shipped.exists():
        present = sorted(p.name for p in packing.SHIPPED_DIR.glob("bed-*.yade.gz"))
        print(f"not shipped: the {PRESET} preset's bed is now {name}; studies/beds/ holds {present or 'none'} "
              "(run studies/ship_bed.py and commit it)")
        return 1
    if args.check:
        fresh = scene.state(O)
        scene.load(O, shipped)
        same_info = json.loads(shipped.with_suffix(".json").read_text()) == info
        same_scene = scene.state(O) == fresh
        print(f"{'same' if same_info and same_scene else 'DIFFERENT'}: {name} rained anew against the shipped "
              f"(info {'equal' if same_info else 'differs'}, {info['grains']} grains and their contacts "
              f"{'equal to the last bit' if same_scene else 'differ'})")
        return 0 if same_info and same_scene else 1
    packing.SHIPPED_DIR.mkdir(parents=True, exist_ok=True)
    made = packing.CACHE_DIR / name
    for src in (made, made.with_suffix(".json")):
        tmp = packing.SHIPPED_DIR / f".tmp-{src.name}"
        shutil.copyfile(src, tmp)
        os.replace(tmp, packing.SHIPPED_DIR / src.name)
    for old in packing.SHIPPED_DIR.glob("bed-*"):
        if not old.name.startswith(f"bed-{info['key']}."):
            old.unlink()
    print(f"shipped: {name} ({info['grains']} grains, {shipped.stat().st_size / 1e6:.1f} MB) in studies/beds/")
    return 0


if __name__ in ("__main__", "builtins"):
    validate.cli_main(main)
