"""Plain-file records: CSV tables and a meta.json whose `complete: true` is written last.

Every write goes to a temporary file in the same folder and is renamed into place, so a
reader sees either the old or the new file, never half of one. Needs no YADE.
"""
import csv
import io
import json
import os
import subprocess
import tempfile
from pathlib import Path

from .validate import InputError


class IncompleteRecord(RuntimeError):
    """A record folder whose meta.json lacks `complete: true`."""


def atomic_write_text(path, text):
    """Write `text` to `path` atomically (temporary file + rename)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_csv(path, columns, rows):
    """Write rows (sequences in `columns` order) as CSV, atomically. Floats keep full precision."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for row in rows:
        w.writerow([repr(float(v)) if isinstance(v, float) else v for v in row])
    atomic_write_text(path, buf.getvalue())


def write_json(path, data):
    """Write `data` as indented JSON, atomically."""
    atomic_write_text(path, json.dumps(data, indent=2, sort_keys=False, default=_jsonable) + "\n")


def _jsonable(obj):
    if hasattr(obj, "tolist"):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def prepare_out_dir(out, force=False, resume=False):
    """Return `out` as a Path ready for a run; refuse to overwrite an existing non-empty folder."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out: {str(out)!r} exists and is not a folder")
    if out.exists() and any(out.iterdir()) and not (force or resume):
        raise InputError(f"--out: {str(out)!r} exists and is not empty (use --force to overwrite or --resume)")
    if resume and not (out / "checkpoint.json").exists():
        raise InputError(f"--resume: no checkpoint in {str(out)!r}")
    if force and not resume and out.exists():
        for p in out.iterdir():
            if p.is_file():
                p.unlink()
    out.mkdir(parents=True, exist_ok=True)
    return out


def read_meta(folder):
    """Return meta.json of a record folder; raise IncompleteRecord unless it says complete."""
    path = Path(folder) / "meta.json"
    if not path.exists():
        raise IncompleteRecord(f"{folder}: no meta.json (run not finished or not a record folder)")
    meta = json.loads(path.read_text())
    if meta.get("complete") is not True:
        raise IncompleteRecord(f"{folder}: meta.json has no 'complete: true' (run unfinished or killed)")
    return meta


def stopped(folder):
    """Return the `stopped` entry ({at_mm, reason}) of a record folder that a runtime guard stopped,
    else None (no meta.json, or a run not stopped)."""
    path = Path(folder) / "meta.json"
    return json.loads(path.read_text()).get("stopped") if path.exists() else None


def fill_physics(parameters):
    """Return a fill's parameters (a config or its meta.json's) as plain JSON without what does not
    change the fill: the preset's name, the material file's place and its [calibration]
    provenance. Two fills with equal physics are the same fill (the fill store's key)."""
    p = json.loads(json.dumps(parameters, default=str))
    p.pop("preset", None)
    for k in ("source_file", "calibration", "description"):
        p["material"].pop(k, None)
    return p


def first_difference(a, b, path=""):
    """Return the dotted key of the first entry in which the nested dicts a and b differ, or None."""
    missing = object()  # a key set to None differs from one that is absent
    for k in sorted(set(a) | set(b)):
        x, y, here = a.get(k, missing), b.get(k, missing), f"{path}.{k}" if path else k
        if isinstance(x, dict) and isinstance(y, dict):
            found = first_difference(x, y, here)
            if found:
                return found
        elif x != y:
            return here
    return None


def provenance():
    """Return the software a record was made with: yade_version, malloc, git_revision."""
    from .runtime import allocator, yade_version
    return dict(yade_version=yade_version(), malloc=allocator(), git_revision=git_revision())


def git_revision(repo=None):
    """Return the git revision of the project (with '+dirty' if modified), or 'unknown'."""
    repo = repo or Path(__file__).resolve().parents[1]
    try:
        rev = subprocess.run(["git", "-C", str(repo), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(repo), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return (rev + ("+dirty" if dirty else "")) if rev else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"
