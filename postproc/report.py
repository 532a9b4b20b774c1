"""The rolling study's report from its records: Markdown and PNGs in the study's folder.

  /usr/bin/python3 postproc/report.py STUDY_DIR

STUDY_DIR is what studies/rolling_study.py writes: study.json (the command, the git revision, the
date, the fills by relative path, optionally an in-bed table, a box table and a speed-accuracy chart) and
fills/<family>-s<seed>/, each fill's meta.json and the tables this report reads (needed_tables),
plain or gzip-compressed. The report goes to STUDY_DIR/report/ (report.md, its figures, the tables
fills.csv and ratios.csv), linked by relative paths; every number in it is computed here from
those records with postproc/compare.py's summarise, postproc/flow.py and postproc/stats.py. A
study folder it cannot read is refused in one line and nothing is written. No YADE.
"""
import inspect
import json
import math
import os
import shutil
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__ if __file__.endswith(".py") else sys.argv[0]).resolve().parents[1]))
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from postproc import fill_plots, flow  # noqa: E402
from postproc.compare import PDR_MARKS_MM, SURFACE_MARKS_MM, summarise  # noqa: E402
from postproc.records import IncompleteRecord, drag_label, read_meta, read_table, row_at, table_path  # noqa: E402
from postproc.records import windowed_mean  # noqa: E402
from postproc.stats import difference_interval, mean_interval, ratio_interval  # noqa: E402
from yade_scripts import validate  # noqa: E402
from yade_scripts.validate import InputError  # noqa: E402

FAMILIES = ("no-rolling", "rolling")
"""The study's two families, the reference first: every ratio is rolling / no-rolling."""
SNAP_COLUMNS = ("x_mm", "y_mm", "r_mm")
"""What the report reads of a snapshot: the free surface and the upheave need positions and radii only."""
SMOOTH_MM = 25.0
"""Each fill's force curves are smoothed by a centred moving mean over this drag before the seed
band (postproc/fill_plots.plot_force's 25 samples at the default 1 mm sampling)."""
EARLY_MM = 600.0
"""The reference study compares its DEM's draft with the measurement up to this displacement."""
TOOTH_MM = 100.0
"""The bucket's stress "near the tooth" is its mean over this length of the inside from the tooth tip
(the reference study finds the stresses highest at the tooth)."""
REFERENCE_DRAFT_GAP_N = 20.0
"""Coetzee, Basson & Vermeer 2007: their DEM (no rolling resistance) about 20 N below the measured
draft up to 600 mm."""
REFERENCE_END_LOW = 0.20
"""Coetzee & Els 2009: their DEM's draft 20 % below the measurement at the end of filling."""
REFERENCE_VOLUME_TOLERANCE = 0.06
"""Coetzee & Els 2009: their DEM's fill volume within +-6 % of the measured one at every stage."""
PDR_MOVING = inspect.signature(flow.pdr_zones).parameters["moving"].default
PDR_STILL = inspect.signature(flow.pdr_zones).parameters["still"].default
BAND_STILL = inspect.signature(flow.shear_band_angle).parameters["still"].default
DEAD_LOAD_MOVING = inspect.signature(flow.dead_load_band_angle).parameters["moving"].default

TABLES = {"in_bed": (("material", "phi_deg"), "postproc/in_bed.py --csv"),
          "box": (("material", "script", "phi_peak_deg"), "calibration/independence.py --summary")}
"""study.json key -> (the columns the report reads the table by, what writes it) of the strength
tables a study copies"""


def _distance_mm(meta):
    return meta["parameters"]["run"]["distance_m"] * 1e3


def needed_tables(meta):
    """Return {table name: the columns the report reads of it (None: all)} of a fill record with
    this meta.json: force.csv, the snapshots at 0 mm (the undisturbed surface) and at the
    free-surface marks, the PDR files at the PDR marks and the bucket stresses at the end."""
    marks = set(meta["snapshots"])
    tables = {"force.csv": None}
    tables.update({f"snap_{d}mm.csv": SNAP_COLUMNS for d in (0, *SURFACE_MARKS_MM) if d in marks})
    tables.update({f"pdr_{d}mm.csv": None for d in PDR_MARKS_MM if d in marks})
    tables[f"stress_{round(_distance_mm(meta))}mm.csv"] = None
    return tables


def _relative(folder, field, rel):
    """Return folder / rel for a path study.json names; refuse one that is not relative or is absent."""
    if not isinstance(rel, str) or not rel or Path(rel).is_absolute():
        raise InputError(f"{field}: {rel!r} is not a relative path (study.json names files relative to its folder)")
    path = Path(folder) / rel
    if not path.exists():
        raise InputError(f"{field}: {rel} is not in the study folder")
    return path


def _setting(meta):
    """Return what every fill of a study shares: its parameters without the material and the seed."""
    p = json.loads(json.dumps(meta["parameters"]))
    for k in ("material", "preset"):
        p.pop(k, None)
    p["bed"].pop("seed", None)
    return p


def _material(meta):
    m = dict(meta["parameters"]["material"])
    m.pop("source_file", None)
    return m


