"""Physics check of the rolling law: a sphere rolling on a flat box (Ai et al. 2011 verification).

With a capped moment M = eta r Fn and rolling without slip, a solid sphere decelerates at
a = (5/7) eta g. Without the rolling law it keeps its speed (no damping, no moment).
"""
import copy

import pytest

from yade_scripts import materials
from tests.conftest import ROOT


def roll(O, mat, v0=0.5, time_s=0.05):
    from yade import utils
    from yade.wrapper import ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, Bo1_Box_Aabb, NewtonIntegrator
    g, s = materials.add_to_scene(O, mat)
    O.bodies.append(utils.box((0, -0.01, 0), (1, 0.01, 0.01), fixed=True, material=s))
    r = 0.004
    b = utils.sphere((-0.5, r, 0), r, material=g)  # solid-sphere mass and inertia (0.4 m r^2)
    b.state.blockedDOFs = "zXY"
    O.bodies.append(b)
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
                 materials.interaction_loop(mat, g, s), NewtonIntegrator(gravity=(0, -9.81, 0), damping=0)]
    O.dt = 2e-6
    O.run(20000, True)  # settle onto the box
    b.state.vel = (v0, 0, 0)
    b.state.angVel = (0, 0, -v0 / r)
    O.run(int(time_s / O.dt), True)
    return (v0 - b.state.vel[0]) / time_s


def material(eta):
    mat = copy.deepcopy(materials.load(ROOT / "calibration/materials/corn-rolling.toml"))
    mat["contact"]["damping"] = 0.0
    mat["rolling"].update(enabled=eta > 0, eta_roll=eta, alpha_kr=0.5 if eta > 0 else 0.0)
    return mat


@pytest.mark.parametrize("eta", [0.05, 0.2])
def test_rolling_sphere_decelerates_at_five_sevenths_eta_g(yade_O, eta):
    a = roll(yade_O, material(eta))
    assert a == pytest.approx(5 / 7 * eta * 9.81, rel=0.02)


def test_without_rolling_law_the_sphere_keeps_rolling(yade_O):
    a = roll(yade_O, material(0.0))
    assert abs(a) < 0.002 * 9.81
