"""Studies: multi-case investigations that produce a report (Markdown, PNG, JSON).

* :mod:`vehicle.studies.hump_study` - speed-hump ride study of the second seed (Azman, King &
  Rahnejat 2007): the anti-roll-bar finding mapped over split-hump lengths and speeds, with
  the closed forms behind its reasons in :mod:`vehicle.studies.hump_physics` and the report
  in :mod:`vehicle.studies.hump_report`.
* :mod:`vehicle.studies.ride_study` - ride over ISO 8608 random roads: MuJoCo frequency
  responses against the linear ride model, comfort and road holding against speed, road
  class, anti-roll bars and dampers.
"""