def read_study(folder):
    """Return (study.json, {family: [(seed, fill folder), ...] by seed}) of a study folder, checked:
    every fill named by a relative path, complete, holding the tables the report reads, one
    material per family, one setting (bed, bucket, motion, run) for all; both families present."""
    folder = Path(folder)
    if not (folder / "study.json").is_file():
        raise InputError(f"STUDY_DIR: {folder} has no study.json (studies/rolling_study.py writes it)")
    try:
        study = json.loads((folder / "study.json").read_text())
    except json.JSONDecodeError as err:
        raise InputError(f"STUDY_DIR: {folder}/study.json is not JSON ({err})") from None
    fills, first, setting = {f: {} for f in FAMILIES}, {}, None
    for i, entry in enumerate(study.get("fills") or []):
        field = f"study.json fills[{i}]"
        if not isinstance(entry, dict):
            raise InputError(f"{field}: expected a table of material, seed and path")
        family = validate.choice(f"{field}.material", entry.get("material"), FAMILIES)
        seed = validate.number(f"{field}.seed", entry.get("seed"), lo=0, integer=True)
        fill = _relative(folder, f"{field}.path", entry.get("path"))
        try:
            meta = read_meta(fill)
        except IncompleteRecord as err:
            raise InputError(f"{field}.path: {err}") from None
        for name in needed_tables(meta):
            if table_path(fill, name) is None:
                raise InputError(f"{field}.path: {entry['path']} has no {name} (nor {name}.gz)")
        if seed in fills[family]:
            raise InputError(f"{field}: a second {family} fill of seed {seed}")
        ref = first.setdefault(family, (entry["path"], _material(meta)))
        if _material(meta) != ref[1]:
            raise InputError(f"{field}.path: {entry['path']}'s material is not that of {ref[0]} (one per family)")
        setting = setting or (entry["path"], _setting(meta))
        if _setting(meta) != setting[1]:
            raise InputError(f"{field}.path: {entry['path']}'s bed, bucket, motion or run is not that of {setting[0]}")
        fills[family][seed] = fill
    for family in FAMILIES:
        if not fills[family]:
            raise InputError(f"study.json fills: no {family} fill (the report compares {FAMILIES[1]} with "
                             f"{FAMILIES[0]})")
    for key in (*TABLES, "speed_accuracy"):
        if study.get(key) is not None:
            _relative(folder, f"study.json {key}", study[key])
    return study, {f: sorted(fills[f].items()) for f in FAMILIES}


def fill_features(folder):
    """Return (meta, force, the report's numbers of one fill): compare.summarise's (the draft and
    vertical force over the last quarter, upheave at the surface marks, cutting-band angle and PDR
    zone areas at the PDR marks), the draft per 100 mm window and up to EARLY_MM, and the fill's
    mass and volume (L) at the surface marks and the end, the dead-load band's inclination to the
    horizontal at the PDR marks, and the bucket's mean normal and shear stress (Pa) at the end over
    its inside and within TOOTH_MM of the tooth tip (means over the table's equal bins)."""
    meta, force, out = summarise(folder)
    dist = _distance_mm(meta)
    for d in PDR_MARKS_MM:
        angle = out.get(f"dead_load_band_deg_{d}mm", math.nan)
        out[f"dead_load_band_incl_deg_{d}mm"] = min(angle, 180 - angle)
    stress = read_table(folder, f"stress_{round(dist)}mm.csv")
    near = stress[stress.s_mm <= TOOTH_MM]
    for col in ("normal_stress_Pa", "shear_stress_Pa"):
        out[f"bucket_{col}_{round(dist)}mm"] = float(stress[col].mean())
        out[f"bucket_{col}_tooth_{round(dist)}mm"] = float(near[col].mean())
    for w in flow.windowed_table(force).itertuples():
        out[f"draft_N_{w.window_mm}mm"] = float(w.mean)
    out[f"draft_N_0-{min(EARLY_MM, dist):g}mm"] = windowed_mean(force, "draft_N", 0, min(EARLY_MM, dist))
    for d in sorted({*(m for m in SURFACE_MARKS_MM if m <= dist), round(dist)}):
        row = row_at(force, d)
        out[f"fill_mass_kg_{d}mm"] = float(row.fill_mass_kg)
        out[f"fill_volume_L_{d}mm"] = 1e3 * float(row.fill_volume_m3)
    return meta, force, out


def ratio_features(dist_mm):
    """Return [(feature, label)] of the ratio table in its order, for a drag of dist_mm."""
    q = 0.75 * dist_mm
    rows = [(f"draft_N_{a}-{a + 100}mm", f"draft {a}-{a + 100} mm (N)") for a in range(0, int(dist_mm) - 99, 100)]
    rows += [("mean_draft_N_last_quarter", f"draft {q:g}-{dist_mm:g} mm (N)"),
             ("mean_vertical_N_last_quarter", f"vertical force {q:g}-{dist_mm:g} mm (N, + up)")]
    marks = sorted({*(m for m in SURFACE_MARKS_MM if m <= dist_mm), round(dist_mm)})
    rows += [(f"fill_mass_kg_{d}mm", f"fill mass at {d} mm (kg)") for d in marks]
    rows += [(f"fill_volume_L_{d}mm", f"fill volume at {d} mm (L)") for d in marks]
    rows += [(f"heave_mm_{d}mm", f"upheave above the tooth at {d} mm (mm)") for d in SURFACE_MARKS_MM]
    rows += [(f"shear_band_deg_{d}mm", f"cutting-band angle at {d} mm (deg)") for d in PDR_MARKS_MM]
    rows += [(f"dead_load_band_incl_deg_{d}mm", f"dead-load band's inclination at {d} mm (deg from the horizontal)")
             for d in PDR_MARKS_MM]
    rows += [(f"moving_area_m2_{d}mm", f"area moving with the bucket at {d} mm (m2)") for d in PDR_MARKS_MM]
    rows += [(f"shear_zone_area_m2_{d}mm", f"shear-zone area at {d} mm (m2)") for d in PDR_MARKS_MM]
    end = round(dist_mm)
    for col, what in (("normal_stress_Pa", "normal"), ("shear_stress_Pa", "shear")):
        rows += [(f"bucket_{col}_{end}mm", f"bucket's mean {what} stress at {end} mm (Pa)"),
                 (f"bucket_{col}_tooth_{end}mm", f"bucket's {what} stress within {TOOTH_MM:g} mm of the tooth "
                                                 f"at {end} mm (Pa)")]
    return rows


