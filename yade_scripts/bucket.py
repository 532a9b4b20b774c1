"""Parametric 2D dragline bucket: profile, facets, forces and surface stresses.

The paper's drawing is not available (reference study), so the profile is parametric.
Local frame: tooth tip at the origin, drag direction +x, y up. From the tip the profile
runs back along the tooth, the floor and the back wall:
  tip -> lip: tooth of `tooth_length_m`, rising backwards at `tooth_angle_deg`;
  lip -> heel: floor of `floor_length_m`, rising backwards at `floor_angle_deg`;
  heel -> top: back wall of `back_height_m`, leaning back by `back_lean_deg` from vertical.
Defaults give a bucket 0.353 m long and 0.200 m high (about 350 mm, reference study).
The mouth is the straight line from the top of the back wall to the tooth tip: grains whose
centres lie inside the closed polygon count as the fill.

Facets: one triangle per segment, with vertices (A, z = -Z), (A, z = +Z) and (B, z = 0).
Its cross-section at z = 0, where every grain centre lies, is exactly the segment AB; a
rectangle of two triangles would have a diagonal crossing z = 0 and double the contact
stiffness of grains touching it there. Z is the layer thickness t, beyond the particles.
"""
import math

import numpy as np

from . import validate as v

DEFAULTS = {"tooth_length_m": 0.040, "tooth_angle_deg": 25.0, "floor_length_m": 0.290,
            "floor_angle_deg": 5.0, "back_height_m": 0.160, "back_lean_deg": 10.0}
LIMITS = {"tooth_length_m": (0.0, 0.2), "tooth_angle_deg": (0.0, 80.0), "floor_length_m": (0.05, 1.0),
          "floor_angle_deg": (-30.0, 45.0), "back_height_m": (0.02, 1.0), "back_lean_deg": (-30.0, 60.0)}


def check(params):
    """Return bucket parameters (defaults filled in) checked against LIMITS."""
    params = dict(DEFAULTS, **(params or {}))
    v.known_keys("bucket", params, DEFAULTS)
    for k, (lo, hi) in LIMITS.items():
        params[k] = v.number(f"bucket.{k}", params[k], lo=lo, hi=hi)
    return params


def profile(params):
    """Return the profile vertices (tip, lip, heel, top) in the local frame, shape (4, 2), m."""
    p = check(params)
    a_t, a_f, lean = (math.radians(p[k]) for k in ("tooth_angle_deg", "floor_angle_deg", "back_lean_deg"))
    tip = np.zeros(2)
    lip = tip + p["tooth_length_m"] * np.array([-math.cos(a_t), math.sin(a_t)])
    heel = lip + p["floor_length_m"] * np.array([-math.cos(a_f), math.sin(a_f)])
    top = heel + p["back_height_m"] * np.array([-math.sin(lean), math.cos(lean)])
    return np.array([tip, lip, heel, top])


def length(params):
    """Return the horizontal length (m) of the bucket."""
    pts = profile(params)
    return float(pts[:, 0].max() - pts[:, 0].min())


def place(points, tip_xy, rot_rad):
    """Return `points` (local frame) rotated by rot_rad about the tip and moved to tip_xy."""
    c, s = math.cos(rot_rad), math.sin(rot_rad)
    return np.asarray(points) @ np.array([[c, s], [-s, c]]) + np.asarray(tip_xy)


