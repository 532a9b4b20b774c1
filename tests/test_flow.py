"""Known answers of the record measures in postproc/flow.py and postproc/stats.py (no YADE)."""
import math

import numpy as np
import pandas as pd

from postproc.flow import disturbed_gaps, heave, packing_fraction, shear_band_angle


def lattice(r_mm, length_mm, height_mm):
    """Return a square lattice of discs of radius r_mm touching each other (area fraction pi/4)."""
    x, y = np.meshgrid(np.arange(r_mm, length_mm, 2 * r_mm), np.arange(r_mm, height_mm, 2 * r_mm))
    return pd.DataFrame(dict(x_mm=x.ravel(), y_mm=y.ravel(), r_mm=r_mm))


def test_packing_fraction_of_a_square_lattice_is_pi_over_4():
    snap = lattice(5.0, 1000.0, 300.0)
    assert abs(packing_fraction(snap, 0.0, 1000.0, 25, 125) - math.pi / 4) < 1e-9


def test_heave_is_the_height_of_a_mound_over_the_tooth():
    bed = lattice(5.0, 1000.0, 200.0)
    mound = lattice(5.0, 200.0, 30.0).assign(x_mm=lambda d: d.x_mm + 400.0, y_mm=lambda d: d.y_mm + 200.0)
    snap = pd.concat([bed, mound])  # a 30 mm (3-grain) mound over x = 400..600 mm on a 200 mm bed
    assert heave(snap, 500.0, 200.0) == 30.0
    assert heave(snap, 800.0, 200.0) == 0.0


def test_disturbed_gaps_are_the_distances_of_the_moving_grains_to_floor_and_end_wall():
    snap = lattice(5.0, 1000.0, 300.0)
    box = (snap.x_mm > 300) & (snap.x_mm < 700) & (snap.y_mm > 120)  # grain centres 305-695, 125-295 mm
    pdr = snap.assign(pdr=np.where(box, 0.5, 0.05))  # the rest moved, but less than the 0.1 threshold
    assert disturbed_gaps(pdr, 1000.0) == dict(floor_gap_mm=125.0, wall_gap_mm=305.0)


def test_shear_band_angle_finds_the_front_of_a_wedge():
    snap = lattice(5.0, 600.0, 250.0)
    for angle in (30.0, 45.0):
        # grains left of a line rising from the tip (0, 0) at `angle` move, the rest stand still
        pdr = snap.assign(pdr=np.where(snap.x_mm <= snap.y_mm / math.tan(math.radians(angle)), 1.0, 0.0))
        assert abs(shear_band_angle(pdr, 0.0, 0.0) - angle) < 2.0  # one-diameter bands and lattice steps


def test_ratio_of_means_and_its_standard_error():
    from postproc.stats import ratio_of_means
    r, se = ratio_of_means([9.0, 11.0], [18.0, 22.0])
    # means 10 and 20 with standard errors 1 and 2: both 10 % relative, so 2 * sqrt(0.1^2 + 0.1^2)
    assert r == 2.0 and abs(se - 2 * math.sqrt(0.02)) < 1e-12
    assert math.isnan(ratio_of_means([10.0], [20.0])[1])


def test_ratio_interval_widens_with_few_seeds():
    from postproc.stats import ratio_interval
    # equal relative scatter on both sides: Welch's degrees of freedom are n_a + n_b - 2
    r, se, half = ratio_interval([9.0, 11.0], [18.0, 22.0])
    assert r == 2.0 and abs(half / se - 4.302653) < 1e-5  # t(0.975, 2)
    r, se, half = ratio_interval([9.0, 11.0, 10.0, 9.0, 11.0], [18.0, 22.0, 20.0, 18.0, 22.0])
    assert abs(half / se - 2.306004) < 1e-5  # t(0.975, 8)
    assert math.isnan(ratio_interval([10.0], [20.0])[2])