def ratio_table(table, features):
    """Return one row per feature (of [(feature, label)]) present in `table` (one row per fill:
    family, seed, the features): each family's seed count, mean and seed sd, and rolling /
    no-rolling with its standard error and 95 % interval (stats.ratio_interval, independent
    samples: each family has its own beds); a seed whose feature is undefined (nan) is left out."""
    rows = []
    for key, label in features:
        if key not in table:
            continue
        a, b = (table.loc[table.family == f, key].dropna().to_numpy(float) for f in FAMILIES)
        if not (len(a) and len(b)):
            continue
        ratio, se, half = ratio_interval(a, b)
        rows.append(dict(feature=key, label=label, n_no_rolling=len(a), n_rolling=len(b),
                         mean_no_rolling=a.mean(), sd_no_rolling=a.std(ddof=1) if len(a) > 1 else math.nan,
                         mean_rolling=b.mean(), sd_rolling=b.std(ddof=1) if len(b) > 1 else math.nan,
                         ratio=ratio, ratio_se=se, ratio_lo=ratio - half, ratio_hi=ratio + half))
    return pd.DataFrame(rows).set_index("feature")


def seed_band(forces, column, dist_mm, smooth_mm=0.0):
    """Return (displacement mm, seed mean, its 95 % half width) of a force-record column over the
    records `forces` up to dist_mm, each first smoothed by a centred moving mean over smooth_mm."""
    base = forces[0]
    grid = base.disp_mm[base.disp_mm <= dist_mm + 1e-9].to_numpy(float)
    step = float(np.median(np.diff(base.disp_mm)))
    n = max(1, int(round(smooth_mm / step)))
    curves = [np.interp(grid, f.disp_mm, f[column].rolling(n, center=True, min_periods=1).mean()) for f in forces]
    mean, half = mean_interval(np.array(curves))
    return grid, mean, half


# figures


def _band(ax, x, mean, half, color, label):
    ax.plot(x, mean, color=color, lw=1.5, label=label)
    if np.isfinite(half).any():
        ax.fill_between(x, mean - half, mean + half, color=color, alpha=0.25, lw=0)


def _family_label(family, fills):
    return f"{family} ({len(fills[family])} seed{'s' if len(fills[family]) > 1 else ''})"


