"""A scene that makes YADE print a WARNING for every contact at every step (pitfall 4:
useIncrementalForm=False with a capped rolling moment). Bounded unless UNBOUNDED=1."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
from yade_scripts import runtime  # noqa: E402

if os.environ.get("UNBOUNDED") == "1":
    runtime.import_yade()
else:
    runtime.start_run()
from yade import O, utils  # noqa: E402
from yade.wrapper import (CohFrictMat, ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, InteractionLoop,  # noqa: E402
                          Ig2_Sphere_Sphere_ScGeom6D, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys,
                          Law2_ScGeom6D_CohFrictPhys_CohesionMoment, NewtonIntegrator)

m = O.materials.append(CohFrictMat(young=1e7, momentRotationLaw=True, etaRoll=0.1, isCohesive=False))
for i in range(10):
    O.bodies.append(utils.sphere((0.0099 * i, 0, 0), 0.005, material=m))
O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb()]),
             InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D()], [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys()],
                             [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=False,
                                                                        always_use_moment_law=True)]),
             NewtonIntegrator(gravity=(0, -9.81, 0))]
O.dt = 1e-6
for b in O.bodies:
    b.state.angVel = (0, 0, 100.0)
O.run(int(sys.argv[1]) if len(sys.argv) > 1 else 2000, True)
print("done", flush=True)