def polygon_area(poly):
    """Return the area (m2) of a closed polygon given by its vertices."""
    x, y = np.asarray(poly).T
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def inside(poly, xy):
    """Return a boolean array: which points `xy` (n, 2) lie inside polygon `poly` (ray casting)."""
    xy = np.atleast_2d(xy)
    x, y = xy[:, 0], xy[:, 1]
    result = np.zeros(len(xy), dtype=bool)
    n = len(poly)
    for i in range(n):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
        crosses = (y1 > y) != (y2 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_at = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        result ^= crosses & (x < x_at)
    return result


def segment_distance(xy, a, b):
    """Return the distance (m) from points xy (n, 2) to segment ab, and the position s in [0, 1]."""
    xy, a, b = np.atleast_2d(xy), np.asarray(a), np.asarray(b)
    ab = b - a
    s = np.clip(((xy - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(xy - (a + s[:, None] * ab), axis=1), s


class Bucket:
    """A rigid bucket: the facet ids in a YADE scene and the tracked pose of its tooth tip."""

    def __init__(self, params, ids, tip_xy, rot_rad=0.0):
        self.params = check(params)
        self.local = profile(self.params)
        self.ids = list(ids)
        self.tip = np.array(tip_xy, dtype=float)
        self.rot = float(rot_rad)

    @classmethod
    def build(cls, O, params, steel_id, tip_xy, t, rot_rad=0.0):
        """Add the bucket's facets (one per profile segment) to the scene; return the Bucket."""
        from yade import utils
        pts = place(profile(check(params)), tip_xy, rot_rad)
        ids = [O.bodies.append(utils.facet([(a[0], a[1], -t), (a[0], a[1], t), (b[0], b[1], 0.0)],
                                           fixed=True, material=steel_id))
               for a, b in zip(pts[:-1], pts[1:])]
        return cls(params, ids, tip_xy, rot_rad)

    def points(self):
        """Return the current profile vertices (4, 2) in the scene, m."""
        return place(self.local, self.tip, self.rot)

    def polygon(self):
        """Return the closed interior polygon (tip, lip, heel, top) in the scene."""
        return self.points()

    def force(self, O):
        """Return the total contact force (Fx, Fy) on the bucket, N per slab of thickness t."""
        fx = fy = 0.0
        for i in self.ids:
            f = O.forces.f(i)
            fx += f[0]
            fy += f[1]
        return fx, fy

    def set_velocity(self, O, vel_xy, omega):
        """Give every facet the rigid-body velocity of (vel_xy at the tip, omega about z)."""
        for i in self.ids:
            b = O.bodies[i]
            rx, ry = b.state.pos[0] - self.tip[0], b.state.pos[1] - self.tip[1]
            b.state.vel = (vel_xy[0] - omega * ry, vel_xy[1] + omega * rx, 0.0)
            b.state.angVel = (0.0, 0.0, omega)

    def advance(self, vel_xy, omega, dt):
        """Advance the tracked pose (tip, rotation) by a time dt at the given velocity."""
        self.tip = self.tip + np.asarray(vel_xy) * dt
        self.rot += omega * dt

    def surface_stresses(self, O, bin_m, t):
        """Return (s_m, normal_Pa, shear_Pa): contact stresses on the inside of the bucket
        binned along the profile from the tooth tip (s = arc length), force / (bin x t)."""
        pts = self.points()
        seg_len = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        s0 = np.concatenate([[0.0], np.cumsum(seg_len)])
        nbins = int(math.ceil(s0[-1] / bin_m))
        normal, shear = np.zeros(nbins), np.zeros(nbins)
        poly = self.polygon()
        for k, fid in enumerate(self.ids):
            a, b = pts[k], pts[k + 1]
            tang = (b - a) / seg_len[k]
            for i in O.interactions.withBody(fid):
                if not i.isReal:
                    continue
                other = i.id2 if i.id1 == fid else i.id1
                c = np.array(O.bodies[other].state.pos)[:2]
                if not inside(poly, c)[0]:  # contacts on the outside of the bucket are left out
                    continue
                _, s = segment_distance(c, a, b)
                foot = a + s[0] * (b - a)
                f = np.array(i.phys.normalForce)[:2] + np.array(i.phys.shearForce)[:2]
                f = f if i.id2 == other else -f  # force on the grain
                nrm = (c - foot) / max(np.linalg.norm(c - foot), 1e-12)
                j = min(int((s0[k] + s[0] * seg_len[k]) / bin_m), nbins - 1)
                normal[j] += abs(f @ nrm)
                shear[j] += abs(f @ tang)
        centres = (np.arange(nbins) + 0.5) * bin_m
        return centres, normal / (bin_m * t), shear / (bin_m * t)