def plot_forces(data, fills, dist, out):
    """Draft and vertical force against displacement, seed means with their 95 % bands."""
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 7), sharex=True)
    for k, family in enumerate(FAMILIES):
        forces = [data[family, s][1] for s, _ in fills[family]]
        for ax, col in zip(axes, ("draft_N", "vertical_N")):
            _band(ax, *seed_band(forces, col, dist, SMOOTH_MM), f"C{k}", _family_label(family, fills))
    axes[0].set_ylabel("draft force at 200 mm width (N)")
    axes[1].set_ylabel("vertical force on the bucket (N, + up)")
    axes[1].set_xlabel("bucket displacement (mm)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def plot_fill(data, fills, dist, out):
    """Fill mass against displacement, seed means with their 95 % bands."""
    fig, ax = plt.subplots(figsize=(7.5, 3.8))
    for k, family in enumerate(FAMILIES):
        forces = [data[family, s][1] for s, _ in fills[family]]
        _band(ax, *seed_band(forces, "fill_mass_kg", dist), f"C{k}", _family_label(family, fills))
    ax.set_xlabel("bucket displacement (mm)")
    ax.set_ylabel("fill mass at 200 mm width (kg)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def map_seeds(fills):
    """Return {family: the seed whose PDR maps are drawn}: the lowest seed both families have, else each's first."""
    common = sorted(set.intersection(*(set(s for s, _ in fills[f]) for f in FAMILIES)))
    return {f: common[0] if common else fills[f][0][0] for f in FAMILIES}


def plot_pdr_maps(data, fills, marks, out):
    """PDR maps of both families side by side at the PDR marks, each with its fitted bands: lines
    through the tooth tip at flow.shear_band_angle (the cutting band, dashed white) and
    flow.dead_load_band_angle (the dead-load band, dash-dotted cyan)."""
    seeds = map_seeds(fills)
    fig, axes = plt.subplots(len(marks), 2, figsize=(14, 3.4 * len(marks)), squeeze=False)
    for j, family in enumerate(FAMILIES):
        folder = dict(fills[family])[seeds[family]]
        meta, force, feats = data[family, seeds[family]]
        for i, d in enumerate(marks):
            ax = axes[i][j]
            fill_plots.plot_map(folder, "pdr", d, ax=ax)
            angle = feats.get(f"shear_band_deg_{d}mm", math.nan)
            dead = feats.get(f"dead_load_band_deg_{d}mm", math.nan)
            row = row_at(force, d)
            top = ax.get_ylim()[1]
            for a, style in ((angle, "w--"), (dead, "c-.")):
                if math.isfinite(a) and 0 < a < 180:
                    ax.plot([row.bucket_x_mm, row.bucket_x_mm + (top - row.bucket_y_mm) / math.tan(math.radians(a))],
                            [row.bucket_y_mm, top], style, lw=1.5)
            ax.set_title(f"{family}, seed {seeds[family]}: PDR at {d} mm, cutting band {_g(angle)} deg, "
                         f"dead-load band {_g(dead)} deg", fontsize=9)
    fig.savefig(out, dpi=80, bbox_inches="tight")
    plt.close(fig)


def plot_surfaces(data, fills, marks, out):
    """Free surfaces of every fill at the surface marks, the tooth tip's x dotted."""
    fig, axes = plt.subplots(len(marks), 1, figsize=(8, 2.3 * len(marks)), sharex=True, squeeze=False)
    x0 = dist = None
    for ax, d in zip(axes[:, 0], marks):
        for k, family in enumerate(FAMILIES):
            for n, (seed, folder) in enumerate(fills[family]):
                meta, force, _ = data[family, seed]
                x0, dist = meta["parameters"]["motion"]["start_x_m"] * 1e3, _distance_mm(meta)
                x, y = flow.free_surface(read_table(folder, f"snap_{d}mm.csv"))
                ax.plot(x, y, color=f"C{k}", lw=1, alpha=0.7, label=_family_label(family, fills) if n == 0 else None)
                if n == 0:
                    ax.axvline(row_at(force, d).bucket_x_mm, color=f"C{k}", ls=":", lw=1)
        ax.set_title(f"free surface at {d} mm (the tooth tip dotted)", fontsize=9)
        ax.set_ylabel("y (mm)")
        ax.grid(alpha=0.3)
    axes[0, 0].set_xlim(x0 - 450, x0 + dist + 450)
    axes[0, 0].legend(fontsize=7)
    axes[-1, 0].set_xlabel("x (mm)")
    fig.savefig(out, dpi=100, bbox_inches="tight")
    plt.close(fig)


def stress_band(folders, name):
    """Return (s mm, {column: (seed mean, 95 % half width)}) of the bucket stress tables `name` of the fills."""
    tables = [read_table(f, name) for f in folders]
    s = tables[0].s_mm.to_numpy(float)
    return s, {c: mean_interval([np.interp(s, t.s_mm, t[c]) for t in tables])
               for c in ("normal_stress_Pa", "shear_stress_Pa")}


def plot_stress(fills, name, out):
    """Normal and shear stress along the inside of the bucket, seed means with their 95 % bands."""
    fig, ax = plt.subplots(figsize=(7.5, 4))
    for k, family in enumerate(FAMILIES):
        s, bands = stress_band([f for _, f in fills[family]], name)
        for col, ls in (("normal_stress_Pa", "-"), ("shear_stress_Pa", "--")):
            mean, half = bands[col]
            ax.plot(s, mean / 1e3, ls, color=f"C{k}", label=f"{col.split('_')[0]}, {_family_label(family, fills)}")
            if np.isfinite(half).any():
                ax.fill_between(s, (mean - half) / 1e3, (mean + half) / 1e3, color=f"C{k}", alpha=0.2, lw=0)
    ax.set_xlabel("distance along the inside of the bucket from the tooth tip (mm)")
    ax.set_ylabel("contact stress (kPa)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


# text


def _seeds(n, family=""):
    """Return "1 seed", "3 seeds" or, with a family, "3 rolling seeds"."""
    return f"{n} {family + ' ' if family else ''}seed{'' if n == 1 else 's'}"


def _g(x, digits=3):
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{digits}g}"


def _deg(x):
    """Return an angle to 0.1 deg, or n/a."""
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.1f}"


def _ratio_text(r):
    """Return "x R (95 % LO-HI)" of a ratio table row, or its value alone if it has no interval."""
    if not math.isfinite(r.ratio):
        return "no ratio: 0 without rolling resistance"
    if not math.isfinite(r.ratio_lo):
        return f"x {r.ratio:.3f} (no interval: one seed on a side)"
    return f"x {r.ratio:.3f} (95 % {r.ratio_lo:.3f}{' to ' if r.ratio_lo < 0 else '-'}{r.ratio_hi:.3f})"


def _direction(r, up, down, same, unknown=None):
    """Return up / down / same as the ratio row's 95 % interval lies above 1, below 1 or across it
    (unknown, default same, if it has no interval)."""
    if not math.isfinite(r.ratio_lo):
        return same if unknown is None else unknown
    return up if r.ratio_lo > 1 else down if r.ratio_hi < 1 else same


def _md_table(header, rows):
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)] + \
        ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]


def _study_table(study_dir, study, key):
    """Return (the table study.json names under `key`, its path), refusing one without TABLES' columns."""
    columns, writer = TABLES[key]
    path = Path(study_dir) / study[key]
    table = pd.read_csv(path)
    for col in columns:
        if col not in table:
            raise InputError(f"study.json {key}: {study[key]} has no column {col} ({writer} writes one)")
    return table, path


def rows_of(table, mat):
    """Return the rows of a strength table that test the material `mat`: its name and, where the
    table has the columns, its Cundall damping and dashpot restitution (the same material under
    another dissipation model is not the fills')."""
    sel = table[table.material == mat["name"]]
    for col in ("damping", "restitution"):
        if col in table:
            sel = sel[np.isclose(sel[col].astype(float), float(mat["contact"].get(col, math.nan)), equal_nan=True)]
    return sel


