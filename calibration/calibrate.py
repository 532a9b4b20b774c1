"""Calibrate both DEM materials against the corn's measured properties (reference study).

  /usr/bin/python3 calibration/calibrate.py [--family no-rolling|rolling|both] [--jobs 2] [--verify]
                                           [--shear-test cell|box] [--bed-preset default]

Targets: peak friction angle 26 deg (Mohr-Coulomb fit of the direct shear peaks through the
origin, as the corn is cohesionless; the free fit's angle and intercept are reported), constrained
modulus 3.07 MPa (E 2.76 MPa, nu 0.2), bulk density 778 kg/m3, and for the rolling family
the dilatancy angle 2 deg. Each trial (a friction, and a rolling coefficient) is one material:
  - density from the bed a fill rains (calibration/bed.py: the --bed-preset's bed and seed) and
    stiffness from the oedometer (3 seeds): rho_p scaled by 778 / the bed's bulk density and kn
    by M_t / M (the deposits are fixed, so both are nearly proportional), re-run until within
    1 % and 3 % (at most 4 rounds of runs); the oedometer sample's own density is reported;
  - the shear tests (1, 2, 4 kPa, 2 seeds each) on that material: by default the periodic
    simple shear cell without walls (calibration/simple_shear.py), or with --shear-test box the
    400 mm split box, which reads 6-7 deg above the cell for these discs and whose angle falls with its size.
The trials are chosen by scipy: no rolling, particle friction by root_scalar (brentq on
[0.1, 1.0], after a first trial at the upper bound: if that is too weak, it is the answer) until
|phi - 26| < 0.5 deg; rolling, friction and rolling coefficient by
least_squares on ((phi - 26) / 0.5 deg, (psi - 2) / 2 deg), bounded; at most 8 and 11 trials.
The trial closest to the targets is written with its own measured values as
[calibration.achieved]: nothing is rescaled after the shear tests.
Every simulation is a run of calibration/bed.py, oedometer.py or the shear test's script (two concurrent
single-thread processes by default, shared by both families, which calibrate side by side: the
rolling family's runs take a free slot first and the no-rolling runs fill the slots it leaves
idle, as between its rounds of three oedometer runs) in runs/<family>/<parameter hash>/...; a
run whose meta.json is complete is never redone, so the driver resumes after a kill.
If a family cannot reach a target, the driver says so and writes the closest material.
"""
import concurrent.futures as cf
import contextlib
import datetime
import hashlib
import json
import math
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

HERE = Path(__file__ if __file__.endswith(".py") else sys.argv[0]).resolve().parent
sys.path.insert(0, str(HERE.parent))
from yade_scripts import fill, materials, records, validate  # noqa: E402
from yade_scripts.apparatus import (cell_features, mohr_coulomb, read_cell_curve, read_shear_curve,  # noqa: E402
                                    shear_features)  # (no YADE)

PY = "/usr/bin/python3"
TARGETS = {"phi_deg": 26.0, "E_Pa": 2.76e6, "nu": 0.2, "psi_deg": 2.0, "bulk_density_kg_m3": 778.0}
TARGETS["M_Pa"] = TARGETS["E_Pa"] * (1 - TARGETS["nu"]) / ((1 + TARGETS["nu"]) * (1 - 2 * TARGETS["nu"]))
SOURCE = ("Coetzee, Basson & Vermeer 2007, J. Terramechanics 44:177-186, corn: phi 26 deg, psi 2 deg, "
          "E 2.76 MPa, nu 0.2, bulk density 778 kg/m3 (shared/reference/reference-study.md)")
