"""2D bucket filling in corn: `yade -n -x studies/fill.py [options]` or `/usr/bin/python3 studies/fill.py`.

Runs the preset (default: studies/presets/default.toml) and writes the records contract
(meta.json, force.csv, snap_/pdr_ CSVs, stress CSV, PNGs) to --out; with --frames a frame_ CSV
every so many mm (for postproc/animate.py), with --vtk the ParaView files (postproc/vtk.py).
"""
import json
import os
import sys

SCRIPT = os.path.abspath(__file__ if __file__.endswith(".py") else sys.argv[0])  # yade -x: __file__ is the launcher
ROOT = os.path.dirname(os.path.dirname(SCRIPT))
sys.path.insert(0, ROOT)
from yade_scripts import runtime, validate  # noqa: E402

runtime.start_run()  # first thing: close the yade launcher's servers, bound stderr


def parse(argv):
    from yade_scripts.fill import BODY_ORDERS, preset_names
    ap = validate.ArgumentParser(prog="studies/fill.py", description="2D DEM bucket filling in corn (YADE).")
    ap.add_argument("--material", help="material TOML (default: the preset's)")
    ap.add_argument("--distance", type=float, metavar="MM", help="drag distance in mm (default 800)")
    ap.add_argument("--speed", type=float, metavar="MM_S", help="drag speed in mm/s (default: preset)")
    ap.add_argument("--seed", type=int, help="bed seed (default: preset)")
    ap.add_argument("--preset", default="default", help=f"one of: {', '.join(preset_names())}")
    ap.add_argument("--dt-safety", type=float, metavar="X", help="time step / sqrt(m_min / k) (default: preset)")
    ap.add_argument("--body-order", choices=BODY_ORDERS, help="grain ids as the bed holds them or renumbered in "
                                                              "space (default: preset)")
    ap.add_argument("--mode", choices=("path", "free"), help="vertical motion: prescribed path or free")
    ap.add_argument("--path", metavar="CSV", help="path file (disp_mm, dx_mm, dy_mm, rot_deg)")
    ap.add_argument("--out", help="output folder (default runs/fill-<preset>)")
    ap.add_argument("--force", action="store_true", help="overwrite an existing output folder")
    ap.add_argument("--resume", action="store_true", help="continue from the last checkpoint in --out")
    ap.add_argument("--keep-at", type=float, nargs="+", metavar="MM", default=[],
                    help="also keep the checkpoints at these displacements, in <out>/kept-<MM>mm/, after the fill "
                         "ends (a --start-from for another fill)")
    ap.add_argument("--start-from", metavar="RUN_DIR", help="start from the last checkpoint of the fill in RUN_DIR, "
                                                            "the same fill up to there but for a later speed step")
    ap.add_argument("--no-figures", action="store_true", help="skip the PNGs")
    ap.add_argument("--pdr-step", type=float, metavar="MM", help="PDR over the next MM mm of drag after each snapshot "
                                                                 "mark, the last one after the drag (default: preset)")
    ap.add_argument("--frames", type=float, metavar="MM", help="write frame_<d>mm.csv (the grains, as a snapshot) "
                                                               "every MM mm for an animation: run.frame_every_m "
                                                               "(default: the preset's, none; 0: none)")
    ap.add_argument("--vtk", action="store_true", help="write the ParaView files (vtk/fill.pvd) of the records")
    return ap.parse_args(argv)


def main(argv=None):
    args = parse(sys.argv[1:] if argv is None else argv)
    from yade_scripts import fill, records
    from yade_scripts.validate import InputError
    over = {"bed": {"seed": args.seed}, "run": {}, "motion": {"mode": args.mode, "path_file": args.path}}
    if args.distance is not None:
        over["run"]["distance_m"] = args.distance / 1e3  # range checked in fill.check_config
    if args.speed is not None:
        over["motion"]["speed_m_s"] = args.speed / 1e3
    over["run"].update(dt_safety=args.dt_safety, body_order=args.body_order)
    if args.frames is not None:
        over["run"]["frame_every_m"] = args.frames / 1e3  # range checked in fill.check_config
    if args.pdr_step is not None:
        over["run"]["pdr_step_m"] = args.pdr_step / 1e3  # range checked in fill.check_config
    cfg = fill.load_config(args.preset, args.material, over)
    keep_at = fill.check_keep_at(cfg, args.keep_at)
    out = args.out or os.path.join("runs", f"fill-{args.preset}")
    if args.start_from and args.resume:
        raise InputError("--start-from: give it or --resume, not both")
    if args.start_from:  # --out is replaced only once the fork is whole
        out = fill.start_from(args.start_from, out, cfg, args.force)
        args.resume = True
    else:
        out = records.prepare_out_dir(out, args.force, args.resume)
    if args.resume:
        saved = json.loads((out / "meta.json").read_text())["parameters"]
        differs = records.first_difference(records.fill_physics(saved), records.fill_physics(cfg))
        if differs:
            raise InputError(f"--resume: the run in {str(out)!r} has another {differs}")
    meta = fill.FillRun(cfg, out, keep_at_mm=keep_at).run(resume=args.resume)
    if not args.no_figures:
        from postproc.fill_plots import write_figures
        write_figures(out)
    if args.vtk:
        from postproc.vtk import write_vtk
        write_vtk(out)
    s = meta["summary"]
    print(f"done: {s['particles']} particles, {meta['steps']} steps, {meta['wall_s']:.0f} s wall; mean draft "
          f"{s['mean_draft_N']:.1f} N over {s['window_mm'][0]:.0f}-{s['window_mm'][1]:.0f} mm; "
          f"fill {s['fill_mass_kg']:.2f} kg; records in {out}")
    return 0


if __name__ in ("__main__", "builtins"):
    validate.cli_main(main)