def _minus(a, b):
    """Return ' (a - b)' to one decimal, or '' if either is not a number."""
    return f" ({a - b:+.1f})" if math.isfinite(a - b) else ""


def _family_rows(mats, cal, table, what, width, cells):
    """Return a strength table's report rows: per family, [family, *cells(row)[0], the cell's phi
    (cells(row)[1] - it)] for each row testing the family's material under its dissipation model
    (rows_of), or one row of `width` cells saying there is no such `what`."""
    rows = []
    for f in FAMILIES:
        cell = cal[f].get("achieved", {}).get("phi_deg", math.nan)
        sel = rows_of(table, mats[f])
        if sel.empty:
            rows.append([f, f"no {what} of `{mats[f]['name']}` under its dissipation model", *["-"] * (width - 1),
                         _g(cell, 3)])
        for r in sel.itertuples():
            values, angle = cells(r)
            rows.append([f, *values, f"{_g(cell, 3)}{_minus(angle, cell)}"])
    return rows


def box_lines(mats, cal, study_dir, study):
    """Return the report's lines on each family's angle in the rained split box (the table study.json
    names under `box`, calibration/independence.py's summary), against the calibration's cell."""
    if study.get("box") is None:
        return ["The study names no direct shear box table: the rained box's angle is not part of this report.", ""]
    box, path = _study_table(study_dir, study, "box")
    box = box[box.script == "direct_shear"]  # the summary's periodic cells are the calibration's test, not a box
    rows = _family_rows(mats, cal, box, "box", 5, lambda r: (
        [f"{getattr(r, 'size', '-')}, {getattr(r, 'rate', '-')}, {_g(getattr(r, 'normal_stress_Pa', math.nan), 4)} Pa",
         _g(getattr(r, "seeds", math.nan), 3), _deg(r.phi_peak_deg), _deg(getattr(r, "phi_peak_plane_deg", math.nan)),
         _deg(getattr(r, "psi_deg", math.nan))], r.phi_peak_deg))
    rel = os.path.relpath(path, Path(study_dir) / "report")
    return [f"The rained split box ([{Path(rel).name}]({rel}), calibration/independence.py: the peak of the seeds' "
            "mean curve; rows matched by material name and, where the table has them, dissipation):", "",
            *_md_table(["family", "box", "seeds", "box phi, peak (deg)", "across the shear plane (deg)", "psi (deg)",
                        "cell phi (box - cell)"], rows), ""]


def in_bed_lines(mats, cal, study_dir, study):
    """Return the report's lines on each family's angle in the bed the bucket cuts (the table
    study.json names under `in_bed`, postproc/in_bed.py's), against the calibration's cell."""
    if study.get("in_bed") is None:
        return ["The study names no in-bed table: the bed's own angle is not part of this report.", ""]
    bed, path = _study_table(study_dir, study, "in_bed")
    rows = _family_rows(mats, cal, bed, "push", 5, lambda r: (
        [r.record if "record" in bed else "-", _g(r.phi_deg, 3),
         _g(getattr(r, "phi_mobilised_wall_friction_deg", math.nan), 3),
         _g(getattr(r, "phi_flat_mobilised_deg", math.nan), 3), _g(getattr(r, "speed_mm_s", math.nan), 3)], r.phi_deg))
    rel = os.path.relpath(path, Path(study_dir) / "report")
    return [f"The in-bed angle ([{Path(rel).name}]({rel}), postproc/in_bed.py's passive wall read through "
            "Lancellotta's solution; rows matched by material name and, where the table has them, "
            "dissipation; n/a: no angle of that solution gives the thrust at that wall friction):", "",
            *_md_table(["family", "record", "in-bed phi at the onset, steel friction (deg)",
                        "at the onset, mobilised wall friction (deg)", "flat surface, mobilised wall friction (deg)",
                        "wall speed (mm/s)", "cell phi (onset, steel friction - cell)"], rows), ""]


def calibration_section(metas, study_dir, study):
    """Return the report's lines on the calibration of both families (the fills' [calibration]
    tables and contact laws) and, where study.json names them, the box and in-bed tables' angles."""
    mats = {f: metas[f]["parameters"]["material"] for f in FAMILIES}
    cal = {f: mats[f].get("calibration", {}) for f in FAMILIES}
    keys = list(dict.fromkeys(k for f in FAMILIES for part in ("targets", "achieved") for k in cal[f].get(part, {})))
    rows = []
    for k in keys:
        targets = {_g(cal[f].get("targets", {}).get(k, math.nan), 4) for f in FAMILIES} - {"n/a"}
        rows.append([k, " / ".join(sorted(targets)) or "-",
                     *(_g(cal[f].get("achieved", {}).get(k, math.nan), 4) for f in FAMILIES)])
    lines = ["## The calibration of both families", "",
             "From each family's material as its fills ran it (the `[calibration]` table in the fills' "
             "meta.json). The angles are the calibration's: " + "; ".join(
                 f"{f}: {cal[f].get('shear_test', 'test not recorded')}" for f in FAMILIES) + ".", "",
             *_md_table(["quantity", "target (corn)", *(f"{f} achieved" for f in FAMILIES)], rows), ""]
    contact = [("friction (mu)", lambda m: m["contact"]["friction"]),
               ("rolling eta", lambda m: m["rolling"]["eta_roll"] if m["rolling"]["enabled"] else math.nan),
               ("kn (N/m)", lambda m: m["contact"]["kn_N_m"]),
               ("particle density (kg/m3)", lambda m: m["particles"]["density_kg_m3"]),
               ("Cundall damping", lambda m: m["contact"]["damping"]),
               ("restitution (dashpot)", lambda m: m["contact"].get("restitution", math.nan))]
    lines += _md_table(["contact law", *FAMILIES], [[name, *(_g(get(mats[f]), 4) for f in FAMILIES)]
                                                     for name, get in contact])
    lines += [""] + [f"- {f} (`{mats[f]['name']}`): {cal[f].get('status', 'no status recorded')} (calibration "
                     f"of {cal[f].get('date', '?')} at {cal[f].get('git_revision', '?')})." for f in FAMILIES]
    return lines + [""] + box_lines(mats, cal, study_dir, study) + in_bed_lines(mats, cal, study_dir, study)