NORMAL_STRESSES_PA = [1000.0, 2000.0, 4000.0]
"""Vertical stress 7.63 kN/m3 x depth for 0.13-0.52 m: the tooth works at <= 0.1 m under a heap of a few 0.1 m."""
FRICTION_BOUNDS = (0.1, 1.0)
"""Particle friction searched in [0.1, 1.0]; a value at the upper bound is reported as such."""
ETA_BOUNDS = (0.005, 0.5)
MAX_TRIALS = {"no-rolling": 8, "rolling": 11}
"""Trials per family (each: 1-4 x 3 oedometer runs and 6 shear tests, 3-5 minutes on 2 cores)."""
TOL = {"M_rel": 0.03, "rho_rel": 0.01, "phi_deg": 0.5, "psi_deg": 2.0}
"""M within 3 %: the modulus of one 206-grain cell changes by several % with the deposit's fabric.
psi within 2 deg (the target's band, docs/calibration.md), not 1: the 2-seed dilatancy scatters
by about +-1.5 deg between neighbouring trials (the calibration of 47e7a26, 2026-12-14, friction
0.27: eta_roll 0.20 / 0.217 / 0.26 / 0.28 gave 3.7 / 3.0 / 1.4 / 4.3 deg), so least squares on a
1 deg scale chased noise for 7 trials."""


SHEAR_TESTS = {
    "box": dict(script="direct_shear.py", prefix="shear", quick=["--max-shift", "20", "--box-length", "150",
                                                                "--box-height", "80"],
                read=read_shear_curve, features=lambda curves, meta: shear_features(curves, meta["max_shift_mm"]),
                name="direct shear, 400 x 200 mm split box"),
    "cell": dict(script="simple_shear.py", prefix="cell", quick=["--cell", "12", "--max-strain", "0.3"],
                 read=read_cell_curve, features=lambda curves, meta: cell_features(curves, meta["max_strain"]),
                 name="simple shear, 30-diameter periodic cell (no walls)")}
"""--shear-test: the split box (the lab's test, but it reads 6-7 deg above the cell for discs:
docs/calibration.md, "Box against cell") or the periodic simple shear cell (no walls)."""

CODE_HASH = hashlib.sha256(b"".join(
    p.read_bytes() for p in [HERE / f"{m}.py" for m in ("bed", "direct_shear", "simple_shear", "oedometer", "common")]
    + [HERE.parent / "yade_scripts" / f"{m}.py" for m in ("apparatus", "engines", "fill", "materials", "packing")]
)).hexdigest()
"""The code a calibration run depends on: a run made by other code is never reused."""
SHEAR_SEEDS = 2
"""Each normal stress is sheared with 2 seeds and the peak is read off their mean curve (the
mean of each curve's maximum is biased high); the fit pools 3 stresses x 2 seeds. Single 400 mm
boxes scatter in peak angle by 16.3-17.6 deg at friction 0.065 (4 seeds, 2 kPa) and by
24.3-30.5 deg at friction 1.0 (3 stresses x 2 seeds); two realisations of the pooled fit at
friction 1.0 gave 25.7 and 24.0 deg: the fitted angle is good to about +-1 deg."""
OEDOMETER_SEEDS = 3
"""The modulus of one 206-grain cell scatters by up to 15 % with the deposit (a density change
of 2 % moved M from 3.10 to 2.62 MPa): M (and the sample's bulk density, reported) are means over 3 seeds."""


class Converged(Exception):
    """Raised inside an objective when the residual is within tolerance (stops scipy early)."""


class BudgetSpent(Exception):
    """Raised when a family has used its trials (scipy's least_squares does not count the
    evaluations of its finite-difference Jacobian against max_nfev)."""


class Slots:
    """At most n simulations at once across the families; a waiting run of a lower priority
    number goes first. Which run takes a slot never changes a result, only when it is ready."""

    def __init__(self, n):
        self.free, self.waiting, self.cv = n, [], threading.Condition()

    @contextlib.contextmanager
    def take(self, priority):
        with self.cv:
            self.waiting.append(priority)
            self.cv.wait_for(lambda: self.free > 0 and priority == min(self.waiting))
            self.waiting.remove(priority)
            self.free -= 1
        try:
            yield
        finally:
            with self.cv:
                self.free += 1
                self.cv.notify_all()


PRIORITY = {"rolling": 0, "no-rolling": 1}
"""The rolling family has the longer chain of trials (11 against 2 in the calibration of c05019e,
2026-12-14)."""


