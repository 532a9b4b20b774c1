"""Reading run records (no YADE needed): refuses folders whose meta.json is not complete."""
from pathlib import Path

import pandas as pd

from yade_scripts.records import IncompleteRecord, read_meta

__all__ = ["IncompleteRecord", "read_meta", "load_fill", "bed_and_overlap", "drag_steps_and_wall", "table_path", "read_table", "windowed_mean",
           "row_at", "drag_label"]


def table_path(folder, name):
    """Return the path of a record's table `name` (e.g. "force.csv") or of its gzip copy `name`.gz
    (a study folder keeps its fills' records compressed); None if neither exists."""
    for path in (Path(folder) / name, Path(folder) / f"{name}.gz"):
        if path.exists():
            return path
    return None


def read_table(folder, name):
    """Return a record's table `name` (or `name`.gz) as a DataFrame; FileNotFoundError if neither exists."""
    path = table_path(folder, name)
    if path is None:
        raise FileNotFoundError(f"{folder}: no {name}")
    return pd.read_csv(path)


def load_fill(folder):
    """Return (meta, force DataFrame) of a complete fill record folder."""
    meta = read_meta(folder)
    return meta, read_table(folder, "force.csv")


def bed_and_overlap(folder):
    """Return a complete fill's bed bulk density (kg/m3) and settled surface (mm above the floor),
    and the largest mean and 99th-percentile overlap / d over its overlap.csv, in the scene and near
    the tooth (nan where a fill made before overlap.csv, or before its tooth columns, has none)."""
    meta = read_meta(folder)
    try:
        ov = read_table(folder, "overlap.csv")
    except FileNotFoundError:
        ov = pd.DataFrame(columns=["mean_overlap_d", "p99_overlap_d"], dtype=float)
    return dict(bulk_density_kg_m3=meta["bed"]["bulk_density_kg_m3"], bed_surface_mm=1e3 * meta["bed"]["surface_m"],
                mean_overlap_d=ov.mean_overlap_d.max(),
                p99_overlap_d=ov.p99_overlap_d.max(),
                tooth_p99_overlap_d=ov.get("tooth_p99_overlap_d", pd.Series(dtype=float)).max())


def drag_steps_and_wall(force):
    """Return (steps, wall_s) of a fill's drag, from its first force sample to its last: the steps
    and time spent on the bed before the drag are not the drag's."""
    first, last = force.iloc[0], force.iloc[-1]
    return int(last.steps - first.steps), float(last.wall_s - first.wall_s)


def windowed_mean(force, column, lo_mm, hi_mm):
    """Return the mean of `column` over lo_mm <= disp_mm <= hi_mm."""
    sel = force[(force.disp_mm >= lo_mm) & (force.disp_mm <= hi_mm)]
    if sel.empty:
        raise ValueError(f"no samples between {lo_mm} and {hi_mm} mm")
    return float(sel[column].mean())


def row_at(force, disp_mm):
    """Return the force record's row (a pandas Series) sampled nearest to disp_mm."""
    return force.iloc[(force.disp_mm - disp_mm).abs().argmin()]


def drag_label(motion):
    """Return a fill's drag speed as text from its motion parameters: "200 mm/s", or with a
    speed step "50 mm/s, 10 from 550 mm"."""
    text = f"{motion['speed_m_s'] * 1e3:g} mm/s"
    if "slow_from_m" in motion:
        text += f", {motion['slow_speed_m_s'] * 1e3:g} from {motion['slow_from_m'] * 1e3:g} mm"
    return text