def reference_section(table, ratios, dist):
    """Return the report's table of the reference study's statements against this study's numbers."""
    def get(key):
        return ratios.loc[key] if key in ratios.index else None

    rows = []
    early = f"draft_N_0-{min(EARLY_MM, dist):g}mm"
    a, b = (table.loc[table.family == f, early].to_numpy(float) for f in FAMILIES)
    diff, _, half = difference_interval(a, b)
    span = f"{diff:+.1f} N" + (f" (95 % {diff - half:+.1f} to {diff + half:+.1f})" if math.isfinite(half) else "")
    if math.isfinite(half) and diff - half <= REFERENCE_DRAFT_GAP_N <= diff + half:
        reading = f"a {REFERENCE_DRAFT_GAP_N:g} N rise lies inside the interval of the change"
    elif math.isfinite(half):
        side = "below" if diff + half < REFERENCE_DRAFT_GAP_N else "above"
        reading = f"the change's interval lies {side} a {REFERENCE_DRAFT_GAP_N:g} N rise"
    else:
        reading = "one seed a side: no interval"
    rows.append([f"Its DEM (no rolling resistance) ran about {REFERENCE_DRAFT_GAP_N:g} N below the measured draft "
                 f"up to {EARLY_MM:g} mm.",
                 f"mean draft 0-{min(EARLY_MM, dist):g} mm: no rolling {a.mean():.1f} N, rolling {b.mean():.1f} N; "
                 f"rolling - no rolling {span}",
                 f"{reading}; the measured curve exists only as a figure, so no number is compared with it"])
    last = get(f"draft_N_{int(dist) - 100}-{int(dist)}mm")
    need = 1 / (1 - REFERENCE_END_LOW)
    if last is not None:
        held = ("one seed a side: no interval" if not math.isfinite(last.ratio_lo) else
                f"this interval {'holds' if last.ratio_lo <= need <= last.ratio_hi else 'does not hold'} it")
        reading = f"a DEM {100 * REFERENCE_END_LOW:g} % low needs x {need:.2f} to meet the measurement; {held}"
        rows.append([f"The companion DEM was {100 * REFERENCE_END_LOW:g} % low in draft at the end of filling.",
                     f"draft {int(dist) - 100}-{int(dist)} mm, rolling / no rolling: {_ratio_text(last)}", reading])
    vols = [(d, get(f"fill_volume_L_{d}mm")) for d in SURFACE_MARKS_MM if get(f"fill_volume_L_{d}mm") is not None]
    if vols:
        tol = REFERENCE_VOLUME_TOLERANCE
        out = [d for d, r in vols if abs(r.ratio - 1) > tol]
        wholly = [d for d, r in vols if r.ratio_hi < 1 - tol or r.ratio_lo > 1 + tol]
        rows.append([f"The companion DEM's fill volume was within +-{100 * tol:g} % of the measured one at every "
                     "stage.",
                     "fill volume, rolling / no rolling: " + "; ".join(f"{d} mm {_ratio_text(r)}" for d, r in vols),
                     f"rolling resistance moves the volume by more than {100 * tol:g} % at {len(out)} of "
                     f"{len(vols)} marks, its whole 95 % interval beyond {100 * tol:g} % at {len(wholly)}"])
    heaves = [(d, get(f"heave_mm_{d}mm")) for d in SURFACE_MARKS_MM if get(f"heave_mm_{d}mm") is not None]
    if heaves:
        up = [d for d, r in heaves if _direction(r, True, False, False)]
        rows.append(["Its DEM showed too little upheave above the tooth throughout.",
                     "upheave, rolling / no rolling: " + "; ".join(f"{d} mm {_ratio_text(r)}" for d, r in heaves),
                     f"rolling resistance raises the upheave (interval above 1) at {len(up)} of {len(heaves)} marks"])
    rows.append(["The dead-load band runs from the tooth to the free surface at an angle close to phi.",
                 *dead_load_reading(table, PDR_MARKS_MM[-1])])
    return ["## Against the reference study", "",
            "The reference study's statements (Coetzee, Basson & Vermeer 2007; the companion DEM is Coetzee & "
            "Els 2009) beside what this study's records give; the reference's DEM had no rolling resistance "
            "and its rig dragged at 10 mm/s.", "",
            *_md_table(["the reference's statement", "this study", "reading"], rows), ""]


