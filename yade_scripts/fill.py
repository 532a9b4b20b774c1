"""The 2D bucket-filling run: preset -> scene -> drag loop -> records (their contract: docs/records.md).

Assumptions of the scene (sources in the preset, material file and modules):
  - 2D layer of discs, thickness t = mean diameter; forces scaled to the rig's 200 mm width.
  - bed rained under gravity into a steel box and settled (packing.SETTLE); cached on disk;
  - rigid bucket of facets (bucket.py) with the tooth engaged at the start, `engage_m` below the
    bed's mean surface (packing: column tops over the whole struck-off bed);
  - constant horizontal drag speed (optionally one step down to `slow_speed_m_s` from `slow_from_m` on:
    the rig's speed at depth after a faster approach), vertical motion prescribed (default) or free (motion.py);
  - the material file's contact stiffness, times the preset's `contact.kn_factor` if it has one (a
    numerical choice for a shorter run, not the corn's modulus);
  - fixed time step packing.stable_dt with the preset's safety factor; Cundall damping from the material file;
  - records sampled by displacement; PDR over `pdr_step_m` after every snapshot mark;
  - runtime guards (guards.py) stop a drag whose numerics fail, keeping the records to the stop.
"""
import copy
import json
import math
import os
import shutil
import time
import tomllib
from pathlib import Path

import numpy as np

from . import RIG_WIDTH_M, bucket as bucket_mod, engines, guards, materials, motion, packing, recorders, records, scene
from . import validate as v

ROOT = Path(__file__).resolve().parents[1]
GUARD_EVERY_M = 0.01
"""Drag between two rows of overlap.csv, each checked by the overlap guard (guards.overlap_row reads
every contact); the energy guard runs at every sample."""
PRESETS = ROOT / "studies" / "presets"
SECTIONS = {
    "material": None,
    "particles": {"d_mean_m", "d_spread"},
    "contact": {"kn_factor"},
    "bed": {"length_m", "depth_m", "overfill_m", "seed", "cut_from", "top_lift_m"},
    "bucket": set(bucket_mod.DEFAULTS),
    "motion": {"mode", "speed_m_s", "start_x_m", "engage_m", "dig_angle_deg", "max_depth_m",
               "effective_weight_N", "bucket_mass_kg", "path_file", "slow_from_m", "slow_speed_m_s"},
    "run": {"distance_m", "sample_m", "snapshot_every_m", "pdr_step_m", "checkpoint_every_m", "dt_safety",
            "body_order", "frame_every_m"},
}


BODY_ORDERS = ("stored", "space")
"""run.body_order: the grains' ids as the bed's file holds them (the rain's random order; every fill
before d98a831, 2026-12-18) or renumbered in space (scene.order_in_space), which runs faster."""


def order_bodies(O, cfg):
    """Renumber the scene's grains in space if the configuration's run.body_order says "space"."""
    if cfg["run"].get("body_order") == "space":
        scene.order_in_space(O, cfg["material"]["particles"]["d_mean_m"])


def preset_names():
    """Return the names of the presets in studies/presets."""
    return sorted(p.stem for p in PRESETS.glob("*.toml"))


def read_preset(name):
    """Return a preset's table; a preset with `base = "NAME"` is that preset with its own values on top."""
    v.choice("--preset", name, preset_names())
    cfg = tomllib.loads((PRESETS / f"{name}.toml").read_text())
    base = cfg.pop("base", None)
    if base is None:
        return cfg
    merged = read_preset(base)
    for key, val in cfg.items():
        if isinstance(val, dict):
            merged.setdefault(key, {}).update(val)
        else:
            merged[key] = val
    return merged