class Driver:
    def __init__(self, family, base, workdir, jobs, seed, quick, slots=None, shear_test="box", bed_preset="default"):
        self.family, self.base, self.work = family, base, Path(workdir) / family
        self.bed_preset, self.bed_seed = bed_preset, fill.read_preset(bed_preset)["bed"]["seed"]
        self.fresh_bed = False  # True: rain the bed even if the fills' cache holds it (--verify)
        self.test = SHEAR_TESTS[shear_test]
        self.jobs, self.seed, self.quick = jobs, seed, quick
        self.slots = slots or Slots(jobs)
        self.history, self.runs_done, self.runs_reused, self.sim_wall_s = [], 0, 0, 0.0
        self.work.mkdir(parents=True, exist_ok=True)

    # -- running simulations ---------------------------------------------------------------
    def material(self, kn, mu, eta, rho):
        mat = json.loads(json.dumps(self.base))
        mat["contact"].update(kn_N_m=float(kn), friction=float(mu))
        mat["rolling"]["eta_roll"] = float(eta)
        mat["particles"]["density_kg_m3"] = float(rho)
        mat.pop("calibration", None)
        mat.pop("source_file", None)
        return materials.check(mat, mat["name"])

    def folder(self, mat):
        """Return the run folder of a trial material: keyed by the material and the code of the
        apparatus, so that a resumed calibration never reuses runs of other code."""
        key = hashlib.sha256(json.dumps(mat, sort_keys=True).encode() + CODE_HASH.encode()).hexdigest()[:12]
        d = self.work / key
        d.mkdir(exist_ok=True)
        if not (d / "material.toml").exists():
            records.atomic_write_text(d / "material.toml", materials.dumps(mat, "trial material (calibration)"))
        return d

    def run(self, jobs):
        """Run (script, material folder, extra args, out name) jobs not yet complete; return their metas."""
        def one(job):
            script, d, extra, name = job
            out = d / name
            try:
                meta = records.read_meta(out)
                self.runs_reused += 1
                self.sim_wall_s += meta["wall_s"]
                return meta
            except records.IncompleteRecord:
                pass
            seed = [] if "--seed" in extra else ["--seed", str(self.seed)]
            cmd = [PY, str(HERE / script), "--material", str(d / "material.toml"), "--out", str(out),
                   "--force"] + seed + extra
            with self.slots.take(PRIORITY[self.family]):
                res = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
            if res.returncode != 0:
                raise RuntimeError(f"{script} failed in {out}: {res.stderr.strip().splitlines()[-1:]}")
            self.runs_done += 1
            meta = records.read_meta(out)
            self.sim_wall_s += meta["wall_s"]
            return meta
        with cf.ThreadPoolExecutor(self.jobs) as pool:
            return list(pool.map(one, jobs))

    def deposits(self, mat):
        """Return the oedometer results averaged over OEDOMETER_SEEDS seeds, with the bulk density
        and packing fraction of the bed (bed_*), run side by side."""
        extra = ["--cell-length", "150", "--cell-height", "60", "--peak-stress", "80000"] if self.quick else []
        seeds = range(self.seed, self.seed + (1 if self.quick else OEDOMETER_SEEDS))
        d = self.folder(mat)
        bed_args = ["--preset", self.bed_preset, "--seed", str(self.bed_seed)] + (["--fresh"] if self.fresh_bed else [])
        bed, *metas = self.run([("bed.py", d, bed_args,
                                 f"bed_{self.bed_preset}_seed{self.bed_seed}")]
                               + [("oedometer.py", d, extra + ["--seed", str(s)], f"oedometer_seed{s}") for s in seeds])
        mean = {k: sum(m[k] for m in metas) / len(metas) for k in ("constrained_modulus_Pa", "bulk_density_kg_m3", "K0")}
        mean["spread_M_Pa"] = max(m["constrained_modulus_Pa"] for m in metas) - min(m["constrained_modulus_Pa"] for m in metas)
        return dict(mean, bed_bulk_density_kg_m3=bed["bulk_density_kg_m3"],
                    bed_packing_fraction=bed["packing_fraction"])

    def shear(self, mat):
        """Return the Mohr-Coulomb angles and dilatancy of the seed-mean shear curves at every normal stress."""
        d = self.folder(mat)
        seeds = range(self.seed, self.seed + (1 if self.quick else SHEAR_SEEDS))
        t = self.test
        names = {(s, k): f"{t['prefix']}_{s:.0f}Pa_seed{k}" for s in self.stresses for k in seeds}
        extra = t["quick"] if self.quick else []
        metas = self.run([(t["script"], d, ["--normal-stress", str(s), "--seed", str(k)] + extra, n)
                          for (s, k), n in names.items()])
        feats = [t["features"]([t["read"](d / names[s, k]) for k in seeds], metas[0]) for s in self.stresses]
        peak = mohr_coulomb([f["peak_normal_stress_Pa"] for f in feats], [f["peak_shear_stress_Pa"] for f in feats])
        res = mohr_coulomb([f["residual_normal_stress_Pa"] for f in feats], [f["residual_shear_stress_Pa"] for f in feats])
        psi = sum(f["dilatancy_deg"] for f in feats) / len(feats)
        # cohesionless corn (c = 0 measured): the angle is fitted through the origin; the free
        # line's angle and intercept are reported next to it
        env = dict(phi_deg=peak[2], phi_free_fit_deg=peak[0], cohesion_free_fit_Pa=peak[1], phi_residual_deg=res[2],
                   psi_deg=psi)
        records.write_json(d / f"{t['prefix']}_envelope.json", dict(
            env, shear_test=t["name"], normal_stresses_Pa=self.stresses, seeds=list(seeds),
            runs={f"{s:.0f}": [names[s, k] for k in seeds] for s in self.stresses},
            seed_mean_features={f"{s:.0f}": f for s, f in zip(self.stresses, feats)}))
        return dict(env, folder=str(d.relative_to(self.work.parent)))

    def log(self, step, mat, **values):
        row = dict(step=step, kn_N_m=mat["contact"]["kn_N_m"], friction=mat["contact"]["friction"],
                   eta_roll=mat["rolling"]["eta_roll"], density_kg_m3=mat["particles"]["density_kg_m3"], **values)
        self.history.append(row)
        print(f"[{self.family}] {step}: " + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                                   for k, v in row.items() if k != "step"), flush=True)

    # -- the calibration -------------------------------------------------------------------
    def trial(self, mu, eta):
        """Run the trial of a friction and rolling coefficient; append (material, deposits (bed and
        oedometer means), shear envelope) to self.trials and return the shear envelope.

        Density and kn are set first: the bed and every sample are deposited alike
        (packing.make_bed, apparatus.DEPOSIT), so the bed's bulk density is proportional to the
        particle density and M nearly to kn; one round of deposits gives the correction, the next
        one checks it (at most 4 rounds). M is the trial's pooled ratio sum(M) / sum(kn) over its
        rounds times kn: one round's 3-seed mean moved by 17 % between rounds 3 % apart in kn (no
        rolling, 2026-12-19), so a correction from the last round alone chased deposit noise. The shear tests
        then run on the corrected material, so a trial's values all belong to one material."""
        if len(self.trials) >= (2 if self.quick else MAX_TRIALS[self.family]):
            raise BudgetSpent
        kn_sum = m_sum = 0.0
        for rounds in range(1, 5):
            mat = self.material(self.kn, mu, eta, self.rho)
            oed = self.deposits(mat)
            kn_sum, m_sum = kn_sum + self.kn, m_sum + oed["constrained_modulus_Pa"]
            oed["M_final_round_Pa"], oed["M_rounds"] = oed["constrained_modulus_Pa"], rounds
            oed["constrained_modulus_Pa"] = self.kn * m_sum / kn_sum
            self.log("oedometer", mat, M_Pa=oed["M_final_round_Pa"], M_pooled_Pa=oed["constrained_modulus_Pa"],
                     bulk_density_kg_m3=oed["bed_bulk_density_kg_m3"], oedometer_bulk_density_kg_m3=oed["bulk_density_kg_m3"])
            m_ratio = oed["constrained_modulus_Pa"] / TARGETS["M_Pa"]
            rho_ratio = oed["bed_bulk_density_kg_m3"] / TARGETS["bulk_density_kg_m3"]
            if rounds == 4 or (abs(m_ratio - 1) < TOL["M_rel"] and abs(rho_ratio - 1) < TOL["rho_rel"]):
                break  # the 4th round measures the 3rd correction, in tolerance or not
            self.kn, self.rho = self.kn / m_ratio, self.rho / rho_ratio
        s = self.shear(mat)
        self.log("shear", mat, **s)
        self.trials.append((mat, oed, s))
        return s

    def calibrate(self):
        """Fit the family; return (material, achieved values) of the trial closest to the targets."""
        c, r, p = self.base["contact"], self.base["rolling"], self.base["particles"]
        self.kn, mu, eta, self.rho = c["kn_N_m"], c["friction"], r["eta_roll"], p["density_kg_m3"]
        self.trials = []
        rolling = bool(r["enabled"])
        self.stresses = NORMAL_STRESSES_PA[::2] if self.quick else NORMAL_STRESSES_PA
        from scipy import optimize

        def misfit(s):
            res = [(s["phi_deg"] - TARGETS["phi_deg"]) / TOL["phi_deg"]]
            return res + ([(s["psi_deg"] - TARGETS["psi_deg"]) / TOL["psi_deg"]] if rolling else [])

        if not rolling:
            seen = {}

            def friction(m_):
                if m_ not in seen:
                    seen[m_] = misfit(self.trial(m_, eta))[0]
                if abs(seen[m_]) < 1:
                    raise Converged
                return seen[m_]

            def search():
                if friction(FRICTION_BOUNDS[1]) < 0:
                    return  # the angle rises with friction: the target is out of reach of the bracket
                optimize.root_scalar(friction, bracket=FRICTION_BOUNDS, method="brentq", xtol=0.005)
            self.solve(search)
        else:
            def shear_residuals(x):
                res = misfit(self.trial(x[0], x[1]))
                if all(abs(v) < 1 for v in res):
                    raise Converged
                return res
            bounds = ([0.01, ETA_BOUNDS[0]], [FRICTION_BOUNDS[1], ETA_BOUNDS[1]])
            self.solve(lambda: optimize.least_squares(shear_residuals, x0=[mu, eta], bounds=bounds, diff_step=0.3))
        final, oed, s = min(self.trials, key=lambda t: sum(v * v for v in misfit(t[2])))
        achieved = achieved_values(oed, s)
        self.log("final", final, folder=s["folder"], trials=len(self.trials), **achieved)
        return final, achieved

    def solve(self, call):
        """Run a scipy solver until it converges, a trial is within tolerance or the budget is spent."""
        try:
            call()
        except (Converged, BudgetSpent):
            pass


