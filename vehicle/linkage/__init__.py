"""Linkage suspensions (double wishbone, MacPherson strut) as MuJoCo mechanisms, and the
kinematics-and-compliance rig that measures them.

* vehicle.linkage.hardpoints -- the hardpoint files (left corner, mirrored in code; front or
  rear axle; optional link compliance);
* vehicle.linkage.build -- the MJCF of one corner (PyMJCF), loop closure and statics;
* vehicle.linkage.corner -- one corner alone: its closure at an imposed wheel travel and
  tie-rod length, its weight at the tyre;
* vehicle.linkage.setup -- the car's set-up of a linkage axle from that corner (coil-over,
  travel rate, steer ratio, steering map);
* vehicle.linkage.car -- a linkage axle on the car (masses, springs, steering, stops);
* vehicle.linkage.rig -- the K&C machine (body fixed, wheels on pads); it measures the car,
  the car never builds it;
* vehicle.linkage.kc -- the K&C tests on the rig: design point, bump, roll, contact-patch
  forces, link compliance, bump-steer trim.

Reports built on them live in vehicle.studies (kc_report: ``vehicle kc``; linkage_compare:
``vehicle linkage-compare``).
"""
from vehicle.linkage.hardpoints import (DOUBLE_WISHBONE, MCPHERSON, Hardpoints, HardpointError,
                                        load_hardpoints)

__all__ = ["Hardpoints", "HardpointError", "load_hardpoints", "DOUBLE_WISHBONE", "MCPHERSON"]