def load_config(preset="default", material=None, overrides=None):
    """Return the checked run configuration: a preset, a material file and command-line overrides."""
    cfg = read_preset(preset)
    cfg["preset"] = preset
    parent = cfg.get("bed", {}).get("cut_from")
    if parent is not None:
        # the bed of the preset `parent` (same material, depth, overfill and seed), cut to this length
        pbed = read_preset(v.choice("bed.cut_from", parent, preset_names()))
        if any(pbed["bed"].get(k) != cfg["bed"].get(k) for k in ("depth_m", "overfill_m", "top_lift_m")) \
                or "cut_from" in pbed["bed"] \
                or any(pbed.get(k) != cfg.get(k) for k in ("particles", "contact")):
            raise v.InputError(f"bed.cut_from: preset {parent}'s bed is not this one's made longer "
                               "(only the length may differ)")
        cfg["bed"]["cut_from"] = {"preset": parent, "length_m": pbed["bed"]["length_m"]}
    for section, values in (overrides or {}).items():
        cfg.setdefault(section, {}).update({k: val for k, val in values.items() if val is not None})
    mat_path = Path(material or cfg["material"])
    mat = materials.load(mat_path if mat_path.is_absolute() or mat_path.exists() else ROOT / mat_path)
    for k, val in cfg.get("particles", {}).items():
        mat["particles"][k] = val
    contact = cfg.pop("contact", {})
    v.known_keys("contact", contact, SECTIONS["contact"])
    if contact.get("kn_factor", 1.0) != 1.0:
        # the material's variant, as the speed-accuracy chart's fills have it (studies/variants.kn_variant):
        # the same scene is the same fill in the store, whichever way it was asked for
        mat = materials.kn_scaled(mat, v.number("contact.kn_factor", contact["kn_factor"], lo=1e-4, hi=4.0))
    cfg["material"] = materials.check(mat, mat.get("name", "material"))
    return check_config(cfg)


def check_config(cfg):
    """Return cfg after checking every field's type and range (raises InputError)."""
    v.known_keys("preset", {k: 1 for k in cfg if k != "preset"}, SECTIONS)
    for s in ("bed", "motion", "run"):
        v.known_keys(s, cfg.get(s, {}), SECTIONS[s])
    bed, mo, run = cfg["bed"], cfg["motion"], cfg["run"]
    cfg["bucket"] = bucket_mod.check(cfg.get("bucket"))
    d = cfg["material"]["particles"]["d_mean_m"]
    v.number("bed.length_m", bed["length_m"], lo=20 * d, hi=20.0)
    v.number("bed.depth_m", bed["depth_m"], lo=8 * d, hi=5.0)
    v.number("bed.overfill_m", bed["overfill_m"], lo=d, hi=bed["depth_m"])
    v.number("--seed", bed["seed"], lo=0, hi=2**31 - 1, integer=True)
    if "top_lift_m" in bed:
        v.number("bed.top_lift_m", bed["top_lift_m"], lo=8 * d, hi=bed["depth_m"] - 2 * d)
    if "cut_from" in bed:
        v.number("bed.length_m", bed["length_m"], lo=20 * d, hi=bed["cut_from"]["length_m"], hi_open=True)
    v.choice("motion.mode", mo["mode"], ("path", "free"))
    v.number("--speed", mo["speed_m_s"] * 1e3, lo=0, lo_open=True, hi=2000)
    length = bucket_mod.length(cfg["bucket"])
    v.number("motion.start_x_m", mo["start_x_m"], lo=length + 2 * d, hi=bed["length_m"])
    v.number("motion.engage_m", mo["engage_m"], lo=0, hi=0.5 * bed["depth_m"])
    v.number("motion.dig_angle_deg", mo["dig_angle_deg"], lo=-30, hi=45)
    v.number("motion.max_depth_m", mo["max_depth_m"], lo=0, hi=0.7 * bed["depth_m"])
    tip, lip, heel, top = bucket_mod.profile(cfg["bucket"])
    clearance = math.degrees(math.atan2(heel[1] - tip[1], tip[0] - heel[0]))
    if mo["mode"] == "path" and not mo.get("path_file"):
        # the heel must stay above the cut the tooth leaves, or the floor ploughs virgin material
        v.number("motion.dig_angle_deg", mo["dig_angle_deg"], lo=-30, hi=clearance, hi_open=True)
    v.number("motion.effective_weight_N", mo["effective_weight_N"], lo=0)
    v.number("motion.bucket_mass_kg", mo["bucket_mass_kg"], lo=0, lo_open=True)
    room = bed["length_m"] - mo["start_x_m"] - 10 * d
    v.number("--distance", run["distance_m"] * 1e3, lo=0, lo_open=True, hi=room * 1e3)
    v.number("run.sample_m", run["sample_m"], lo=1e-4, hi=0.05)
    if ("slow_from_m" in mo) != ("slow_speed_m_s" in mo):
        raise v.InputError("motion.slow_from_m and motion.slow_speed_m_s: give both or neither")
    if "slow_from_m" in mo:
        v.number("motion.slow_from_m", mo["slow_from_m"], lo=run["sample_m"], hi=run["distance_m"], hi_open=True)
        v.number("motion.slow_speed_m_s", mo["slow_speed_m_s"] * 1e3, lo=0, lo_open=True, hi=2000)
    v.number("--dt-safety", run["dt_safety"], lo=0.05, hi=3.0)
    v.number("run.snapshot_every_m", run["snapshot_every_m"], lo=run["sample_m"])
    v.number("--pdr-step", run["pdr_step_m"] * 1e3, lo=run["sample_m"] * 1e3, hi=50.0)  # in mm, as the option
    v.number("run.checkpoint_every_m", run["checkpoint_every_m"], lo=run["sample_m"])
    if v.choice("run.body_order", run.get("body_order", "stored"), BODY_ORDERS) == "stored":
        run.pop("body_order", None)  # "stored" is spelt by its absence: the fills stored before the option
        # existed keep their keys (studies/batch.parameters_key)
    if run.get("frame_every_m") in (None, 0):
        run.pop("frame_every_m", None)  # no frames (the default) is spelt by its absence, as body_order
    else:  # frame_<d>mm.csv names a frame by whole mm
        every = v.number("run.frame_every_m", run["frame_every_m"], lo=max(run["sample_m"], 1e-3), hi=run["distance_m"])
        if abs(every / run["sample_m"] - round(every / run["sample_m"])) > 1e-6:
            raise v.InputError(f"run.frame_every_m: {every!r} is not a whole number of samples "
                               f"(run.sample_m {run['sample_m']:g})")
    if mo.get("path_file"):
        motion.read_path(mo["path_file"])
    return cfg