def achieved_values(oed, s):
    """Return the [calibration.achieved] table of an oedometer mean and a shear envelope."""
    return dict(phi_deg=s["phi_deg"], phi_residual_deg=s["phi_residual_deg"], psi_deg=s["psi_deg"],
                phi_free_fit_deg=s["phi_free_fit_deg"], cohesion_free_fit_Pa=s["cohesion_free_fit_Pa"],
                M_Pa=oed["constrained_modulus_Pa"], E_Pa=oed["constrained_modulus_Pa"] * TARGETS["E_Pa"] / TARGETS["M_Pa"],
                M_final_round_Pa=oed.get("M_final_round_Pa", oed["constrained_modulus_Pa"]), M_rounds=oed.get("M_rounds", 1),
                K0=oed["K0"], bulk_density_kg_m3=oed["bed_bulk_density_kg_m3"],
                bed_packing_fraction=oed["bed_packing_fraction"],
                oedometer_bulk_density_kg_m3=oed["bulk_density_kg_m3"])


def verify(fam, path, args):
    """Re-run a material file's bed (rained anew), oedometer and shear tests in a fresh folder; return the largest
    relative difference from its [calibration.achieved] values (0: reproduced to the bit)."""
    mat = materials.load(path)
    stored = mat["calibration"]["achieved"]
    test = next((k for k, t in SHEAR_TESTS.items() if t["name"] == mat["calibration"].get("shear_test")), "box")
    drv = Driver(fam, mat, Path(args.workdir) / f"verify-{datetime.datetime.now():%Y%m%d-%H%M%S}", args.jobs,
                 mat["calibration"]["seed"], args.quick, shear_test=test, bed_preset=mat["calibration"]["bed_preset"])
    drv.stresses, drv.fresh_bed = mat["calibration"]["normal_stresses_Pa"], True
    c = mat["contact"]
    trial = drv.material(c["kn_N_m"], c["friction"], mat["rolling"]["eta_roll"], mat["particles"]["density_kg_m3"])
    got = achieved_values(drv.deposits(trial), drv.shear(trial))
    worst = 0.0
    pooled = ("M_Pa", "E_Pa", "M_rounds") if stored.get("M_rounds", 1) > 1 else ()
    for k, v in stored.items():
        if k in pooled:  # pooled over the calibration's rounds: one re-run round checks M_final_round_Pa
            print(f"[{fam}] {k}: stored {v:.6g}, pooled over {stored['M_rounds']} rounds (not re-run)")
            continue
        diff = abs(got[k] - v) / max(abs(v), 1e-12)
        worst = max(worst, diff)
        print(f"[{fam}] {k}: stored {v:.6g}, re-run {got[k]:.6g}" + ("" if diff == 0 else f" (rel. diff {diff:.2e})"))
    print(f"[{fam}] {drv.runs_done} simulations re-run; largest relative difference {worst:.2e}")
    return worst


