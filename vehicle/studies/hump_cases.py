"""The grid of the speed-hump study (vehicle.studies.hump_study): hump lengths and speeds,
layouts, the no-bar overrides, the measures of the map and the case of one run. Shared by
the study, its closed forms (hump_physics) and its report (hump_report).
"""
from __future__ import annotations

from dataclasses import dataclass

from vehicle.conventions import CORNERS, mps

LENGTHS_M = (0.9, 1.8, 3.7)
SPEEDS_KMH = (5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0)
FULL_SPEEDS_KMH = (10.0, 40.0)
LAYOUTS = ("split", "full")
NO_BAR = {"suspension.front.anti_roll_bar_rate": 0.0, "suspension.rear.anti_roll_bar_rate": 0.0}

#: travel measures of the map (see the module docstring); each corner is one too
TRAVEL_MEASURES = ("front", "rear", "all", "rms")
MEASURE_NAMES = {"front": "front-axle peak |travel|", "rear": "rear-axle peak |travel|",
                 "all": "all-corner peak |travel|", "rms": "r.m.s. travel (4 corners)",
                 "fl": "fl peak |travel|", "fr": "fr peak |travel|", "rl": "rl peak |travel|",
                 "rr": "rr peak |travel|", "roll": "peak |roll|", "roll_rate": "peak |roll rate|",
                 "a_w": "seat a_w (Wk)", "front_bounce": "front bounce/pitch part",
                 "rear_bounce": "rear bounce/pitch part", "front_twist": "front-axle twist",
                 "rear_twist": "rear-axle twist"}
#: the parts of each axle's travel: bounce/pitch (mean of the axle's corners) and twist (half
#: the left-right difference); the bars act on the twist only
PART_MEASURES = ("front_bounce", "rear_bounce", "front_twist", "rear_twist")
MAP_MEASURES = CORNERS + TRAVEL_MEASURES + ("roll", "roll_rate", "a_w") + PART_MEASURES


@dataclass(frozen=True)
class Case:
    speed_kmh: float
    length_m: float
    layout: str       # "split" (left track only) or "full" (both tracks)
    bar: bool         # True: the preset's anti-roll bars; False: both bars removed

    @property
    def name(self) -> str:
        return (f"{self.layout}_{self.length_m:g}m_{self.speed_kmh:g}kmh_"
                f"{'bar' if self.bar else 'nobar'}")

    @property
    def overrides(self) -> dict:
        return {} if self.bar else dict(NO_BAR)

    @property
    def speed(self) -> float:
        return mps(self.speed_kmh)


def cases(speeds=SPEEDS_KMH, lengths=LENGTHS_M, full_speeds=FULL_SPEEDS_KMH) -> list[Case]:
    """Every case of the grid: split humps at every (length, speed), full-width ones at every
    (length, full speed), each with and without the bars."""
    out = [Case(float(v), float(l), "split", bar) for l in lengths for v in speeds
           for bar in (True, False)]
    out += [Case(float(v), float(l), "full", bar) for l in lengths for v in full_speeds
            for bar in (True, False)]
    return out


__all__ = ["LENGTHS_M", "SPEEDS_KMH", "FULL_SPEEDS_KMH", "LAYOUTS", "NO_BAR", "TRAVEL_MEASURES",
           "MEASURE_NAMES", "PART_MEASURES", "MAP_MEASURES", "Case", "cases"]
