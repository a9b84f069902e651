"""Studies and reports: the applications built on the library, each producing files
(Markdown, PNG, CSV, JSON) for a ``vehicle`` sub-command. They import the library; nothing in
the library (vehicle/*.py, analytic/, linkage/, manoeuvres/, tyres/, drivers/) imports them.

* :mod:`vehicle.studies.hump_study` - speed-hump ride study of the second seed (Azman, King &
  Rahnejat 2007): the anti-roll-bar finding mapped over split-hump lengths and speeds; its
  grid and measures in :mod:`vehicle.studies.hump_cases`, the closed forms behind its
  reasons in :mod:`vehicle.studies.hump_physics` and the report in
  :mod:`vehicle.studies.hump_report` (``vehicle study hump``).
* :mod:`vehicle.studies.ride_study` - ride over ISO 8608 random roads: MuJoCo frequency
  responses against the linear ride model, comfort and road holding against speed, road
  class, anti-roll bars and dampers (``vehicle study ride``).
* :mod:`vehicle.studies.kc_report` - the K&C rig's figures and curves of a linkage axle
  (vehicle.linkage.kc; ``vehicle kc``).
* :mod:`vehicle.studies.linkage_compare` - the linkage car against the equivalent car and the
  planar model fitted from the rig (``vehicle linkage-compare``).
* :mod:`vehicle.studies.enveloping_study` - single-point against multi-point tyre contact
  over a hump and a step (``vehicle enveloping``).
"""