def speed_at(motion_cfg, d):
    """Return the drag speed (m/s) over the sample that starts at horizontal displacement d (m)."""
    if d >= motion_cfg.get("slow_from_m", math.inf) - 1e-9:
        return motion_cfg["slow_speed_m_s"]
    return motion_cfg["speed_m_s"]


SPEED_STEP_KEYS = ("slow_from_m", "slow_speed_m_s")


def check_start_from(src, out, cfg):
    """Return (checkpoint.json, meta.json) of the fill in `src` (a fill folder or a kept-<D>mm/ one)
    if a fill of cfg in `out` may start from its checkpoint (start_from), else raise InputError naming why."""
    src, out = Path(src), Path(out)
    if not (src / "checkpoint.json").is_file():
        raise v.InputError(f"--start-from: {str(src)!r} holds no checkpoint (a complete fill keeps only its "
                           f"--keep-at ones, in kept-<MM>mm/)")
    a, b = out.resolve(), src.resolve()
    if a == b or b in a.parents or a in b.parents:
        raise v.InputError(f"--out: {str(out)!r} is --start-from's folder, inside it or holds it")
    st = json.loads((src / "checkpoint.json").read_text())
    meta = json.loads((src / "meta.json").read_text())

    def shared(parameters):
        p = records.fill_physics(parameters)
        for key in SPEED_STEP_KEYS:
            p["motion"].pop(key, None)
        return p
    differs = records.first_difference(shared(meta["parameters"]), shared(cfg))
    if differs:
        raise v.InputError(f"--start-from: {str(src)!r} is another fill: its {differs} differs (only the speed "
                           f"step may)")
    ds = cfg["run"]["sample_m"]
    if any(speed_at(meta["parameters"]["motion"], k * ds) != speed_at(cfg["motion"], k * ds) for k in range(st["k"])):
        raise v.InputError(f"--start-from: the drag speeds differ before {str(src)!r}'s checkpoint at "
                           f"{st['k'] * ds * 1e3:.0f} mm (motion.slow_from_m must be at or after it)")
    return st, meta


def start_from(src, out, cfg, force=False):
    """Make `out` a fill of cfg that resumes from the checkpoint in `src`, when check_start_from
    allows it; resuming it then gives, bitwise, the fill cfg runs from its start without paying
    again for the drag both share. meta.json is cfg's with `started_from` (src relative to out,
    the checkpoint's displacement in mm, src's git revision). Built aside, then put in place: an
    existing non-empty `out` only with `force`, and it stays as it was if anything fails."""
    src, out = Path(src), Path(out)
    st, meta = check_start_from(src, out, cfg)
    if out.exists() and (not out.is_dir() or (any(out.iterdir()) and not force)):
        raise v.InputError(f"--out: {str(out)!r} exists and is not an empty folder (use --force to overwrite)")
    meta.pop("stopped", None)
    meta.update(parameters=json.loads(json.dumps(cfg, default=str)), complete=False, **records.provenance(),
                started_from=dict(run=os.path.relpath(src, out), at_mm=st["k"] * cfg["run"]["sample_m"] * 1e3,
                                  git_revision=meta.get("git_revision")))
    try:
        place_state(src, out, st, meta)
        if json.loads((src / "checkpoint.json").read_text()) == st:
            return out
    except OSError:
        pass  # the source checkpointed again, or ended, while it was copied
    raise v.InputError(f"--start-from: the fill in {str(src)!r} changed while it was copied: try again")


