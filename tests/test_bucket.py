"""Bucket geometry and 2D scaling (pure geometry, plus one YADE scene)."""
import math

import numpy as np
import pytest

from yade_scripts import RIG_WIDTH_M, bucket, materials
from yade_scripts.validate import InputError
from tests.conftest import ROOT


def test_default_profile_is_about_350mm_long_and_starts_at_the_tip():
    pts = bucket.profile({})
    assert np.allclose(pts[0], 0)
    assert 0.33 < bucket.length({}) < 0.37  # reference study: total length about 350 mm
    assert pts[:, 0].max() == 0  # the tooth tip is the leading point (drag direction +x)
    tooth = np.linalg.norm(pts[1] - pts[0])
    assert tooth == pytest.approx(bucket.DEFAULTS["tooth_length_m"])


def test_profile_follows_its_parameters():
    pts = bucket.profile({"floor_angle_deg": 0, "tooth_angle_deg": 0, "back_lean_deg": 0})
    assert pts[1][1] == pytest.approx(0) and pts[2][1] == pytest.approx(0)
    assert pts[3][0] == pytest.approx(pts[2][0])  # vertical back wall
    assert pts[3][1] == pytest.approx(bucket.DEFAULTS["back_height_m"])


def test_polygon_area_and_inside():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]])
    assert bucket.polygon_area(square) == pytest.approx(1)
    assert bucket.inside(square, np.array([[0.5, 0.5], [1.5, 0.5], [-0.1, 0.2]])).tolist() == [True, False, False]


def test_place_rotates_about_the_tip():
    pts = bucket.place(np.array([[0, 0], [-1, 0]]), (2, 3), math.radians(90))
    assert np.allclose(pts, [[2, 3], [2, 2]])


def test_bad_bucket_parameter_is_refused():
    with pytest.raises(InputError, match="bucket.floor_length_m"):
        bucket.check({"floor_length_m": -1})
    with pytest.raises(InputError, match="bucket.lip_mm: unknown key"):
        bucket.check({"lip_mm": 3})


def test_facets_cover_each_segment_once_at_the_layer_plane(yade_O):
    """One triangle per segment whose z = 0 cross-section is the segment: a grain pressed
    on the middle of the floor has exactly one contact with the bucket."""
    mat = materials.load(ROOT / "calibration/materials/corn-no-rolling.toml")
    g, s = materials.add_to_scene(yade_O, mat)
    t = materials.thickness(mat)
    bk = bucket.Bucket.build(yade_O, {}, s, (0.5, 0.2), t)
    assert len(bk.ids) == 3
    lip, heel = bk.points()[1], bk.points()[2]
    mid = 0.5 * (lip + heel)
    normal = np.array([-(heel - lip)[1], (heel - lip)[0]]) / np.linalg.norm(heel - lip)
    from yade import utils
    from yade.wrapper import ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, Bo1_Facet_Aabb, NewtonIntegrator
    r = 0.005
    c = mid + normal * (r * 0.9)  # 0.5 mm overlap with the floor from inside
    yade_O.bodies.append(utils.sphere((c[0], c[1], 0), r, material=g, fixed=True))
    yade_O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb()]),
                      materials.interaction_loop(mat, g, s), NewtonIntegrator(gravity=(0, 0, 0))]
    yade_O.dt = 1e-6
    yade_O.run(1, True)
    real = [i for i in yade_O.interactions if i.isReal]
    assert len(real) == 1
    fx, fy = bk.force(yade_O)
    assert math.hypot(fx, fy) == pytest.approx(real[0].phys.kn * 0.1 * r, rel=1e-6)


def test_rig_scale_factor():
    """Forces per slab of thickness t scale to the rig's 200 mm width by 0.2 / t."""
    mat = materials.load(ROOT / "calibration/materials/corn-no-rolling.toml")
    t = materials.thickness(mat)
    assert t == mat["particles"]["d_mean_m"]
    assert RIG_WIDTH_M / t == pytest.approx(20.0)
