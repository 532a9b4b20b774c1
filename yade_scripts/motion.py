"""Bucket kinematics along the drag: a prescribed path (default) or free vertical motion.

PrescribedPath: the tooth tip's pose (x, y, rotation) as a function of the horizontal
displacement d. The paper's simulations used the rig's recorded path as input, which is not
available, so the default is a synthetic dig-in: the tooth starts `engage_m` below the
surface and descends at `dig_angle_deg` until it is `max_depth_m` deep, then runs level;
no rotation. A CSV path file (disp_mm, dx_mm, dy_mm, rot_deg: offsets from the start
pose) replaces it.

FreeVertical: the rig's mechanism. Horizontal speed imposed; vertical motion integrated
from m y'' = Fy_contacts - W_eff at every step (effective weight and mass at rig scale,
scaled to the slab by t / 0.2); no rotation.
"""
import builtins
import csv
import math

import numpy as np

from . import RIG_WIDTH_M
from . import validate as v


class PrescribedPath:
    """Tooth-tip pose as a function of horizontal displacement d (m)."""

    def __init__(self, start_xy, engage_m, dig_angle_deg, max_depth_m, path_file=None):
        self.start = np.asarray(start_xy, dtype=float)
        self.engage, self.max_depth = engage_m, max_depth_m
        self.slope = math.tan(math.radians(dig_angle_deg))
        self.table = read_path(path_file) if path_file else None

    def pose(self, d):
        """Return (x, y, rot_rad) of the tooth tip at horizontal displacement d."""
        if self.table is not None:
            disp, dx, dy, rot = self.table
            return (self.start[0] + np.interp(d, disp, dx), self.start[1] + np.interp(d, disp, dy),
                    math.radians(np.interp(d, disp, rot)))
        depth = min(self.engage + d * self.slope, max(self.max_depth, self.engage))
        return self.start[0] + d, self.start[1] + self.engage - depth, 0.0

    def step(self, bucket, O, d_next, duration):
        """Set the bucket's velocity so that it reaches pose(d_next) after `duration` s."""
        x, y, rot = self.pose(d_next)
        vel = ((x - bucket.tip[0]) / duration, (y - bucket.tip[1]) / duration)
        omega = (rot - bucket.rot) / duration
        bucket.set_velocity(O, vel, omega)

    def arrive(self, bucket, d):
        """Record that the bucket has reached pose(d)."""
        x, y, rot = self.pose(d)
        bucket.tip, bucket.rot = np.array([x, y]), rot


def read_path(path):
    """Return (disp_m, dx_m, dy_m, rot_deg) arrays from a path CSV; checks columns and order."""
    try:
        with open(path) as f:
            rows = list(csv.DictReader(f))
    except OSError as err:
        raise v.InputError(f"--path: cannot read {path!r} ({err.strerror})") from None
    need = ("disp_mm", "dx_mm", "dy_mm", "rot_deg")
    if not rows or any(c not in rows[0] for c in need):
        raise v.InputError(f"--path: {path!r} needs columns {', '.join(need)}")
    cols = [np.array([v.number(f"path.{c}", r[c]) for r in rows]) for c in need]
    if cols[0][0] != 0 or np.any(np.diff(cols[0]) <= 0):
        raise v.InputError("path.disp_mm: must start at 0 and increase strictly")
    return cols[0] / 1e3, cols[1] / 1e3, cols[2] / 1e3, cols[3]


class FreeVertical:
    """Bucket free to move vertically under an effective weight; integrated every step."""

    def __init__(self, effective_weight_N, mass_kg, t):
        scale = t / RIG_WIDTH_M
        self.weight, self.mass = effective_weight_N * scale, mass_kg * scale
        self.vy = 0.0
        self.speed = 0.0
        self.bucket = None

    def attach(self, O, bucket):
        """Install the per-step vertical integrator (a PyRunner) in the scene."""
        from yade.wrapper import PyRunner
        self.bucket = bucket
        builtins._fill_free_vertical = self._step
        O.engines = O.engines + [PyRunner(command="_fill_free_vertical()", iterPeriod=1, label="freeVertical")]

    def _step(self):
        from yade import O
        fy = self.bucket.force(O)[1]
        self.vy += O.dt * (fy - self.weight) / self.mass
        self.bucket.set_velocity(O, (self.speed, self.vy), 0.0)
        self.bucket.advance((self.speed, self.vy), 0.0, O.dt)

    def step(self, bucket, O, d_next, duration):
        """Set the horizontal speed for the next sample interval (vertical is integrated)."""
        self.speed = (bucket.start_x + d_next - bucket.tip[0]) / duration

    def arrive(self, bucket, d):
        """Nothing to do: the per-step integrator tracks the pose."""