def dead_load_reading(table, d):
    """Return (what the study gives, its reading) of the dead-load band at d mm against each family's
    calibrated phi: the band's inclination to the horizontal (flow.dead_load_band_angle's angle, or
    180 minus it where the band leans back over the bucket), its seed mean and 95 % interval."""
    key = f"dead_load_band_deg_{d}mm"
    if key not in table:
        return f"the records hold no PDR file at {d} mm", "not compared"
    found, reading = [], []
    for f in FAMILIES:
        rows = table[table.family == f]
        angle = rows[key].dropna().to_numpy(float)
        phi = rows.phi_deg.mean()
        if not len(angle):
            found.append(f"{f}: no dead-load band fitted in any seed")
            continue
        mean, half = mean_interval(rows[f"dead_load_band_incl_deg_{d}mm"].dropna().to_numpy(float))
        back = int((angle > 90).sum())
        span = f" (95 % {mean - half:.1f}-{mean + half:.1f})" if math.isfinite(half) else " (one seed)"
        found.append(f"{f}: {mean:.1f} deg{span} from the horizontal over {len(angle)} of {len(rows)} seeds, "
                     f"leaning back over the bucket in {back}; phi {_g(phi)} deg")
        if not math.isfinite(phi):
            reading.append(f"{f}: the material file gives no calibrated phi")
        elif math.isfinite(half):
            where = ("holds phi" if mean - half <= phi <= mean + half else
                     f"lies {'above' if mean - half > phi else 'below'} phi")
            reading.append(f"{f}: the interval {where}")
        else:
            reading.append(f"{f}: {mean - phi:+.1f} deg from phi, no interval")
    return "; ".join(found), "; ".join(reading) or "not compared"


def answer(ratios, metas, fills, dist):
    """Return the answer in two sentences, from the ratio table."""
    speed = drag_label(metas[FAMILIES[0]]["parameters"]["motion"])
    counts = [len(fills[f]) for f in FAMILIES]
    n = (f"{_seeds(counts[0])} of each family" if counts[0] == counts[1] else
         " and ".join(_seeds(c, f) for c, f in zip(counts, FAMILIES)))
    q = 0.75 * dist
    draft = ratios.loc["mean_draft_N_last_quarter"]
    verb = _direction(draft, "raises", "lowers", "does not resolvably change", "changes")
    first = (f"At {speed}, over {n}, rolling resistance {verb} the draft over "
             f"{q:g}-{dist:g} mm: {draft.mean_rolling:.1f} N with it against {draft.mean_no_rolling:.1f} N "
             f"without, {_ratio_text(draft)}.")
    parts = []
    for key, what, unit in ((f"fill_mass_kg_{round(dist)}mm", "fills the bucket with {} the mass", "kg"),
                            (f"heave_mm_{round(dist)}mm", "heaves the surface above the tooth {} as high", "mm")):
        if key in ratios.index:
            r = ratios.loc[key]
            parts.append((what.format(_ratio_text(r)), f"{r.mean_rolling:.3g} against {r.mean_no_rolling:.3g} {unit}"))
    second = (f"At {dist:g} mm it " + " and ".join(p for p, _ in parts) + " as without it ("
              + "; ".join(n for _, n in parts) + ")." if parts
              else f"The records hold no fill or upheave at {dist:g} mm.")
    return [first, second]


def write_report(study_dir):
    """Write STUDY_DIR/report/ (report.md, its figures, fills.csv, ratios.csv) from the study's records
    (a report already there is replaced whole); return report.md's path."""
    study_dir = Path(study_dir)
    study, fills = read_study(study_dir)
    data = {(f, s): fill_features(folder) for f in FAMILIES for s, folder in fills[f]}
    metas = {f: data[f, fills[f][0][0]][0] for f in FAMILIES}
    dist = _distance_mm(metas[FAMILIES[0]])
    table = pd.DataFrame([dict(family=f, seed=s, path=os.path.relpath(folder, study_dir),
                               **{k: v for k, v in data[f, s][2].items() if k not in ("run", "material")})
                          for f in FAMILIES for s, folder in fills[f]])
    ratios = ratio_table(table, ratio_features(dist))
    marks = [set(m["snapshots"]) for m in (data[k][0] for k in data)]
    surface_marks = [d for d in SURFACE_MARKS_MM if all(d in m for m in marks)]
    pdr_marks = [d for d in PDR_MARKS_MM if all(d in m for m in marks)]
    stress = f"stress_{round(dist)}mm.csv"
    tmp = Path(tempfile.mkdtemp(dir=study_dir, prefix=".report-"))
    try:
        plot_forces(data, fills, dist, tmp / "forces.png")
        plot_fill(data, fills, dist, tmp / "fill_mass.png")
        if pdr_marks:
            plot_pdr_maps(data, fills, pdr_marks, tmp / "pdr_maps.png")
        if surface_marks:
            plot_surfaces(data, fills, surface_marks, tmp / "free_surface.png")
        plot_stress(fills, stress, tmp / "bucket_stress.png")
        table.to_csv(tmp / "fills.csv", index=False)
        ratios.to_csv(tmp / "ratios.csv")
        text = report_text(study, study_dir, fills, data, metas, table, ratios, dist, surface_marks, pdr_marks)
        (tmp / "report.md").write_text("\n".join(text) + "\n")
        old = study_dir / "report"
        if old.exists():
            gone = Path(tempfile.mkdtemp(dir=study_dir, prefix=".report-old-"))
            old.rename(gone / "report")
            tmp.rename(old)
            shutil.rmtree(gone)
        else:
            tmp.rename(old)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return study_dir / "report" / "report.md"


