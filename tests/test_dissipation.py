"""Physics checks of the dissipation model (docs/dissipation.md).

A linear spring-dashpot contact of damping ratio beta gives a binary collision the coefficient
of restitution e = exp(-pi beta / sqrt(1 - beta^2)); materials.damping_ratio inverts it. Two
discs colliding head on, and a disc dropped on a steel wall, must rebound at e times their
approach speed (measured within 1.2 %: the contact lasts some 90 steps here).
"""
import copy

import pytest

from yade_scripts import apparatus, collision, engines, materials, packing, validate
from tests.conftest import ROOT

NO_ROLLING = ROOT / "calibration/materials/corn-no-rolling.toml"


def plain_material():
    """The calibrated no-rolling material without any dissipation."""
    mat = copy.deepcopy(materials.load(NO_ROLLING))
    for k in ("restitution", "steel_restitution", "damp_gravity"):
        mat["contact"].pop(k, None)
    mat["contact"]["damping"] = 0.0
    return mat


def viscous_material(e, e_steel=None):
    mat = plain_material()
    mat["contact"]["restitution"] = e
    if e_steel is not None:
        mat["contact"]["steel_restitution"] = e_steel
    return materials.check(mat)


def fine_dt(mat):
    """A twentieth of the fills' stable step: some 90 steps a contact, near continuous time."""
    return 0.05 * packing.stable_dt(mat)


@pytest.mark.parametrize("e", [0.3, 0.6])
def test_two_discs_rebound_at_the_restitution(yade_O, e):
    mat = viscous_material(e)
    restitution, steps = collision.rebound(yade_O, mat, fine_dt(mat), 0.005)
    assert steps > 50
    assert restitution == pytest.approx(e, rel=0.02)


@pytest.mark.parametrize("e, e_steel", [(0.4, None), (0.318, 0.5)])
def test_a_disc_rebounds_from_the_steel_at_the_steel_restitution(yade_O, e, e_steel):
    mat = viscous_material(e, e_steel)
    assert collision.target_restitution(mat, steel=True) == (e_steel or e)
    restitution, _ = collision.rebound(yade_O, mat, fine_dt(mat), 0.005, steel=True)
    assert restitution == pytest.approx(e_steel or e, rel=0.02)


def test_without_a_dashpot_the_collision_is_elastic(yade_O):
    mat = plain_material()
    assert collision.target_restitution(mat) == 1.0
    restitution, _ = collision.rebound(yade_O, mat, fine_dt(mat), 0.005, phase=0.5)
    assert restitution == pytest.approx(1.0, abs=1e-4)


def test_the_switch_from_the_deposit_keeps_the_damping_ratio(yade_O):
    """apparatus.switch_to_material scales kn and the masses of a settled sample: a dashpot made at the
    deposit's values must keep its damping ratio (cn scales with sqrt(kn m))."""
    mat = viscous_material(0.3)
    g, s = apparatus.new_scene(yade_O, mat)
    ids = [collision.disc(yade_O, g, (x, 0), 0.005) for x in (-0.00495, 0.00495)]
    yade_O.engines[-1].gravity = (0, 0, 0)
    yade_O.step()
    apparatus.switch_to_material(yade_O, mat, ids)
    i = next(i for i in yade_O.interactions if i.isReal)
    m1, m2 = (yade_O.bodies[k].state.mass for k in ids)
    beta = i.phys.cn / (2 * (m1 * m2 / (m1 + m2) * i.phys.kn) ** 0.5)
    assert beta == pytest.approx(materials.damping_ratio(0.3), rel=1e-9)
    assert yade_O.engines[-1].damping == 0.0


def test_preparation_damps_whatever_the_material_and_the_drag_takes_the_materials():
    mat = viscous_material(0.3)
    mat["contact"]["damp_gravity"] = False
    assert engines.newton_damping(mat) == {"damping": 0.0, "dampGravity": False}
    assert engines.newton_damping(mat, preparation=True) == {"damping": engines.PREPARATION_DAMPING,
                                                             "dampGravity": True}


def test_the_bed_does_not_depend_on_the_drags_cundall_damping():
    mat = plain_material()
    other = copy.deepcopy(mat)
    other["contact"].update(damping=0.0, damp_gravity=False)
    key = lambda m: packing.bed_key(m, 1.7, 0.46875, 0.06, 1)  # noqa: E731
    assert key(other) == key(mat)
    other["contact"]["restitution"] = 0.3  # a dashpot acts while the bed settles: another bed
    assert key(other) != key(mat)


@pytest.mark.parametrize("change, message", [
    (lambda m: m["contact"].update(restitution=0.0), "contact.restitution"),
    (lambda m: m["contact"].update(restitution=1.5), "contact.restitution"),
    (lambda m: m["contact"].update(damp_gravity="no"), "contact.damp_gravity"),
    (lambda m: m["contact"].update(kn_N_m=1e300), "contact.kn_N_m"),
    (lambda m: m["contact"].update(steel_restitution=0.5), "contact.steel_restitution: give contact.restitution"),
    (lambda m: m["contact"].update(restitution=0.318, steel_restitution=0.6), "contact.steel_restitution"),
    (lambda m: (m["rolling"].update(enabled=True, eta_roll=0.2, alpha_kr=0.5),
                m["contact"].update(restitution=0.3)), "contact.restitution: the rolling law"),
])
def test_bad_dissipation_fields_are_refused_by_name(change, message):
    mat = plain_material()
    change(mat)
    with pytest.raises(validate.InputError, match=message):
        materials.check(mat)


def test_damping_ratio_inverts_the_restitution():
    import math
    for e in (0.1, 0.318, 0.5, 0.9):
        b = materials.damping_ratio(e)
        assert math.exp(-math.pi * b / math.sqrt(1 - b * b)) == pytest.approx(e, rel=1e-12)


def test_at_the_default_step_the_dashpot_keeps_the_corn_restitution_within_15_pct(yade_O):
    """The fills integrate a contact in 4-8 steps (docs/time-step.md): averaged over where in a
    step the grains first touch, the calibrated material still rebounds within 15 % of its 0.318
    (benchmarks/results/time-step/restitution: -10 % at the mean grain, 0.8), and never gains
    energy; a step twice as long (safety 1.6) lets the smallest grains do both."""
    from yade_scripts import fill
    mat = materials.load(NO_ROLLING)
    r_min, r_mean, _ = packing.radius_range(mat)
    safety = fill.load_config("default")["run"]["dt_safety"]
    es = [collision.rebound(yade_O, mat, packing.stable_dt(mat, safety), r_mean, phase=k / 8)[0] for k in range(8)]
    assert sum(es) / 8 == pytest.approx(mat["contact"]["restitution"], rel=0.15)
    assert max(es) < 1
    coarse = [collision.rebound(yade_O, mat, packing.stable_dt(mat, 2 * safety), r_min, phase=k / 4)[0]
              for k in range(4)]
    assert max(coarse) > 1


def test_a_collision_refuses_a_phase_outside_a_step(yade_O):
    with pytest.raises(ValueError, match="phase: 1 is not in"):
        collision.rebound(yade_O, plain_material(), 1e-6, 0.005, phase=1)
