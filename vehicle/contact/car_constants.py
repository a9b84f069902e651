"""What the contact kernel needs to know of one car: a typed record (units in the names' notes),
built once per parameter set from the vehicle parameters and their derived figures."""
from __future__ import annotations

from dataclasses import dataclass

from vehicle.formulas import drive_split


@dataclass(frozen=True)
class CarConstants:
    """One car's constants for the kernel's tables (vehicle.contact.tables.TyrePipeline).

    Pairs are (front axle, rear axle). Steer, drive and brake limits act on the driver's
    commands (vehicle.contact.commands); the rest sets up each wheel's row."""

    wheelbase: float                          #: m
    track_front: float                        #: m
    ackermann: float                          #: 1 (0 parallel steer, 1 full Ackermann)
    max_torque: float                         #: N m, at the wheels in total
    max_power: float                          #: W
    max_steer: float                          #: rad, road-wheel angle
    drive_split: tuple[float, float]          #: share of the drive torque per axle
    brake_split: tuple[float, float]          #: share of the brake torque per axle
    static_corner_load: tuple[float, float]   #: N, one wheel of each axle
    low_speed: float                          #: m/s, the low-speed range of the tyre states
    low_speed_damping: float                  #: N s/m, the patch's damping at standstill
    transient: bool                           #: slips from deflection states (else steady)
    #: kg m^2, one wheel's spin inertia per axle; None on a rig that has no spinning wheel mass
    spin_inertia: tuple[float, float] | None = None
    carcass_damping_ratio: float = 0.0        #: 1
    contact_points: int = 1                   #: radial springs of the enveloping contact
    contact_half_angle: float = 0.6           #: rad, the springs' half arc

    @classmethod
    def of(cls, params, derived) -> "CarConstants":
        """From vehicle parameters (vehicle.params.VehicleParams) and their derived figures
        (vehicle.derived.derive)."""
        p = params
        return cls(
            wheelbase=p.wheelbase, track_front=p.front.track,
            ackermann=p["steering.ackermann"], max_torque=p["driveline.max_torque"],
            max_power=p["driveline.max_power"], max_steer=p["steering.max_road_wheel_angle"],
            drive_split=drive_split(p["driveline.layout"],
                                    p["driveline.front_torque_fraction"]),
            brake_split=(p["brakes.front_fraction"], 1 - p["brakes.front_fraction"]),
            static_corner_load=(derived.front.static_corner_load,
                                derived.rear.static_corner_load),
            low_speed=p["tyre.low_speed"], low_speed_damping=p["tyre.low_speed_damping"],
            transient=bool(p["tyre.transient"]),
            spin_inertia=(p.front.wheel_spin_inertia, p.rear.wheel_spin_inertia),
            carcass_damping_ratio=p["tyre.carcass_damping_ratio"],
            contact_points=int(p["tyre.contact_points"]),
            contact_half_angle=p["tyre.contact_half_angle"])