def verdict(achieved, rolling):
    """Return the list of targets missed, each as one sentence (dilatancy only for the rolling family)."""
    missed = []
    if abs(achieved["phi_deg"] - TARGETS["phi_deg"]) > 1.0:
        missed.append(f"phi {achieved['phi_deg']:.1f} deg is outside 26 +- 1 deg")
    if abs(achieved["E_Pa"] / TARGETS["E_Pa"] - 1) > 0.05:
        missed.append(f"E {achieved['E_Pa'] / 1e6:.2f} MPa is outside 2.76 MPa +- 5 %")
    if abs(achieved["bulk_density_kg_m3"] / TARGETS["bulk_density_kg_m3"] - 1) > 0.02:
        missed.append(f"bulk density {achieved['bulk_density_kg_m3']:.0f} kg/m3 is outside 778 +- 2 %")
    if rolling and abs(achieved["psi_deg"] - TARGETS["psi_deg"]) > 2.0:
        missed.append(f"dilatancy {achieved['psi_deg']:.1f} deg is outside 2 +- 2 deg")
    return missed


def calibrate_family(fam, path, args, slots):
    """Calibrate one family with simulations in `slots`; write its material file to `path` and its history."""
    t0 = time.time()
    drv = Driver(fam, materials.load(Path(args.seeds) / f"corn-{fam}.toml"), args.workdir, args.jobs,
                 args.seed, args.quick, slots, args.shear_test, args.bed_preset)
    final, achieved = drv.calibrate()
    rolling = bool(final["rolling"]["enabled"])
    missed = verdict(achieved, rolling)
    note = "" if rolling else (f" (not fitted in this family: dilatancy {achieved['psi_deg']:.1f} deg and residual "
                               f"{achieved['phi_residual_deg']:.1f} deg against the corn's 2 deg and ~26 deg)")
    if final["contact"]["friction"] >= 0.999 * FRICTION_BOUNDS[1]:
        note += (f"; friction at the search's upper bound {FRICTION_BOUNDS[1]:g}, ten times the paper's "
                 "2D DEM value (0.1)")
    final["calibration"] = {
        "status": ("calibrated" if not missed else "closest reachable: " + "; ".join(missed)) + note,
        "targets": {k: TARGETS[k] for k in ("phi_deg", "E_Pa", "M_Pa", "bulk_density_kg_m3")}
        | ({"psi_deg": TARGETS["psi_deg"]} if rolling else {}),
        "targets_source": SOURCE,
        "normal_stresses_Pa": drv.stresses,
        "method": f"calibration/calibrate.py from {Path(args.seeds).name}/: bed of preset {args.bed_preset} (bulk "
                  f"density, seed {drv.bed_seed}), oedometer (M; {1 if args.quick else OEDOMETER_SEEDS} seeds), "
                  f"{drv.test['name'].split(',')[0]} (Mohr-Coulomb through the origin of the peaks of "
                  f"{1 if args.quick else SHEAR_SEEDS}-seed mean curves)",
        "shear_test": drv.test["name"], "bed_preset": args.bed_preset,
        "date": datetime.date.today().isoformat(), "seed": args.seed,
        "simulations_run": drv.runs_done, "simulations_reused": drv.runs_reused,
        "wall_s": round(time.time() - t0, 1), "simulations_wall_s_sum": round(drv.sim_wall_s, 1),
        "trials": len(drv.trials), "git_revision": records.git_revision(),
        "achieved": achieved}
    header = (f"Corn as 2D discs, {'with' if rolling else 'without'} rolling resistance.\n"
              "Written by calibration/calibrate.py: do not edit by hand; re-run the calibration.")
    records.atomic_write_text(path, materials.dumps(final, header))
    cols = list(dict.fromkeys(k for h in drv.history for k in h))
    records.write_csv(drv.work / "history.csv", cols, [[h.get(k, "") for k in cols] for h in drv.history])
    print(f"[{fam}] {'all targets met' if not missed else 'TARGETS MISSED: ' + '; '.join(missed)}; "
          f"{drv.runs_done} simulations run, {drv.runs_reused} reused, {time.time() - t0:.0f} s; wrote {path}", flush=True)


