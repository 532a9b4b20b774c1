"""A head-on collision in a material's contact law: the restitution it gives at a time step.

A linear spring-dashpot gives e = exp(-pi beta / sqrt(1 - beta^2)) in continuous time; a fill
integrates it in a few steps a contact, where the rebound also depends on where within a step the
grains first touch (the phase). The dissipation tests and the time-step benchmark
(benchmarks/restitution_dt.py) both collide grains here.
"""
from yade_scripts import materials

SPEED_M_S = 0.1
"""approach speed of each grain (a linear contact's restitution does not depend on it)"""


def rebound(O, mat, dt, radius, phase=0.0, steel=False, speed=SPEED_M_S, max_steps=20000):
    """Return (restitution, contact_steps) of a head-on collision of two discs of `radius` (m), or of
    one disc on a fixed steel box (`steel`), in the material's contact law at time step dt (s),
    without gravity or numerical damping: the separation speed over the approach speed, and the
    steps the contact lasted. The grains first touch `phase` (0 to 1) of a step after the first step."""
    from yade import utils
    if not 0 <= phase < 1:
        raise ValueError(f"phase: {phase} is not in [0, 1)")
    grain, steel_id = scene(O, mat, dt)
    gap = (1 + phase) * speed * dt  # each body closes speed * dt a step
    if steel:
        O.bodies.append(utils.box((0, -radius, 0), (4 * radius, radius, radius), fixed=True, material=steel_id))
        ids = [disc(O, grain, (0, radius + gap), radius, (0, -speed))]
        approach = lambda: -O.bodies[ids[0]].state.vel[1]  # noqa: E731
    else:
        ids = [disc(O, grain, (-radius - gap, 0), radius, (speed, 0)),
               disc(O, grain, (radius + gap, 0), radius, (-speed, 0))]
        approach = lambda: O.bodies[ids[0]].state.vel[0] - O.bodies[ids[1]].state.vel[0]  # noqa: E731
    v0, steps = approach(), 0
    for _ in range(max_steps):
        O.step()
        if any(i.isReal for i in O.interactions):
            steps += 1
        elif steps:
            return -approach() / v0, steps
    raise RuntimeError(f"the collision at dt {dt:.3g} s did not end within {max_steps} steps")


def target_restitution(mat, steel=False):
    """Return the restitution the material's dissipation model gives in continuous time: its
    contact.restitution (steel_restitution on the steel), 1 without a dashpot."""
    if not materials.viscous(mat):
        return 1.0
    c = mat["contact"]
    return c.get("steel_restitution", c["restitution"]) if steel else c["restitution"]


def scene(O, mat, dt):
    """Reset O to an empty scene of the material's grain and steel and its contact law, without
    gravity or numerical damping, at time step dt (s); return (grain_id, steel_id)."""
    from yade.wrapper import Bo1_Box_Aabb, Bo1_Sphere_Aabb, ForceResetter, InsertionSortCollider, NewtonIntegrator
    O.reset()
    grain, steel = materials.add_to_scene(O, mat)
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
                 materials.interaction_loop(mat, grain, steel), NewtonIntegrator(gravity=(0, 0, 0), damping=0)]
    O.dt = dt
    return grain, steel


def disc(O, material, xy, radius, vel=(0.0, 0.0)):
    """Add a disc of `radius` (m) at xy (m) moving at vel (m/s), free in the plane only; return its id."""
    from yade import utils
    b = utils.sphere((xy[0], xy[1], 0), radius, material=material)
    b.state.blockedDOFs = "zXY"
    b.state.vel = (vel[0], vel[1], 0)
    return O.bodies.append(b)