def place_state(src, dst, checkpoint, meta):
    """Put in folder `dst`, replacing it whole, the state of the fill in `src` at `checkpoint` (its
    checkpoint.json, a dict): force.csv and overlap.csv from the checkpoint's rows, the snapshots,
    frames and PDR files written by then, the checkpoint's scene, `meta` as meta.json and
    checkpoint.json. Built in a sibling folder and renamed, so dst is never half made."""
    run = meta["parameters"]["run"]
    ds, k = run["sample_m"], checkpoint["k"]
    pending = {int(i) for i in checkpoint["pdr_start"]}
    names = [f"snap_{m}mm.csv" for m in checkpoint["marks"]]
    names += [f"pdr_{m}mm.csv" for m in checkpoint["marks"] if m > 0 and round(m / 1e3 / ds) not in pending]
    frame = run.get("frame_every_m")
    if frame:
        n = int(round(frame / ds))
        names += [f"frame_{int(round(i * ds * 1e3))}mm.csv" for i in range(0, k + 1, n)]
    tmp = dst.parent / f".tmp-{dst.name}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    try:
        records.write_csv(tmp / "force.csv", recorders.FORCE_COLUMNS, checkpoint["rows"])
        records.write_csv(tmp / "overlap.csv", guards.OVERLAP_COLUMNS, checkpoint.get("overlap_rows", []))
        for name in [*names, checkpoint["state"]]:
            shutil.copyfile(src / name, tmp / name)
        records.write_json(tmp / "meta.json", meta)
        records.write_json(tmp / "checkpoint.json", checkpoint)
        if dst.exists():
            shutil.rmtree(dst)
        os.replace(tmp, dst)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def checkpoint_samples(run):
    """Return how many samples a fill of run settings `run` drags between checkpoints."""
    return int(round(run["checkpoint_every_m"] / run["sample_m"]))


def check_keep_at(cfg, keep_at_mm):
    """Return the displacements (mm) whose checkpoints a fill of cfg is to keep (--keep-at), each
    one of its checkpoints' within the drag."""
    run = cfg["run"]
    every = checkpoint_samples(run) * run["sample_m"] * 1e3
    end = run["distance_m"] * 1e3
    for mm in keep_at_mm:
        if not (0 < mm < end and abs(mm / every - round(mm / every)) < 1e-6):
            raise v.InputError(f"--keep-at: {mm:g} mm is not a checkpoint of this fill (a multiple of "
                               f"{every:g} mm below {end:g} mm)")
    return tuple(round(mm) for mm in keep_at_mm)


