"""Drivers: what steers, drives and brakes a car.

Signs: vehicle.conventions (steer positive left, road-wheel angle unless ``at =
"steering_wheel"``). Units SI; torques at the wheels [N m], summed over the car.

A driver is asked, once per output sample ``t_k``, for the command to reach at
``t_{k+1}``; the tyre kernel ramps linearly from the previous command, so open-loop profiles
are followed exactly at the sample instants and closed-loop controllers act as sampled
controllers with a first-order hold (one sample of delay).

Open loop: profiles (constant, step, ramp, sine, sine with dwell, table from CSV, scaled
copies) for the steer (road wheel or steering wheel, with a rate limit), the drive and
the brake torque (:class:`OpenLoopTorque`).

Closed loop:
* :class:`PathFollower` steers along a :class:`ReferencePath` (:class:`Polyline`,
  :class:`Circle`) by
  pure pursuit or by the Stanley law; its gains are scaled with speed (see the class).
* :class:`SpeedPI` holds a speed target through drive and brake torque;
  :class:`Release` lets go of the pedals (coasting) from a time or a distance on, as the
  ISO 3888-2 and FMVSS 126 drivers do.

A steering object either has ``road_wheel_angle(t)`` (open loop) or ``steer(t, obs)``
(closed loop); a longitudinal controller either ``torques(t, vx)`` or ``control(t, obs)``.
Both may have ``reset()``; :class:`Driver` dispatches.

The package: vehicle.drivers.profiles (open-loop profiles), vehicle.drivers.paths (reference
paths), vehicle.drivers.controllers (steering, speed and pedal controllers, the driver);
every public name is also here.
"""
from vehicle.drivers.controllers import (Driver, OpenLoopTorque, PathFollower, Release,
                                         SpeedPI, Steering, cruise)
from vehicle.drivers.paths import Circle, Polyline, ReferencePath
from vehicle.drivers.profiles import (Constant, Profile, Ramp, Scaled, Sine, SineWithDwell,
                                      Step, Table)

__all__ = ["Profile", "Constant", "Step", "Ramp", "Sine", "SineWithDwell", "Table", "Scaled",
           "ReferencePath", "Polyline", "Circle", "Steering", "SpeedPI", "OpenLoopTorque",
           "Release", "Driver", "cruise", "PathFollower"]
