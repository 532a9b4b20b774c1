"""The engine list every scene runs: reset, collide, interact, integrate."""
from . import materials


def standard(mat, grain_id, steel_id, gravity=(0, -9.81, 0)):
    """Return [ForceResetter, InsertionSortCollider, InteractionLoop, NewtonIntegrator] for `mat`.

    The collider's targetInterv = -1 keeps the full Verlet distance for every body: YADE's
    default (30) shrinks the sweep of slow grains so that a vibrating settled bed re-sorts
    at three steps out of four; with -1 it re-sorts only when a grain has moved far enough,
    with the same contacts (measured on the default bed: same velocities, 18 % less time).
    Cundall damping from the material file.
    """
    from yade.wrapper import (ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, Bo1_Box_Aabb,
                              Bo1_Facet_Aabb, NewtonIntegrator)
    return [ForceResetter(),
            InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb(), Bo1_Facet_Aabb()], targetInterv=-1,
                                  label="collider"),
            materials.interaction_loop(mat, grain_id, steel_id),
            NewtonIntegrator(gravity=gravity, damping=mat["contact"]["damping"], label="newton")]


def advance(O, n):
    """Run n steps in the calling thread: O.run(n, True) costs about 40 ms per call here
    (thread start and polling), which dominates short chunks; O.step() costs about 1 us."""
    step = O.step
    for _ in range(n):
        step()