class FillRun:
    """One fill: build or resume the scene, drag the bucket, write records to `out`."""

    def __init__(self, cfg, out, log=print, keep_at_mm=()):
        self.cfg, self.out, self.log = cfg, Path(out), log
        self.keep_at_mm = set(keep_at_mm)  # checkpoints also kept in kept-<D>mm/, a start for another fill
        self.mat = cfg["material"]
        self.t = materials.thickness(self.mat)
        self.rows, self.marks, self.pdr_start, self.overlap_rows = [], [], {}, []
        self.wall_before = 0.0
        self.k = 0  # number of samples done

    # -- building ----------------------------------------------------------------------------
    def build(self):
        """Make the bed (cached), place the bucket with the tooth engaged, install the engines."""
        from yade import O
        bed, mo = self.cfg["bed"], self.cfg["motion"]
        self.bed = packing.bed_of(O, self.mat, bed, log=self.log)
        x0 = mo["start_x_m"]
        # the levelled bed's mean surface (column tops over the whole bed): a local measure near
        # the start scatters by 1-2 mm, and 1 mm of cut depth is about 2.4 % of the draft
        surf = self.bed["surface_m"]
        self.start = (x0, surf - mo["engage_m"])
        bk = bucket_mod.Bucket.build(O, self.cfg["bucket"], self.bed["steel_mat"], self.start, self.t)
        removed = self._clear_bucket(O, bk)
        order_bodies(O, self.cfg)
        self.log(f"bucket: tooth at x {x0 * 1e3:.0f} mm, {mo['engage_m'] * 1e3:.0f} mm below the surface "
                 f"({surf * 1e3:.1f} mm); {removed} overlapping grains removed")
        O.engines = engines.standard(self.mat, self.bed["grain_mat"], self.bed["steel_mat"])
        O.dt = packing.stable_dt(self.mat, self.cfg["run"]["dt_safety"])
        self.facets = bk.ids
        self.grain_ids = [b.id for b in packing.grains(O)]

    def _clear_bucket(self, O, bk):
        """Erase grains overlapping the bucket's facets or inside its polygon; return how many."""
        pts, poly = bk.points(), bk.polygon()
        doomed = []
        for b in packing.grains(O):
            c = np.array(b.state.pos)[:2]
            near = min(bucket_mod.segment_distance(c, a, e)[0][0] for a, e in zip(pts[:-1], pts[1:]))
            if near < b.shape.radius or bucket_mod.inside(poly, c)[0]:
                doomed.append(b.id)
        for i in doomed:
            O.bodies.erase(i)
        return len(doomed)

    def _bucket(self):
        """Return the Bucket of the scene's facets at the tracked pose."""
        bk = bucket_mod.Bucket(self.cfg["bucket"], self.facets, self.pose[:2], self.pose[2])
        bk.start_x = self.start[0]
        return bk

    # -- checkpoints -------------------------------------------------------------------------
    def checkpoint(self, O, wall):
        """Save the scene and the recorder state atomically; checkpoint.json (written last) names them."""
        name = f"checkpoint-{self.k:06d}.yade.gz"
        tmp = self.out / (".tmp-" + name)
        O.save(str(tmp))
        os.replace(tmp, self.out / name)
        self._write_rows()
        state = dict(k=self.k, state=name, pose=list(self.pose), vy=getattr(self.motion, "vy", 0.0),
                     marks=self.marks, rows=self.rows, overlap_rows=self.overlap_rows, wall_s=wall,
                     pdr_start=self.pdr_start, start=list(self.start),
                     facets=self.facets, grain_ids=self.grain_ids, bed=self.bed, dt=O.dt)
        self._keep(state)  # before checkpoint.json: a kill in between keeps, on resume, what is to be kept
        records.write_json(self.out / "checkpoint.json", state)
        for p in self.out.glob("checkpoint-*.yade.gz"):
            if p.name != name:
                p.unlink()
        scene.load(O, self.out / name)  # continue from the saved state, so a resumed run is bitwise the same

    def _keep(self, state):
        """Put this checkpoint's state in kept-<D>mm/ if D is one of keep_at_mm (and it is not there)."""
        at_mm = round(self.k * self.cfg["run"]["sample_m"] * 1e3)
        kept = self.out / f"kept-{at_mm}mm"
        if at_mm in self.keep_at_mm and not (kept / "checkpoint.json").exists():
            place_state(self.out, kept, state, json.loads((self.out / "meta.json").read_text()))

    def resume(self):
        """Restore the scene and the recorder state from the last checkpoint."""
        from yade import O
        st = json.loads((self.out / "checkpoint.json").read_text())
        scene.load(O, self.out / st["state"])
        self.k, self.pose, self.marks, self.rows = st["k"], tuple(st["pose"]), st["marks"], st["rows"]
        self.overlap_rows = st.get("overlap_rows", [])  # absent from checkpoints made before overlap.csv
        self.pdr_start = {int(k): val for k, val in st["pdr_start"].items()}
        self.start, self.facets, self.grain_ids, self.bed = tuple(st["start"]), st["facets"], st["grain_ids"], st["bed"]
        self.wall_before = st["wall_s"]
        self.resumed_vy = st["vy"]
        self.log(f"resumed at {self.k * self.cfg['run']['sample_m'] * 1e3:.0f} mm from {st['state']}")
        self._keep(st)  # a checkpoint to keep that was made before --keep-at named it

    # -- the drag ----------------------------------------------------------------------------
    def run(self, resume=False):
        """Drag the bucket over the distance (plus the last PDR step); write records; return meta."""
        from yade import O
        run, mo = self.cfg["run"], self.cfg["motion"]
        t_wall = time.time()
        if resume:
            self.resume()
        else:
            for old in self.out.glob("kept-*mm"):  # a former run's, in a folder run again with --force
                shutil.rmtree(old)
            self.build()
            self.pose = (self.start[0], self.start[1], 0.0)
            self.meta = self._meta(complete=False)
            records.write_json(self.out / "meta.json", self.meta)
        if mo["mode"] == "path":
            self.motion = motion.PrescribedPath(self.start, mo["engage_m"], mo["dig_angle_deg"], mo["max_depth_m"],
                                                mo.get("path_file"))
        else:
            self.motion = motion.FreeVertical(mo["effective_weight_N"], mo["bucket_mass_kg"], self.t)
            self.motion.vy = getattr(self, "resumed_vy", 0.0)
        ds = run["sample_m"]
        n_total = int(round((run["distance_m"] + run["pdr_step_m"]) / ds))
        steps = [max(1, int(round(ds / (speed_at(mo, k * ds) * O.dt)))) for k in range(n_total)]
        self.drag_steps = sum(steps)
        every_snap, every_ckpt = int(round(run["snapshot_every_m"] / ds)), checkpoint_samples(run)
        pdr_n = int(round(run["pdr_step_m"] / ds))
        every_guard = max(1, int(round(GUARD_EVERY_M / ds)))
        ke_limit = 1e3 * len(self.grain_ids) * packing.disc_mass(self.mat, packing.radius_range(self.mat)[1]) * \
            (max(mo["speed_m_s"], mo.get("slow_speed_m_s", 0.0)) ** 2 + 9.81 * self.mat["particles"]["d_mean_m"])
        bk = self._bucket()
        if isinstance(self.motion, motion.FreeVertical) and not resume:
            self.motion.attach(O, bk)
        elif isinstance(self.motion, motion.FreeVertical):
            self._reattach(O, bk)
        last_print, t_loop, k0 = 0.0, time.time(), self.k
        if not resume:
            self._marks(O, bk, 0, every_snap, pdr_n)
        while self.k < n_total:
            wall = self.wall_before + time.time() - t_wall
            self.motion.step(bk, O, (self.k + 1) * ds, steps[self.k] * O.dt)
            engines.advance(O, steps[self.k])
            self.motion.arrive(bk, (self.k + 1) * ds)
            self.k += 1
            self.pose = (bk.tip[0], bk.tip[1], bk.rot)
            self.rows.append(recorders.force_row(O, bk, self.grain_ids, self.k * ds, self.t,
                                                 self.bed["bulk_density_kg_m3"], wall))
            bad = guards.stable(O, self.grain_ids, ke_limit, -0.1)
            if not bad and self.k % every_guard == 0:
                self.overlap_rows.append(guards.overlap_row(O, self.k * ds * 1e3, bk.tip))
                bad = guards.overlap(self.overlap_rows[-1])
            if bad:
                self.stop(bad)
            self._marks(O, bk, self.k, every_snap, pdr_n)
            if time.time() - last_print > 10 or self.k == n_total:
                last_print = time.time()
                frac = self.k / n_total
                eta = (time.time() - t_loop) * sum(steps[self.k:]) / max(sum(steps[k0:self.k]), 1)
                self.log(f"fill: {100 * frac:5.1f} % ({self.k * ds * 1e3:.0f}/{n_total * ds * 1e3:.0f} mm) "
                         f"draft {self.rows[-1][2]:7.1f} N  fill {self.rows[-1][8]:.2f} kg  ETA {eta:.0f} s")
            # by displacement only: a checkpoint reloads the scene (see checkpoint), so a wall-clock
            # trigger would make the trajectory depend on the machine's load
            if self.k % every_ckpt == 0:
                self.checkpoint(O, self.wall_before + time.time() - t_wall)
                if isinstance(self.motion, motion.FreeVertical):
                    self._reattach(O, bk)
        wall = self.wall_before + time.time() - t_wall
        self._write_rows()
        s, sn, st = bk.surface_stresses(O, 0.02, self.t)
        d_end = int(round(run["distance_m"] * 1e3))
        records.write_csv(self.out / f"stress_{d_end}mm.csv", ["s_mm", "normal_stress_Pa", "shear_stress_Pa"],
                          np.column_stack([s * 1e3, sn, st]).tolist())
        meta = json.loads((self.out / "meta.json").read_text())
        meta.pop("stopped", None)  # a stopped run resumed with --resume and finished
        meta.update(steps=O.iter, wall_s=wall, sim_time_s=O.time, snapshots=self.marks,
                    summary=self.summary(), complete=True)
        records.write_json(self.out / "meta.json", meta)
        for p in list(self.out.glob("checkpoint*")):
            p.unlink()
        return meta

    def _write_rows(self):
        """Write the force and overlap records as far as the drag has come."""
        records.write_csv(self.out / "force.csv", recorders.FORCE_COLUMNS, self.rows)
        records.write_csv(self.out / "overlap.csv", guards.OVERLAP_COLUMNS, self.overlap_rows)

    def stop(self, reason):
        """Stop a drag that a guard failed: write the force record up to this sample and meta.json
        with `stopped` (complete stays false; the last checkpoint stays), then raise the reason."""
        d_mm = self.k * self.cfg["run"]["sample_m"] * 1e3
        self._write_rows()
        meta = json.loads((self.out / "meta.json").read_text())
        meta.update(complete=False, stopped=dict(at_mm=d_mm, reason=reason))
        records.write_json(self.out / "meta.json", meta)
        ckpt = self.out / "checkpoint.json"
        kept = f"the checkpoint at {json.loads(ckpt.read_text())['k'] * self.cfg['run']['sample_m'] * 1e3:.0f} mm" \
            if ckpt.exists() else "no checkpoint"
        raise RuntimeError(f"stopped at {d_mm:.0f} mm: {reason} (force.csv to {d_mm:.0f} mm and {kept} kept)")

    def _reattach(self, O, bk):
        """After a load, point the free-vertical PyRunner at this process's integrator."""
        import builtins
        self.motion.bucket = bk
        builtins._fill_free_vertical = self.motion._step

    def _marks(self, O, bk, k, every_snap, pdr_n):
        """Write snapshots at every mark and the PDR file pdr_n samples after it; and, if
        run.frame_every_m is given, a frame (the snapshot's columns) at every frame mark."""
        ds = self.cfg["run"]["sample_m"]
        d_mm = int(round(k * ds * 1e3))
        frame_m = self.cfg["run"].get("frame_every_m")
        if frame_m and k % int(round(frame_m / ds)) == 0:
            records.write_csv(self.out / f"frame_{d_mm}mm.csv", recorders.SNAP_COLUMNS,
                              recorders.snapshot_rows(O, self.grain_ids))
        if k % every_snap == 0:
            records.write_csv(self.out / f"snap_{d_mm}mm.csv", recorders.SNAP_COLUMNS,
                              recorders.snapshot_rows(O, self.grain_ids))
            self.marks.append(d_mm)
            if k > 0:
                self.pdr_start[k] = {"pos": recorders.grain_arrays(O, self.grain_ids)[0].tolist(),
                                     "tip": bk.tip.tolist()}
        if k - pdr_n in self.pdr_start:
            start = self.pdr_start.pop(k - pdr_n)
            moved = float(np.linalg.norm(bk.tip - np.array(start["tip"])))
            mark = int(round((k - pdr_n) * ds * 1e3))
            records.write_csv(self.out / f"pdr_{mark}mm.csv", recorders.PDR_COLUMNS,
                              recorders.pdr_rows(start["pos"], O, self.grain_ids, moved))

    def summary(self):
        """Return the mean draft force (N, rig scale) over the last quarter of the drag, and the final fill."""
        d = np.array([r[0] for r in self.rows])
        f = np.array([r[2] for r in self.rows])
        dist = self.cfg["run"]["distance_m"] * 1e3
        win = (d >= 0.75 * dist) & (d <= dist)
        end = np.argmin(abs(d - dist))
        return dict(mean_draft_N=float(f[win].mean()), window_mm=[0.75 * dist, dist],
                    fill_mass_kg=float(self.rows[end][8]), particles=len(self.grain_ids))

    def _meta(self, complete):
        from yade import O
        cfg = copy.deepcopy(self.cfg)
        return dict(kind="fill", parameters=cfg, seed=cfg["bed"]["seed"], **records.provenance(),
                    particles=len(self.grain_ids), thickness_m=self.t,
                    rig_width_m=RIG_WIDTH_M, force_scale=RIG_WIDTH_M / self.t, dt_s=O.dt, bed=self.bed,
                    start_tip_m=list(self.start), steps=0, wall_s=0.0, complete=complete)