def report_text(study, study_dir, fills, data, metas, table, ratios, dist, surface_marks, pdr_marks):
    """Return report.md's lines."""
    meta = metas[FAMILIES[0]]
    seeds = {f: ", ".join(str(s) for s, _ in fills[f]) for f in FAMILIES}
    fill_rows = [[f, s, f"[{Path(folder).name}](../{os.path.relpath(folder, study_dir)})", data[f, s][0]["particles"],
                  data[f, s][0]["parameters"]["material"]["name"], data[f, s][0].get("git_revision", "?")[:12],
                  data[f, s][0].get("yade_version", "?")] for f in FAMILIES for s, folder in fills[f]]
    text = ["# With against without rolling resistance", "",
            f"Preset `{meta['parameters'].get('preset', '?')}`, drag {drag_label(meta['parameters']['motion'])} over "
            f"{dist:g} mm; seeds {seeds[FAMILIES[0]]} without and {seeds[FAMILIES[1]]} with rolling resistance, each "
            "seed its own bed per family. Made by `" + str(study.get("command", "?")) + f"` at "
            f"{study.get('git_revision', '?')} on {study.get('date', '?')}; rebuilt from the records in `fills/` by "
            "`/usr/bin/python3 postproc/report.py STUDY_DIR`. Every number below is computed from those records. "
            "Ratios are rolling / no rolling, with 95 % intervals from Student's t at the Welch-Satterthwaite "
            "degrees of freedom (independent samples: each family has its own beds); bands are the seed "
            "mean's 95 % interval (t at n - 1).", "",
            "## The answer", "", *answer(ratios, metas, fills, dist), ""]
    text += calibration_section(metas, study_dir, study)
    text += ["## Forces and fill", "",
             f"Draft and vertical force, each fill smoothed over {SMOOTH_MM:g} mm, then the seed mean and its "
             "95 % band:", "", "![draft and vertical force](forces.png)", "",
             "Fill mass (the grains inside the bucket closed by the line from the back wall's top to the tooth):", "",
             "![fill mass](fill_mass.png)", ""]
    text += ["## Ratios with / without rolling resistance", "",
             *_md_table(["feature", "no rolling: mean (sd)", "rolling: mean (sd)", "seeds", "rolling / no rolling"],
                        [[r.label, f"{_g(r.mean_no_rolling, 4)} ({_g(r.sd_no_rolling, 2)})",
                          f"{_g(r.mean_rolling, 4)} ({_g(r.sd_rolling, 2)})", f"{r.n_no_rolling} + {r.n_rolling}",
                          _ratio_text(r)] for r in ratios.itertuples()]), "",
             f"Upheave: the mean free surface within 50 mm of the tooth tip's x above the undisturbed bed's "
             f"(flow.heave). Zones (flow.pdr_zones): moving with the bucket PDR >= {PDR_MOVING:g}, the shear zone "
             f"{PDR_STILL:g} <= PDR < {PDR_MOVING:g}; cutting band (flow.shear_band_angle): a line through the tooth "
             f"tip fitted to the front of the grains ahead of it and above it with PDR >= {BAND_STILL:g}; dead-load band "
             f"(flow.dead_load_band_angle): a line through the tooth tip fitted to the front of the largest connected "
             f"body of grains with PDR >= {DEAD_LOAD_MOVING:g} above it, in degrees from the drag direction (above 90: "
             "leaning back over the bucket). The table "
             "as CSV: [ratios.csv](ratios.csv); every fill's numbers: [fills.csv](fills.csv).", ""]
    if pdr_marks:
        seeds_drawn = map_seeds(fills)
        text += ["## Flow zones", "",
                 f"PDR maps at {', '.join(f'{d}' for d in pdr_marks)} mm (seed "
                 f"{' and '.join(str(seeds_drawn[f]) for f in FAMILIES)}; PDR = |grain displacement| / |bucket "
                 f"displacement| over the next {1e3 * meta['parameters']['run']['pdr_step_m']:g} mm of drag), the "
                 "fitted cutting band dashed white, the dead-load band dash-dotted cyan (where the seed drawn has "
                 "one).", "", "![PDR maps](pdr_maps.png)", ""]
    else:
        text += ["## Flow zones", "", "The records hold no PDR file at the marks " +
                 ", ".join(map(str, PDR_MARKS_MM)) + " mm.", ""]
    if surface_marks:
        text += ["## Free surfaces", "", "Every fill's free surface (the highest grain top in bins one mean "
                 "diameter wide), the first seed's tooth tip dotted:", "", "![free surfaces](free_surface.png)", ""]
    text += ["## Bucket surface stresses", "",
             f"Normal and shear contact stress along the inside of the bucket at the end of the drag "
             f"(`stress_{round(dist)}mm.csv`), seed means and their 95 % bands (their means over the inside and "
             f"within {TOOTH_MM:g} mm of the tooth are in the ratio table):", "",
             "![bucket stresses](bucket_stress.png)", ""]
    text += ["## Speed and accuracy", ""]
    if study.get("speed_accuracy") is None:
        text += ["The study names no speed-accuracy chart.", ""]
    else:
        rel = os.path.relpath(Path(study_dir) / study["speed_accuracy"], Path(study_dir) / "report")
        text += [f"![speed and accuracy]({rel})", ""]
    text += reference_section(table, ratios, dist)
    text += ["## The fills", "", *_md_table(["family", "seed", "records", "grains", "material", "git revision",
                                             "YADE"], fill_rows), ""]
    return text


def main(argv=None):
    ap = validate.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study", metavar="STUDY_DIR", help="a folder studies/rolling_study.py wrote (study.json, fills/)")
    args = ap.parse_args(argv)
    path = write_report(args.study)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    validate.cli_main(main)