def main(argv=None):
    ap = validate.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--family", default="both", help="no-rolling, rolling or both")
    ap.add_argument("--jobs", type=int, default=2, help="concurrent single-thread simulations (default 2)")
    ap.add_argument("--seed", type=int, default=1, help="packing seed of every test")
    ap.add_argument("--workdir", default=str(HERE / "runs"), help="folder of the runs (resumable)")
    ap.add_argument("--seeds", default=str(HERE / "seeds"), help="folder of the starting materials")
    ap.add_argument("--materials", default=str(HERE / "materials"), help="folder the calibrated files go to")
    ap.add_argument("--shear-test", default="cell", help="cell (periodic, no walls; default) or box (split box)")
    ap.add_argument("--bed-preset", help="fill preset whose bed sets the density (default: default, quick with --quick)")
    ap.add_argument("--quick", action="store_true", help="tiny calibration (small boxes, 2 stresses) for tests")
    ap.add_argument("--verify", action="store_true",
                    help="re-run the written material files' tests in a fresh folder and compare with [calibration.achieved]")
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    validate.choice("--family", args.family, ("no-rolling", "rolling", "both"))
    validate.choice("--shear-test", args.shear_test, tuple(SHEAR_TESTS))
    args.bed_preset = args.bed_preset or ("quick" if args.quick else "default")
    validate.choice("--bed-preset", args.bed_preset, fill.preset_names())
    validate.number("--jobs", args.jobs, lo=1, hi=16, integer=True)
    validate.number("--seed", args.seed, lo=0, hi=2**31 - 1, integer=True)
    families = ["no-rolling", "rolling"] if args.family == "both" else [args.family]
    paths = {f: Path(args.materials) / f"corn-{f}.toml" for f in families}
    if args.verify:
        return 0 if max(verify(f, paths[f], args) for f in families) == 0 else 1
    slots = Slots(args.jobs)
    t0 = time.time()
    with cf.ThreadPoolExecutor(len(families)) as pool:
        for f in [pool.submit(calibrate_family, fam, paths[fam], args, slots) for fam in families]:
            f.result()
    print(f"calibration of {' and '.join(families)}: {time.time() - t0:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    validate.cli_main(main)
