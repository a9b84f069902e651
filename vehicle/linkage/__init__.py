"""Linkage suspensions (double wishbone, MacPherson strut) as MuJoCo mechanisms, and the
kinematics-and-compliance rig that measures them.

* vehicle.linkage.hardpoints -- the hardpoint files (left corner, mirrored in code; front or
  rear axle; optional link compliance);
* vehicle.linkage.build -- the MJCF of one corner (PyMJCF), loop closure and statics;
* vehicle.linkage.kc -- the K&C rig: bump, rebound, roll, contact-patch forces, link
  compliance, bump-steer trim; CSV, PNG and JSON;
* vehicle.linkage.car -- a linkage axle on the car (springs, masses, steering map);
* vehicle.linkage.compare -- the linkage car against the equivalent car and the planar
  model fitted from the rig (``vehicle linkage-compare``).
"""
from vehicle.linkage.hardpoints import (DOUBLE_WISHBONE, MCPHERSON, Hardpoints, HardpointError,
                                        load_hardpoints)

__all__ = ["Hardpoints", "HardpointError", "load_hardpoints", "DOUBLE_WISHBONE", "MCPHERSON"]
